/**
 * The runs of a comparison as the page keeps them: one frame store per
 * variant, each variant's failure, and the shared clock the timeline, the
 * playhead and the energy plot read.
 *
 * The server sends, for each reference step it stops at (steps of the
 * largest dt), one frame of every variant that still runs, tagged with its
 * index (`protocol.FRAME_KIND_VARIANT`). So frame k of every store shows the
 * same moment, and frame k of the clock says which: its reference step and
 * time. A variant that failed keeps its frames; past its last one, it shows
 * its last one.
 */

import { decodeFrame, type Frame } from "../connection";
import { FrameStore } from "../frames";
import { frameKind } from "../header";
import type { RGB } from "../player/drawing";
import { FRAME_KIND_VARIANT, VARIANT_PREFIX_BYTES, type CompareLoadedMessage, type VariantFailedMessage } from "../protocol";

/** The runs' colours, in variant order: in the legend, the energy plot and the overlaid drawing. */
export const RUN_COLOURS: readonly RGB[] = [
  [0.12, 0.47, 0.71],
  [0.84, 0.15, 0.16],
  [0.17, 0.63, 0.17],
  [0.58, 0.4, 0.74],
];

/** A CSS colour of a run's colour. */
export function runCss(variant: number): string {
  const c = RUN_COLOURS[variant % RUN_COLOURS.length]!;
  return `rgb(${c.map((v) => Math.round(255 * v)).join(", ")})`;
}

/** The integrator a comparison sets against the scene's by default: explicit against symplectic Euler, else symplectic. */
export function defaultOther(integrator: string, known: string[]): string {
  const preferred = integrator === "symplectic-euler" ? "explicit-euler" : "symplectic-euler";
  return known.includes(preferred) ? preferred : known.find((k) => k !== integrator) ?? integrator;
}

/** Memory for all the variants' positions together (bytes), shared out between them. */
const BUDGET_BYTES = 384 * 1024 * 1024;

/** Whether a binary message is a variant's frame (else a single run's). */
export function isVariantFrame(buffer: ArrayBuffer): boolean {
  return buffer.byteLength >= 4 && frameKind(new DataView(buffer)) === FRAME_KIND_VARIANT;
}

/**
 * A variant's frame: its index from the 8-byte prefix, and the run's frame
 * after it (decoded as a single run's: `n` particles, `triangles` strain values).
 */
export function decodeVariantFrame(buffer: ArrayBuffer, n: number, triangles = 0): { variant: number; frame: Frame } {
  if (buffer.byteLength < VARIANT_PREFIX_BYTES) throw new Error(`variant frame too short: ${buffer.byteLength} bytes`);
  const view = new DataView(buffer);
  const kind = frameKind(view);
  if (kind !== FRAME_KIND_VARIANT) throw new Error(`not a variant frame: kind ${kind}`);
  // A copy of the run's frame, so that its float32 arrays start aligned.
  return { variant: view.getUint32(4, true), frame: decodeFrame(buffer.slice(VARIANT_PREFIX_BYTES), n, triangles) };
}

/**
 * How far a run's total energy may move from its first value, in units of the largest
 * |first energy| of the runs, and still set the energy plot's scale. Past that a run has
 * blown up (explicit Euler on a stiff spring reaches 1e38 before its numbers stop being
 * finite): drawn to that scale, every other line would read flat.
 */
export const EXPLODED_FACTOR = 100;

/**
 * The energy plot's y range [min, max] (J), with a 5% margin. A run's sound part is its
 * finite values up to the first one that leaves E0 ± EXPLODED_FACTOR·S (E0: its first
 * energy; S: the largest |E0| of the runs, 1 J when they are all 0). The range covers the
 * sound parts of the runs that have not failed, or, when every run failed, of all of them:
 * a failed run's line goes off the chart where it blew up, and the others keep the scale.
 * `columns`: each run's energy per frame (null: none there), as `energyData` gives them
 * after its time column; `failed[i]`: whether run i failed. Null when nothing is finite.
 */
export function energyRange(columns: ArrayLike<number | null>[], failed: readonly boolean[] = []): [number, number] | null {
  const first = columns.map((col) => {
    for (let k = 0; k < col.length; k++) {
      const v = col[k];
      if (v !== null && v !== undefined && Number.isFinite(v)) return v;
    }
    return null;
  });
  const scale = Math.max(0, ...first.map((v) => (v === null ? 0 : Math.abs(v)))) || 1;
  const rangeOf = (runs: number[]): [number, number] | null => {
    let lo = Infinity;
    let hi = -Infinity;
    for (const r of runs) {
      const col = columns[r]!;
      const e0 = first[r];
      if (e0 === null || e0 === undefined) continue;
      for (let k = 0; k < col.length; k++) {
        const v = col[k];
        if (v === null || v === undefined) continue;
        if (!Number.isFinite(v) || Math.abs(v - e0) > EXPLODED_FACTOR * scale) break; // blown up from here on
        lo = Math.min(lo, v);
        hi = Math.max(hi, v);
      }
    }
    return lo <= hi ? [lo, hi] : null;
  };
  const all = columns.map((_, i) => i);
  const range = rangeOf(all.filter((i) => !failed[i])) ?? rangeOf(all);
  if (!range) return null;
  const [lo, hi] = range;
  const pad = hi > lo ? 0.05 * (hi - lo) : Math.max(0.05 * Math.abs(hi), 1e-9);
  return [lo - pad, hi + pad];
}

export class CompareRuns {
  readonly stores: FrameStore[];
  readonly failures: (VariantFailedMessage | null)[];
  /** Frame k of the comparison: its reference step and time (no positions). */
  readonly clock = new FrameStore();

  constructor(readonly info: CompareLoadedMessage) {
    const budget = BUDGET_BYTES / Math.max(1, info.variants.length);
    this.stores = info.variants.map(() => {
      const s = new FrameStore(budget);
      s.clear(info.n, info.triangles);
      return s;
    });
    this.failures = info.variants.map(() => null);
    this.clock.clear(0, 0);
  }

  get variants(): CompareLoadedMessage["variants"] {
    return this.info.variants;
  }

  /** The reference step a variant's frame at time `t` stands for (its time is at most one of its dt before it). */
  refStep(t: number): number {
    return Math.max(0, Math.ceil(t / this.info.dt - 1e-6));
  }

  /** Keep a variant's frame; frame 0 starts that variant (and the clock) over, as after a reset. */
  push(variant: number, frame: Frame): void {
    const store = this.stores[variant];
    if (!store) throw new Error(`a frame of run ${variant + 1}, but the comparison has ${this.stores.length}`);
    if (frame.step === 0 && store.count > 0) {
      // This run starts again (a reset): so do its failure and, once, the clock.
      this.failures[variant] = null;
      if (this.clock.count > 0 && this.clock.stepAt(this.clock.count - 1) > 0) this.clock.clear(0, 0);
    }
    store.push(frame);
    if (store.count > this.clock.count) {
      const ref = this.refStep(frame.t);
      this.clock.push({ step: ref, t: ref * this.info.dt, kinetic: 0, potential: 0, momentumX: 0, momentumY: 0, xy: new Float32Array(0), strain: new Float32Array(0), box: null });
    }
  }

  fail(m: VariantFailedMessage): void {
    if (m.variant >= 0 && m.variant < this.failures.length) this.failures[m.variant] = m;
  }

  // --- the timeline (what Playback and Controls read) ----------------------------------

  get count(): number {
    return this.clock.count;
  }

  get t(): FrameStore["t"] {
    return this.clock.t;
  }

  get dropped(): number {
    return Math.max(0, ...this.stores.map((s) => s.dropped));
  }

  stepAt(k: number): number {
    return this.clock.stepAt(k);
  }

  indexAtOrBefore(step: number): number {
    return this.clock.indexAtOrBefore(step);
  }

  /** How many variants have not failed. */
  get running(): number {
    return this.failures.filter((f) => f === null).length;
  }

  /** Whether nothing more will come: the duration is reached, or every run failed. */
  finished(): boolean {
    return this.running === 0 || (this.count > 0 && this.stepAt(this.count - 1) >= this.info.num_steps);
  }

  // --- what is drawn and plotted -------------------------------------------------------

  /** The frame of `variant` shown at comparison frame k: its own, or its last one. */
  frameOf(variant: number, k: number): number {
    const store = this.stores[variant];
    if (!store || store.count === 0) return -1;
    return Math.min(Math.max(0, k), store.count - 1);
  }

  positions(variant: number, k: number): Float32Array | null {
    const f = this.frameOf(variant, k);
    return f < 0 ? null : this.stores[variant]!.positions(f);
  }

  /** (E_k - E_0) / |E_0| of a variant's total energy at its frame shown at k (null: no frames, or E_0 = 0). */
  drift(variant: number, k: number): number | null {
    const f = this.frameOf(variant, k);
    if (f < 0) return null;
    const total = this.stores[variant]!.total.data;
    const e0 = total[0]!;
    return e0 === 0 ? null : (total[f]! - e0) / Math.abs(e0);
  }

  /**
   * The energy plot's data: the clock's times, then each variant's total energy
   * at every comparison frame (null past its last frame).
   */
  energyData(): (Float64Array | (number | null)[])[] {
    const count = this.count;
    const columns: (Float64Array | (number | null)[])[] = [this.clock.t.view()];
    for (const store of this.stores) {
      const total = store.total.data;
      const col = new Array<number | null>(count);
      const have = Math.min(store.count, count);
      for (let k = 0; k < count; k++) col[k] = k < have && Number.isFinite(total[k]!) ? total[k]! : null;
      columns.push(col);
    }
    return columns;
  }
}
