/**
 * The view transform: which part of the scene plane the canvas shows.
 *
 * `cx, cy` is the scene point at the canvas centre and `half` the half-extent
 * of the canvas's smaller side in scene units (the course's viewport `size`).
 * Screen coordinates are CSS pixels from the canvas's top-left corner, y down;
 * scene coordinates have y up.
 */

import type { Particle, Viewport } from "../protocol";

export interface ViewState {
  cx: number;
  cy: number;
  half: number;
}

export const MIN_HALF = 1e-6;
export const MAX_HALF = 1e7;

export class View {
  /**
   * How many times the user moved the view (pan, zoom): the camera leaves the
   * view alone from the first such move until "fit view" is asked for.
   */
  userMoves = 0;
  cx = 0;
  cy = 0;
  half = 1;
  /** Canvas size in CSS pixels. */
  width = 1;
  height = 1;

  resize(width: number, height: number): void {
    this.width = Math.max(1, width);
    this.height = Math.max(1, height);
  }

  /** Pixels per scene unit. */
  get scale(): number {
    return Math.min(this.width, this.height) / (2 * this.half);
  }

  worldToScreen(x: number, y: number): [number, number] {
    const s = this.scale;
    return [this.width / 2 + (x - this.cx) * s, this.height / 2 - (y - this.cy) * s];
  }

  screenToWorld(sx: number, sy: number): [number, number] {
    const s = this.scale;
    return [this.cx + (sx - this.width / 2) / s, this.cy - (sy - this.height / 2) / s];
  }

  /** Move the view by a drag of (dx, dy) CSS pixels: the scene follows the pointer. */
  panPixels(dx: number, dy: number): void {
    this.userMoves++;
    const s = this.scale;
    this.cx -= dx / s;
    this.cy += dy / s;
  }

  /** Zoom by `factor` (> 1 zooms in) keeping the scene point under (sx, sy) in place. */
  zoomAt(sx: number, sy: number, factor: number): void {
    this.userMoves++;
    const [wx, wy] = this.screenToWorld(sx, sy);
    this.half = Math.min(MAX_HALF, Math.max(MIN_HALF, this.half / factor));
    const [nx, ny] = this.screenToWorld(sx, sy);
    this.cx += wx - nx;
    this.cy += wy - ny;
  }

  set(state: ViewState): void {
    this.cx = state.cx;
    this.cy = state.cy;
    this.half = Math.min(MAX_HALF, Math.max(MIN_HALF, state.half));
  }

  /**
   * The column-major 3x3 matrix (as a mat3 for the shaders) taking scene
   * coordinates to clip space.
   */
  clipMatrix(): Float32Array {
    const s = this.scale;
    const ax = (2 * s) / this.width;
    const ay = (2 * s) / this.height;
    return new Float32Array([ax, 0, 0, 0, ay, 0, -this.cx * ax, -this.cy * ay, 1]);
  }
}

/**
 * The view "fit view" goes to: the scene's viewport when it has one, else the
 * bounding box of the particles (with their radii) and a 10% margin, on a
 * canvas of `aspect` = width / height.
 */
export function fitView(viewport: Viewport | null, positions: ArrayLike<number>, particles: Particle[], aspect = 1): ViewState {
  if (viewport) return { cx: viewport.cx, cy: viewport.cy, half: viewport.size > 0 ? viewport.size : 1 };
  const n = Math.floor(positions.length / 2);
  if (n === 0) return { cx: 0, cy: 0, half: 5 };
  let minX = Infinity;
  let minY = Infinity;
  let maxX = -Infinity;
  let maxY = -Infinity;
  for (let i = 0; i < n; i++) {
    const r = particles[i]?.radius ?? 0;
    const x = positions[2 * i]!;
    const y = positions[2 * i + 1]!;
    if (!Number.isFinite(x) || !Number.isFinite(y)) continue;
    minX = Math.min(minX, x - r);
    maxX = Math.max(maxX, x + r);
    minY = Math.min(minY, y - r);
    maxY = Math.max(maxY, y + r);
  }
  if (!Number.isFinite(minX)) return { cx: 0, cy: 0, half: 5 };
  // `half` spans the smaller side: a wide canvas shows `aspect` times more across.
  const wide = Math.max(aspect, 1);
  const tall = Math.max(1 / aspect, 1);
  const half = Math.max((maxX - minX) / 2 / wide, (maxY - minY) / 2 / tall, 0.5) * 1.1;
  return { cx: (minX + maxX) / 2, cy: (minY + maxY) / 2, half };
}

/** An axis-aligned box in scene units; empty while minX > maxX. */
export interface Bounds {
  minX: number;
  minY: number;
  maxX: number;
  maxY: number;
}

export function emptyBounds(): Bounds {
  return { minX: Infinity, minY: Infinity, maxX: -Infinity, maxY: -Infinity };
}

export function isEmpty(b: Bounds): boolean {
  return !(b.minX <= b.maxX && b.minY <= b.maxY);
}

/**
 * Grow `b` (in place) by the discs of one frame: `positions` (2N, scene units)
 * with `radii` (N, scene units; missing ones count as 0). Non-finite positions
 * (a run that blew up) are skipped. Returns `b`.
 */
export function extendByDiscs(b: Bounds, positions: ArrayLike<number>, radii: ArrayLike<number>): Bounds {
  const n = Math.floor(positions.length / 2);
  let { minX, minY, maxX, maxY } = b;
  for (let i = 0; i < n; i++) {
    const x = positions[2 * i]!;
    const y = positions[2 * i + 1]!;
    if (!Number.isFinite(x) || !Number.isFinite(y)) continue;
    const r = radii[i] ?? 0;
    if (x - r < minX) minX = x - r;
    if (x + r > maxX) maxX = x + r;
    if (y - r < minY) minY = y - r;
    if (y + r > maxY) maxY = y + r;
  }
  b.minX = minX;
  b.minY = minY;
  b.maxX = maxX;
  b.maxY = maxY;
  return b;
}

/** Grow `b` (in place) by the point (x, y); returns `b`. */
export function extendByPoint(b: Bounds, x: number, y: number): Bounds {
  if (!Number.isFinite(x) || !Number.isFinite(y)) return b;
  b.minX = Math.min(b.minX, x);
  b.maxX = Math.max(b.maxX, x);
  b.minY = Math.min(b.minY, y);
  b.maxY = Math.max(b.maxY, y);
  return b;
}

/** `b` grown to hold box `box` widened by `margin` on each side (in place; returns `b`). */
export function extendByBox(b: Bounds, box: Bounds, margin: number): Bounds {
  extendByPoint(b, box.minX - margin, box.minY - margin);
  return extendByPoint(b, box.maxX + margin, box.maxY + margin);
}

/** The union of two boxes (a new box). */
export function union(a: Bounds, b: Bounds): Bounds {
  return { minX: Math.min(a.minX, b.minX), minY: Math.min(a.minY, b.minY), maxX: Math.max(a.maxX, b.maxX), maxY: Math.max(a.maxY, b.maxY) };
}

/** The part of the scene plane a view shows on a canvas of `aspect` = width / height. */
export function boundsOfView(v: ViewState, aspect: number): Bounds {
  const hx = v.half * Math.max(aspect, 1);
  const hy = v.half * Math.max(1 / aspect, 1);
  return { minX: v.cx - hx, minY: v.cy - hy, maxX: v.cx + hx, maxY: v.cy + hy };
}

/**
 * The smallest view showing box `b` with `margin` (a fraction of the box's
 * size, each side) on a canvas of `aspect`; at least `minHalf` across the
 * smaller side. An empty box gives the view of the origin, 5 units across.
 */
export function viewOfBounds(b: Bounds, aspect: number, margin = 0.1, minHalf = 0.5): ViewState {
  if (isEmpty(b)) return { cx: 0, cy: 0, half: 5 };
  const wide = Math.max(aspect, 1);
  const tall = Math.max(1 / aspect, 1);
  const half = Math.max((b.maxX - b.minX) / 2 / wide, (b.maxY - b.minY) / 2 / tall, minHalf) * (1 + margin);
  return { cx: (b.minX + b.maxX) / 2, cy: (b.minY + b.maxY) / 2, half };
}

/** Whether view `v` on a canvas of `aspect` shows all of box `b` (an empty box always is). */
export function shows(v: ViewState, aspect: number, b: Bounds): boolean {
  if (isEmpty(b)) return true;
  const s = boundsOfView(v, aspect);
  const eps = 1e-9 * Math.max(1, v.half);
  return b.minX >= s.minX - eps && b.maxX <= s.maxX + eps && b.minY >= s.minY - eps && b.maxY <= s.maxY + eps;
}
