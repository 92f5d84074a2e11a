import { describe, expect, it } from "vitest";
import { decodeFrame } from "../src/connection";
import { decodeFrameHeader, frameKind } from "../src/header";
import { decodeFluidFrame } from "../src/kinds/fluids/codec";
import { decodeRigidFrame, rigidFrameBytes } from "../src/kinds/rigid/codec";
import { FLUID_LAYERS, FRAME_HEADER_BYTES, FRAME_KIND_FLUID, FRAME_KIND_POSITIONS, FRAME_KIND_RIGID, FRAME_OFFSETS } from "../src/protocol";

/** A frame of `bytes` bytes whose header holds distinct values, as the server writes it. */
function frame(bytes: number, kind: number): ArrayBuffer {
  const buffer = new ArrayBuffer(bytes);
  const view = new DataView(buffer);
  view.setUint32(FRAME_OFFSETS.kind, kind, true);
  view.setUint32(FRAME_OFFSETS.step, 4_000_000_001, true);
  view.setFloat64(FRAME_OFFSETS.t, 1.25, true);
  view.setFloat64(FRAME_OFFSETS.kinetic, -0.5, true);
  view.setFloat64(FRAME_OFFSETS.potential, 3e-300, true);
  view.setFloat64(FRAME_OFFSETS.momentum_x, 7, true);
  view.setFloat64(FRAME_OFFSETS.momentum_y, -8.5, true);
  return buffer;
}

const HEADER = { step: 4_000_000_001, t: 1.25, kinetic: -0.5, potential: 3e-300, momentumX: 7, momentumY: -8.5 };

describe("frame header", () => {
  it("reads every field at its offset, little-endian, in full precision", () => {
    const view = new DataView(frame(FRAME_HEADER_BYTES, FRAME_KIND_RIGID));
    expect(frameKind(view)).toBe(FRAME_KIND_RIGID);
    expect(decodeFrameHeader(view)).toEqual(HEADER);
  });

  it("is what the particle, rigid-body and fluid codecs report", () => {
    const particles = decodeFrame(frame(FRAME_HEADER_BYTES + 8 * 2, FRAME_KIND_POSITIONS), 2);
    expect(particles).toMatchObject(HEADER);
    const rigid = decodeRigidFrame(frame(rigidFrameBytes(1, 0), FRAME_KIND_RIGID), 1);
    expect(rigid).toMatchObject(HEADER);
    const fluid = decodeFluidFrame(frame(FRAME_HEADER_BYTES + 4 * FLUID_LAYERS.length * 4, FRAME_KIND_FLUID), 2);
    expect(fluid).toMatchObject({ step: HEADER.step, t: HEADER.t, kinetic: HEADER.kinetic });
  });

  it("each codec still refuses another kind's frame", () => {
    expect(() => decodeRigidFrame(frame(rigidFrameBytes(1, 0), FRAME_KIND_FLUID), 1)).toThrow(/not a rigid-body frame/);
    expect(() => decodeFrame(frame(FRAME_HEADER_BYTES + 16, FRAME_KIND_RIGID), 2)).toThrow(/unknown frame kind/);
  });
});
