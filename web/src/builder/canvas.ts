/**
 * Direct manipulation on the player's canvas:
 * - click empty space: add a particle there;
 * - drag a particle: move it (one at least GRAB_PX across on screen: by its rim);
 * - drag from a large particle's centre, or Shift+drag any particle: set its
 *   velocity (the arrow, 1 s of motion); release on another particle instead:
 *   join the two with a spring;
 * - drag empty space: pan; the wheel zooms about the pointer;
 * - with the keyboard focus on the canvas: n / Shift+n select a particle,
 *   arrows move it, Shift+arrows change its velocity, Delete removes it.
 * Every particle can be grabbed within GRAB_PX of its centre, however small.
 * Gestures edit the scene (its initial state), so `beforeEdit` first rewinds
 * the player to the start, where what is drawn is the scene itself.
 */

import type { View } from "../player/view";
import type { SceneEditor } from "./model";

/** Pixels a press may move and still count as a click. */
const CLICK_SLOP = 4;
/** Every particle is grabbed within this many CSS pixels of its centre, however small it is drawn. */
export const GRAB_PX = 12;
/** Particles at least this radius on screen (CSS pixels) are moved by the rim and aimed from the centre. */
export const AIM_RADIUS_PX = 10;
/** Screen pixels an arrow key moves the selected particle (Alt: one). */
const KEY_STEP_PX = 10;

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
    const r = Math.max((radii[i] ?? 0) * view.scale, GRAB_PX);
    if (d <= r && d < bestD) {
      best = i;
      bestD = d;
      bestR = r;
    }
  }
  if (best < 0) return { particle: -1, centre: false };
  // A small particle has no centre to aim from: all of its grab area moves it (Shift+drag aims).
  const drawn = (radii[best] ?? 0) * view.scale;
  return { particle: best, centre: drawn >= AIM_RADIUS_PX && bestD <= Math.max(0.45 * bestR, 5) };
}

/**
 * A place for a new particle of radius `r` (scene units) in free space in the
 * view: the view's centre if free, else the first free point on rings around
 * it, each point at least r apart from every particle's rim and inside the view.
 * Falls back to the centre when the view is full.
 */
export function freeSpot(view: View, positions: ArrayLike<number>, radii: ArrayLike<number>, r: number): [number, number] {
  const n = Math.floor(positions.length / 2);
  const [minX, maxY] = view.screenToWorld(0, 0);
  const [maxX, minY] = view.screenToWorld(view.width, view.height);
  const free = (x: number, y: number): boolean => {
    if (x - r < minX || x + r > maxX || y - r < minY || y + r > maxY) return false;
    for (let i = 0; i < n; i++) {
      const gap = (radii[i] ?? 0) + 2 * r;
      const dx = positions[2 * i]! - x;
      const dy = positions[2 * i + 1]! - y;
      if (dx * dx + dy * dy < gap * gap) return false;
    }
    return true;
  };
  const step = Math.max(3 * r, view.half / 8);
  for (let ring = 0; ring <= 24; ring++) {
    const count = ring === 0 ? 1 : 6 * ring;
    for (let k = 0; k < count; k++) {
      const a = (2 * Math.PI * k) / count;
      const x = view.cx + ring * step * Math.cos(a);
      const y = view.cy + ring * step * Math.sin(a);
      if (free(x, y)) return [round(x), round(y)];
    }
  }
  return [round(view.cx), round(view.cy)];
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
  /** The particle the keyboard works on (-1: none; the arrows then pan). */
  selected = -1;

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
    el.addEventListener("keydown", (e) => this.key(e));
    el.addEventListener("blur", () => this.host.redraw());
  }

  /** A new particle for "+ Add particle": the last one's radius (or one to see), in free space in view. */
  newParticle(): { m: number; px: number; py: number; vx: number; vy: number; fixed: boolean; radius: number } {
    const radius = this.editor.scene.particles.at(-1)?.radius ?? Math.max(0.05, round(0.06 * this.host.view.half));
    const [px, py] = freeSpot(this.host.view, this.host.positions(), this.host.radii(), radius);
    return { m: 1, px, py, vx: 0, vy: 0, fixed: false, radius };
  }

  /** The canvas's own keys (it has the focus): select, move, aim, delete. */
  private key(e: KeyboardEvent): void {
    if (e.ctrlKey || e.metaKey) return;
    const ps = this.editor.scene.particles;
    const n = ps.length;
    if (this.selected >= n) this.selected = -1;
    const arrows: Record<string, [number, number]> = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, 1], ArrowDown: [0, -1] };
    if (e.key === "n" || e.key === "N") {
      if (n === 0) {
        this.host.status("No particle to select: click the canvas (or + Add particle) to add one.");
      } else {
        this.selected = e.shiftKey ? (this.selected <= 0 ? n - 1 : this.selected - 1) : (this.selected + 1) % n;
        this.host.beforeEdit();
        const p = ps[this.selected]!;
        this.host.status(`Particle ${this.selected} selected at (${p.px}, ${p.py}), velocity (${p.vx}, ${p.vy}): arrows move it, Shift+arrows change its velocity, Delete removes it, Esc selects none.`);
      }
    } else if (e.key === "Escape" && this.selected >= 0) {
      this.selected = -1;
      this.host.status("No particle selected: arrows pan the view.");
    } else if ((e.key === "Delete" || e.key === "Backspace") && this.selected >= 0) {
      const i = this.selected;
      this.selected = -1;
      this.editor.deleteParticle(i);
      this.host.status(`Deleted particle ${i}.`);
    } else if (e.key in arrows && this.selected >= 0) {
      const [dx, dy] = arrows[e.key]!;
      const d = (e.altKey ? 1 : KEY_STEP_PX) / this.host.view.scale;
      const i = this.selected;
      const p = ps[i]!;
      this.host.beforeEdit();
      if (e.shiftKey) {
        this.editor.setVelocity(i, round(p.vx + dx * d), round(p.vy + dy * d));
        this.host.status(`Particle ${i}: velocity (${ps[i]!.vx}, ${ps[i]!.vy}).`);
      } else {
        this.editor.moveParticle(i, round(p.px + dx * d), round(p.py + dy * d));
        this.host.status(`Particle ${i} at (${ps[i]!.px}, ${ps[i]!.py}).`);
      }
    } else {
      return;
    }
    e.preventDefault(); // the player's keys (arrows pan) do not apply
    this.host.redraw();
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
    this.gesture = hit.centre || e.shiftKey ? { kind: "aim", particle: hit.particle, x: sx, y: sy, target: null } : { kind: "move", particle: hit.particle, dx: p.px - wx, dy: p.py - wy };
  }

  private move(e: PointerEvent): void {
    const [sx, sy] = this.point(e);
    const g = this.gesture;
    if (g.kind === "none") {
      const hit = hitTest(this.host.view, this.host.positions(), this.host.radii(), sx, sy);
      this.el.style.cursor = hit.particle < 0 ? "crosshair" : hit.centre ? "alias" : "move";
      this.host.status(hit.particle < 0 ? "Click to add a particle; drag to pan; wheel to zoom." : hit.centre || e.shiftKey ? `Particle ${hit.particle}: drag to set its velocity, or onto another particle for a spring.` : `Particle ${hit.particle}: drag to move it; Shift+drag to set its velocity.`);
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
    return this.velocitiesShown(atStart) || this.gesture.kind === "aim" || this.selectionShown();
  }

  /** The keyboard's selection is drawn while the canvas has the focus. */
  private selectionShown(): boolean {
    return this.selected >= 0 && this.selected < this.editor.scene.particles.length && document.activeElement === this.el;
  }

  /** The initial velocities are drawn when the scene's own state is shown and it is small enough to read. */
  private velocitiesShown(atStart: boolean): boolean {
    return atStart && this.editor.scene.particles.length <= 500;
  }

  /** Draw the initial velocities (see velocitiesShown) and the gesture in progress on the 2D overlay. */
  drawOverlay(ctx: CanvasRenderingContext2D, atStart: boolean): void {
    if (this.velocitiesShown(atStart)) this.drawVelocities(ctx);
    if (this.selectionShown()) {
      const p = this.editor.scene.particles[this.selected]!;
      const [x, y] = this.host.view.worldToScreen(p.px, p.py);
      const r = Math.max(p.radius * this.host.view.scale, GRAB_PX) + 3;
      ctx.save();
      ctx.strokeStyle = "#0b6e6e";
      ctx.lineWidth = 2;
      ctx.setLineDash([4, 3]);
      ctx.beginPath();
      ctx.arc(x, y, r, 0, 2 * Math.PI);
      ctx.stroke();
      ctx.restore();
    }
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
