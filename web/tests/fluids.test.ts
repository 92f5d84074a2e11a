import { describe, expect, it } from "vitest";
import { FLUID_LAYERS, FRAME_HEADER_BYTES, FRAME_KIND_FLUID } from "../src/protocol";
import { decodeFluidFrame, dyeStats } from "../src/kinds/fluids/codec";
import { colourMap } from "../src/kinds/fluids/draw";

/** A fluid frame as the server packs it (kinds/fluids/frames.py). */
function fluidFrame(n: number, step: number, dye: (i: number, j: number) => number): ArrayBuffer {
  const buffer = new ArrayBuffer(FRAME_HEADER_BYTES + 4 * FLUID_LAYERS.length * n * n);
  const view = new DataView(buffer);
  view.setUint32(0, FRAME_KIND_FLUID, true);
  view.setUint32(4, step, true);
  view.setFloat64(8, step * 0.01, true);
  view.setFloat64(16, 0.5, true);
  const layers = new Float32Array(buffer, FRAME_HEADER_BYTES);
  for (let i = 0; i < n; i++) for (let j = 0; j < n; j++) {
    layers[i * n + j] = dye(i, j);
    layers[n * n + i * n + j] = 1; // u
    layers[2 * n * n + i * n + j] = -2; // v
    layers[3 * n * n + i * n + j] = i - j; // pressure
  }
  return buffer;
}

describe("fluid frames", () => {
  it("decode every layer at its place", () => {
    const f = decodeFluidFrame(fluidFrame(4, 7, (i, j) => (i === 1 && j === 2 ? 1 : 0)), 4);
    expect([f.step, f.t, f.kinetic, f.n]).toEqual([7, 0.07, 0.5, 4]);
    expect(f.dye[1 * 4 + 2]).toBe(1);
    expect(f.u[5]).toBe(1);
    expect(f.v[5]).toBe(-2);
    expect(f.pressure[3 * 4 + 0]).toBe(3);
  });

  it("refuse frames of another size or kind", () => {
    expect(() => decodeFluidFrame(fluidFrame(4, 0, () => 0), 5)).toThrow(/5x5 grid/);
    const b = fluidFrame(4, 0, () => 0);
    new DataView(b).setUint32(0, 1, true);
    expect(() => decodeFluidFrame(b, 4)).toThrow(/not a fluid frame/);
  });

  it("find the dye's centre in box fractions", () => {
    const f = decodeFluidFrame(fluidFrame(4, 0, (i, j) => (i === 3 && j === 0 ? 2 : 0)), 4);
    expect(dyeStats(f)).toEqual({ total: 2, x: 0.125, y: 0.875 });
    expect(dyeStats(decodeFluidFrame(fluidFrame(4, 0, () => 0), 4))).toBeNull();
  });

  it("colour dye from white (none) to ink (1 and more)", () => {
    const f = decodeFluidFrame(fluidFrame(2, 0, (i) => (i === 0 ? 0 : 5)), 2);
    const px = colourMap(f, "dye");
    expect(Array.from(px.slice(0, 4))).toEqual([255, 255, 255, 255]);
    expect(Array.from(px.slice(8, 12))).toEqual([30, 55, 165, 255]);
    const p = colourMap(f, "pressure");
    expect(p[3 * 4 + 2]).toBe(255); // i - j < 0 at (0, 1): blue
  });
});
