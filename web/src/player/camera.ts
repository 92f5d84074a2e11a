/**
 * The camera: what the view does by itself so that the motion stays in sight.
 *
 * - "run" (the default): the view shows the scene's own viewport when it has
 *   one, and everything the run has shown so far: every particle of every
 *   frame received (with its radius) and the points the halfplanes go
 *   through. It only grows, as the run does, with some headroom so that it
 *   does not change at every frame; "fit view" goes back to it.
 * - "follow": the view pans (and zooms out when needed) smoothly to keep the
 *   particles of the shown frame in sight.
 * A pan or zoom by the user stops both until "fit view" (or a new mode) is
 * asked for.
 *
 * The bounding box of the run is kept incrementally: each frame is read once,
 * when it arrives (a min/max over its 2N floats). The shown frame's own box is
 * computed only when the mode needs it, and once per frame: a paused player,
 * or one whose frame did not change since the last animation frame, reads no
 * positions at all (frames are never rewritten in place: the store's frames
 * and the draft's positions are new arrays when they change).
 */

import type { Viewport } from "../protocol";
import {
  boundsOfView, emptyBounds, extendByBox, extendByDiscs, extendByPoint, isEmpty, shows, union, viewOfBounds,
  type Bounds, type View, type ViewState,
} from "./view";

export type CameraMode = "run" | "follow";

/** What the camera reads of the frame store. */
export interface FrameSource {
  readonly count: number;
  /** Frames dropped from the front (the store's memory budget). */
  readonly dropped: number;
  positions(k: number): Float32Array;
  /** The box of frame `k`'s positions when the server sent one (large scenes), else null. */
  box?(k: number): Bounds | null;
}

/** Margin around the run's box (fraction of its size, each side) when it is first fitted. */
const FIT_MARGIN = 0.1;
/** Headroom given when the run outgrows the view: the view need not grow again at once. */
const GROW_MARGIN = 0.25;
/** Margin around the particles in follow mode. */
const FOLLOW_MARGIN = 0.3;
/** Time constant of the smooth moves (ms). */
const EASE_MS = 180;
/** Above this many floats read per animation frame, arriving frames are sampled, not all read. */
const READ_BUDGET = 4_000_000;

export class Camera {
  mode: CameraMode = "run";
  /** True after the user moved the view: the camera leaves it alone. */
  manual = false;
  /** The box of every frame taken in so far (and the halfplanes' points). */
  private run = emptyBounds();
  /** Frames taken in: the store's dropped + count when last read. */
  private seen = 0;
  /** The scene's viewport, the least the run mode shows. */
  private base: ViewState | null = null;
  private halfplanePoints: [number, number][] = [];
  private userMoves = 0;
  /** Where the view is going (smooth moves), or null when it is there. */
  private target: ViewState | null = null;
  /** The view's half-size when follow mode started: it zooms out, never in, from there. */
  private followHalf = 0;
  private fresh = true;
  /** The box of the positions last measured, and which array (memory, offset, length) and radii it was of. */
  private shownCache: { buffer: ArrayBufferLike; offset: number; length: number; radii: ArrayLike<number>; box: Bounds } | null = null;

  constructor(private readonly view: View) {
    this.userMoves = view.userMoves;
  }

  /**
   * A new scene: forget the run; the view starts at `viewport` when the scene
   * has one, or (`keepView`, after an edit) where it is, else at the fit of the
   * first frame (or of the draft).
   */
  restart(viewport: Viewport | null, halfplanes: { px: number; py: number }[], keepView: boolean): void {
    this.run = emptyBounds();
    this.seen = 0;
    this.target = null;
    this.halfplanePoints = halfplanes.map((h) => [h.px, h.py]);
    if (keepView && !this.fresh) {
      this.base = { cx: this.view.cx, cy: this.view.cy, half: this.view.half };
    } else {
      this.base = viewport ? { cx: viewport.cx, cy: viewport.cy, half: viewport.size > 0 ? viewport.size : 1 } : null;
      this.manual = false;
      this.fresh = true;
    }
    this.userMoves = this.view.userMoves;
  }

  /** Back to the whole run ("fit view"), at once. */
  fit(shown: Float32Array, radii: Float32Array): void {
    this.manual = false;
    this.mode = "run";
    this.userMoves = this.view.userMoves;
    this.view.set(this.runView(this.boxNow(shown, radii), FIT_MARGIN));
    this.target = null;
  }

  setMode(mode: CameraMode): void {
    this.mode = mode;
    this.manual = false;
    this.userMoves = this.view.userMoves;
    this.followHalf = this.view.half;
    this.target = null;
  }

  /** The box of what the run has shown so far (empty before any frame). */
  get runBounds(): Bounds {
    return { ...this.run };
  }

  /**
   * Take in the frames that arrived since the last call (cheap: each frame is
   * read once, and a frame that came with its box is not read: its box widened
   * by the largest radius, a box never smaller than its discs'). A store that
   * restarted (reset, a new run) restarts the box.
   */
  absorb(store: FrameSource, radii: ArrayLike<number>): void {
    const total = store.dropped + store.count;
    if (total < this.seen) {
      this.run = emptyBounds();
      this.seen = 0;
    }
    if (total === this.seen || store.count === 0) return;
    const first = Math.max(0, this.seen - store.dropped);
    if (store.box?.(store.count - 1)) {
      const r = this.largestRadius(radii);
      for (let k = first; k < store.count; k++) {
        const b = store.box(k);
        if (b) extendByBox(this.run, b, r);
        else extendByDiscs(this.run, store.positions(k), radii);
      }
    } else {
      this.absorbPositions(store, first, radii);
    }
    for (const [x, y] of this.halfplanePoints) extendByPoint(this.run, x, y);
    this.seen = total;
  }

  /** The largest of `radii` (0 for none), worked out once for each array. */
  private largestRadius(radii: ArrayLike<number>): number {
    if (radii !== this.radiiOf) {
      this.radiiOf = radii;
      this.radiiMax = 0;
      for (let i = 0; i < radii.length; i++) this.radiiMax = Math.max(this.radiiMax, radii[i]!);
    }
    return this.radiiMax;
  }

  private radiiOf: ArrayLike<number> | null = null;
  private radiiMax = 0;

  /** `absorb` reading the positions of stored frames `first`.. (a sample of them for very large scenes). */
  private absorbPositions(store: FrameSource, first: number, radii: ArrayLike<number>): void {
    const count = store.count - first;
    const floats = count * store.positions(store.count - 1).length;
    // Very large scenes: read a sample of the new frames, always the newest.
    const stride = floats > READ_BUDGET ? Math.ceil(floats / READ_BUDGET) : 1;
    for (let k = store.count - 1; k >= first; k -= stride) extendByDiscs(this.run, store.positions(k), radii);
    // The oldest new frame too, when the stride stepped over it (read once, not twice).
    if ((store.count - 1 - first) % stride !== 0) extendByDiscs(this.run, store.positions(first), radii);
  }

  /**
   * Once per animation frame, after `absorb`: move the view as the mode says.
   * `shown` (2N) are the positions drawn now with their `radii`; `dtMs` the
   * time since the last frame. A user's pan or zoom since the last call makes
   * the camera stop.
   */
  tick(shown: Float32Array, radii: Float32Array, dtMs: number): void {
    if (this.view.userMoves !== this.userMoves) {
      this.userMoves = this.view.userMoves;
      this.manual = true;
      this.target = null;
    }
    if (this.manual) return;
    const aspect = this.view.width / this.view.height;
    if (this.fresh) {
      // The first view of a scene: no easing.
      this.fresh = false;
      this.view.set(this.runView(this.boxNow(shown, radii), FIT_MARGIN));
      this.followHalf = this.view.half;
      return;
    }
    const now = this.state();
    if (this.mode === "run") {
      const box = this.boxNow(shown, radii);
      if (!shows(now, aspect, box)) this.target = this.runView(box, GROW_MARGIN);
    } else if (!isEmpty(this.shownBox(shown, radii))) {
      const fitted = viewOfBounds(this.shownBox(shown, radii), aspect, FOLLOW_MARGIN);
      this.target = { cx: fitted.cx, cy: fitted.cy, half: Math.max(fitted.half, this.followHalf) };
    }
    if (!this.target) return;
    const frame = this.shownBox(shown, radii);
    const k = 1 - Math.exp(-Math.max(0, dtMs) / EASE_MS);
    const next = {
      cx: now.cx + (this.target.cx - now.cx) * k,
      cy: now.cy + (this.target.cy - now.cy) * k,
      half: now.half + (this.target.half - now.half) * k,
    };
    // Easing never lets the shown particles leave the picture: then it jumps.
    const arrived = Math.abs(next.half - this.target.half) < 1e-4 * this.target.half &&
      Math.hypot(next.cx - this.target.cx, next.cy - this.target.cy) < 1e-4 * this.target.half;
    if (arrived || !shows(next, aspect, frame)) {
      this.view.set(this.target);
      this.target = null;
    } else {
      this.view.set(next);
    }
  }

  private state(): ViewState {
    return { cx: this.view.cx, cy: this.view.cy, half: this.view.half };
  }

  /**
   * The box of the discs at `shown` (2N) with `radii` (N): measured once per
   * array, then reused while the same frame is shown (the returned box is shared: copy it to change it).
   */
  private shownBox(shown: Float32Array, radii: ArrayLike<number>): Bounds {
    const c = this.shownCache;
    if (c && c.buffer === shown.buffer && c.offset === shown.byteOffset && c.length === shown.length && c.radii === radii) return c.box;
    const box = extendByDiscs(emptyBounds(), shown, radii);
    this.shownCache = { buffer: shown.buffer, offset: shown.byteOffset, length: shown.length, radii, box };
    return box;
  }

  /** The run's box, or the shown positions' before any frame is taken in. */
  private boxNow(shown: Float32Array, radii: Float32Array): Bounds {
    if (!isEmpty(this.run)) return this.run;
    const b = { ...this.shownBox(shown, radii) };
    for (const [x, y] of this.halfplanePoints) extendByPoint(b, x, y);
    return b;
  }

  /** The run mode's view of `box`: the scene's viewport while the box fits in it, else both with `margin`. */
  private runView(box: Bounds, margin: number): ViewState {
    const aspect = this.view.width / this.view.height;
    if (this.base) {
      if (shows(this.base, aspect, box)) return { ...this.base };
      return viewOfBounds(union(boundsOfView(this.base, aspect), box), aspect, margin);
    }
    return viewOfBounds(box, aspect, margin);
  }
}
