import { describe, expect, it } from "vitest";
import { View, fitView } from "../src/player/view";
import type { Particle } from "../src/protocol";

function view(): View {
  const v = new View();
  v.resize(800, 600);
  v.set({ cx: 1, cy: 2, half: 3 });
  return v;
}

describe("View", () => {
  it("puts the centre in the middle and `half` at the smaller side's edge, y up", () => {
    const v = view();
    expect(v.worldToScreen(1, 2)).toEqual([400, 300]);
    expect(v.worldToScreen(1, 5)).toEqual([400, 0]);
    expect(v.worldToScreen(4, 2)).toEqual([700, 300]);
  });

  it("screenToWorld inverts worldToScreen", () => {
    const v = view();
    const [x, y] = v.screenToWorld(...v.worldToScreen(-3.5, 7.25));
    expect(x).toBeCloseTo(-3.5, 12);
    expect(y).toBeCloseTo(7.25, 12);
  });

  it("pans with the pointer and zooms about it", () => {
    const v = view();
    v.panPixels(100, -50);
    expect(v.worldToScreen(1, 2)).toEqual([500, 250]);
    const before = v.screenToWorld(123, 456);
    v.zoomAt(123, 456, 2);
    expect(v.half).toBeCloseTo(1.5);
    const after = v.screenToWorld(123, 456);
    expect(after[0]).toBeCloseTo(before[0], 12);
    expect(after[1]).toBeCloseTo(before[1], 12);
  });

  it("clip matrix agrees with worldToScreen", () => {
    const v = view();
    const m = v.clipMatrix();
    const [x, y] = [2.5, -1];
    const cx = m[0]! * x + m[6]!;
    const cy = m[4]! * y + m[7]!;
    const [sx, sy] = v.worldToScreen(x, y);
    expect((cx + 1) * 400).toBeCloseTo(sx, 3);
    expect((1 - cy) * 300).toBeCloseTo(sy, 3);
  });
});

describe("fitView", () => {
  const p = (radius: number): Particle => ({ m: 1, px: 0, py: 0, vx: 0, vy: 0, fixed: false, radius });
  it("uses the scene's viewport when it has one", () => {
    expect(fitView({ cx: 0, cy: 6, size: 14 }, [], [])).toEqual({ cx: 0, cy: 6, half: 14 });
  });
  it("else frames the particles with their radii and a margin", () => {
    const f = fitView(null, [-4, 0, 4, 0], [p(1), p(1)]);
    expect(f.cx).toBe(0);
    expect(f.cy).toBe(0);
    expect(f.half).toBeCloseTo(5 * 1.1);
  });
});
