/**
 * The store of every frame the page has received for the current scene.
 *
 * The player draws the frame under the playhead and the plots read the same
 * arrays; scrubbing only moves an index into this store and never asks the
 * server for anything. Positions of all frames live in large chunks of
 * float32 (frame k of a chunk at [k * 2N, (k + 1) * 2N)), so a long run does
 * not allocate one small array per frame. Scenes with constant strain
 * triangles also keep each frame's strain (float32, T per frame) the same way.
 * A chunk holds up to 256 frames and at most about 16 MB: a big scene's
 * frames (0.8 MB each at 100,000 particles) come in chunks of a few dozen, so
 * that neither a new chunk (memory the browser must find at once) nor the
 * budget's dropping of the oldest is a step of hundreds of megabytes.
 */

import type { Frame } from "./connection";
import type { Bounds } from "./player/view";

/** The most frames a chunk holds; a chunk holds framesPerChunk * (2N + T) float32. */
const FRAMES_PER_CHUNK = 256;
/** The largest chunk (bytes) when frames are big: fewer frames per chunk then. */
const CHUNK_BYTES_MAX = 16 * 1024 * 1024;

/** Frames per chunk for frames of `floats` float32 each (between 1 and FRAMES_PER_CHUNK). */
export function framesPerChunk(floats: number): number {
  return Math.max(1, Math.min(FRAMES_PER_CHUNK, Math.floor(CHUNK_BYTES_MAX / Math.max(1, 4 * floats))));
}
/** Default cap on the memory held by positions (bytes); the oldest frames go first. */
const DEFAULT_BUDGET_BYTES = 512 * 1024 * 1024;

/** A growable float64 column (time, energies, momentum). */
class Column {
  data = new Float64Array(1024);
  length = 0;

  push(value: number): void {
    if (this.length === this.data.length) {
      const grown = new Float64Array(this.data.length * 2);
      grown.set(this.data);
      this.data = grown;
    }
    this.data[this.length++] = value;
  }

  view(): Float64Array {
    return this.data.subarray(0, this.length);
  }

  dropFirst(count: number): void {
    this.data.copyWithin(0, count, this.length);
    this.length -= count;
  }
}

export class FrameStore {
  /** Particles per frame. */
  n = 0;
  /** Strain values (constant strain triangles) per frame. */
  triangles = 0;
  /** The largest |strain| of any frame received since the run began (0 without triangles). */
  maxAbsStrain = 0;
  readonly step = new Column();
  readonly t = new Column();
  readonly kinetic = new Column();
  readonly potential = new Column();
  readonly total = new Column();
  readonly momentumX = new Column();
  readonly momentumY = new Column();
  /** Each frame's box as the server sent it (NaN where it sent none): minX, minY, maxX, maxY. */
  private readonly boxes = [new Column(), new Column(), new Column(), new Column()] as const;
  /** Frames dropped from the front to respect the memory budget. */
  dropped = 0;
  private chunks: Float32Array[] = [];
  private strainChunks: Float32Array[] = [];
  /** Index of the first kept frame within chunks[0]. */
  private offset = 0;
  /** Frames per chunk for the current n and triangles. */
  private perChunk = FRAMES_PER_CHUNK;
  private readonly budgetBytes: number;

  constructor(budgetBytes = DEFAULT_BUDGET_BYTES) {
    this.budgetBytes = budgetBytes;
  }

  /** Number of frames kept. */
  get count(): number {
    return this.step.length;
  }

  /** Forget every frame and expect frames of `n` particles (and `triangles` strain values). */
  clear(n: number, triangles = this.triangles): void {
    this.n = n;
    this.triangles = triangles;
    this.maxAbsStrain = 0;
    this.strainChunks = [];
    for (const c of this.columns()) c.length = 0;
    this.chunks = [];
    this.offset = 0;
    this.dropped = 0;
    this.perChunk = framesPerChunk(2 * n + triangles);
  }

  /** Every per-frame column. */
  private columns(): Column[] {
    return [this.step, this.t, this.kinetic, this.potential, this.total, this.momentumX, this.momentumY, ...this.boxes];
  }

  /**
   * Where the next frame's 2N positions will be kept (a view of the store's memory):
   * a frame decoded into it is pushed without a copy. (A frame that starts the run over
   * is copied to where the new run begins.)
   */
  nextPositions(): Float32Array {
    const slot = this.offset + this.count;
    if (Math.floor(slot / this.perChunk) === this.chunks.length) {
      this.chunks.push(new Float32Array(this.perChunk * 2 * this.n));
      this.strainChunks.push(new Float32Array(this.perChunk * this.triangles));
    }
    return this.positionsAt(slot);
  }

  /** The positions (2N) of slot `slot`, counted from the first chunk's start. */
  private positionsAt(slot: number): Float32Array {
    const size = 2 * this.n;
    const within = slot % this.perChunk;
    return this.chunks[Math.floor(slot / this.perChunk)]!.subarray(within * size, (within + 1) * size);
  }

  /** The strain (T) of slot `slot`, counted from the first chunk's start. */
  private strainAt(slot: number): Float32Array {
    const tris = this.triangles;
    const within = slot % this.perChunk;
    return this.strainChunks[Math.floor(slot / this.perChunk)]!.subarray(within * tris, (within + 1) * tris);
  }

  /**
   * Append a frame. A frame whose step is not after the last one starts the
   * run over (the server was reset), so the store never holds two histories.
   */
  push(frame: Frame): void {
    const last = this.count > 0 ? this.step.data[this.count - 1]! : -1;
    if (frame.step <= last) this.clear(this.n);
    const tris = this.triangles;
    const dst = this.nextPositions();
    if (frame.xy.buffer !== dst.buffer || frame.xy.byteOffset !== dst.byteOffset) dst.set(frame.xy.subarray(0, dst.length));
    if (tris > 0) {
      const strain = frame.strain.subarray(0, tris);
      this.strainAt(this.offset + this.count).set(strain);
      for (const e of strain) this.maxAbsStrain = Math.max(this.maxAbsStrain, Math.abs(e));
    }
    this.step.push(frame.step);
    this.t.push(frame.t);
    this.kinetic.push(frame.kinetic);
    this.potential.push(frame.potential);
    this.total.push(frame.kinetic + frame.potential);
    this.momentumX.push(frame.momentumX);
    this.momentumY.push(frame.momentumY);
    const b = frame.box;
    this.boxes[0].push(b ? b.minX : NaN);
    this.boxes[1].push(b ? b.minY : NaN);
    this.boxes[2].push(b ? b.maxX : NaN);
    this.boxes[3].push(b ? b.maxY : NaN);
    this.enforceBudget();
  }

  /** Positions (float32, length 2N) of kept frame `k` (0 = oldest kept). A view, not a copy. */
  positions(k: number): Float32Array {
    if (k < 0 || k >= this.count) throw new RangeError(`frame ${k} is not stored (0..${this.count - 1})`);
    return this.positionsAt(this.offset + k);
  }

  /** The box of kept frame `k`'s positions as the server sent it, or null when it sent none. */
  box(k: number): Bounds | null {
    if (k < 0 || k >= this.count) throw new RangeError(`frame ${k} is not stored (0..${this.count - 1})`);
    const [minX, minY, maxX, maxY] = this.boxes.map((c) => c.data[k]!);
    return Number.isNaN(minX) ? null : { minX: minX!, minY: minY!, maxX: maxX!, maxY: maxY! };
  }

  /** Strain (float32, length T) of kept frame `k`; empty without triangles. A view, not a copy. */
  strain(k: number): Float32Array {
    if (k < 0 || k >= this.count) throw new RangeError(`frame ${k} is not stored (0..${this.count - 1})`);
    return this.strainAt(this.offset + k);
  }

  /** Simulation step of kept frame `k`. */
  stepAt(k: number): number {
    return this.step.data[k] ?? 0;
  }

  /** The kept frame with the largest step <= `step`, or -1 when there is none. */
  indexAtOrBefore(step: number): number {
    const steps = this.step.data;
    let lo = 0;
    let hi = this.count - 1;
    let best = -1;
    while (lo <= hi) {
      const mid = (lo + hi) >> 1;
      if (steps[mid]! <= step) {
        best = mid;
        lo = mid + 1;
      } else {
        hi = mid - 1;
      }
    }
    return best;
  }

  /**
   * The line strip of particle `particle`'s path ending at kept frame `k`:
   * its positions in the kept frames whose step lies in (step_k - points, step_k].
   * Returns 2K float32 (K <= points).
   */
  trail(k: number, particle: number, points: number): Float32Array {
    if (k < 0 || k >= this.count || particle < 0 || particle >= this.n) return new Float32Array(0);
    const first = Math.max(0, this.indexAtOrBefore(this.step.data[k]! - points) + 1);
    const out = new Float32Array(2 * (k - first + 1));
    for (let f = first; f <= k; f++) {
      const xy = this.positions(f);
      out[2 * (f - first)] = xy[2 * particle]!;
      out[2 * (f - first) + 1] = xy[2 * particle + 1]!;
    }
    return out;
  }

  /** Bytes held by position chunks. */
  get bytes(): number {
    return [...this.chunks, ...this.strainChunks].reduce((sum, c) => sum + c.byteLength, 0);
  }

  private enforceBudget(): void {
    const chunkBytes = this.perChunk * (2 * this.n + this.triangles) * 4;
    // Always keep at least two chunks, however large a frame is.
    while (this.chunks.length > 2 && this.chunks.length * chunkBytes > this.budgetBytes) {
      const drop = this.perChunk - this.offset;
      this.chunks.shift();
      this.strainChunks.shift();
      this.offset = 0;
      for (const c of this.columns()) c.dropFirst(drop);
      this.dropped += drop;
    }
  }
}
