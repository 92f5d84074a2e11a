import { describe, expect, it } from "vitest";
import { CompareRuns, decodeVariantFrame, defaultOther, energyRange, EXPLODED_FACTOR, isVariantFrame } from "../src/compare/runs";
import { decodeFrame } from "../src/connection";
import { FRAME_KIND_VARIANT, VARIANT_PREFIX_BYTES, type CompareLoadedMessage } from "../src/protocol";
import { packFrame } from "./helpers";

/** A variant's frame as the server sends it: the 8-byte prefix, then the run's frame. */
function packVariant(variant: number, step: number, t: number, xy: number[], strain: number[] = []): ArrayBuffer {
  const inner = new Uint8Array(packFrame(step, t, xy, 0, 1, strain));
  const out = new Uint8Array(VARIANT_PREFIX_BYTES + inner.length);
  const v = new DataView(out.buffer);
  v.setUint32(0, FRAME_KIND_VARIANT, true);
  v.setUint32(4, variant, true);
  out.set(inner, VARIANT_PREFIX_BYTES);
  return out.buffer;
}

function info(dts: number[], duration = 1): CompareLoadedMessage {
  const dt = Math.max(...dts);
  return {
    type: "compare_loaded",
    variants: dts.map((d, index) => ({ index, label: `symplectic-euler, dt=${d}`, integrator: "symplectic-euler", dt: d, num_steps: Math.ceil(duration / d) })),
    n: 1, triangles: 0, dt, num_steps: Math.ceil(duration / dt),
  };
}

/** A frame of `variant` at its own step, with total energy `energy` (the packed header has KE 1.5, PE -2.25). */
function push(runs: CompareRuns, variant: number, step: number, dt: number): void {
  const { variant: v, frame } = decodeVariantFrame(packVariant(variant, step, step * dt, [step, -step]), 1);
  runs.push(v, frame);
}

describe("variant frames", () => {
  it("are told from a single run's and decoded after their prefix", () => {
    const buf = packVariant(3, 7, 0.07, [1.5, -2], [0.25]);
    expect(isVariantFrame(buf)).toBe(true);
    expect(isVariantFrame(packFrame(7, 0.07, [1.5, -2]))).toBe(false);
    const { variant, frame } = decodeVariantFrame(buf, 1, 1);
    expect(variant).toBe(3);
    expect(frame.step).toBe(7);
    expect(frame.t).toBe(0.07);
    expect(Array.from(frame.xy)).toEqual([1.5, -2]);
    expect(Array.from(frame.strain)).toEqual([0.25]);
    // The same bytes after the prefix are a single run's frame.
    expect(decodeFrame(buf.slice(VARIANT_PREFIX_BYTES), 1, 1)).toEqual(frame);
  });

  it("give clear errors when short or of another kind", () => {
    expect(() => decodeVariantFrame(new ArrayBuffer(4), 1)).toThrow(/too short: 4 bytes/);
    expect(() => decodeVariantFrame(packFrame(1, 0.01, [0, 0]), 1)).toThrow(/not a variant frame: kind 1/);
    expect(() => decodeVariantFrame(packVariant(0, 1, 0.01, [0]), 1)).toThrow(/frame too short/);
  });
});

describe("CompareRuns", () => {
  it("keeps one store per variant and one clock of reference steps", () => {
    // dt 0.01 against 0.004: the second takes 2 or 3 steps a reference step (floor(K * 2.5)).
    const runs = new CompareRuns(info([0.01, 0.004]));
    for (let k = 0; k <= 4; k++) {
      push(runs, 0, k, 0.01);
      push(runs, 1, Math.floor(k * 2.5 + 1e-9), 0.004);
    }
    expect(runs.count).toBe(5);
    expect([0, 1, 2, 3, 4].map((k) => runs.stepAt(k))).toEqual([0, 1, 2, 3, 4]);
    expect(runs.t.data[3]).toBeCloseTo(0.03, 12);
    expect(runs.indexAtOrBefore(2)).toBe(2);
    expect(runs.stores[1]!.stepAt(3)).toBe(7);
    expect(Array.from(runs.positions(1, 4)!)).toEqual([10, -10]);
    expect(runs.finished()).toBe(false);
  });

  it("shows a failed run's last frame, plots nothing past it, and a reset brings it back", () => {
    const runs = new CompareRuns(info([0.01, 0.01]));
    for (let k = 0; k <= 5; k++) push(runs, 0, k, 0.01);
    for (let k = 0; k <= 2; k++) push(runs, 1, k, 0.01);
    runs.fail({ type: "variant_failed", variant: 1, message: "the state became infinite or NaN", step: 3, problem: null });
    expect(runs.running).toBe(1);
    expect(runs.frameOf(1, 5)).toBe(2);
    expect(Array.from(runs.positions(1, 5)!)).toEqual([2, -2]);
    const [t, e0, e1] = runs.energyData();
    expect(Array.from(t!)).toHaveLength(6);
    expect(e0).toEqual(Array(6).fill(1.5 - 2.25));
    expect(e1).toEqual([-0.75, -0.75, -0.75, null, null, null]);
    expect(runs.drift(0, 5)).toBe(0);
    runs.fail({ type: "variant_failed", variant: 0, message: "boom", step: 6, problem: null });
    expect(runs.finished()).toBe(true);
    // Reset: frame 0 of every run starts them, and the clock, over.
    push(runs, 0, 0, 0.01);
    push(runs, 1, 0, 0.01);
    expect(runs.count).toBe(1);
    expect(runs.failures).toEqual([null, null]);
    expect(runs.stores.map((s) => s.count)).toEqual([1, 1]);
  });

  it("is finished at the duration's last reference step", () => {
    const runs = new CompareRuns(info([0.25, 0.125], 1));
    for (let k = 0; k <= 4; k++) {
      push(runs, 0, k, 0.25);
      push(runs, 1, 2 * k, 0.125);
    }
    expect(runs.stepAt(runs.count - 1)).toBe(4);
    expect(runs.finished()).toBe(true);
  });

  it("refuses a frame of a variant it does not have", () => {
    const runs = new CompareRuns(info([0.01, 0.01]));
    expect(() => push(runs, 2, 0, 0.01)).toThrow(/run 3, but the comparison has 2/);
  });

  it("sets explicit Euler against symplectic Euler by default", () => {
    const known = ["explicit-euler", "implicit-euler", "symplectic-euler"];
    expect(defaultOther("symplectic-euler", known)).toBe("explicit-euler");
    expect(defaultOther("implicit-euler", known)).toBe("symplectic-euler");
    expect(defaultOther("mine", ["mine"])).toBe("mine");
  });
});

describe("energyRange", () => {
  /** A stable run's energy oscillating about -1 J, and explicit Euler's growing 25% a frame to 1e38, then failing. */
  const frames = 400;
  const stable = Array.from({ length: frames }, (_, k) => -1 + 0.01 * Math.sin(k / 5));
  const exploding: (number | null)[] = Array.from({ length: frames }, (_, k) => (1.25 ** k < 1e38 ? -1 + 1.25 ** k - 1 : null));

  it("keeps a failed run that blew up off the scale: the stable line fills the chart", () => {
    const [lo, hi] = energyRange([stable, exploding], [false, true])!;
    expect(lo).toBeCloseTo(-1.01 - 0.001, 3);
    expect(hi).toBeCloseTo(-0.99 + 0.001, 3);
  });

  it("with every run failed, covers each up to where it left E0 ± 100 |E0|", () => {
    const [lo, hi] = energyRange([stable, exploding], [true, true])!;
    const sound = exploding.filter((v): v is number => v !== null && Math.abs(v + 1) <= EXPLODED_FACTOR);
    const top = Math.max(...sound);
    expect(top).toBeGreaterThan(0.8 * EXPLODED_FACTOR - 1);
    expect(hi).toBeCloseTo(top + 0.05 * (top + 1.01), 6);
    expect(lo).toBeCloseTo(-1.01 - 0.05 * (top + 1.01), 3);
  });

  it("covers every finite value of runs that stay within bounds, with a 5% margin", () => {
    const [lo, hi] = energyRange([[1, 2, 3], [1, 0.5, null, 4]])!;
    expect(lo).toBeCloseTo(0.5 - 0.175, 12);
    expect(hi).toBeCloseTo(4 + 0.175, 12);
  });

  it("stops a run at its first non-finite or exploded value and gives null with nothing finite", () => {
    expect(energyRange([[2, 2.5, Infinity, 3]])).toEqual([2 - 0.025, 2.5 + 0.025]);
    expect(energyRange([[2, 2.5, 1e6, 3]])).toEqual([2 - 0.025, 2.5 + 0.025]);
    expect(energyRange([[null, null], []])).toBeNull();
    // A constant energy (and an all-zero one) still gets a range around it.
    const [lo, hi] = energyRange([[0, 0, 0]])!;
    expect(lo).toBeLessThan(0);
    expect(hi).toBeGreaterThan(0);
  });
});
