/**
 * What a rigid-body scene looks like, on a 2D canvas: each body a filled polygon
 * with its collision radius r as a rounded halo of width r around it, its centre
 * of mass as a dot and its angle as a line from it; springs as zigzags (a world
 * anchor as a small hatched square); wind as arrows across the view; gravity as an
 * arrow in a corner; contacts as points with their normals. Reads the scene, a
 * frame and the view; changes none of them.
 */

import { bodyState, type RigidFrame } from "./codec";
import { toWorld, type BodyGeometry, type Point, type Pose, type RigidSceneJSON } from "./model";

/** World (m, y up) to canvas pixels (y down): centre of the view and pixels per metre. */
export interface View { cx: number; cy: number; scale: number; width: number; height: number }

export function toScreen(v: View, p: Point): Point {
  return [(p[0] - v.cx) * v.scale + v.width / 2, v.height / 2 - (p[1] - v.cy) * v.scale];
}

export function toWorldPoint(v: View, sx: number, sy: number): Point {
  return [(sx - v.width / 2) / v.scale + v.cx, (v.height / 2 - sy) / v.scale + v.cy];
}

/** A view showing the box (x0..x1, y0..y1) with a margin, in a canvas of the given size. */
export function fitView(b: { x0: number; y0: number; x1: number; y1: number }, width: number, height: number): View {
  const w = Math.max(b.x1 - b.x0, 0.5), h = Math.max(b.y1 - b.y0, 0.5);
  const scale = Math.min(width / (w * 1.3), height / (h * 1.3));
  return { cx: (b.x0 + b.x1) / 2, cy: (b.y0 + b.y1) / 2, scale, width, height };
}

/** The poses of the frame's bodies (X, theta). */
export function framePoses(f: RigidFrame): Pose[] {
  const out: Pose[] = [];
  for (let b = 0; b < f.n; b++) {
    const s = bodyState(f, b);
    out.push({ x: s.x, y: s.y, theta: s.theta });
  }
  return out;
}

/** Body b's polygon in the world at `pose`. */
export function worldPolygon(g: BodyGeometry, pose: Pose): Point[] {
  return g.vertices.map((v) => toWorld(pose, v));
}

const PALETTE = ["#3b7dd8", "#e07b39", "#3aa17e", "#b34fb3", "#c9a227", "#d04a5a", "#4aa6c9", "#7b6bd6"];

export function bodyColour(b: number, fixed: boolean): string {
  return fixed ? "#6b7280" : PALETTE[b % PALETTE.length]!;
}

export interface DrawOptions {
  contacts: boolean;
  selected: number | null;
}

export interface DrawCounts { bodies: number; springs: number; contacts: number; windArrows: number }

/** Draw the scene at frame `f` (or at its t = 0 geometry when `f` is null); counts what was drawn. */
export function drawScene(ctx: CanvasRenderingContext2D, v: View, scene: RigidSceneJSON, geometry: BodyGeometry[],
  poses: Pose[], f: RigidFrame | null, opts: DrawOptions): DrawCounts {
  const counts: DrawCounts = { bodies: 0, springs: 0, contacts: 0, windArrows: 0 };
  ctx.save();
  ctx.fillStyle = "#fbfbfd";
  ctx.fillRect(0, 0, v.width, v.height);
  drawGrid(ctx, v);
  counts.windArrows = drawWind(ctx, v, scene);
  drawGravity(ctx, v, scene);
  geometry.forEach((g, b) => {
    const pose = poses[b];
    if (!pose) return;
    drawBody(ctx, v, g, pose, bodyColour(b, g.fixed), opts.selected === b);
    counts.bodies++;
  });
  scene.springs.forEach((sp) => {
    const end = (body: number, x: number, y: number): Point => (body < 0 || !poses[body] ? [x, y] : toWorld(poses[body]!, [x, y]));
    const a = end(sp.i, sp.pix, sp.piy), c = end(sp.j, sp.pjx, sp.pjy);
    drawSpring(ctx, v, a, c, Math.hypot(c[0] - a[0], c[1] - a[1]) - sp.l0);
    if (sp.i < 0) drawAnchor(ctx, v, a);
    if (sp.j < 0) drawAnchor(ctx, v, c);
    counts.springs++;
  });
  if (opts.contacts && f) counts.contacts = drawContacts(ctx, v, f);
  ctx.restore();
  return counts;
}

function drawGrid(ctx: CanvasRenderingContext2D, v: View): void {
  // a line every 1, 0.1 or 10 m, whichever gives 40-400 px
  let step = 1;
  while (step * v.scale < 40) step *= 10;
  while (step * v.scale > 400) step /= 10;
  const [x0, y1] = toWorldPoint(v, 0, 0), [x1, y0] = toWorldPoint(v, v.width, v.height);
  ctx.strokeStyle = "#eceef2";
  ctx.lineWidth = 1;
  ctx.beginPath();
  for (let x = Math.ceil(x0 / step) * step; x <= x1; x += step) {
    const [sx] = toScreen(v, [x, 0]);
    ctx.moveTo(Math.round(sx) + 0.5, 0);
    ctx.lineTo(Math.round(sx) + 0.5, v.height);
  }
  for (let y = Math.ceil(y0 / step) * step; y <= y1; y += step) {
    const [, sy] = toScreen(v, [0, y]);
    ctx.moveTo(0, Math.round(sy) + 0.5);
    ctx.lineTo(v.width, Math.round(sy) + 0.5);
  }
  ctx.stroke();
}

function arrow(ctx: CanvasRenderingContext2D, a: Point, b: Point, head: number): void {
  const dx = b[0] - a[0], dy = b[1] - a[1];
  const l = Math.hypot(dx, dy);
  if (l < 1e-9) return;
  const ux = dx / l, uy = dy / l;
  ctx.beginPath();
  ctx.moveTo(a[0], a[1]);
  ctx.lineTo(b[0], b[1]);
  ctx.moveTo(b[0] - head * (ux - 0.5 * uy), b[1] - head * (uy + 0.5 * ux));
  ctx.lineTo(b[0], b[1]);
  ctx.lineTo(b[0] - head * (ux + 0.5 * uy), b[1] - head * (uy - 0.5 * ux));
  ctx.stroke();
}

/** Arrows along each wind's velocity on a grid across the canvas; the number drawn. */
function drawWind(ctx: CanvasRenderingContext2D, v: View, scene: RigidSceneJSON): number {
  let drawn = 0;
  const gap = 90;
  for (const w of scene.winds) {
    const speed = Math.hypot(w.fx, w.fy);
    if (!(speed > 0)) continue;
    const ux = w.fx / speed, uy = -w.fy / speed; // screen y runs down
    const len = Math.min(60, 14 + 8 * Math.log2(1 + speed));
    ctx.strokeStyle = "rgba(70, 140, 190, 0.45)";
    ctx.lineWidth = 1.5;
    for (let y = gap / 2; y < v.height; y += gap) {
      for (let x = gap / 2; x < v.width; x += gap) {
        arrow(ctx, [x - (ux * len) / 2, y - (uy * len) / 2], [x + (ux * len) / 2, y + (uy * len) / 2], 7);
        drawn++;
      }
    }
    ctx.fillStyle = "rgba(40, 100, 150, 0.8)";
    ctx.font = "12px system-ui, sans-serif";
    ctx.fillText(`wind (${w.fx}, ${w.fy}) m/s, β = ${w.beta}`, 8, v.height - 10);
  }
  return drawn;
}

function drawGravity(ctx: CanvasRenderingContext2D, v: View, scene: RigidSceneJSON): void {
  for (const g of scene.gravity) {
    const l = Math.hypot(g.fx, g.fy);
    if (!(l > 0)) continue;
    const o: Point = [v.width - 30, 34];
    ctx.strokeStyle = "#555";
    ctx.lineWidth = 2;
    arrow(ctx, [o[0] - (12 * g.fx) / l, o[1] + (12 * g.fy) / l], [o[0] + (12 * g.fx) / l, o[1] - (12 * g.fy) / l], 6);
    ctx.fillStyle = "#555";
    ctx.font = "11px system-ui, sans-serif";
    ctx.fillText("g", o[0] + 10, o[1] - 12);
  }
}

function drawBody(ctx: CanvasRenderingContext2D, v: View, g: BodyGeometry, pose: Pose, colour: string, selected: boolean): void {
  const pts = worldPolygon(g, pose).map((p) => toScreen(v, p));
  const path = new Path2D();
  pts.forEach((p, k) => (k === 0 ? path.moveTo(p[0], p[1]) : path.lineTo(p[0], p[1])));
  path.closePath();
  // the collision radius: every point within r of the polygon touches (a rounded outline)
  ctx.lineJoin = "round";
  ctx.lineCap = "round";
  ctx.strokeStyle = colour + "40";
  ctx.lineWidth = Math.max(1, 2 * g.r * v.scale);
  ctx.stroke(path);
  ctx.fillStyle = "#fff"; // opaque under the colour: the halo shows only outside
  ctx.fill(path);
  ctx.fillStyle = colour + (g.fixed ? "cc" : "b0");
  ctx.fill(path);
  ctx.strokeStyle = selected ? "#111" : colour;
  ctx.lineWidth = selected ? 2.5 : 1.2;
  ctx.setLineDash(selected ? [6, 3] : []);
  ctx.stroke(path);
  ctx.setLineDash([]);
  // centre of mass and angle
  const c = toScreen(v, [pose.x, pose.y]);
  const reach = Math.max(8, 0.6 * Math.max(...g.vertices.map(([x, y]) => Math.hypot(x, y))) * v.scale);
  ctx.strokeStyle = "#1d232a";
  ctx.lineWidth = 1.5;
  ctx.beginPath();
  ctx.moveTo(c[0], c[1]);
  ctx.lineTo(c[0] + reach * Math.cos(pose.theta), c[1] - reach * Math.sin(pose.theta));
  ctx.stroke();
  ctx.fillStyle = "#1d232a";
  ctx.beginPath();
  ctx.arc(c[0], c[1], 3.5, 0, 2 * Math.PI);
  ctx.fill();
}

function drawSpring(ctx: CanvasRenderingContext2D, v: View, a: Point, b: Point, stretch: number): void {
  const p = toScreen(v, a), q = toScreen(v, b);
  const dx = q[0] - p[0], dy = q[1] - p[1];
  const l = Math.hypot(dx, dy);
  ctx.strokeStyle = stretch > 1e-6 ? "#b3261e" : stretch < -1e-6 ? "#1f5fbf" : "#444";
  ctx.lineWidth = 1.5;
  ctx.beginPath();
  ctx.moveTo(p[0], p[1]);
  if (l > 24) {
    const turns = 10, amp = 5;
    const ux = dx / l, uy = dy / l;
    for (let k = 1; k < 2 * turns; k++) {
      const t = 0.1 + (0.8 * k) / (2 * turns);
      const side = k % 2 === 0 ? -amp : amp;
      ctx.lineTo(p[0] + t * dx - side * uy, p[1] + t * dy + side * ux);
    }
  }
  ctx.lineTo(q[0], q[1]);
  ctx.stroke();
  for (const e of [p, q]) {
    ctx.fillStyle = "#444";
    ctx.beginPath();
    ctx.arc(e[0], e[1], 2.5, 0, 2 * Math.PI);
    ctx.fill();
  }
}

/** A world point a spring is tied to: a small hatched square. */
function drawAnchor(ctx: CanvasRenderingContext2D, v: View, a: Point): void {
  const [x, y] = toScreen(v, a);
  ctx.fillStyle = "#fff";
  ctx.strokeStyle = "#222";
  ctx.lineWidth = 1.5;
  ctx.fillRect(x - 6, y - 6, 12, 12);
  ctx.strokeRect(x - 6, y - 6, 12, 12);
  ctx.beginPath();
  ctx.moveTo(x - 6, y + 6);
  ctx.lineTo(x + 6, y - 6);
  ctx.moveTo(x - 6, y);
  ctx.lineTo(x, y - 6);
  ctx.moveTo(x, y + 6);
  ctx.lineTo(x + 6, y);
  ctx.stroke();
}

/** Each contact as a red point with its normal (from the lower body to the higher one). */
function drawContacts(ctx: CanvasRenderingContext2D, v: View, f: RigidFrame): number {
  ctx.strokeStyle = "#d11";
  ctx.fillStyle = "#d11";
  ctx.lineWidth = 1.5;
  for (let c = 0; c < f.k; c++) {
    const o = 4 * c;
    const p = toScreen(v, [f.contacts[o]!, f.contacts[o + 1]!]);
    const nx = f.contacts[o + 2]!, ny = f.contacts[o + 3]!;
    arrow(ctx, p, [p[0] + 22 * nx, p[1] - 22 * ny], 5);
    ctx.beginPath();
    ctx.arc(p[0], p[1], 3, 0, 2 * Math.PI);
    ctx.fill();
  }
  return f.k;
}

/** The builder's previews: a box being dragged, a polygon being clicked, a spring being aimed. */
export function drawPreview(ctx: CanvasRenderingContext2D, v: View, points: Point[], closed: boolean, cursor: Point | null): void {
  if (points.length === 0) return;
  ctx.save();
  ctx.strokeStyle = "#0b6e6e";
  ctx.fillStyle = "rgba(11, 110, 110, 0.12)";
  ctx.lineWidth = 1.5;
  ctx.setLineDash([5, 4]);
  const s = points.map((p) => toScreen(v, p));
  ctx.beginPath();
  s.forEach((p, k) => (k === 0 ? ctx.moveTo(p[0], p[1]) : ctx.lineTo(p[0], p[1])));
  if (cursor) {
    const c = toScreen(v, cursor);
    ctx.lineTo(c[0], c[1]);
  }
  if (closed) {
    ctx.closePath();
    ctx.fill();
  }
  ctx.stroke();
  ctx.setLineDash([]);
  for (const [k, p] of s.entries()) {
    ctx.beginPath();
    ctx.arc(p[0], p[1], k === 0 ? 6 : 3, 0, 2 * Math.PI);
    ctx.stroke();
  }
  ctx.restore();
}
