/**
 * Rigid-body frames (kind FRAME_KIND_RIGID), as `src/fosssim/kinds/rigid/frames.py` writes
 * them: the protocol's 48-byte header (step, t, kinetic = translational + rotational,
 * potential, linear momentum), then little-endian
 *
 *   offset 48        float64 translational, rotational, angular momentum
 *   offset 72        float32 body[N][6]: X.x, X.y, theta, V.x, V.y, omega
 *   offset 72 + 24N  uint32 K (contacts of the step that made the frame)
 *   then             float32 contact[K][4]: position x, y, normal x, y
 *   then             uint32 pair[K][2]
 */

import { decodeFrameHeader, frameKind, type FrameHeader } from "../../header";
import { FRAME_HEADER_BYTES, FRAME_KIND_RIGID } from "../../protocol";

/** Floats per body in a frame: X.x, X.y, theta, V.x, V.y, omega. */
export const BODY_FLOATS = 6;
const BODIES_OFFSET = FRAME_HEADER_BYTES + 24;

export interface RigidFrame extends FrameHeader {
  translational: number;
  rotational: number;
  angular: number;
  /** Bodies in the frame. */
  n: number;
  /** Body b at [6b, 6b + 6): X.x, X.y, theta, V.x, V.y, omega. */
  bodies: Float32Array;
  /** Contacts in the frame. */
  k: number;
  /** Contact c at [4c, 4c + 4): position x, y, normal x, y (from pairs[2c] to pairs[2c+1]). */
  contacts: Float32Array;
  pairs: Uint32Array;
}

/** The size in bytes of a frame of `n` bodies and `k` contacts. */
export function rigidFrameBytes(n: number, k: number): number {
  return BODIES_OFFSET + 4 * BODY_FLOATS * n + 4 + 24 * k;
}

/** Decode a frame of `n` bodies; throws with a clear message on the wrong kind or size. */
export function decodeRigidFrame(buffer: ArrayBuffer, n: number): RigidFrame {
  const countAt = BODIES_OFFSET + 4 * BODY_FLOATS * n;
  if (buffer.byteLength < countAt + 4) {
    throw new Error(`a rigid-body frame of ${n} bodies has at least ${countAt + 4} bytes, got ${buffer.byteLength}`);
  }
  const view = new DataView(buffer);
  const kind = frameKind(view);
  if (kind !== FRAME_KIND_RIGID) throw new Error(`not a rigid-body frame (kind ${kind})`);
  const k = view.getUint32(countAt, true);
  if (buffer.byteLength !== rigidFrameBytes(n, k)) {
    throw new Error(`a rigid-body frame of ${n} bodies and ${k} contacts has ${rigidFrameBytes(n, k)} bytes, got ${buffer.byteLength}`);
  }
  // Copies: a frame is kept for the timeline, and views would pin the whole message.
  return {
    ...decodeFrameHeader(view),
    translational: view.getFloat64(FRAME_HEADER_BYTES, true),
    rotational: view.getFloat64(FRAME_HEADER_BYTES + 8, true),
    angular: view.getFloat64(FRAME_HEADER_BYTES + 16, true),
    n,
    bodies: new Float32Array(buffer.slice(BODIES_OFFSET, countAt)),
    k,
    contacts: new Float32Array(buffer.slice(countAt + 4, countAt + 4 + 16 * k)),
    pairs: new Uint32Array(buffer.slice(countAt + 4 + 16 * k, countAt + 4 + 24 * k)),
  };
}

/** Body `b`'s state in a frame. */
export function bodyState(f: RigidFrame, b: number): { x: number; y: number; theta: number; vx: number; vy: number; omega: number } {
  const o = BODY_FLOATS * b;
  const s = f.bodies;
  return { x: s[o]!, y: s[o + 1]!, theta: s[o + 2]!, vx: s[o + 3]!, vy: s[o + 4]!, omega: s[o + 5]! };
}
