import { describe, expect, it } from "vitest";
import { decodeFrame } from "../src/connection";
import { FrameStore } from "../src/frames";
import { packFrame } from "./helpers";

function fill(store: FrameStore, steps: number[], n = 2): void {
  for (const s of steps) store.push(decodeFrame(packFrame(s, s * 0.01, Array.from({ length: 2 * n }, (_, k) => s * 10 + k)), n));
}

describe("FrameStore", () => {
  it("keeps every frame, positions copied out of the message", () => {
    const store = new FrameStore();
    store.clear(2);
    fill(store, [0, 1, 2, 3]);
    expect(store.count).toBe(4);
    expect(Array.from(store.positions(2))).toEqual([20, 21, 22, 23]);
    expect(store.stepAt(3)).toBe(3);
    expect(store.total.data[0]).toBeCloseTo(1.5 - 2.25);
  });

  it("spans chunks (256 frames each) without mixing frames", () => {
    const store = new FrameStore();
    store.clear(1);
    fill(store, Array.from({ length: 600 }, (_, k) => k), 1);
    expect(store.count).toBe(600);
    expect(Array.from(store.positions(255))).toEqual([2550, 2551]);
    expect(Array.from(store.positions(256))).toEqual([2560, 2561]);
    expect(Array.from(store.positions(599))).toEqual([5990, 5991]);
  });

  it("keeps a frame decoded into nextPositions without copying it, and where a reset moves it", () => {
    const store = new FrameStore();
    store.clear(1);
    const frame = (s: number, xy: Float32Array) =>
      ({ step: s, t: s, kinetic: 0, potential: 0, momentumX: 0, momentumY: 0, xy, strain: new Float32Array(0), box: null });
    for (let s = 0; s < 300; s++) {
      const slot = store.nextPositions();
      slot.set([s, -s]);
      store.push(frame(s, slot));
    }
    expect(Array.from(store.positions(0))).toEqual([0, -0]);
    expect(Array.from(store.positions(299))).toEqual([299, -299]);
    // The next slot is handed out before the frame says it starts the run over.
    const slot = store.nextPositions();
    slot.set([7, 8]);
    store.push(frame(0, slot));
    expect(store.count).toBe(1);
    expect(Array.from(store.positions(0))).toEqual([7, 8]);
  });

  it("keeps each frame's box as the server sent it, null where it sent none", () => {
    const store = new FrameStore();
    store.clear(1);
    const box = { minX: -1, minY: -2, maxX: 3, maxY: 4 };
    store.push({ step: 0, t: 0, kinetic: 0, potential: 0, momentumX: 0, momentumY: 0, xy: Float32Array.of(1, 1), strain: new Float32Array(0), box });
    fill(store, [1], 1);
    expect(store.box(0)).toEqual(box);
    expect(store.box(1)).toBeNull();
    expect(() => store.box(2)).toThrow(RangeError);
  });

  it("starts over when a frame's step is not after the last (the run was reset)", () => {
    const store = new FrameStore();
    store.clear(2);
    fill(store, [0, 1, 2, 0]);
    expect(store.count).toBe(1);
    expect(store.stepAt(0)).toBe(0);
  });

  it("finds the frame at or before a step, with strided frames", () => {
    const store = new FrameStore();
    store.clear(1);
    fill(store, [0, 10, 20, 30], 1);
    expect(store.indexAtOrBefore(25)).toBe(2);
    expect(store.indexAtOrBefore(30)).toBe(3);
    expect(store.indexAtOrBefore(-1)).toBe(-1);
  });

  it("gives a particle's path over the last `points` steps", () => {
    const store = new FrameStore();
    store.clear(2);
    fill(store, [0, 1, 2, 3, 4]);
    // particle 1 at frame s is (s*10 + 2, s*10 + 3); 3 points ending at step 4: steps 2, 3, 4.
    expect(Array.from(store.trail(4, 1, 3))).toEqual([22, 23, 32, 33, 42, 43]);
    expect(Array.from(store.trail(1, 0, 10))).toEqual([0, 1, 10, 11]);
  });

  it("drops the oldest chunks beyond its memory budget and says how many", () => {
    const store = new FrameStore(3 * 256 * 2 * 4); // three chunks of 1 particle
    store.clear(1);
    fill(store, Array.from({ length: 1100 }, (_, k) => k), 1);
    expect(store.dropped).toBe(256 * 2);
    expect(store.count).toBe(1100 - 512);
    expect(store.stepAt(0)).toBe(512);
    expect(Array.from(store.positions(0))).toEqual([5120, 5121]);
    expect(Array.from(store.positions(store.count - 1))).toEqual([10990, 10991]);
  });

  it("refuses a frame it does not hold", () => {
    const store = new FrameStore();
    store.clear(1);
    expect(() => store.positions(0)).toThrow(/not stored/);
  });
});

describe("FrameStore chunks of large frames", () => {
  it("holds fewer frames a chunk when frames are big: at most 16 MB, at least one frame", async () => {
    const { framesPerChunk } = await import("../src/frames");
    expect(framesPerChunk(2)).toBe(256);
    expect(framesPerChunk(2 * 100_489)).toBe(20); // 0.8 MB frames
    expect(framesPerChunk(2 * 100_489) * 4 * 2 * 100_489).toBeLessThanOrEqual(16 * 1024 * 1024);
    expect(framesPerChunk(10_000_000)).toBe(1);
  });

  it("reads every frame back across chunks of a few frames, and drops whole old chunks to its budget", () => {
    const n = 600_000; // 4.8 MB frames: 3 a chunk
    const store = new FrameStore(40 * 1024 * 1024);
    store.clear(n);
    const xy = new Float32Array(2 * n);
    for (let s = 0; s < 14; s++) {
      xy[0] = s;
      xy[2 * n - 1] = -s;
      store.push({ step: s, t: s, kinetic: 0, potential: 0, momentumX: 0, momentumY: 0, xy, strain: new Float32Array(0), box: null });
    }
    // 14 frames in chunks of 3: the budget (40 MB, 2.8 chunks of 14.4 MB) keeps the last two chunks.
    expect(store.count).toBeLessThan(14);
    expect(store.count).toBeGreaterThanOrEqual(5);
    const first = store.stepAt(0);
    for (let k = 0; k < store.count; k++) {
      const p = store.positions(k);
      expect(p.length).toBe(2 * n);
      expect(p[0]).toBe(first + k);
      expect(p[2 * n - 1]).toBe(-(first + k));
    }
    expect(store.stepAt(store.count - 1)).toBe(13);
  });
});
