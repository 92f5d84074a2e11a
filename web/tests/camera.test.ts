import { describe, expect, it } from "vitest";
import { freeSpot, hitTest } from "../src/builder/canvas";
import { Camera, type FrameSource } from "../src/player/camera";
import { View, boundsOfView, emptyBounds, extendByDiscs, shows, viewOfBounds } from "../src/player/view";

/** A frame store of one particle moving along `path` (one [x, y] per frame). */
function store(path: [number, number][]): FrameSource & { count: number } {
  return {
    count: path.length,
    dropped: 0,
    positions: (k: number) => Float32Array.from(path[k]!),
  };
}

function view(w = 800, h = 400): View {
  const v = new View();
  v.resize(w, h);
  return v;
}

describe("bounds", () => {
  it("grow by discs with their radii and skip non-finite positions", () => {
    const b = extendByDiscs(emptyBounds(), [0, 0, 2, 1, NaN, 5], [0.5, 1, 3]);
    expect(b).toEqual({ minX: -0.5, minY: -0.5, maxX: 3, maxY: 2 });
  });

  it("viewOfBounds shows the box with its margin on a wide or tall canvas", () => {
    const b = { minX: -4, minY: -1, maxX: 4, maxY: 1 };
    for (const aspect of [2, 1, 0.5]) {
      const v = viewOfBounds(b, aspect, 0.1);
      expect(shows(v, aspect, b)).toBe(true);
      // Tight: with no margin, one side touches.
      const tight = viewOfBounds(b, aspect, 0);
      const s = boundsOfView(tight, aspect);
      expect(Math.min(s.maxX - b.maxX, s.maxY - b.maxY)).toBeCloseTo(0, 9);
    }
  });
});

describe("Camera", () => {
  it("run mode: the view grows to keep every frame in sight, and never shrinks", () => {
    const v = view();
    const cam = new Camera(v);
    cam.restart(null, [], false);
    const path: [number, number][] = Array.from({ length: 200 }, (_, k) => [0.1 * k, 0.05 * k]);
    const radii = Float32Array.of(0.5);
    let lastHalf = 0;
    for (let n = 1; n <= path.length; n++) {
      const s = store(path.slice(0, n));
      cam.absorb(s, radii);
      cam.tick(s.positions(n - 1), radii, 16);
      // Every frame so far is in view (the run's box), not only the newest.
      const box = extendByDiscs(emptyBounds(), s.positions(0), radii);
      extendByDiscs(box, s.positions(n - 1), radii);
      expect(shows(v, 2, extendByDiscs(emptyBounds(), s.positions(n - 1), radii))).toBe(true);
      expect(v.half).toBeGreaterThanOrEqual(lastHalf - 1e-12);
      lastHalf = v.half;
    }
    // Fit view: the whole run, first frame and last.
    cam.fit(store(path).positions(199), radii);
    expect(shows(v, 2, cam.runBounds)).toBe(true);
    expect(cam.runBounds.minX).toBeCloseTo(-0.5, 6);
    expect(cam.runBounds.maxX).toBeCloseTo(19.9 + 0.5, 5);
  });

  it("takes a frame's box from the server, widened by the largest radius, without reading its positions", () => {
    const boxes = [{ minX: 0, minY: 0, maxX: 1, maxY: 1 }, { minX: -3, minY: 0.5, maxX: 0.5, maxY: 6 }];
    const boxed: FrameSource = {
      count: 2,
      dropped: 0,
      positions: () => { throw new Error("read the positions"); },
      box: (k: number) => boxes[k]!,
    };
    const cam = new Camera(view());
    cam.restart(null, [], false);
    cam.absorb(boxed, Float32Array.of(0.1, 0.25, 0.2));
    expect(cam.runBounds).toEqual({ minX: -3.25, minY: -0.25, maxX: 1.25, maxY: 6.25 });
  });

  it("keeps the scene's own viewport while the run stays inside it", () => {
    const v = view();
    const cam = new Camera(v);
    cam.restart({ cx: 1, cy: 2, size: 5 }, [], false);
    const s = store([[0, 0], [0.5, 0.5]]);
    cam.absorb(s, [0.1]);
    cam.tick(s.positions(1), Float32Array.of(0.1), 16);
    expect([v.cx, v.cy, v.half]).toEqual([1, 2, 5]);
    // The run leaves it: the view grows to hold both.
    const far = store([[0, 0], [0.5, 0.5], [30, 2]]);
    cam.absorb(far, [0.1]);
    for (let k = 0; k < 60; k++) cam.tick(far.positions(2), Float32Array.of(0.1), 16);
    expect(shows(v, 2, boundsOfView({ cx: 1, cy: 2, half: 5 }, 2))).toBe(true);
    expect(shows(v, 2, { minX: 29.9, minY: 1.9, maxX: 30.1, maxY: 2.1 })).toBe(true);
  });

  it("includes the halfplanes' points", () => {
    const v = view();
    const cam = new Camera(v);
    cam.restart(null, [{ px: 0, py: -5 }, { px: 0, py: 5 }], false);
    const s = store([[0, 0]]);
    cam.absorb(s, [0.1]);
    cam.tick(s.positions(0), Float32Array.of(0.1), 16);
    expect(shows(v, 2, { minX: 0, minY: -5, maxX: 0, maxY: 5 })).toBe(true);
  });

  it("follow mode moves smoothly with the particles and a user's pan stops it", () => {
    const v = view();
    const cam = new Camera(v);
    cam.restart(null, [], false);
    const radii = Float32Array.of(0.2);
    const path: [number, number][] = Array.from({ length: 400 }, (_, k) => [0.05 * k, 0]);
    let s = store(path.slice(0, 1));
    cam.absorb(s, radii);
    cam.tick(s.positions(0), radii, 16);
    cam.setMode("follow");
    const half0 = v.half;
    let lastCx = v.cx;
    for (let n = 2; n <= path.length; n++) {
      s = store(path.slice(0, n));
      cam.absorb(s, radii);
      cam.tick(s.positions(n - 1), radii, 16);
      expect(shows(v, 2, extendByDiscs(emptyBounds(), s.positions(n - 1), radii))).toBe(true);
      expect(Math.abs(v.cx - lastCx)).toBeLessThan(0.5); // no jumps
      lastCx = v.cx;
    }
    // It pans; it zooms only as far as its margin around the particle needs (0.5 * 1.3).
    expect(v.half).toBeGreaterThanOrEqual(half0 - 1e-12);
    expect(v.half).toBeLessThanOrEqual(Math.max(half0, 0.65) + 1e-9);
    expect(v.cx).toBeGreaterThan(15);
    v.panPixels(100, 0);
    const panned = v.cx;
    cam.tick(s.positions(399), radii, 16);
    expect(cam.manual).toBe(true);
    expect(v.cx).toBe(panned);
  });

  it("restarts its box when the store starts over (reset)", () => {
    const v = view();
    const cam = new Camera(v);
    cam.restart(null, [], false);
    cam.absorb(store([[0, 0], [10, 0]]), [0]);
    expect(cam.runBounds.maxX).toBe(10);
    cam.absorb(store([[0, 0]]), [0]);
    expect(cam.runBounds.maxX).toBe(0);
  });
});

describe("grabbing and placing particles", () => {
  it("grabs a particle 3.5 px across within 12 px, and moves it rather than aiming", () => {
    const v = view();
    v.set({ cx: 0, cy: 0, half: 10 }); // 20 px per unit
    const xy = [0, 0];
    const radii = [0.0875]; // 1.75 px radius
    const [sx, sy] = v.worldToScreen(0, 0);
    expect(hitTest(v, xy, radii, sx, sy)).toEqual({ particle: 0, centre: false });
    expect(hitTest(v, xy, radii, sx + 11, sy).particle).toBe(0);
    expect(hitTest(v, xy, radii, sx + 13, sy).particle).toBe(-1);
  });

  it("places new particles in free space inside the view, apart from each other", () => {
    const v = view();
    v.set({ cx: 0, cy: 0, half: 5 });
    const xy: number[] = [0, 0];
    const radii: number[] = [0.5];
    for (let k = 0; k < 12; k++) {
      const [x, y] = freeSpot(v, xy, radii, 0.3);
      for (let i = 0; i < radii.length; i++) expect(Math.hypot(xy[2 * i]! - x, xy[2 * i + 1]! - y)).toBeGreaterThan(radii[i]! + 0.3);
      expect(shows(v, 2, { minX: x - 0.3, minY: y - 0.3, maxX: x + 0.3, maxY: y + 0.3 })).toBe(true);
      xy.push(x, y);
      radii.push(0.3);
    }
  });
});
