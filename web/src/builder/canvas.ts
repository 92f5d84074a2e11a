/**
 * Direct manipulation on the player's canvas:
 * - click empty space: add a particle there;
 * - drag a particle by its rim: move it;
 * - drag from a particle's centre: set its velocity (the arrow, 1 s of motion);
 *   release on another particle instead: join the two with a spring;
 * - drag empty space: pan; the wheel zooms about the pointer.
 * Gestures edit the scene (its initial state), so `beforeEdit` first rewinds
 * the player to the start, where what is drawn is the scene itself.
 */

import type { View } from "../player/view";
import type { SceneEditor } from "./model";

/** Pixels a press may move and still count as a click. */
const CLICK_SLOP = 4;

export type Gesture =
  | { kind: "none" }
  | { kind: "pan"; x: number; y: number; moved: boolean; startX: number; startY: number }
  | { kind: "move"; particle: number; dx: number; dy: number }
  | { kind: "aim"; particle: number; x: number; y: number; target: number | null };

/** Which particle a screen point hits and whether it is on its centre (-1 when none). */
export function hitTest(view: View, positions: ArrayLike<number>, radii: ArrayLike<number>, sx: number, sy: number): { particle: number; centre: boolean } {
  const n = Math.floor(positions.length / 2);
  let best = -1;
  let bestD = Infinity;
  let bestR = 0;
  for (let i = 0; i < n; i++) {
    const [px, py] = view.worldToScreen(positions[2 * i]!, positions[2 * i + 1]!);
    const d = Math.hypot(px - sx, py - sy);
    const r = Math.max((radii[i] ?? 0) * view.scale, 8);
    if (d <= r && d < bestD) {
      best = i;
      bestD = d;
      bestR = r;
    }
  }
  if (best < 0) return { particle: -1, centre: false };
  return { particle: best, centre: bestD <= Math.max(0.45 * bestR, 5) };
}

export interface CanvasHost {
  view: View;
  /** Positions drawn now (the scene's own when rewound). */
  positions(): Float32Array;
  radii(): Float32Array;
  /** Pause and rewind to the start, so that what is drawn is the scene being edited. */
  beforeEdit(): void;
  /** Ask for the picture to be drawn again (the animation loop draws what changed). */
  redraw(): void;
  status(text: string): void;
}

export class CanvasTools {
  gesture: Gesture = { kind: "none" };

  constructor(
    private readonly el: HTMLCanvasElement,
    private readonly editor: SceneEditor,
    private readonly host: CanvasHost,
  ) {
    el.addEventListener("pointerdown", (e) => this.down(e));
    el.addEventListener("pointermove", (e) => this.move(e));
    el.addEventListener("pointerup", (e) => this.up(e));
    el.addEventListener("pointercancel", () => (this.gesture = { kind: "none" }));
    el.addEventListener("wheel", (e) => this.wheel(e), { passive: false });
  }

  private point(e: PointerEvent | WheelEvent): [number, number] {
    const r = this.el.getBoundingClientRect();
    return [e.clientX - r.left, e.clientY - r.top];
  }

  private down(e: PointerEvent): void {
    const [sx, sy] = this.point(e);
    this.el.setPointerCapture(e.pointerId);
    if (e.button !== 0) {
      this.gesture = { kind: "pan", x: sx, y: sy, moved: true, startX: sx, startY: sy };
      return;
    }
    const hit = hitTest(this.host.view, this.host.positions(), this.host.radii(), sx, sy);
    if (hit.particle < 0) {
      this.gesture = { kind: "pan", x: sx, y: sy, moved: false, startX: sx, startY: sy };
      return;
    }
    this.host.beforeEdit();
    const p = this.editor.scene.particles[hit.particle]!;
    const [wx, wy] = this.host.view.screenToWorld(sx, sy);
    this.gesture = hit.centre ? { kind: "aim", particle: hit.particle, x: sx, y: sy, target: null } : { kind: "move", particle: hit.particle, dx: p.px - wx, dy: p.py - wy };
  }

  private move(e: PointerEvent): void {
    const [sx, sy] = this.point(e);
    const g = this.gesture;
    if (g.kind === "none") {
      const hit = hitTest(this.host.view, this.host.positions(), this.host.radii(), sx, sy);
      this.el.style.cursor = hit.particle < 0 ? "crosshair" : hit.centre ? "alias" : "move";
      this.host.status(hit.particle < 0 ? "Click to add a particle; drag to pan; wheel to zoom." : hit.centre ? `Particle ${hit.particle}: drag to set its velocity, or onto another particle for a spring.` : `Particle ${hit.particle}: drag to move it.`);
      return;
    }
    if (g.kind === "pan") {
      if (Math.hypot(sx - g.startX, sy - g.startY) > CLICK_SLOP) g.moved = true;
      if (g.moved) {
        this.host.view.panPixels(sx - g.x, sy - g.y);
        this.host.redraw();
      }
      g.x = sx;
      g.y = sy;
    } else if (g.kind === "move") {
      const [wx, wy] = this.host.view.screenToWorld(sx, sy);
      this.editor.moveParticle(g.particle, round(wx + g.dx), round(wy + g.dy));
    } else {
      g.x = sx;
      g.y = sy;
      const hit = hitTest(this.host.view, this.host.positions(), this.host.radii(), sx, sy);
      g.target = hit.particle >= 0 && hit.particle !== g.particle ? hit.particle : null;
      const [vx, vy] = this.aimVelocity(g);
      this.host.status(g.target !== null ? `Release to add a spring from particle ${g.particle} to ${g.target}.` : `Velocity (${vx}, ${vy}); release to set it.`);
      this.host.redraw();
    }
  }

  private aimVelocity(g: Extract<Gesture, { kind: "aim" }>): [number, number] {
    const p = this.editor.scene.particles[g.particle]!;
    const [wx, wy] = this.host.view.screenToWorld(g.x, g.y);
    return [round(wx - p.px), round(wy - p.py)];
  }

  private up(e: PointerEvent): void {
    const g = this.gesture;
    this.gesture = { kind: "none" };
    if (g.kind === "pan" && !g.moved && e.button === 0) {
      this.host.beforeEdit();
      const [wx, wy] = this.host.view.screenToWorld(g.startX, g.startY);
      const radius = this.editor.scene.particles.at(-1)?.radius ?? Math.max(0.05, round(0.06 * this.host.view.half));
      const i = this.editor.addParticle({ m: 1, px: round(wx), py: round(wy), vx: 0, vy: 0, fixed: false, radius });
      this.host.status(`Added particle ${i}.`);
    } else if (g.kind === "aim") {
      if (g.target !== null) {
        this.editor.addSpring(g.particle, g.target);
        this.host.status(`Added a spring from particle ${g.particle} to ${g.target}.`);
      } else {
        const [vx, vy] = this.aimVelocity(g);
        this.editor.setVelocity(g.particle, vx, vy);
      }
    }
    this.host.redraw();
  }

  private drawVelocities(ctx: CanvasRenderingContext2D): void {
    drawVelocitiesOf(ctx, this.host.view, this.editor, this.gesture.kind === "aim" ? this.gesture.particle : -1);
  }

  private wheel(e: WheelEvent): void {
    e.preventDefault();
    const [sx, sy] = this.point(e);
    this.host.view.zoomAt(sx, sy, Math.exp(-e.deltaY * 0.0015));
    this.host.redraw();
  }

  /**
   * Whether drawOverlay draws anything: velocity arrows at the start, or a
   * spring or velocity being dragged.
   */
  overlayShown(atStart: boolean): boolean {
    return this.velocitiesShown(atStart) || this.gesture.kind === "aim";
  }

  /** The initial velocities are drawn when the scene's own state is shown and it is small enough to read. */
  private velocitiesShown(atStart: boolean): boolean {
    return atStart && this.editor.scene.particles.length <= 500;
  }

  /** Draw the initial velocities (see velocitiesShown) and the gesture in progress on the 2D overlay. */
  drawOverlay(ctx: CanvasRenderingContext2D, atStart: boolean): void {
    if (this.velocitiesShown(atStart)) this.drawVelocities(ctx);
    const g = this.gesture;
    if (g.kind !== "aim") return;
    const p = this.editor.scene.particles[g.particle];
    if (!p) return;
    const [ax, ay] = this.host.view.worldToScreen(p.px, p.py);
    let bx = g.x;
    let by = g.y;
    if (g.target !== null) {
      const q = this.editor.scene.particles[g.target]!;
      [bx, by] = this.host.view.worldToScreen(q.px, q.py);
    }
    ctx.save();
    ctx.strokeStyle = g.target !== null ? "#0b7a75" : "#c0392b";
    ctx.fillStyle = ctx.strokeStyle;
    ctx.lineWidth = 2;
    ctx.setLineDash(g.target !== null ? [6, 4] : []);
    ctx.beginPath();
    ctx.moveTo(ax, ay);
    ctx.lineTo(bx, by);
    ctx.stroke();
    if (g.target === null) arrowHead(ctx, ax, ay, bx, by);
    ctx.restore();
  }
}

const VELOCITY_COLOR = "rgba(192, 57, 43, 0.55)";

function drawVelocitiesOf(ctx: CanvasRenderingContext2D, view: View, editor: SceneEditor, skip: number): void {
  ctx.save();
  ctx.strokeStyle = VELOCITY_COLOR;
  ctx.fillStyle = VELOCITY_COLOR;
  ctx.lineWidth = 1.5;
  editor.scene.particles.forEach((p, i) => {
    if (i === skip || (p.vx === 0 && p.vy === 0)) return;
    const [ax, ay] = view.worldToScreen(p.px, p.py);
    const [bx, by] = view.worldToScreen(p.px + p.vx, p.py + p.vy);
    if (Math.hypot(bx - ax, by - ay) < 3) return;
    ctx.beginPath();
    ctx.moveTo(ax, ay);
    ctx.lineTo(bx, by);
    ctx.stroke();
    arrowHead(ctx, ax, ay, bx, by);
  });
  ctx.restore();
}

export function arrowHead(ctx: CanvasRenderingContext2D, ax: number, ay: number, bx: number, by: number): void {
  const angle = Math.atan2(by - ay, bx - ax);
  const size = 10;
  ctx.beginPath();
  ctx.moveTo(bx, by);
  ctx.lineTo(bx - size * Math.cos(angle - 0.4), by - size * Math.sin(angle - 0.4));
  ctx.lineTo(bx - size * Math.cos(angle + 0.4), by - size * Math.sin(angle + 0.4));
  ctx.closePath();
  ctx.fill();
}

/** Values set by dragging are rounded to 3 decimals so the forms stay readable. */
function round(v: number): number {
  return Math.round(v * 1000) / 1000;
}
