import { describe, expect, it } from "vitest";
import type { StudyResultMessage } from "../src/protocol";
import { chartData, formatOrder } from "../src/study/panel";

function result(): StudyResultMessage {
  return {
    type: "study_result", id: 1, status: "done", message: "", end_time: 1, norm: "", reference: "", fit_rule: "", criterion: "",
    convergence: [
      { integrator: "explicit-euler", order: 1.0012, fitted: [1, 2], points: [
        { dt: 0.01, steps: 100, error: null, failure: "blew up" },
        { dt: 0.005, steps: 200, error: 2e-3, failure: "" },
        { dt: 0.0025, steps: 400, error: 1e-3, failure: "" },
      ] },
      { integrator: "symplectic-euler", order: null, fitted: [], points: [
        { dt: 0.01, steps: 100, error: 4e-4, failure: "" },
        { dt: 0.005, steps: 200, error: 0, failure: "" },
        { dt: 0.0025, steps: 400, error: 1e-4, failure: "" },
      ] },
    ],
    stability: [],
  };
}

describe("study panel", () => {
  it("aligns the errors on ascending dts, gaps where a run blew up or the error is not > 0 (log axes)", () => {
    const { dts, series } = chartData(result());
    expect(dts).toEqual([0.0025, 0.005, 0.01]);
    expect(series[0]).toEqual([1e-3, 2e-3, null]);
    expect(series[1]).toEqual([1e-4, null, 4e-4]);
  });

  it("prints orders to three decimals, a dash for none", () => {
    expect(formatOrder(1.0012)).toBe("1.001");
    expect(formatOrder(null)).toBe("–");
  });
});
