/**
 * A CPU rasteriser for the dense part of a picture: edges thin enough to be
 * 1-pixel lines and discs a few pixels across, drawn into an RGBA8 pixel
 * buffer that the renderer uploads as one texture and lays over its WebGL
 * drawing.
 *
 * Why: a browser without a GPU runs WebGL in a software rasteriser
 * (SwiftShader, llvmpipe) whose cost per primitive is high: 20,000 lines and
 * 10,000 point sprites take it 15-35 ms a frame, more than the 16.7 ms of a
 * 60 Hz display. The same picture written pixel by pixel here costs 2-4 ms:
 * a cloth's edges and particles cover few pixels, so the work is a few
 * hundred thousand pixel writes. With a GPU, WebGL is faster and this module
 * is not used (see `chooseRaster`).
 *
 * The picture matches the WebGL path's: lines one pixel wide, sampled like
 * GL's diamond-exit rule at pixel centres (close enough at this size), and
 * discs whose coverage is `clamp(r + 1/2 - d, 0, 1)` for a pixel centre at
 * distance `d` from the disc's centre (the point-sprite shader's formula).
 *
 * Pixels are premultiplied RGBA, row 0 at the top; byte order R, G, B, A in
 * memory, so a pixel read as a little-endian uint32 is `A<<24 | B<<16 | G<<8 | R`.
 */

/** Device-pixel coordinates of scene point (x, y): `(ox + x * s, oy - y * s)`. */
export interface PixelTransform {
  ox: number;
  oy: number;
  /** Device pixels per scene unit. */
  s: number;
}

/** Opaque packed pixels (premultiplied RGBA8 as a little-endian uint32) of `count` RGB colours in [0, 1]. */
export function packColors(rgb: Float32Array, count: number): Uint32Array<ArrayBuffer> {
  const out = new Uint32Array(count);
  const byte = (v: number) => Math.max(0, Math.min(255, Math.round(v * 255)));
  for (let k = 0; k < count; k++) {
    out[k] = ((255 << 24) | (byte(rgb[3 * k + 2]!) << 16) | (byte(rgb[3 * k + 1]!) << 8) | byte(rgb[3 * k]!)) >>> 0;
  }
  return out;
}

/**
 * Clip the segment from (x0, y0) to (x1, y1) to the box [0, w) x [0, h)
 * (Liang-Barsky): the parameter range [t0, t1] inside, or null when none is.
 */
export function clipSegment(x0: number, y0: number, x1: number, y1: number, w: number, h: number): [number, number] | null {
  return clipInto(x0, y0, x1, y1, w, h, CLIP) ? [CLIP[0]!, CLIP[1]!] : null;
}

/** Where `clipInto` leaves its answer when `clipSegment` asks. */
const CLIP = new Float64Array(2);

/**
 * `clipSegment` without allocating: the range goes into `out[0], out[1]`;
 * false when no part of the segment is inside. (Called once per edge of a
 * frame: 200,000 times for a big cloth, where arrays made per call would be
 * most of the work and of the garbage.)
 */
function clipInto(x0: number, y0: number, x1: number, y1: number, w: number, h: number, out: Float64Array): boolean {
  let t0 = 0;
  let t1 = 1;
  const dx = x1 - x0;
  const dy = y1 - y0;
  // Each side: p * t <= q keeps the point inside it (left, right, top, bottom).
  for (let side = 0; side < 4; side++) {
    const p = side === 0 ? -dx : side === 1 ? dx : side === 2 ? -dy : dy;
    const q = side === 0 ? x0 : side === 1 ? w - x0 : side === 2 ? y0 : h - y0;
    if (p === 0) {
      if (q < 0) return false;
      continue;
    }
    const t = q / p;
    if (p < 0) {
      if (t > t1) return false;
      if (t > t0) t0 = t;
    } else {
      if (t < t0) return false;
      if (t < t1) t1 = t;
    }
  }
  out[0] = t0;
  out[1] = t1;
  return true;
}

/**
 * Premultiplied "over" of an opaque colour at coverage `a8` in [0, 255] (of 255) on packed
 * pixel `dst`: each byte out = round((colour * a8 + dst * (255 - a8)) / 255), alpha
 * included. `crb` is the colour's red and blue bytes (`c & 0xff00ff`), `cga` its green and
 * alpha bytes shifted down (`(c >>> 8) & 0xff00ff`). Returns the packed pixel as int32.
 *
 * Two bytes a multiplication (16 bits apart: a product is at most 255 * 255, so they do not
 * mix), and round(v / 255) as (t + (t >> 8)) >> 8 with t = v + 128, exact for v up to
 * 255 * 255: a third of the time per pixel of four float channels.
 */
export function blend(crb: number, cga: number, a8: number, dst: number): number {
  const k = 255 - a8;
  // `| 0`: the sums are kept as int32 bit patterns (V8 would make doubles past 2^31).
  let rb = (Math.imul(crb, a8) + Math.imul(dst & 0xff00ff, k) + 0x800080) | 0;
  rb = (((rb + ((rb >>> 8) & 0xff00ff)) | 0) >>> 8) & 0xff00ff;
  let ga = (Math.imul(cga, a8) + Math.imul((dst >>> 8) & 0xff00ff, k) + 0x800080) | 0;
  ga = ((ga + ((ga >>> 8) & 0xff00ff)) | 0) & 0xff00ff00;
  return rb | ga;
}

/**
 * Premultiplied "over" of opaque colour (r, g, b) (bytes) at coverage `a` in [0, 1] on
 * packed pixel `dst`: out = colour * a + dst * (1 - a), alpha included, with the coverage
 * rounded to 8 bits (`blend`). Returns the packed pixel as uint32.
 */
export function over(r: number, g: number, b: number, a: number, dst: number): number {
  return blend(r | (b << 16), g | (255 << 16), (a * 255 + 0.5) | 0, dst) >>> 0;
}

/**
 * Half of the coarsest subpixel grid GPUs snap vertices to (4 bits, 1/16 px): a pixel centre
 * this close to a halfplane's line counts as on its solid side, as WebGL then draws it.
 */
export const LINE_SNAP_PX = 1 / 32;

/** The memory of `a` as int32 (the same bits). */
function asInt32(a: Uint32Array): Int32Array {
  return new Int32Array(a.buffer, a.byteOffset, a.length);
}

export class PixelLayer {
  width = 0;
  height = 0;
  /** (width * height) premultiplied RGBA8 pixels, row 0 at the top. */
  pixels = new Uint32Array(0);
  /** The same memory as bytes, for texture upload. */
  bytes = new Uint8Array(0);
  /** A clipped edge's parameter range (scratch, reused by every edge). */
  private readonly clip = new Float64Array(2);
  /** Scratch for `toPixels`. */
  private screen = new Float64Array(0);

  resize(width: number, height: number): void {
    if (width === this.width && height === this.height) return;
    this.width = width;
    this.height = height;
    this.pixels = new Uint32Array(width * height);
    this.bytes = new Uint8Array(this.pixels.buffer);
  }

  /** Paint into `memory` (width * height * 4 bytes, e.g. memory moved here from another thread) from now on. */
  use(memory: ArrayBuffer, width: number, height: number): void {
    if (memory.byteLength !== 4 * width * height) throw new RangeError(`${memory.byteLength} bytes for ${width}x${height} pixels`);
    this.width = width;
    this.height = height;
    this.pixels = new Uint32Array(memory);
    this.bytes = new Uint8Array(memory);
  }

  /** Device-pixel positions (2N, float64) of the scene points `xy` (2N), in scratch memory kept for the next call. */
  private toPixels(xy: Float32Array, tf: PixelTransform): Float64Array {
    if (this.screen.length < xy.length) this.screen = new Float64Array(xy.length);
    const p = this.screen;
    const { ox, oy, s } = tf;
    for (let i = 0; i < xy.length; i += 2) {
      p[i] = ox + xy[i]! * s;
      p[i + 1] = oy - xy[i + 1]! * s;
    }
    return p;
  }

  /** Every pixel `color` (packed; default transparent). */
  clear(color = 0): void {
    this.pixels.fill(color);
  }

  /**
   * One-pixel lines for the edges: `edges` (2E) particle indices, `xy` (2N)
   * scene positions, `colors` (E) packed opaque colours.
   */
  lines(xy: Float32Array, edges: Uint32Array, colors: Uint32Array, tf: PixelTransform): void {
    const { width: w, height: h } = this;
    const pixels = asInt32(this.pixels); // see `discs`
    const cols = asInt32(colors);
    const clip = this.clip;
    // Each end's pixel position, worked out once a point (a point of a cloth ends four edges).
    const p = this.toPixels(xy, tf);
    for (let e = 0, m = edges.length >> 1; e < m; e++) {
      const a = edges[2 * e]! << 1;
      const b = edges[2 * e + 1]! << 1;
      const x0 = p[a]!;
      const y0 = p[a + 1]!;
      const x1 = p[b]!;
      const y1 = p[b + 1]!;
      const c = cols[e]!;
      if (x0 >= 2 && x0 < w - 2 && y0 >= 2 && y0 < h - 2 && x1 >= 2 && x1 < w - 2 && y1 >= 2 && y1 < h - 2) {
        // Most edges of a large scene: wholly inside, two pixels from each side. The DDA
        // below steps as the clipping one does, pixel for pixel: one pixel a step along the
        // major axis (dx / |dx| is exactly 1 or -1, so that axis is an integer counter), and
        // it passes an end by less than a pixel on each axis (steps < len + 1, and the other
        // axis moves at most a pixel a step): no pixel is outside, and none is tested.
        const dx = x1 - x0;
        const dy = y1 - y0;
        const adx = Math.abs(dx);
        const ady = Math.abs(dy);
        if (adx >= ady) {
          const iy = adx > 0 ? dy / adx : 0;
          let k = Math.floor(y0) * w + Math.floor(x0);
          let y = y0;
          let fy = Math.floor(y);
          const step = dx < 0 ? -1 : 1;
          for (let n = Math.ceil(adx); n >= 0; n--) {
            pixels[k] = c;
            y += iy;
            const gy = Math.floor(y);
            k += step + (gy - fy) * w;
            fy = gy;
          }
        } else {
          const ix = dx / ady;
          let x = x0;
          let row = Math.floor(y0) * w;
          const step = dy < 0 ? -w : w;
          for (let n = Math.ceil(ady); n >= 0; n--) {
            pixels[row + Math.floor(x)] = c;
            x += ix;
            row += step;
          }
        }
        continue;
      }
      let t0 = 0;
      let t1 = 1;
      // Near the picture's sides, across them or off it: clipped, and each pixel tested (an end
      // that is not finite fails every comparison above, so its edge comes here and is skipped).
      if ((x0 < 0 && x1 < 0) || (y0 < 0 && y1 < 0) || (x0 >= w && x1 >= w) || (y0 >= h && y1 >= h)) continue;
      if (!(Number.isFinite(x0) && Number.isFinite(y0) && Number.isFinite(x1) && Number.isFinite(y1))) continue;
      if (!(x0 >= 0 && x0 < w && y0 >= 0 && y0 < h && x1 >= 0 && x1 < w && y1 >= 0 && y1 < h)) {
        if (!clipInto(x0, y0, x1, y1, w, h, clip)) continue;
        t0 = clip[0]!;
        t1 = clip[1]!;
      }
      const dx = x1 - x0;
      const dy = y1 - y0;
      // Step one pixel along the major axis through pixel centres (DDA).
      const len = Math.max(Math.abs(dx), Math.abs(dy));
      const steps = Math.max(0, Math.ceil(len * (t1 - t0)));
      const ix = len > 0 ? dx / len : 0;
      const iy = len > 0 ? dy / len : 0;
      let x = x0 + dx * t0;
      let y = y0 + dy * t0;
      for (let k = 0; k <= steps; k++) {
        const px = Math.floor(x);
        const py = Math.floor(y);
        if (px >= 0 && px < w && py >= 0 && py < h) pixels[py * w + px] = c;
        x += ix;
        y += iy;
      }
    }
  }

  /**
   * Anti-aliased discs for the particles, in index order (later over
   * earlier): `xy` (2N) scene positions, `radii` (N) scene units, at least
   * `minRadiusPx` device pixels, `colors` (N) packed opaque colours.
   */
  discs(xy: Float32Array, radii: Float32Array, colors: Uint32Array, minRadiusPx: number, tf: PixelTransform): void {
    const { width: w, height: h } = this;
    // The same memory as int32: packed pixels with alpha 255 are past 2^31 as uint32, which
    // V8 then handles as doubles; as int32 they stay integers (a quarter of the time here).
    const pixels = asInt32(this.pixels);
    const cols = asInt32(colors);
    const { ox, oy, s } = tf;
    for (let i = 0, n = radii.length; i < n; i++) {
      const cx = ox + xy[2 * i]! * s;
      const cy = oy - xy[2 * i + 1]! * s;
      const reach = Math.max(radii[i]! * s, minRadiusPx) + 0.5; // coverage is 0 past r + 1/2
      // Only pixels whose centre p + 1/2 is within `reach` on each axis can be covered:
      // cx - reach < px + 1/2 < cx + reach. (A disc a pixel across visits 4 to 9 pixels,
      // not the 16 to 25 of the box [cx - reach, cx + reach] rounded outwards.)
      const xa = Math.max(0, Math.floor(cx - reach - 0.5) + 1);
      const xb = Math.min(w - 1, Math.ceil(cx + reach - 0.5) - 1);
      const ya = Math.max(0, Math.floor(cy - reach - 0.5) + 1);
      const yb = Math.min(h - 1, Math.ceil(cy + reach - 0.5) - 1);
      if (!(xa <= xb && ya <= yb)) continue; // off the picture, or not a finite position
      // Pixel indices as int32 from here (in range now): V8 would otherwise keep them as
      // doubles after a -0 from Math.floor, and convert at every pixel.
      const x0 = xa | 0;
      const x1 = xb | 0;
      const c = cols[i]!;
      const crb = c & 0xff00ff;
      const cg8 = (c >> 8) & 0xff00ff; // green and alpha
      const reach2 = reach * reach;
      const ddx0 = x0 + 0.5 - cx;
      let ddy = (ya | 0) + 0.5 - cy;
      for (let row = (ya | 0) * w, end = (yb | 0) * w; row <= end; row += w, ddy += 1) {
        const dy2 = ddy * ddy;
        let ddx = ddx0;
        for (let k = row + x0, kEnd = row + x1; k <= kEnd; k++, ddx += 1) {
          const d2 = ddx * ddx + dy2;
          // Outside the disc's reach the coverage is 0: no square root needed (most of the
          // box of a disc a pixel or two across).
          if (d2 >= reach2) continue;
          const a = reach - Math.sqrt(d2);
          if (a >= 1) {
            pixels[k] = c;
            continue;
          }
          pixels[k] = blend(crb, cg8, (a * 255 + 0.5) | 0, pixels[k]!);
        }
      }
    }
  }

  /**
   * A halfplane, as the WebGL path draws it: the pixels whose centres lie on
   * the solid side of the line through scene point (px, py) (away from the
   * normal (nx, ny)) tinted with `color` at opacity `alpha`, and those within
   * `stripPx` of the line on that side in the opaque colour.
   */
  halfplane(px: number, py: number, nx: number, ny: number, color: number, alpha: number, stripPx: number, tf: PixelTransform): void {
    const { width: w, height: h, pixels } = this;
    const len = Math.hypot(nx, ny) || 1;
    // The unit normal in pixel coordinates (y down), and the line's point there.
    const ux = nx / len;
    const uy = -ny / len;
    const lx = tf.ox + px * tf.s;
    const ly = tf.oy - py * tf.s;
    if (!(Number.isFinite(lx) && Number.isFinite(ly))) return;
    const cr = color & 255;
    const cg = (color >>> 8) & 255;
    const cb = (color >>> 16) & 255;
    for (let y = 0; y < h; y++) {
      // Signed distance of pixel (x, y)'s centre from the line: d = ux * (x + 1/2) + c, less
      // LINE_SNAP_PX: a centre that close to the line is on it, as a GPU that snaps the
      // strip's corners to its subpixel grid (1/16 px and finer) draws it.
      const c = uy * (y + 0.5 - ly) - ux * lx - LINE_SNAP_PX;
      let xa = 0;
      let xb = w;
      // Only the solid run of the row (d < 0) is visited.
      if (ux > 0) xb = Math.max(0, Math.min(w, Math.ceil(-c / ux - 0.5) + 1));
      else if (ux < 0) xa = Math.max(0, Math.min(w, Math.floor(-c / ux - 0.5)));
      else if (c >= 0) continue;
      const row = y * w;
      for (let x = xa; x < xb; x++) {
        const d = ux * (x + 0.5) + c;
        if (d >= 0) continue;
        if (d > -stripPx) {
          pixels[row + x] = color;
          continue;
        }
        pixels[row + x] = over(cr, cg, cb, alpha, pixels[row + x]!);
      }
    }
  }
}

/** Edges (2(K-1) indices) joining K points in order: a line strip as `lines` takes it. */
export function stripEdges(points: number): Uint32Array {
  const out = new Uint32Array(2 * Math.max(0, points - 1));
  for (let k = 0; k + 1 < points; k++) {
    out[2 * k] = k;
    out[2 * k + 1] = k + 1;
  }
  return out;
}

/** How the renderer draws thin edges and small discs. */
export type RasterMode = "auto" | "gpu" | "cpu";

/** Whether a WebGL renderer string names a software rasteriser. */
export function isSoftwareRenderer(name: string): boolean {
  return /swiftshader|llvmpipe|softpipe|software|basic render driver|lavapipe/i.test(name);
}

/**
 * Below this many thin edges plus small discs a software WebGL is quick
 * enough, and drawing through the pixel layer (a full-canvas texture upload
 * each frame) would cost more than it saves.
 */
export const CPU_RASTER_MIN_PRIMITIVES = 2000;

/** Whether the dense part of a picture is drawn on the CPU. */
export function chooseRaster(mode: RasterMode, software: boolean, primitives: number): boolean {
  if (mode === "cpu") return true;
  if (mode === "gpu") return false;
  return software && primitives >= CPU_RASTER_MIN_PRIMITIVES;
}
