/**
 * Where the page's main-thread time goes, by phase: milliseconds summed and
 * calls counted since the last `reset`, read by the browser benchmark
 * (`bench/bench_web.py`) through `window.__fosssim.perf`.
 *
 * Timing is `performance.now()` around each phase (two calls a phase, no
 * allocation), cheap enough to stay on in the page.
 */

/** The phases timed: a frame's message handled, the camera, the drawing, the read-outs. */
export const PHASES = ["message", "absorb", "camera", "draw", "ui", "loop"] as const;
export type Phase = (typeof PHASES)[number];

export class PhaseTimes {
  /** Milliseconds spent in each phase since the last reset. */
  readonly ms: Record<Phase, number> = { message: 0, absorb: 0, camera: 0, draw: 0, ui: 0, loop: 0 };
  /** Times each phase ran since the last reset. */
  readonly calls: Record<Phase, number> = { message: 0, absorb: 0, camera: 0, draw: 0, ui: 0, loop: 0 };

  /** Count the time from `t0` (a `performance.now()` reading, ms) to now in `phase`. */
  add(phase: Phase, t0: number): void {
    this.ms[phase] += performance.now() - t0;
    this.calls[phase]++;
  }

  reset(): void {
    for (const p of PHASES) {
      this.ms[p] = 0;
      this.calls[p] = 0;
    }
  }

  /** A copy of the sums: `{phase: [ms, calls]}`. */
  snapshot(): Record<Phase, [number, number]> {
    const out = {} as Record<Phase, [number, number]>;
    for (const p of PHASES) out[p] = [this.ms[p], this.calls[p]];
    return out;
  }
}
