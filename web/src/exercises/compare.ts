/**
 * The user's run against the reference run of the same scene: the reference's
 * positions at a frame's step (for the ghost), and the per-frame position error,
 * max over particles of |x_user - x_ref| (scene units).
 *
 * Frames are float32 and the reference float64: a right solution differs by
 * float32 rounding (about 1e-7 of the positions' size). The compare view marks the
 * first frame whose error is over `tolerance(ref)`, 1e-5 of the reference's
 * extent: far above rounding, and far below what the eye sees. (The per-step
 * grading of Check is exact and its tolerances much smaller; it reports its own
 * first failing step.)
 */

/** A reference run: S + 1 states of N particles, positions (S + 1) x N x 2, step-major. */
export interface Reference {
  n: number;
  steps: number;
  positions: Float64Array;
}

/** What the comparison reads of the frame store. */
export interface Frames {
  readonly count: number;
  positions(k: number): Float32Array;
  stepAt(k: number): number;
}

export const RELATIVE_TOLERANCE = 1e-5;

/** The reference from its JSON answer (`ReferenceResponse`); an error names a size that does not fit. */
export function referenceOf(r: { n: number; steps: number; positions: number[] }): Reference {
  const expected = (r.steps + 1) * r.n * 2;
  if (r.positions.length !== expected) throw new Error(`the reference has ${r.positions.length} numbers; (steps + 1) x N x 2 = ${expected} expected`);
  return { n: r.n, steps: r.steps, positions: Float64Array.from(r.positions) };
}

/** The reference's positions at `step` as float32 (2N), or null past its end. */
export function referenceAt(ref: Reference, step: number): Float32Array | null {
  if (!Number.isInteger(step) || step < 0 || step > ref.steps) return null;
  return Float32Array.from(ref.positions.subarray(2 * ref.n * step, 2 * ref.n * (step + 1)));
}

/**
 * max over particles of |x_user - x_ref| at `step` (Euclidean per particle), or
 * null when the reference has no such step or the particle counts differ.
 * A particle that is not finite in the user's run counts as an infinite error.
 */
export function frameError(user: Float32Array, ref: Reference, step: number): number | null {
  if (!Number.isInteger(step) || step < 0 || step > ref.steps || user.length < 2 * ref.n || user.length > 2 * ref.n) return null;
  const base = 2 * ref.n * step;
  let worst = 0;
  for (let i = 0; i < ref.n; i++) {
    const dx = user[2 * i]! - ref.positions[base + 2 * i]!;
    const dy = user[2 * i + 1]! - ref.positions[base + 2 * i + 1]!;
    const d = Math.hypot(dx, dy);
    if (!Number.isFinite(d)) return Infinity;
    if (d > worst) worst = d;
  }
  return worst;
}

/** 1e-5 of the reference's extent (its largest |coordinate|, at least 1). */
export function tolerance(ref: Reference): number {
  let extent = 1;
  for (let k = 0; k < ref.positions.length; k++) extent = Math.max(extent, Math.abs(ref.positions[k]!));
  return RELATIVE_TOLERANCE * extent;
}

/**
 * The error of every frame of the store, kept up to date as frames arrive
 * (only new frames are compared; a cleared or trimmed store is compared again).
 */
export class ErrorSeries {
  /** Per frame of the store: the error, NaN where there is nothing to compare. */
  errors: number[] = [];
  private firstStep = -1;

  constructor(readonly ref: Reference, readonly tol = tolerance(ref)) {}

  /** Compare the frames not compared yet; true when anything changed. */
  update(frames: Frames): boolean {
    const first = frames.count > 0 ? frames.stepAt(0) : -1;
    let changed = false;
    if (frames.count < this.errors.length || first !== this.firstStep) {
      this.errors = [];
      this.firstStep = first;
      changed = true;
    }
    for (let k = this.errors.length; k < frames.count; k++) {
      this.errors.push(frameError(frames.positions(k), this.ref, frames.stepAt(k)) ?? NaN);
      changed = true;
    }
    return changed;
  }

  /** Forget what was compared (the store holds another run). */
  reset(): void {
    this.errors = [];
    this.firstStep = -1;
  }

  /** The first frame whose error is over the tolerance, or -1. */
  firstOver(): number {
    return firstOver(this.errors, this.tol);
  }
}

/** The first index whose value is over `tol` (NaN is not), or -1. */
export function firstOver(errors: ArrayLike<number>, tol: number): number {
  for (let k = 0; k < errors.length; k++) if (errors[k]! > tol) return k;
  return -1;
}
