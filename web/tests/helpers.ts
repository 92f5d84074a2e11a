import { FRAME_HEADER_BYTES } from "../src/protocol";

/** A frame as the server packs it: '<IIddddd' header, then float32 xy. */
export function packFrame(step: number, t: number, xy: number[], extra = 0, kind = 1): ArrayBuffer {
  const buf = new ArrayBuffer(FRAME_HEADER_BYTES + 4 * xy.length + extra);
  const v = new DataView(buf);
  v.setUint32(0, kind, true);
  v.setUint32(4, step, true);
  v.setFloat64(8, t, true);
  v.setFloat64(16, 1.5, true);
  v.setFloat64(24, -2.25, true);
  v.setFloat64(32, 3, true);
  v.setFloat64(40, -4, true);
  xy.forEach((x, k) => v.setFloat32(FRAME_HEADER_BYTES + 4 * k, x, true));
  return buf;
}

