import { describe, expect, it } from "vitest";
import { DEFAULT_TEXT, meshRequest, parsePoints } from "../src/builder/mesh";
import { SceneEditor, defaultParticle, emptyScene } from "../src/builder/model";
import type { ForceType, ParamInfo, Scene } from "../src/protocol";

const param = (name: string, kind: ParamInfo["kind"]): ParamInfo => ({ name, kind, required: true, default: null, rule: "any", doc: "" });
const FORCES: ForceType[] = [
  { type: "elasticbodycstforce", description: "cst", params: [param("i1", "particle"), param("i2", "particle"), param("i3", "particle"), param("youngsmodulus", "float"), param("xb1x", "float")], has_energy: true, has_hess_x: true, has_hess_v: false },
  { type: "springforce", description: "spring", params: [param("edge", "edge"), param("k", "float")], has_energy: true, has_hess_x: true, has_hess_v: true },
  { type: "simplegravity", description: "g", params: [param("fx", "float"), param("fy", "float")], has_energy: true, has_hess_x: true, has_hess_v: false },
];

describe("Mesh form fields", () => {
  it("reads points as 'x y; x y' (commas allowed) and says which point is wrong", () => {
    expect(parsePoints("0 0; 2,0;\n1 1.5", 3)).toEqual({ ok: true, value: [[0, 0], [2, 0], [1, 1.5]] });
    expect(parsePoints("0 0; 2 x; 1 1", 3)).toEqual({ ok: false, message: 'point 2 ("2 x") is not two numbers x y' });
    expect(parsePoints("0 0; 1 1", 3)).toMatchObject({ ok: false, message: expect.stringMatching(/at least 3 points/) });
  });

  it("builds the request of a shape from its fields only, and collects every bad field", () => {
    const r = meshRequest("rectangle", DEFAULT_TEXT, ["left"]);
    expect(r).toEqual({ ok: true, request: { shape: "rectangle", fixed: ["left"], width: 2, height: 1, nx: 12, ny: 6, youngsmodulus: 1000, poissonratio: 0.3, density: 1, cx: 0, cy: 0 } });
    const bad = meshRequest("rectangle", { ...DEFAULT_TEXT, width: "-1", nx: "2.5", poissonratio: "1" }, []);
    expect(bad.ok).toBe(false);
    if (!bad.ok) {
      expect([...bad.errors.keys()].sort()).toEqual(["nx", "poissonratio", "width"]);
      expect(bad.errors.get("width")).toMatch(/greater than 0/);
      expect(bad.errors.get("nx")).toMatch(/whole number/);
      expect(bad.errors.get("poissonratio")).toMatch(/between -1 and 1/);
    }
    const rod = meshRequest("rod", { ...DEFAULT_TEXT, points: "0 0; 1 0", segments: "" }, []);
    expect(rod).toMatchObject({ ok: true, request: { shape: "rod", points: [[0, 0], [1, 0]], segments: null, stretch: 100, bend: 1 } });
  });
});

describe("SceneEditor.appendScene", () => {
  const body = (): Scene => ({
    ...emptyScene(),
    integrator: { type: "implicit-euler", dt: 0.005 },
    duration: 3,
    particles: [defaultParticle(0, 0), defaultParticle(1, 0), defaultParticle(0, 1)],
    edges: [{ i: 0, j: 1, radius: 0.01 }],
    forces: [{ type: "elasticbodycstforce", i1: 0, i2: 1, i3: 2, youngsmodulus: 10, xb1x: 0 }],
    particlecolors: [{ i: 2, r: 1, g: 0, b: 0 }],
  });

  it("into an empty scene takes the body and its settings, with gravity once", () => {
    const ed = new SceneEditor(emptyScene(), FORCES);
    expect(ed.appendScene(body(), true)).toBe(0);
    expect(ed.scene.integrator).toEqual({ type: "implicit-euler", dt: 0.005 });
    expect(ed.scene.forces.map((f) => f.type)).toEqual(["elasticbodycstforce", "simplegravity"]);
    ed.appendScene(body(), true);
    expect(ed.scene.forces.filter((f) => f.type === "simplegravity")).toHaveLength(1);
    expect(ed.valid).toBe(true);
  });

  it("after existing bodies moves particle and edge indices past them, rest positions untouched", () => {
    const ed = new SceneEditor(emptyScene(), FORCES);
    ed.addParticle(defaultParticle(5, 5));
    ed.addParticle(defaultParticle(6, 5));
    ed.addEdge(0, 1);
    ed.addForce("springforce", { edge: 0, k: 1 });
    ed.appendScene(body(), false);
    const s = ed.scene;
    expect(s.integrator.type).toBe("symplectic-euler"); // the scene keeps its settings
    expect(s.particles).toHaveLength(5);
    expect(s.edges[1]).toEqual({ i: 2, j: 3, radius: 0.01 });
    expect(s.forces[1]).toEqual({ type: "elasticbodycstforce", i1: 2, i2: 3, i3: 4, youngsmodulus: 10, xb1x: 0 });
    expect(s.forces[0]).toEqual({ type: "springforce", edge: 0, k: 1 });
    expect(s.particlecolors).toEqual([{ i: 4, r: 1, g: 0, b: 0 }]);
    expect(s.forces.some((f) => f.type === "simplegravity")).toBe(false);
    expect(ed.valid).toBe(true);
  });
});
