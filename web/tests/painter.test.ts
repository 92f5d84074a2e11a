import { describe, expect, it } from "vitest";
import { answer, HALFPLANE_LINE_PX, HALFPLANE_TINT, OffThreadPainter, Painter, type PaintJob, type PaintPort, type PaintReply, type PaintRequest, type PaintScene } from "../src/player/painter";
import { packColors, PixelLayer, stripEdges } from "../src/player/raster";

const [RED, BLUE, WHITE, GREEN] = packColors(new Float32Array([1, 0, 0, 0, 0, 1, 1, 1, 1, 0, 0.6, 0]), 4);

/** A 3x3 grid of particles a pixel and a half apart, rows joined, a halfplane at the right and a path. */
function scene(): PaintScene {
  return {
    edges: Uint32Array.of(0, 1, 1, 2, 3, 4, 4, 5, 6, 7, 7, 8),
    radii: new Float32Array(9).fill(0.6),
    colors: new Uint32Array(9).fill(RED!),
    edgeColors: new Uint32Array(6).fill(BLUE!),
    pathColors: Uint32Array.of(GREEN!),
    background: WHITE!,
    halfplanes: [{ px: 6, py: 0, nx: -1, ny: 0, color: BLUE! }],
  };
}

function job(cx = 0, xy?: Float32Array): PaintJob {
  const grid = new Float32Array(18);
  for (let k = 0; k < 9; k++) {
    grid[2 * k] = 1.5 * (k % 3) + 0.2;
    grid[2 * k + 1] = 1.5 * Math.floor(k / 3) + 0.1;
  }
  return {
    width: 24, height: 16, dpr: 1, minRadiusPx: 0.75, tf: { ox: 8 - 2 * cx, oy: 12, s: 2 },
    xy: xy ?? grid, paths: [Float32Array.of(-3, -1, -2, 3)], edges: true, discs: true, opaque: true,
  };
}

/** What `Painter.paint` is to do, written out with the layer's own calls. */
function byHand(sc: PaintScene, j: PaintJob): Uint32Array {
  const layer = new PixelLayer();
  layer.resize(j.width, j.height);
  layer.clear(sc.background);
  for (const h of sc.halfplanes) layer.halfplane(h.px, h.py, h.nx, h.ny, h.color, HALFPLANE_TINT, HALFPLANE_LINE_PX * j.dpr, j.tf);
  const path = j.paths[0]!;
  layer.lines(path, stripEdges(path.length / 2), new Uint32Array(path.length / 2 - 1).fill(sc.pathColors[0]!), j.tf);
  layer.lines(j.xy, sc.edges, sc.edgeColors, j.tf);
  layer.discs(j.xy, sc.radii, sc.colors, j.minRadiusPx, j.tf);
  return layer.pixels;
}

describe("Painter", () => {
  it("paints background, halfplanes, paths, edges and discs in that order, the backdrop kept while the view stays", () => {
    const sc = scene();
    const painter = new Painter();
    painter.setScene(sc);
    expect(Array.from(painter.paint(job()).pixels)).toEqual(Array.from(byHand(sc, job())));
    // Painted again at the same view (the kept backdrop) and at another (a new one).
    expect(Array.from(painter.paint(job()).pixels)).toEqual(Array.from(byHand(sc, job())));
    expect(Array.from(painter.paint(job(1.5)).pixels)).toEqual(Array.from(byHand(sc, job(1.5))));
    const colours = new Set(painter.layer.pixels);
    for (const c of [RED, BLUE, WHITE, GREEN]) expect(colours.has(c!)).toBe(true);
  });

  it("paints nothing of a scene before it has one, and transparency without `opaque`", () => {
    const painter = new Painter();
    expect(Array.from(new Set(painter.paint(job()).pixels))).toEqual([0]);
    painter.setScene(scene());
    const layer = painter.paint({ ...job(), opaque: false, paths: [], edges: false });
    expect(layer.pixels.filter((p) => p === 0).length).toBeGreaterThan(200);
    expect(layer.pixels.some((p) => p === RED)).toBe(true);
  });
});

describe("the painting worker's answer", () => {
  it("keeps the scene, and answers a job with its pixels in the memory it came with", () => {
    const painter = new Painter();
    expect(answer(painter, { type: "scene", version: 3, scene: scene() })).toBeNull();
    const memory = new ArrayBuffer(4 * 24 * 16);
    const reply = answer(painter, { type: "paint", id: 7, version: 3, job: job(), pixels: memory })!;
    expect([reply.id, reply.version, reply.width, reply.height]).toEqual([7, 3, 24, 16]);
    expect(reply.xy.byteLength).toBe(18 * 4); // the positions' memory, to go back
    expect(reply.pixels).toBe(memory);
    expect(Array.from(new Uint32Array(reply.pixels))).toEqual(Array.from(byHand(scene(), job())));
    // Memory of another size (the canvas was resized) is not used.
    const other = answer(painter, { type: "paint", id: 8, version: 3, job: job(), pixels: new ArrayBuffer(16) })!;
    expect(other.pixels.byteLength).toBe(4 * 24 * 16);
  });
});

/** A worker answering only when told to (`deliver`), as a real one answers later. */
class FakeWorker implements PaintPort {
  onmessage: ((event: MessageEvent<PaintReply>) => void) | null = null;
  readonly queue: PaintRequest[] = [];
  readonly painter = new Painter();

  postMessage(message: PaintRequest): void {
    this.queue.push(message);
  }

  /** Answer every request so far. */
  deliver(): void {
    for (const request of this.queue.splice(0)) {
      const reply = answer(this.painter, request);
      if (reply) this.onmessage!({ data: reply } as MessageEvent<PaintReply>);
    }
  }

  get paints(): number {
    return this.queue.filter((m) => m.type === "paint").length;
  }
}

describe("OffThreadPainter", () => {
  function setup() {
    const worker = new FakeWorker();
    const shown: { tag: string; pixels: Uint32Array }[] = [];
    const off = new OffThreadPainter<string>(worker, (pixels, _w, _h, tag) => shown.push({ tag, pixels: new Uint32Array(pixels).slice() }));
    off.setScene(scene());
    return { worker, shown, off };
  }

  it("paints one picture at a time; of those asked for meanwhile only the newest is painted next", () => {
    const { worker, shown, off } = setup();
    off.request(job(0), "a");
    off.request(job(0.5), "b");
    off.request(job(1.5), "c");
    expect(off.painting).toBe(true);
    expect(worker.paints).toBe(1);
    worker.deliver(); // a is shown, then c is sent
    expect(shown.map((s) => s.tag)).toEqual(["a"]);
    worker.deliver();
    expect(shown.map((s) => s.tag)).toEqual(["a", "c"]);
    expect(Array.from(shown[1]!.pixels)).toEqual(Array.from(byHand(scene(), job(1.5))));
    expect(off.painting).toBe(false);
  });

  it("sends a copy of the positions and gets its pixel memory back for the next picture", () => {
    const { worker, shown, off } = setup();
    const xy = job().xy.slice();
    off.request(job(0, xy), "a");
    xy.fill(-100); // the caller's array changes after asking (the frame store's memory is reused)
    const sent = worker.queue.find((m) => m.type === "paint")!;
    worker.deliver();
    expect(Array.from(shown[0]!.pixels)).toEqual(Array.from(byHand(scene(), job())));
    expect(sent.type === "paint" && sent.pixels).toBeNull();
    off.request(job(0, xy), "b");
    const next = worker.queue.find((m) => m.type === "paint")!;
    expect(next.type === "paint" && next.pixels?.byteLength).toBe(4 * 24 * 16);
    // The positions go in the memory the last ones came back in, a copy of the caller's.
    expect(next.type === "paint" && sent.type === "paint" && next.job.xy.buffer === sent.job.xy.buffer).toBe(true);
    expect(next.type === "paint" && next.job.xy !== xy && Array.from(next.job.xy)).toEqual(Array.from(xy));
  });

  it("does not show a picture asked for before a cancel or for an older scene", () => {
    const { worker, shown, off } = setup();
    off.request(job(), "old");
    off.cancel(); // a picture was drawn on the main thread since
    worker.deliver();
    off.request(job(), "before the new scene");
    off.setScene({ ...scene(), background: RED! });
    worker.deliver();
    off.request(job(), "new");
    worker.deliver();
    expect(shown.map((s) => s.tag)).toEqual(["new"]);
    expect(shown[0]!.pixels[0]).toBe(RED);
  });
});
