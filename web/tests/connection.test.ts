import { describe, expect, it } from "vitest";
import { decodeFrame, reconnectDelay } from "../src/connection";
import { packFrame } from "./helpers";

describe("decodeFrame", () => {
  it("reads the header and the positions", () => {
    const f = decodeFrame(packFrame(7, 0.07, [-4, 0, 4.5, 1]), 2);
    expect(f.step).toBe(7);
    expect(f.t).toBeCloseTo(0.07, 15);
    expect([f.kinetic, f.potential, f.momentumX, f.momentumY]).toEqual([1.5, -2.25, 3, -4]);
    expect(Array.from(f.xy)).toEqual([-4, 0, 4.5, 1]);
  });

  it("ignores trailing bytes (later protocol versions append data)", () => {
    const f = decodeFrame(packFrame(1, 0.01, [1, 2], 64), 1);
    expect(f.xy.length).toBe(2);
    expect(Array.from(f.xy)).toEqual([1, 2]);
  });

  it("refuses a frame too short for N particles, saying so", () => {
    expect(() => decodeFrame(packFrame(1, 0, [1, 2]), 2)).toThrow(/too short: 56 bytes, expected at least 64 for 2 particles/);
  });

  it("refuses a frame of an unknown kind", () => {
    expect(() => decodeFrame(packFrame(1, 0, [1, 2], 0, 9), 1)).toThrow(/unknown frame kind 9/);
  });
});

describe("reconnectDelay", () => {
  it("backs off from 250 ms, doubling, to at most 5 s", () => {
    expect([0, 1, 2, 3, 4, 5, 10].map(reconnectDelay)).toEqual([250, 500, 1000, 2000, 4000, 5000, 5000]);
  });
});
