/**
 * Drawing a fluid frame on a 2D canvas: a colour map of one layer (dye, pressure or
 * speed) as an N x N picture scaled up with smoothing, and the velocity as arrows.
 */

import type { FluidFrame } from "./codec";

export type Layer = "dye" | "pressure" | "speed";

/** RGBA bytes (N x N x 4) of `layer`: dye white to ink, pressure blue-white-red, speed dark to bright. */
export function colourMap(f: FluidFrame, layer: Layer, out?: Uint8ClampedArray): Uint8ClampedArray {
  const cells = f.n * f.n;
  const px = out && out.length === 4 * cells ? out : new Uint8ClampedArray(4 * cells);
  if (layer === "dye") {
    for (let k = 0; k < cells; k++) {
      const d = Math.min(1, Math.max(0, f.dye[k]!));
      // white -> deep blue-violet
      px[4 * k] = 255 - 225 * d;
      px[4 * k + 1] = 255 - 200 * d;
      px[4 * k + 2] = 255 - 90 * d;
      px[4 * k + 3] = 255;
    }
    return px;
  }
  if (layer === "pressure") {
    let scale = 0;
    for (let k = 0; k < cells; k++) scale = Math.max(scale, Math.abs(f.pressure[k]!));
    scale = scale > 0 ? 1 / scale : 0;
    for (let k = 0; k < cells; k++) {
      const p = f.pressure[k]! * scale; // -1..1
      const a = 255 * (1 - Math.abs(p));
      px[4 * k] = p > 0 ? 255 : a;
      px[4 * k + 1] = a;
      px[4 * k + 2] = p < 0 ? 255 : a;
      px[4 * k + 3] = 255;
    }
    return px;
  }
  let top = 0;
  const speed = new Float32Array(cells);
  for (let k = 0; k < cells; k++) {
    speed[k] = Math.hypot(f.u[k]!, f.v[k]!);
    top = Math.max(top, speed[k]!);
  }
  const s = top > 0 ? 1 / top : 0;
  for (let k = 0; k < cells; k++) {
    const w = speed[k]! * s;
    px[4 * k] = 20 + 235 * w;
    px[4 * k + 1] = 20 + 180 * w * w;
    px[4 * k + 2] = 60 + 40 * (1 - w);
    px[4 * k + 3] = 255;
  }
  return px;
}

/** Arrows of the centre velocities every `stride` cells; `scale`: pixels per unit of velocity. */
export function drawArrows(ctx: CanvasRenderingContext2D, f: FluidFrame, size: number, stride: number, scale: number): void {
  const cell = size / f.n;
  ctx.save();
  ctx.strokeStyle = "rgba(20, 20, 20, 0.65)";
  ctx.lineWidth = 1;
  ctx.beginPath();
  for (let i = Math.floor(stride / 2); i < f.n; i += stride) {
    for (let j = Math.floor(stride / 2); j < f.n; j += stride) {
      const u = f.u[i * f.n + j]!;
      const v = f.v[i * f.n + j]!;
      const len = Math.hypot(u, v) * scale;
      if (!(len > 0.5)) continue;
      const x0 = (j + 0.5) * cell;
      const y0 = (i + 0.5) * cell;
      const k = Math.min(len, 2.5 * stride * cell) / len;
      const x1 = x0 + u * scale * k;
      const y1 = y0 + v * scale * k;
      ctx.moveTo(x0, y0);
      ctx.lineTo(x1, y1);
      // head
      const a = Math.atan2(y1 - y0, x1 - x0);
      const hl = Math.min(4, 0.4 * len * k);
      ctx.moveTo(x1, y1);
      ctx.lineTo(x1 - hl * Math.cos(a - 0.5), y1 - hl * Math.sin(a - 0.5));
      ctx.moveTo(x1, y1);
      ctx.lineTo(x1 - hl * Math.cos(a + 0.5), y1 - hl * Math.sin(a + 0.5));
    }
  }
  ctx.stroke();
  ctx.restore();
}
