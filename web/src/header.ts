/**
 * The 48-byte header that starts every binary frame the server sends, whatever
 * the kind of simulation (`FRAME_OFFSETS` in the generated protocol): kind and
 * step (uint32), then t, kinetic and potential energy, momentum x and y (float64),
 * little-endian. Each kind's codec reads its own payload after it.
 */

import { FRAME_OFFSETS } from "./protocol";

/** The header's values: time in s, energies in J, momentum in kg·m/s. */
export interface FrameHeader {
  step: number;
  t: number;
  kinetic: number;
  potential: number;
  momentumX: number;
  momentumY: number;
}

/** The kind of the frame in `view` (its first uint32). */
export function frameKind(view: DataView): number {
  return view.getUint32(FRAME_OFFSETS.kind, true);
}

/** The header of the frame in `view` (the caller has checked it holds 48 bytes). */
export function decodeFrameHeader(view: DataView): FrameHeader {
  return {
    step: view.getUint32(FRAME_OFFSETS.step, true),
    t: view.getFloat64(FRAME_OFFSETS.t, true),
    kinetic: view.getFloat64(FRAME_OFFSETS.kinetic, true),
    potential: view.getFloat64(FRAME_OFFSETS.potential, true),
    momentumX: view.getFloat64(FRAME_OFFSETS.momentum_x, true),
    momentumY: view.getFloat64(FRAME_OFFSETS.momentum_y, true),
  };
}
