/**
 * Stable-fluids frames (kind FRAME_KIND_FLUID): the protocol's 48-byte header, then
 * float32 layers of N x N cells, row 0 at the top wall (`FLUID_LAYERS`: dye, u, v
 * at the cell centres, pressure). See `src/fosssim/kinds/fluids/frames.py`.
 */

import { decodeFrameHeader, frameKind } from "../../header";
import { FLUID_LAYERS, FRAME_HEADER_BYTES, FRAME_KIND_FLUID } from "../../protocol";

export interface FluidFrame {
  step: number;
  t: number;
  kinetic: number;
  n: number;
  dye: Float32Array;
  u: Float32Array;
  v: Float32Array;
  pressure: Float32Array;
}

/** Decode a fluid frame of an `n` x `n` grid; throws with a clear message on the wrong kind or size. */
export function decodeFluidFrame(buffer: ArrayBuffer, n: number): FluidFrame {
  const cells = n * n;
  const need = FRAME_HEADER_BYTES + 4 * FLUID_LAYERS.length * cells;
  if (buffer.byteLength !== need) {
    throw new Error(`a fluid frame of a ${n}x${n} grid has ${need} bytes, got ${buffer.byteLength}`);
  }
  const view = new DataView(buffer);
  const kind = frameKind(view);
  if (kind !== FRAME_KIND_FLUID) throw new Error(`not a fluid frame (kind ${kind})`);
  const header = decodeFrameHeader(view);
  const layer = (k: number) => new Float32Array(buffer, FRAME_HEADER_BYTES + 4 * k * cells, cells);
  return {
    step: header.step,
    t: header.t,
    kinetic: header.kinetic,
    n,
    dye: layer(0),
    u: layer(1),
    v: layer(2),
    pressure: layer(3),
  };
}

/** The dye's total and its centre of mass in box fractions (x right, y down); null without dye. */
export function dyeStats(f: FluidFrame): { total: number; x: number; y: number } | null {
  let total = 0;
  let sx = 0;
  let sy = 0;
  for (let i = 0; i < f.n; i++) {
    for (let j = 0; j < f.n; j++) {
      const d = f.dye[i * f.n + j]!;
      total += d;
      sx += d * (j + 0.5);
      sy += d * (i + 0.5);
    }
  }
  if (!(total > 1e-9)) return null;
  return { total, x: sx / total / f.n, y: sy / total / f.n };
}
