import { describe, expect, it } from "vitest";
import { emptyScene } from "../src/builder/model";
import { gifFrameIndices } from "../src/io/media";
import { describeProblem, formatOf } from "../src/io/files";
import { DEFAULT_EDGE_COLOR, DEFAULT_PARTICLE_COLOR, drawingOf, initialPositions } from "../src/player/drawing";
import { halfplaneQuad } from "../src/player/renderer";

describe("drawingOf", () => {
  const scene = emptyScene();
  scene.integrator.dt = 0.01;
  scene.particles = [0, 1, 2].map((k) => ({ m: 1, px: k, py: -k, vx: 0, vy: 0, fixed: false, radius: 0.1 * (k + 1) }));
  scene.edges = [{ i: 0, j: 2, radius: 0.05 }];
  scene.halfplanes = [{ px: 0, py: -1, nx: 0, ny: 1 }];
  scene.particlecolors = [{ i: 1, r: 1, g: 0, b: 0 }];
  scene.particlepaths = [{ i: 2, duration: 0.255, r: 0, g: 0, b: 1 }];

  it("uses the course's default colours where the scene sets none", () => {
    const d = drawingOf(scene);
    expect(Array.from(d.colors.slice(0, 3))).toEqual(Array.from(new Float32Array(DEFAULT_PARTICLE_COLOR)));
    expect(Array.from(d.colors.slice(3, 6))).toEqual([1, 0, 0]);
    expect(Array.from(d.edgeColors)).toEqual(Array.from(new Float32Array(DEFAULT_EDGE_COLOR)));
    expect(d.halfplanes[0]!.color).toEqual([0, 0, 0]);
    expect(d.background).toEqual([1, 1, 1]);
  });

  it("keeps radii, edge ends, and paths of ceil(duration / dt) points", () => {
    const d = drawingOf(scene);
    expect(Array.from(d.radii)).toEqual(Array.from(new Float32Array([0.1, 0.2, 0.3])));
    expect(Array.from(d.edges)).toEqual([0, 2]);
    expect(d.paths).toEqual([{ particle: 2, points: 26, color: [0, 0, 1] }]);
    expect(d.triangles.length).toBe(0);
    expect(Array.from(drawingOf(scene, [[0, 1, 2], [2, 1, 0]]).triangles)).toEqual([0, 1, 2, 2, 1, 0]);
    expect(Array.from(initialPositions(scene))).toEqual([0, -0, 1, -1, 2, -2]);
  });
});

describe("halfplaneQuad", () => {
  it("covers the side opposite to the normal", () => {
    const q = halfplaneQuad(0, -1, 0, 2, 10, 3);
    const ys = [q[1], q[3], q[5], q[7]];
    expect(ys).toEqual([-1, -1, -4, -4]);
  });
});

describe("export helpers", () => {
  it("picks GIF frames evenly and always the last", () => {
    expect(gifFrameIndices(10, 4)).toEqual([0, 3, 6, 9]);
    expect(gifFrameIndices(11, 4)).toEqual([0, 3, 6, 9, 10]);
    expect(gifFrameIndices(3, 300)).toEqual([0, 1, 2]);
  });
  it("knows file formats by extension and describes problems where-first", () => {
    expect([formatOf("a.XML"), formatOf("b.json"), formatOf("c.txt")]).toEqual(["xml", "json", null]);
    expect(describeProblem({ kind: "particle", index: 1, attribute: "m", message: "mass must be > 0", line: 3 })).toBe("line 3, <particle> #1, attribute 'm': mass must be > 0");
  });
});
