import { describe, expect, it } from "vitest";
import { decodeFrame } from "../src/connection";
import { FrameStore } from "../src/frames";
import { AT_REST, COMPRESSED, MIN_RANGE, STRETCHED, colorBarGradient, formatStrain, strainColor, strainRange, triangleColors } from "../src/player/strain";
import { packFrame } from "./helpers";

function close(a: number[], b: number[]): void {
  expect(a.length).toBe(b.length);
  a.forEach((x, k) => expect(x).toBeCloseTo(b[k]!, 6));
}

describe("strain colour map", () => {
  it("is white at rest, blue compressed, red stretched, symmetric, clamped at the range", () => {
    close(strainColor(0, 0.1), AT_REST);
    close(strainColor(0.1, 0.1), STRETCHED);
    close(strainColor(-0.1, 0.1), COMPRESSED);
    close(strainColor(0.5, 0.1), STRETCHED);
    close(strainColor(-3, 0.1), COMPRESSED);
    close(strainColor(Number.NaN, 0.1), AT_REST);
    const half = strainColor(0.05, 0.1);
    half.forEach((c, k) => expect(c).toBeCloseTo(0.5 * (AT_REST[k]! + STRETCHED[k]!)));
    // Stretched is reddish, compressed bluish, and both grow darker with |strain|.
    const [r, g, b] = strainColor(0.03, 0.1);
    expect(r).toBeGreaterThan(b);
    const [r2, , b2] = strainColor(-0.03, 0.1);
    expect(b2).toBeGreaterThan(r2);
    expect(strainColor(0.06, 0.1)[1]).toBeLessThan(g);
  });

  it("range: the largest |strain| rounded up to 1, 2 or 5 times a power of ten, at least 1 %", () => {
    expect(strainRange(0)).toBe(MIN_RANGE);
    expect(strainRange(0.004)).toBe(MIN_RANGE);
    expect(strainRange(0.013)).toBeCloseTo(0.02);
    expect(strainRange(0.2)).toBeCloseTo(0.2);
    expect(strainRange(0.21)).toBeCloseTo(0.5);
    expect(strainRange(0.7)).toBeCloseTo(1);
    expect(strainRange(3)).toBeCloseTo(5);
    expect(strainRange(Number.NaN)).toBe(MIN_RANGE);
  });

  it("gives every vertex of a triangle its triangle's colour", () => {
    const out = triangleColors(Float32Array.from([0.1, -0.1]), 0.1);
    close(Array.from(out.subarray(0, 9)), [...STRETCHED, ...STRETCHED, ...STRETCHED]);
    close(Array.from(out.subarray(9)), [...COMPRESSED, ...COMPRESSED, ...COMPRESSED]);
  });

  it("per-vertex colours equal the map's colour of each strain", () => {
    const strain = Float32Array.from([-0.3, -0.05, 0, 0.01, 0.07, Number.NaN]);
    const out = triangleColors(strain, 0.1);
    strain.forEach((s, t) => {
      for (let v = 0; v < 3; v++) close(Array.from(out.subarray(9 * t + 3 * v, 9 * t + 3 * v + 3)), strainColor(s, 0.1));
    });
  });

  it("bar: gradient from compressed to stretched through white; numbers as percentages", () => {
    const g = colorBarGradient(3);
    expect(g).toBe("linear-gradient(to right, rgb(33, 102, 172) 0.0%, rgb(255, 255, 255) 50.0%, rgb(178, 24, 43) 100.0%)");
    expect(formatStrain(0.1)).toBe("+10 %");
    expect(formatStrain(-0.025)).toBe("−2.5 %");
    expect(formatStrain(0)).toBe("0");
  });
});

describe("frames with strain", () => {
  it("decodes the strain after the positions and ignores what follows", () => {
    const f = decodeFrame(packFrame(3, 0.03, [1, 2, 3, 4, 5, 6], 16, 1, [0.25, -0.5]), 3, 2);
    expect(Array.from(f.xy)).toEqual([1, 2, 3, 4, 5, 6]);
    expect(Array.from(f.strain)).toEqual([0.25, -0.5]);
    expect(decodeFrame(packFrame(3, 0.03, [1, 2]), 1).strain.length).toBe(0);
  });

  it("refuses a frame without room for its strain", () => {
    expect(() => decodeFrame(packFrame(1, 0, [1, 2], 0, 1, [0.1]), 1, 2)).toThrow(/too short: 60 bytes, expected at least 64 for 1 particles and 2 triangles/);
  });

  it("keeps each frame's strain across chunks and the largest |strain| of the run", () => {
    const store = new FrameStore();
    store.clear(1, 2);
    for (let s = 0; s < 300; s++) store.push(decodeFrame(packFrame(s, s, [s, s], 0, 1, [s / 1000, -s / 2000]), 1, 2));
    expect(Array.from(store.strain(0))).toEqual([0, -0]);
    expect(Array.from(store.strain(299))).toEqual([Math.fround(0.299), Math.fround(-0.1495)]);
    expect(Array.from(store.strain(256))).toEqual([Math.fround(0.256), Math.fround(-0.128)]);
    expect(store.maxAbsStrain).toBeCloseTo(0.299, 6);
    store.clear(1);
    expect(store.maxAbsStrain).toBe(0);
    expect(store.triangles).toBe(2);
  });
});
