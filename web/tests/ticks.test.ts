import { describe, expect, it } from "vitest";
import { formatTicks, formatValue } from "../src/plots/ticks";

/** Evenly spaced ticks from `a` by `step`, computed as uPlot does (with round-off). */
function ticks(a: number, step: number, n: number): number[] {
  return Array.from({ length: n }, (_, k) => a + k * step);
}

describe("formatTicks", () => {
  it("gives every tick of a small range its own label, and no -0", () => {
    const labels = formatTicks(ticks(-0.0004, 0.0002, 5));
    expect(new Set(labels).size).toBe(5);
    expect(labels).not.toContain("-0");
    expect(labels).toContain("0");
    const near = formatTicks(ticks(10, 0.0002, 4));
    expect(near).toEqual(["10.0000", "10.0002", "10.0004", "10.0006"]);
  });

  it("uses as many decimals as the spacing needs", () => {
    expect(formatTicks(ticks(0, 0.5, 4))).toEqual(["0", "0.5", "1.0", "1.5"]);
    expect(formatTicks(ticks(0, 2, 4))).toEqual(["0", "2", "4", "6"]);
    expect(formatTicks([0.1, 0.2, 0.30000000000000004])).toEqual(["0.1", "0.2", "0.3"]);
    // Each label says its tick: 0.25 is not "0.3".
    expect(formatTicks(ticks(0, 0.25, 5))).toEqual(["0", "0.25", "0.50", "0.75", "1.00"]);
    expect(formatTicks(ticks(0, 2.5e5, 3))).toEqual(["0", "250e3", "500e3"]);
  });

  it("writes large and tiny values in engineering notation, short and distinct", () => {
    const big = formatTicks(ticks(0, 50_000, 4));
    expect(big).toEqual(["0", "50e3", "100e3", "150e3"]);
    const huge = formatTicks(ticks(1.2e6, 1e5, 3));
    expect(huge).toEqual(["1.2e6", "1.3e6", "1.4e6"]);
    const tiny = formatTicks(ticks(0, 2e-5, 3));
    expect(tiny).toEqual(["0", "20e-6", "40e-6"]);
    for (const labels of [big, huge, tiny]) for (const l of labels) expect(l.length).toBeLessThanOrEqual(6);
  });

  it("keeps non-finite ticks blank", () => {
    expect(formatTicks([NaN, 1, 2])).toEqual(["", "1", "2"]);
  });
});

describe("formatValue", () => {
  it("shows four significant digits, engineering notation outside 1e-3..1e5", () => {
    expect(formatValue(3.14159)).toBe("3.142");
    expect(formatValue(-0.0123456)).toBe("-0.01235");
    expect(formatValue(4.4e-5)).toBe("44e-6");
    expect(formatValue(123456)).toBe("123.5e3");
    expect(formatValue(0)).toBe("0");
    expect(formatValue(null)).toBe("—");
  });
});
