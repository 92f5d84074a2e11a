import { describe, expect, it } from "vitest";
import { cycleIndex } from "../src/help/overlay";

describe("the help dialog's focus cycle", () => {
  it("goes forward and back round its elements, wrapping at both ends", () => {
    expect([0, 1, 2].map((i) => cycleIndex(i, 3, false))).toEqual([1, 2, 0]);
    expect([0, 1, 2].map((i) => cycleIndex(i, 3, true))).toEqual([2, 0, 1]);
    expect(cycleIndex(0, 1, false)).toBe(0);
    expect(cycleIndex(0, 1, true)).toBe(0);
  });

  it("enters at the first (Tab) or the last (Shift+Tab) from outside, and has nowhere to go when empty", () => {
    expect(cycleIndex(-1, 4, false)).toBe(0);
    expect(cycleIndex(-1, 4, true)).toBe(3);
    expect(cycleIndex(-1, 0, false)).toBe(-1);
    expect(cycleIndex(2, 0, true)).toBe(-1);
  });
});
