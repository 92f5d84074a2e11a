import { FRAME_HEADER_BYTES } from "../src/protocol";

/** A frame as the server packs it: '<IIddddd' header, then float32 xy, then float32 strain. */
export function packFrame(step: number, t: number, xy: number[], extra = 0, kind = 1, strain: number[] = []): ArrayBuffer {
  const buf = new ArrayBuffer(FRAME_HEADER_BYTES + 4 * xy.length + 4 * strain.length + extra);
  const v = new DataView(buf);
  v.setUint32(0, kind, true);
  v.setUint32(4, step, true);
  v.setFloat64(8, t, true);
  v.setFloat64(16, 1.5, true);
  v.setFloat64(24, -2.25, true);
  v.setFloat64(32, 3, true);
  v.setFloat64(40, -4, true);
  xy.forEach((x, k) => v.setFloat32(FRAME_HEADER_BYTES + 4 * k, x, true));
  strain.forEach((e, k) => v.setFloat32(FRAME_HEADER_BYTES + 4 * xy.length + 4 * k, e, true));
  return buf;
}

