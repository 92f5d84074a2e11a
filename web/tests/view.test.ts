import { describe, expect, it } from "vitest";
import { hitTest } from "../src/builder/canvas";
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
  it("uses the room a wide or tall canvas has across", () => {
    expect(fitView(null, [-4, 0, 4, 0], [p(1), p(1)], 2).half).toBeCloseTo(2.5 * 1.1);
    expect(fitView(null, [0, -4, 0, 4], [p(1), p(1)], 0.5).half).toBeCloseTo(2.5 * 1.1);
    expect(fitView(null, [0, -4, 0, 4], [p(1), p(1)], 2).half).toBeCloseTo(5 * 1.1);
  });
});

describe("hitTest", () => {
  it("finds the particle under the pointer and whether it is its centre", () => {
    const v = view(); // 100 px per unit
    const xy = [1, 2, 2, 2];
    const radii = [0.2, 0.05];
    const [sx, sy] = v.worldToScreen(1, 2);
    expect(hitTest(v, xy, radii, sx, sy)).toEqual({ particle: 0, centre: true });
    expect(hitTest(v, xy, radii, sx + 15, sy)).toEqual({ particle: 0, centre: false });
    expect(hitTest(v, xy, radii, sx + 25, sy)).toEqual({ particle: -1, centre: false });
    // A tiny particle is still hit within 8 px.
    const [tx, ty] = v.worldToScreen(2, 2);
    expect(hitTest(v, xy, radii, tx + 7, ty).particle).toBe(1);
  });
});
