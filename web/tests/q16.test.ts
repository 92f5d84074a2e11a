import { describe, expect, it } from "vitest";
import { decodeFrame, q16Bounds, unpackQ16 } from "../src/connection";
import { FRAME_HEADER_BYTES, FRAME_KIND_POSITIONS_Q16, FRAME_OFFSETS, Q16_BOX_BYTES } from "../src/protocol";

/** A Q16 frame as the server packs it: header, box (x0, y0, sx, sy), uint16 q[2N], float32 strain[T]. */
function q16Frame(step: number, box: [number, number, number, number], q: number[], strain: number[] = []): ArrayBuffer {
  const buffer = new ArrayBuffer(FRAME_HEADER_BYTES + Q16_BOX_BYTES + 2 * q.length + 4 * strain.length);
  const view = new DataView(buffer);
  view.setUint32(FRAME_OFFSETS.kind, FRAME_KIND_POSITIONS_Q16, true);
  view.setUint32(FRAME_OFFSETS.step, step, true);
  view.setFloat64(FRAME_OFFSETS.t, 0.5, true);
  box.forEach((v, k) => view.setFloat64(FRAME_HEADER_BYTES + 8 * k, v, true));
  q.forEach((v, k) => view.setUint16(FRAME_HEADER_BYTES + Q16_BOX_BYTES + 2 * k, v, true));
  strain.forEach((v, k) => view.setFloat32(FRAME_HEADER_BYTES + Q16_BOX_BYTES + 2 * q.length + 4 * k, v, true));
  return buffer;
}

describe("16-bit position frames (large scenes)", () => {
  it("unpacks x0 + q sx, y0 + q sy for every particle, both ends of the box included", () => {
    const box: [number, number, number, number] = [-2, 10, 4 / 65535, 0.5 / 65535];
    const f = decodeFrame(q16Frame(7, box, [0, 0, 65535, 65535, 32768, 1]), 3);
    expect(f.step).toBe(7);
    expect(f.t).toBe(0.5);
    expect(Array.from(f.xy)).toEqual([
      Math.fround(-2), Math.fround(10), Math.fround(2), Math.fround(10.5),
      Math.fround(-2 + 32768 * box[2]), Math.fround(10 + box[3]),
    ]);
  });

  it("reads the strain after the 16-bit positions", () => {
    const f = decodeFrame(q16Frame(1, [0, 0, 1, 1], [1, 2, 3, 4], [0.25, -0.5]), 2, 2);
    expect(Array.from(f.xy)).toEqual([1, 2, 3, 4]);
    expect(Array.from(f.strain)).toEqual([0.25, -0.5]);
  });

  it("says a short frame is short, counting the box and 4 bytes a particle", () => {
    const buffer = q16Frame(1, [0, 0, 1, 1], [1, 2, 3, 4]);
    expect(() => decodeFrame(buffer, 3)).toThrow(`frame too short: ${buffer.byteLength} bytes, expected at least ${FRAME_HEADER_BYTES + Q16_BOX_BYTES + 12} for 3 particles`);
  });

  it("gives the box of the unpacked positions without reading them, a flat axis too", () => {
    // As the server packs: each axis's smallest coordinate is q = 0 and its largest 65535.
    const box: [number, number, number, number] = [-2.3, 10.1, 4.7 / 65535, 0.5 / 65535];
    const q = [0, 300, 65535, 0, 32768, 65535, 17, 9];
    const f = decodeFrame(q16Frame(7, box, q), 4);
    const xs = Array.from(f.xy).filter((_, k) => k % 2 === 0);
    const ys = Array.from(f.xy).filter((_, k) => k % 2 === 1);
    expect(f.box).toEqual({ minX: Math.min(...xs), minY: Math.min(...ys), maxX: Math.max(...xs), maxY: Math.max(...ys) });
    // All y equal: the server's step is 1 and every q 0; the box is flat there, not 65535 tall.
    const flat = decodeFrame(q16Frame(8, [1, 4, 1 / 65535, 1], [0, 0, 65535, 0]), 2);
    expect(flat.box).toEqual({ minX: 1, minY: 4, maxX: 2, maxY: 4 });
    // A float32 frame carries no box; no particles, no box.
    expect(q16Bounds(q16Frame(1, [0, 0, 1, 1], []), FRAME_HEADER_BYTES, 0)).toBeNull();
  });

  it("unpacks into the array it is given (the frame store's memory)", () => {
    const into = new Float32Array(6).fill(-1);
    const f = decodeFrame(q16Frame(7, [1, 2, 0.25, 0.125], [4, 8, 0, 0]), 2, 0, into.subarray(0, 4));
    expect(f.xy.buffer).toBe(into.buffer);
    expect(Array.from(into)).toEqual([2, 3, 1, 2, -1, -1]);
    expect(() => decodeFrame(q16Frame(7, [1, 2, 0.25, 0.125], [4, 8, 0, 0]), 2, 0, new Float32Array(2))).toThrow(/room for 1 positions, not 2/);
  });

  it("unpackQ16 reads at any 8-byte aligned offset (a compare variant's frame is sliced first)", () => {
    const buffer = q16Frame(1, [1, 2, 0.25, 0.125], [4, 8]);
    expect(Array.from(unpackQ16(buffer, FRAME_HEADER_BYTES, 1))).toEqual([2, 3]);
  });
});
