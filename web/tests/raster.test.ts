import { describe, expect, it } from "vitest";
import { CPU_RASTER_MIN_PRIMITIVES, PixelLayer, blend, chooseRaster, clipSegment, isSoftwareRenderer, over, packColors, stripEdges } from "../src/player/raster";

const RED = packColors(new Float32Array([1, 0, 0]), 1)[0]!;
/** Scene y up: with oy = h and s = 1, scene (x, y) is at pixel coordinates (x, h - y). */
const yUp = (h: number) => ({ ox: 0, oy: h, s: 1 });
/** Scene positions of points given in pixel coordinates [x0, y0, x1, y1, ...] (y down) of a layer h high. */
function at(h: number, pixelXY: number[]): Float32Array {
  return Float32Array.from(pixelXY, (v, k) => (k % 2 === 0 ? v : h - v));
}

function lit(layer: PixelLayer): [number, number][] {
  const out: [number, number][] = [];
  for (let y = 0; y < layer.height; y++) for (let x = 0; x < layer.width; x++) if (layer.pixels[y * layer.width + x] !== 0) out.push([x, y]);
  return out;
}

/** Numbers in [0, 1) from a linear congruential generator: the same sequence on every run. */
function seeded(seed: number): () => number {
  return () => (seed = (seed * 1103515245 + 12345) % 2147483648) / 2147483648;
}

function rgba(p: number): [number, number, number, number] {
  return [p & 255, (p >>> 8) & 255, (p >>> 16) & 255, p >>> 24];
}

describe("packColors", () => {
  it("packs RGB in [0, 1] as opaque little-endian RGBA bytes, clamped", () => {
    const c = packColors(new Float32Array([1, 0.5, 0, 2, -1, 0.2]), 2);
    expect(rgba(c[0]!)).toEqual([255, 128, 0, 255]);
    expect(rgba(c[1]!)).toEqual([255, 0, 51, 255]);
  });
});

describe("clipSegment", () => {
  it("keeps a segment inside whole and cuts one crossing a side", () => {
    expect(clipSegment(1, 1, 5, 5, 10, 10)).toEqual([0, 1]);
    const [t0, t1] = clipSegment(-10, 5, 10, 5, 10, 10)!;
    expect(t0).toBeCloseTo(0.5, 12);
    expect(t1).toBeCloseTo(1, 12);
  });

  it("rejects a segment wholly outside, also one passing a corner", () => {
    expect(clipSegment(-5, -5, -1, 20, 10, 10)).toBeNull();
    expect(clipSegment(8, -5, 15, 2, 10, 10)).toBeNull();
  });
});

describe("PixelLayer.lines", () => {
  it("draws a horizontal edge as a one-pixel row from end to end", () => {
    const layer = new PixelLayer();
    layer.resize(10, 5);
    layer.lines(at(5, [1.5, 2.5, 7.5, 2.5]), new Uint32Array([0, 1]), new Uint32Array([RED]), yUp(5));
    expect(lit(layer)).toEqual([1, 2, 3, 4, 5, 6, 7].map((x) => [x, 2]));
    expect(layer.pixels[2 * 10 + 3]).toBe(RED);
  });

  it("draws a diagonal edge with one pixel per column and scene y up", () => {
    const layer = new PixelLayer();
    layer.resize(8, 8);
    // Scene (0.5, 0.5) to (6.5, 6.5) is pixel column 0..6 from the bottom row up.
    layer.lines(new Float32Array([0.5, 0.5, 6.5, 6.5]), new Uint32Array([0, 1]), new Uint32Array([RED]), yUp(8));
    const px = lit(layer);
    expect(px.length).toBe(7);
    for (const [x, y] of px) expect(y).toBe(7 - x);
  });

  it("clips an edge running far past the picture without stepping through the outside", () => {
    const layer = new PixelLayer();
    layer.resize(16, 4);
    const far = 1e9;
    layer.lines(at(4, [-far, 1.5, far, 1.5]), new Uint32Array([0, 1]), new Uint32Array([RED]), yUp(4));
    expect(lit(layer).length).toBe(16);
  });

  it("skips edges with a non-finite end and edges wholly outside", () => {
    const layer = new PixelLayer();
    layer.resize(8, 8);
    const xy = at(8, [1, 1, Number.NaN, 3, -5, -5, -1, -9]);
    layer.lines(xy, new Uint32Array([0, 1, 2, 3]), new Uint32Array([RED, RED]), yUp(8));
    expect(lit(layer)).toEqual([]);
  });

  it("uses each edge's own colour", () => {
    const layer = new PixelLayer();
    layer.resize(4, 4);
    const colors = packColors(new Float32Array([1, 0, 0, 0, 0, 1]), 2);
    layer.lines(at(4, [0.5, 0.5, 3.5, 0.5, 0.5, 2.5, 3.5, 2.5]), new Uint32Array([0, 1, 2, 3]), colors, yUp(4));
    expect(rgba(layer.pixels[0 * 4 + 2]!)).toEqual([255, 0, 0, 255]);
    expect(rgba(layer.pixels[2 * 4 + 2]!)).toEqual([0, 0, 255, 255]);
  });
});

describe("PixelLayer.discs", () => {
  it("covers clamp(r + 1/2 - d, 0, 1) of each pixel: opaque inside, partial at the rim, none outside", () => {
    const layer = new PixelLayer();
    layer.resize(20, 20);
    const r = 4;
    layer.discs(at(20, [10, 10]), new Float32Array([r]), new Uint32Array([RED]), 0, yUp(20));
    for (let y = 0; y < 20; y++) {
      for (let x = 0; x < 20; x++) {
        const d = Math.hypot(x + 0.5 - 10, y + 0.5 - 10);
        const coverage = Math.min(1, Math.max(0, r + 0.5 - d));
        const [red, g, b, a] = rgba(layer.pixels[y * 20 + x]!);
        expect(a).toBeCloseTo(255 * coverage, -0.5); // within a unit of 8-bit rounding
        expect(red).toBe(a); // premultiplied red over transparent
        expect(g + b).toBe(0);
      }
    }
  });

  it("is at least minRadiusPx wide, and later discs cover earlier ones", () => {
    const layer = new PixelLayer();
    layer.resize(10, 10);
    const colors = packColors(new Float32Array([1, 0, 0, 0, 1, 0]), 2);
    layer.discs(at(10, [5, 5, 5, 5]), new Float32Array([0, 0]), colors, 2, yUp(10));
    expect(rgba(layer.pixels[5 * 10 + 5]!)).toEqual([0, 255, 0, 255]);
    const covered = lit(layer).length;
    expect(covered).toBeGreaterThanOrEqual(12); // about pi * 2.5^2
    expect(covered).toBeLessThanOrEqual(32);
  });

  it("blends a partial pixel over what is under it (premultiplied over)", () => {
    const layer = new PixelLayer();
    layer.resize(3, 3);
    const blue = packColors(new Float32Array([0, 0, 1]), 1);
    layer.pixels.fill(blue[0]!);
    // Radius 0.2 at a pixel centre: coverage 0.7 there.
    layer.discs(at(3, [1.5, 1.5]), new Float32Array([0.2]), new Uint32Array([RED]), 0, yUp(3));
    const [r, g, b, a] = rgba(layer.pixels[4]!);
    expect(Math.abs(r - 255 * 0.7)).toBeLessThanOrEqual(1);
    expect(Math.abs(b - 255 * 0.3)).toBeLessThanOrEqual(1);
    expect(g).toBe(0);
    expect(a).toBe(255);
  });

  it("keeps every pixel opaque over an opaque background (so its bytes are straight RGBA too)", () => {
    // The page puts such a layer on a 2D canvas as it is, which takes straight (not premultiplied) RGBA.
    const layer = new PixelLayer();
    layer.resize(12, 12);
    const white = packColors(new Float32Array([1, 1, 1]), 1)[0]!;
    layer.clear(white);
    expect(rgba(layer.pixels[0]!)).toEqual([255, 255, 255, 255]);
    layer.lines(at(12, [0.5, 0.5, 11.5, 9.2]), new Uint32Array([0, 1]), new Uint32Array([RED]), yUp(12));
    layer.discs(at(12, [3.3, 4.1, 4.0, 4.6, 9.7, 8.2]), new Float32Array([1.7, 0.4, 2.2]), new Uint32Array([RED, white, RED]), 0.75, yUp(12));
    const alphas = new Set(Array.from(layer.pixels, (p) => p >>> 24));
    expect([...alphas]).toEqual([255]);
    expect(lit(layer).length).toBe(144);
    expect(Array.from(layer.pixels).filter((p) => p !== white).length).toBeGreaterThan(20);
  });

  it("draws nothing for a disc off the picture or at a non-finite position", () => {
    const layer = new PixelLayer();
    layer.resize(6, 6);
    layer.discs(at(6, [-20, 3, Number.NaN, 3, 3, Infinity]), new Float32Array([1, 1, 1]), new Uint32Array([RED, RED, RED]), 0, yUp(6));
    expect(lit(layer)).toEqual([]);
  });
});

describe("chooseRaster", () => {
  it("names software WebGL renderers", () => {
    expect(isSoftwareRenderer("ANGLE (Google, Vulkan 1.3.0 (SwiftShader Device (Subzero) (0x0000C0DE)), SwiftShader driver)")).toBe(true);
    expect(isSoftwareRenderer("llvmpipe (LLVM 15.0.6, 256 bits)")).toBe(true);
    expect(isSoftwareRenderer("ANGLE (NVIDIA, NVIDIA GeForce RTX 3060 Direct3D11 vs_5_0 ps_5_0)")).toBe(false);
  });

  it("draws on the CPU only on a software renderer with many primitives, unless forced", () => {
    expect(chooseRaster("auto", true, CPU_RASTER_MIN_PRIMITIVES)).toBe(true);
    expect(chooseRaster("auto", true, CPU_RASTER_MIN_PRIMITIVES - 1)).toBe(false);
    expect(chooseRaster("auto", false, 1e6)).toBe(false);
    expect(chooseRaster("cpu", false, 1)).toBe(true);
    expect(chooseRaster("gpu", true, 1e6)).toBe(false);
  });
});

describe("PixelLayer.halfplane", () => {
  const white = packColors(new Float32Array([1, 1, 1]), 1)[0]!;
  const grey = packColors(new Float32Array([0.5, 0.5, 0.5]), 1)[0]!;

  it("tints the solid side (away from the normal), lines its boundary, leaves the free side", () => {
    const layer = new PixelLayer();
    layer.resize(10, 4);
    layer.clear(white);
    // The line x = 4 (scene units = pixels here), normal -x: solid for x > 4.
    layer.halfplane(4, 0, -1, 0, grey, 0.25, 2, yUp(4));
    for (let y = 0; y < 4; y++) {
      const row = Array.from(layer.pixels.subarray(10 * y, 10 * y + 10), (p) => rgba(p)[0]);
      // Pixel centres 4.5 and 5.5 are within 2 of the line: the opaque line; beyond, 0.25 of grey over white.
      expect(row).toEqual([255, 255, 255, 255, 128, 128, 223, 223, 223, 223]);
    }
    expect(new Set(Array.from(layer.pixels, (p) => p >>> 24))).toEqual(new Set([255]));
  });

  it("handles any direction: a slanted line with scene y up", () => {
    const layer = new PixelLayer();
    layer.resize(8, 8);
    layer.clear(0);
    // Normal (1, 1): solid where x + y < 8.25 in scene units, i.e. below-left on screen (no pixel centre on the line).
    layer.halfplane(4.25, 4, 1, 1, grey, 1, 0, yUp(8));
    for (let py = 0; py < 8; py++) {
      for (let px = 0; px < 8; px++) {
        const x = px + 0.5;
        const y = 8 - (py + 0.5);
        expect([px, py, layer.pixels[py * 8 + px] !== 0]).toEqual([px, py, x + y < 8.25]);
      }
    }
  });
});

describe("stripEdges", () => {
  it("joins K points in order", () => {
    expect(Array.from(stripEdges(4))).toEqual([0, 1, 1, 2, 2, 3]);
    expect(Array.from(stripEdges(1))).toEqual([]);
    expect(Array.from(stripEdges(0))).toEqual([]);
  });
});

/** The discs as first written: every pixel of the box [c - reach, c + reach] rounded outwards. */
function referenceDiscs(layer: PixelLayer, xy: Float32Array, radii: Float32Array, colors: Uint32Array, minRadiusPx: number, tf: { ox: number; oy: number; s: number }): void {
  const { width: w, height: h, pixels } = layer;
  for (let i = 0; i < radii.length; i++) {
    const cx = tf.ox + xy[2 * i]! * tf.s;
    const cy = tf.oy - xy[2 * i + 1]! * tf.s;
    const reach = Math.max(radii[i]! * tf.s, minRadiusPx) + 0.5;
    const xa = Math.max(0, Math.floor(cx - reach));
    const xb = Math.min(w - 1, Math.ceil(cx + reach));
    const ya = Math.max(0, Math.floor(cy - reach));
    const yb = Math.min(h - 1, Math.ceil(cy + reach));
    const c = colors[i]!;
    for (let py = ya; py <= yb; py++) {
      for (let px = xa; px <= xb; px++) {
        const ddx = px + 0.5 - cx;
        const ddy = py + 0.5 - cy;
        const a = reach - Math.sqrt(ddx * ddx + ddy * ddy);
        if (a <= 0) continue;
        if (a >= 1) {
          pixels[py * w + px] = c;
          continue;
        }
        pixels[py * w + px] = over(c & 255, (c >>> 8) & 255, (c >>> 16) & 255, a, pixels[py * w + px]!);
      }
    }
  }
}

describe("PixelLayer.discs, visiting only the pixels a disc can cover", () => {
  it("gives the picture of the whole-box loop, pixel for pixel, for random discs of every size", () => {
    const rand = seeded(12345);
    const w = 40;
    const h = 30;
    const n = 400;
    const xy = new Float32Array(2 * n);
    const radii = new Float32Array(n);
    const colors = new Uint32Array(n);
    for (let i = 0; i < n; i++) {
      xy[2 * i] = rand() * 46 - 3; // some past the edges
      xy[2 * i + 1] = rand() * 36 - 3;
      radii[i] = rand() < 0.7 ? rand() * 1.2 : rand() * 4;
      colors[i] = (0xff000000 | Math.floor(rand() * 0xffffff)) >>> 0;
    }
    const tf = { ox: 0, oy: h, s: 1 };
    const fast = new PixelLayer();
    fast.resize(w, h);
    fast.clear(0xffffffff);
    fast.discs(xy, radii, colors, 0.75, tf);
    const ref = new PixelLayer();
    ref.resize(w, h);
    ref.clear(0xffffffff);
    referenceDiscs(ref, xy, radii, colors, 0.75, tf);
    const differ = Array.from(fast.pixels).filter((p, k) => p !== ref.pixels[k]).length;
    expect(differ).toBe(0);
    expect(Array.from(fast.pixels).filter((p) => p !== 0xffffffff).length).toBeGreaterThan(300);
  });
});

/** The lines as first written: every edge clipped (an array per edge), then stepped pixel by pixel. */
function referenceLines(layer: PixelLayer, xy: Float32Array, edges: Uint32Array, colors: Uint32Array, tf: { ox: number; oy: number; s: number }): void {
  const { width: w, height: h, pixels } = layer;
  for (let e = 0; e < edges.length / 2; e++) {
    const a = 2 * edges[2 * e]!;
    const b = 2 * edges[2 * e + 1]!;
    const x0 = tf.ox + xy[a]! * tf.s;
    const y0 = tf.oy - xy[a + 1]! * tf.s;
    const x1 = tf.ox + xy[b]! * tf.s;
    const y1 = tf.oy - xy[b + 1]! * tf.s;
    if (![x0, y0, x1, y1].every(Number.isFinite)) continue;
    const clip = clipSegment(x0, y0, x1, y1, w, h);
    if (!clip) continue;
    const [t0, t1] = clip;
    const dx = x1 - x0;
    const dy = y1 - y0;
    const len = Math.max(Math.abs(dx), Math.abs(dy));
    const steps = Math.max(0, Math.ceil(len * (t1 - t0)));
    const ix = len > 0 ? dx / len : 0;
    const iy = len > 0 ? dy / len : 0;
    let x = x0 + dx * t0;
    let y = y0 + dy * t0;
    for (let k = 0; k <= steps; k++) {
      const px = Math.floor(x);
      const py = Math.floor(y);
      if (px >= 0 && px < w && py >= 0 && py < h) pixels[py * w + px] = colors[e]!;
      x += ix;
      y += iy;
    }
  }
}

/** The edges drawn by `lines` and by `referenceLines` on two w x h layers (scene y up, a
 * pixel a unit): the first layer, once the two agree pixel for pixel. */
function linesLikeReference(w: number, h: number, xy: Float32Array, edges: Uint32Array, colors: Uint32Array): PixelLayer {
  const tf = { ox: 0, oy: h, s: 1 };
  const fast = new PixelLayer();
  fast.resize(w, h);
  fast.lines(xy, edges, colors, tf);
  const ref = new PixelLayer();
  ref.resize(w, h);
  referenceLines(ref, xy, edges, colors, tf);
  expect(Array.from(fast.pixels).filter((p, k) => p !== ref.pixels[k]).length).toBe(0);
  return fast;
}

describe("PixelLayer.lines, with edges wholly inside not clipped", () => {
  it("gives the picture of clipping every edge, pixel for pixel: inside, across the sides, outside, not finite", () => {
    const rand = seeded(777);
    const w = 50;
    const h = 40;
    const n = 600;
    const xy = new Float32Array(2 * n);
    for (let i = 0; i < n; i++) {
      xy[2 * i] = rand() * 70 - 10;
      xy[2 * i + 1] = rand() * 60 - 10;
    }
    xy[10] = Number.NaN;
    xy[13] = Infinity;
    const m = 900;
    const edges = new Uint32Array(2 * m);
    const colors = new Uint32Array(m);
    for (let e = 0; e < m; e++) {
      const i = Math.floor(rand() * n);
      // Mostly short edges (a cloth's), some long ones.
      const j = rand() < 0.8 ? Math.min(n - 1, i + 1) : Math.floor(rand() * n);
      edges[2 * e] = i;
      edges[2 * e + 1] = j;
      colors[e] = (0xff000000 | Math.floor(rand() * 0xffffff)) >>> 0;
    }
    edges[0] = 5; // the NaN and infinite particles' edges
    edges[2] = 6;
    const fast = linesLikeReference(w, h, xy, edges, colors);
    expect(lit(fast).length).toBeGreaterThan(500);
  });
});

describe("PixelLayer.lines, a cloth's short edges", () => {
  it("gives the clipping loop's picture for edges a few pixels long in every direction, ends on pixel borders too", () => {
    const rand = seeded(4242);
    const w = 64;
    const h = 48;
    const g = 18; // a g x g grid 3 pixels apart, jittered; every fourth point on a pixel corner
    const xy = new Float32Array(2 * g * g);
    for (let r = 0; r < g; r++) {
      for (let c = 0; c < g; c++) {
        const k = r * g + c;
        const snap = k % 4 === 0;
        xy[2 * k] = 3 + 3.2 * c + (snap ? 0 : rand() - 0.5);
        xy[2 * k + 1] = 2 + 2.4 * r + (snap ? 0 : rand() - 0.5);
        if (snap) [xy[2 * k], xy[2 * k + 1]] = [Math.round(xy[2 * k]!), Math.round(xy[2 * k + 1]!)];
      }
    }
    const pairs: number[] = [];
    for (let r = 0; r < g; r++) {
      for (let c = 0; c < g; c++) {
        const k = r * g + c;
        // Right, down, both diagonals, and back (each direction of the DDA), and a point's own.
        for (const [dr, dc] of [[0, 1], [1, 0], [1, 1], [1, -1], [0, -1], [-1, 0], [-1, -1], [-1, 1], [0, 0]] as const) {
          const rr = r + dr;
          const cc = c + dc;
          if (rr >= 0 && rr < g && cc >= 0 && cc < g) pairs.push(k, rr * g + cc);
        }
      }
    }
    const edges = Uint32Array.from(pairs);
    const colors = Uint32Array.from({ length: pairs.length / 2 }, (_, e) => (0xff000000 | (e * 2654435761) % 0xffffff) >>> 0);
    const fast = linesLikeReference(w, h, xy, edges, colors);
    expect(lit(fast).length).toBeGreaterThan(1000);
  });
});

describe("blend", () => {
  it("is round((colour * a + under * (255 - a)) / 255) in each byte, for every coverage", () => {
    const rand = seeded(99);
    for (let trial = 0; trial < 200; trial++) {
      const c = [0, 1, 2].map(() => Math.floor(rand() * 256));
      const d = [0, 1, 2, 3].map(() => Math.floor(rand() * 256));
      if (trial < 4) c.fill(trial % 2 ? 255 : 0), d.fill(trial < 2 ? 255 : 0); // the extremes
      const dst = ((d[3]! << 24) | (d[2]! << 16) | (d[1]! << 8) | d[0]!) >>> 0;
      for (let a = 0; a <= 255; a++) {
        const got = rgba(blend(c[0]! | (c[2]! << 16), c[1]! | (255 << 16), a, dst));
        const want = [c[0]!, c[1]!, c[2]!, 255].map((v, k) => Math.round((v * a + d[k]! * (255 - a)) / 255));
        expect(got).toEqual(want);
      }
    }
  });

  it("is what `over` does with the coverage rounded to 8 bits", () => {
    expect(over(255, 0, 0, 0.5, 0)).toBe((blend(255, 255 << 16, 128, 0) >>> 0));
    expect(rgba(over(255, 0, 0, 1, 0xff0000ff))).toEqual([255, 0, 0, 255]);
    expect(over(10, 20, 30, 0, 0x12345678)).toBe(0x12345678);
  });
});
