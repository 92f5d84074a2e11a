/**
 * Overlay tracks: other runs of the scene drawn over the user's particles,
 * translucent and in a colour of their own (an exercise's reference run as a
 * ghost, extra runs side by side). The renderer draws every shown track after
 * the scene, at the frame it draws.
 *
 * A track is data, not drawing: a label, a colour, an opacity, and a function
 * from the frame store's index to that frame's positions (2N float32, scene
 * units) or null when the track has nothing for that frame. Its discs take the
 * scene's radii and its edges the scene's edges unless the track brings its own.
 *
 * ```ts
 * renderer.overlays.set({ label: "reference", colour: [0.1, 0.4, 0.9], alpha: 0.35,
 *   positions: (k) => referenceAt(store.stepAt(k)) });
 * renderer.overlays.setShown("reference", false);  // hidden, kept
 * renderer.overlays.remove("reference");
 * ```
 *
 * The geometry (discs as triangle fans, edges as quads) is made here by pure
 * functions over flat arrays; the renderer hands it to WebGL, or, when the
 * whole picture is drawn on the CPU, draws the tracks on its 2D canvas.
 */

import type { RGB } from "./drawing";

export interface OverlayTrack {
  /** Names the track (unique: setting a track of the same label replaces it). */
  label: string;
  /** Fill colour, components in [0, 1]. */
  colour: RGB;
  /** Opacity in [0, 1]. */
  alpha: number;
  /** Positions (2N float32, x y per particle) at the frame store's index, or null: nothing then. */
  positions(frameIndex: number): Float32Array | null;
  /** (N,) disc radii; default: the scene's particles'. */
  radii?: Float32Array;
  /** (2E,) particle indices of edge ends; default: the scene's edges. */
  edges?: Uint32Array;
}

/** Sides of the polygon a disc is drawn as. */
export const DISC_SEGMENTS = 20;

/** The tracks the renderer draws over the scene, in the order they were set. */
export class Overlays {
  private tracks: OverlayTrack[] = [];
  private readonly hidden = new Set<string>();
  private readonly listeners: (() => void)[] = [];
  /** Grows at every change: a picture drawn for another version is out of date. */
  version = 0;

  /** Add a track, or replace the one of the same label (keeping whether it is shown). */
  set(track: OverlayTrack): void {
    const k = this.tracks.findIndex((t) => t.label === track.label);
    if (k === -1) this.tracks.push(track);
    else this.tracks[k] = track;
    this.changed();
  }

  remove(label: string): void {
    const before = this.tracks.length;
    this.tracks = this.tracks.filter((t) => t.label !== label);
    if (this.tracks.length !== before) this.changed();
  }

  clear(): void {
    if (this.tracks.length === 0) return;
    this.tracks = [];
    this.changed();
  }

  get(label: string): OverlayTrack | null {
    return this.tracks.find((t) => t.label === label) ?? null;
  }

  /** Every track, shown or not. */
  get all(): readonly OverlayTrack[] {
    return this.tracks;
  }

  /** The tracks drawn now. */
  get shown(): OverlayTrack[] {
    return this.tracks.filter((t) => !this.hidden.has(t.label));
  }

  isShown(label: string): boolean {
    return this.get(label) !== null && !this.hidden.has(label);
  }

  /** Show or hide a track by label (a hidden label stays hidden when its track is replaced). */
  setShown(label: string, shown: boolean): void {
    if (shown === !this.hidden.has(label)) return;
    if (shown) this.hidden.delete(label);
    else this.hidden.add(label);
    this.changed();
  }

  /** Called after every change (to redraw). */
  onChange(listener: () => void): void {
    this.listeners.push(listener);
  }

  private changed(): void {
    this.version++;
    for (const l of this.listeners) l();
  }
}

/**
 * Discs as triangles (`segments` per disc, three xy vertices each): 6 * segments
 * floats per particle, for gl.TRIANGLES. A particle whose position is not finite
 * is left out. `minRadius` (scene units) keeps tiny discs visible.
 */
export function discTriangles(xy: Float32Array, radii: ArrayLike<number>, minRadius: number, segments = DISC_SEGMENTS): Float32Array {
  const n = Math.min(xy.length >> 1, radii.length);
  const out = new Float32Array(6 * segments * n);
  const cos = new Float32Array(segments + 1);
  const sin = new Float32Array(segments + 1);
  for (let s = 0; s <= segments; s++) {
    cos[s] = Math.cos((2 * Math.PI * s) / segments);
    sin[s] = Math.sin((2 * Math.PI * s) / segments);
  }
  let o = 0;
  for (let i = 0; i < n; i++) {
    const x = xy[2 * i]!;
    const y = xy[2 * i + 1]!;
    if (!Number.isFinite(x) || !Number.isFinite(y)) continue;
    const r = Math.max(radii[i]!, minRadius);
    for (let s = 0; s < segments; s++) {
      out[o++] = x;
      out[o++] = y;
      out[o++] = x + r * cos[s]!;
      out[o++] = y + r * sin[s]!;
      out[o++] = x + r * cos[s + 1]!;
      out[o++] = y + r * sin[s + 1]!;
    }
  }
  return out.subarray(0, o);
}

/**
 * Edges as quads (two triangles, 12 floats each) `halfWidth` (scene units, per
 * edge or one for all) to either side of the segment, for gl.TRIANGLES. Edges
 * with an end out of range, not finite, or of zero length are left out.
 */
export function edgeQuads(xy: Float32Array, edges: Uint32Array, halfWidth: ArrayLike<number> | number, minHalfWidth = 0): Float32Array {
  const m = edges.length >> 1;
  const n = xy.length >> 1;
  const out = new Float32Array(12 * m);
  let o = 0;
  for (let e = 0; e < m; e++) {
    const i = edges[2 * e]!;
    const j = edges[2 * e + 1]!;
    if (i >= n || j >= n) continue;
    const ax = xy[2 * i]!, ay = xy[2 * i + 1]!, bx = xy[2 * j]!, by = xy[2 * j + 1]!;
    const len = Math.hypot(bx - ax, by - ay);
    if (!Number.isFinite(len) || len === 0) continue;
    const w = Math.max(typeof halfWidth === "number" ? halfWidth : halfWidth[e] ?? 0, minHalfWidth);
    const px = (-(by - ay) / len) * w;
    const py = ((bx - ax) / len) * w;
    const quad = [ax + px, ay + py, ax - px, ay - py, bx + px, by + py, bx + px, by + py, ax - px, ay - py, bx - px, by - py];
    out.set(quad, o);
    o += 12;
  }
  return out.subarray(0, o);
}

/** What a track draws at a frame: its positions, radii and edges (the scene's where it has none). */
export interface TrackFrame {
  track: OverlayTrack;
  xy: Float32Array;
  radii: ArrayLike<number>;
  edges: Uint32Array;
  /** Per-edge half widths (the scene's edge radii) when the edges are the scene's, else null. */
  edgeRadii: Float32Array | null;
}

/** The shown tracks that have something at `frameIndex` (negative: none). */
export function tracksAt(overlays: Overlays, frameIndex: number, scene: { radii: Float32Array; edges: Uint32Array; edgeRadii: Float32Array }): TrackFrame[] {
  if (frameIndex < 0) return [];
  const out: TrackFrame[] = [];
  for (const track of overlays.shown) {
    const xy = track.positions(frameIndex);
    if (!xy || xy.length < 2) continue;
    out.push({
      track, xy,
      radii: track.radii ?? scene.radii,
      edges: track.edges ?? scene.edges,
      edgeRadii: track.edges ? null : scene.edgeRadii,
    });
  }
  return out;
}

/** A CSS colour of a track's colour and opacity. */
export function cssColour(colour: RGB, alpha: number): string {
  const c = colour.map((v) => Math.round(255 * Math.min(1, Math.max(0, v))));
  return `rgba(${c[0]}, ${c[1]}, ${c[2]}, ${Math.min(1, Math.max(0, alpha))})`;
}

/**
 * The tracks on a 2D canvas (used when the whole picture is drawn on the CPU).
 * `tf` maps scene units to the canvas's pixels: (ox + s x, oy - s y).
 */
export function paintTracks2d(ctx: CanvasRenderingContext2D, frames: TrackFrame[], tf: { ox: number; oy: number; s: number }, minRadiusPx: number): void {
  for (const f of frames) {
    ctx.save();
    ctx.fillStyle = cssColour(f.track.colour, f.track.alpha);
    ctx.strokeStyle = ctx.fillStyle;
    ctx.lineCap = "round";
    const n = f.xy.length >> 1;
    for (let e = 0; e < f.edges.length >> 1; e++) {
      const i = f.edges[2 * e]!;
      const j = f.edges[2 * e + 1]!;
      if (i >= n || j >= n) continue;
      ctx.lineWidth = Math.max(1, 2 * (f.edgeRadii?.[e] ?? 0) * tf.s);
      ctx.beginPath();
      ctx.moveTo(tf.ox + tf.s * f.xy[2 * i]!, tf.oy - tf.s * f.xy[2 * i + 1]!);
      ctx.lineTo(tf.ox + tf.s * f.xy[2 * j]!, tf.oy - tf.s * f.xy[2 * j + 1]!);
      ctx.stroke();
    }
    ctx.beginPath();
    for (let i = 0; i < Math.min(n, f.radii.length); i++) {
      const x = tf.ox + tf.s * f.xy[2 * i]!;
      const y = tf.oy - tf.s * f.xy[2 * i + 1]!;
      if (!Number.isFinite(x) || !Number.isFinite(y)) continue;
      const r = Math.max(f.radii[i]! * tf.s, minRadiusPx);
      ctx.moveTo(x + r, y);
      ctx.arc(x, y, r, 0, 2 * Math.PI);
    }
    ctx.fill();
    ctx.restore();
  }
}
