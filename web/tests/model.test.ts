import { describe, expect, it } from "vitest";
import { SceneEditor, defaultParticle, describeRemoval, emptyScene } from "../src/builder/model";
import type { ForceType, ParamInfo } from "../src/protocol";

const param = (name: string, kind: ParamInfo["kind"], rule: ParamInfo["rule"] = "any", def: number | null = null): ParamInfo => ({ name, kind, required: def === null, default: def, rule, doc: "" });
const FORCES: ForceType[] = [
  { type: "springforce", description: "spring", params: [param("edge", "edge"), param("k", "float", "nonnegative"), param("l0", "float", "nonnegative"), param("b", "float", "nonnegative", 0)], has_energy: true, has_hess_x: true, has_hess_v: true },
  { type: "gravitationalforce", description: "gravity", params: [param("i", "particle"), param("j", "particle"), param("G", "float")], has_energy: true, has_hess_x: true, has_hess_v: false },
];

/** The 2014 port's example, built the way the forms build it. */
function example(): SceneEditor {
  const ed = new SceneEditor(emptyScene(), FORCES);
  for (const x of [-4, 4]) {
    const i = ed.addParticle(defaultParticle());
    for (const [f, v] of [["px", x], ["py", 0], ["vx", 1], ["vy", 1], ["m", 1], ["radius", 1]] as const) ed.setField(`particles.${i}.${f}`, String(v));
  }
  ed.addEdge(0, 1);
  const k = ed.addForce("springforce");
  ed.setField(`forces.${k}.k`, "1");
  ed.setField(`forces.${k}.l0`, "4");
  ed.setField(`forces.${k}.b`, "0");
  return ed;
}

describe("SceneEditor", () => {
  it("builds the 2014 example through field edits", () => {
    const scene = example().validScene()!;
    expect(scene.particles).toEqual([
      { m: 1, px: -4, py: 0, vx: 1, vy: 1, fixed: false, radius: 1 },
      { m: 1, px: 4, py: 0, vx: 1, vy: 1, fixed: false, radius: 1 },
    ]);
    expect(scene.edges).toEqual([{ i: 0, j: 1, radius: 0.015 }]);
    expect(scene.forces).toEqual([{ type: "springforce", edge: 0, k: 1, l0: 4, b: 0 }]);
  });

  it("keeps the last good value in the scene while a field is bad, and no valid scene", () => {
    const ed = example();
    expect(ed.setField("particles.0.m", "-1")).toBe(false);
    expect(ed.scene.particles[0]!.m).toBe(1);
    expect(ed.text("particles.0.m")).toBe("-1");
    expect(ed.message("particles.0.m")).toBe("must be greater than 0, got -1");
    expect(ed.validScene()).toBeNull();
    ed.setField("particles.0.m", "2");
    expect(ed.message("particles.0.m")).toBeNull();
    expect(ed.validScene()!.particles[0]!.m).toBe(2);
  });

  it("lists every field marked bad, once, with where and why", () => {
    const ed = example();
    expect(ed.problems()).toEqual([]);
    ed.setField("particles.0.m", "-1");
    ed.setField("edges.0.j", "0");
    expect(ed.problems()).toEqual([
      "particles.0.m: must be greater than 0, got -1",
      "edges.0.j: an edge needs two different particles, both ends are 0",
    ]);
    ed.setField("particles.0.m", "1");
    ed.setField("edges.0.j", "1");
    expect(ed.problems()).toEqual([]);
  });

  it("a new force names different particles, and a rest length starts at their distance", () => {
    const types: ForceType[] = [...FORCES, { type: "elasticbodyspringforce", description: "", params: [param("i1", "particle"), param("i2", "particle"), param("alpha", "float", "positive"), param("l0", "float", "positive")], has_energy: true, has_hess_x: true, has_hess_v: false }];
    const ed = new SceneEditor(emptyScene(), types);
    for (const [x, y] of [[0, 0], [3, 4], [1, 1]]) {
      const i = ed.addParticle(defaultParticle());
      ed.setField(`particles.${i}.px`, String(x));
      ed.setField(`particles.${i}.py`, String(y));
    }
    const g = ed.addForce("gravitationalforce");
    expect([ed.scene.forces[g]!.i, ed.scene.forces[g]!.j]).toEqual([0, 1]);
    const e = ed.addForce("elasticbodyspringforce");
    expect(ed.scene.forces[e]).toMatchObject({ i1: 0, i2: 1, l0: 5 });
    // With one particle there is nothing better than 0 for both.
    const one = new SceneEditor(emptyScene(), types);
    one.addParticle(defaultParticle());
    const k = one.addForce("elasticbodyspringforce");
    expect(one.scene.forces[k]).toMatchObject({ i1: 0, i2: 0, l0: 0 });
  });

  it("shows the collision settings each type reads, and forgets problems in the others", () => {
    const ed = example();
    expect(ed.collisionFields()).toEqual([]);
    ed.setChoice("collision.type", "hybrid");
    expect(ed.collisionFields()).toEqual(["COR", "k", "thickness", "maxiters"]);
    ed.setField("collision.maxiters", "-2");
    expect(ed.valid).toBe(false);
    ed.setChoice("collision.type", "simple");
    expect(ed.collisionFields()).toEqual(["COR"]);
    expect(ed.valid).toBe(true);
    ed.setChoice("collision.type", "penalty");
    expect(ed.collisionFields()).toEqual(["k", "thickness"]);
  });

  it("undoes and redoes edits, a field's typing and a drag each as one step", () => {
    const ed = example();
    const start = structuredClone(ed.scene);
    expect(ed.canUndo).toBe(true); // the example was built by edits
    const built = new SceneEditor(start, FORCES);
    expect(built.canUndo).toBe(false);
    // Typing "2", "2.", "2.5" in one field is one step; a bad value is kept with its text.
    for (const t of ["2", "2.", "2.5"]) built.setField("particles.0.m", t);
    built.setField("particles.1.m", "-1");
    for (let k = 1; k <= 5; k++) built.moveParticle(1, 4 + k, 0);
    expect(built.scene.particles[1]!.px).toBe(9);
    built.addSpring(0, 1); // an edge and a force: one step
    expect(built.scene.forces.length).toBe(2);
    built.undo();
    expect(built.scene.forces.length).toBe(1);
    expect(built.scene.edges.length).toBe(1);
    built.undo();
    expect(built.scene.particles[1]!.px).toBe(4);
    built.undo();
    expect(built.text("particles.1.m")).toBe("1");
    expect(built.valid).toBe(true);
    built.redo();
    expect(built.text("particles.1.m")).toBe("-1");
    expect(built.valid).toBe(false);
    built.undo();
    built.undo();
    expect(built.scene).toEqual(start);
    expect(built.undo()).toBe(false);
    // A new edit after undoing drops what could have been redone.
    expect(built.canRedo).toBe(true);
    built.addParticle(defaultParticle());
    expect(built.canRedo).toBe(false);
    // Another scene starts a fresh history.
    built.replace(emptyScene());
    expect(built.canUndo).toBe(false);
  });

  it("marks a zero dt and an edge index that does not exist", () => {
    const ed = example();
    ed.setField("integrator.dt", "0");
    expect(ed.message("integrator.dt")).toMatch(/greater than 0/);
    ed.setField("integrator.dt", "0.01");
    ed.setField("edges.0.j", "5");
    expect(ed.message("edges.0.j")).toBe("there is no particle 5: the scene has 2 particles (0..1)");
    ed.setField("edges.0.j", "0");
    expect(ed.message("edges.0.j")).toBe("an edge needs two different particles, both ends are 0");
    expect(ed.valid).toBe(false);
  });

  it("deleting a particle removes its edges and their springs and renumbers the rest", () => {
    const ed = example();
    ed.addParticle(defaultParticle(0, 3)); // 2
    ed.addEdge(1, 2); // edge 1
    const s = ed.addForce("springforce", { edge: 1, k: 2, l0: 1 });
    ed.addForce("gravitationalforce", { i: 0, j: 2, G: 1 });
    ed.addForce("gravitationalforce", { i: 1, j: 2, G: 1 });
    expect(s).toBe(1);
    const removed = ed.deleteParticle(0);
    // Edge 0 (0-1) with its spring, and the gravity between 0 and 2.
    expect(removed).toEqual({ edges: 1, forces: 2 });
    expect(describeRemoval("particle 0", removed)).toBe("Deleted particle 0, with the 1 edge and 2 forces that used it.");
    expect(describeRemoval("edge 3", { edges: 0, forces: 0 })).toBe("Deleted edge 3.");
    const sc = ed.scene;
    expect(sc.particles.map((p) => p.py)).toEqual([0, 3]);
    expect(sc.edges).toEqual([{ i: 0, j: 1, radius: 0.015 }]);
    expect(sc.forces).toEqual([
      { type: "springforce", edge: 0, k: 2, l0: 1, b: 0 },
      { type: "gravitationalforce", i: 0, j: 1, G: 1 },
    ]);
    expect(ed.valid).toBe(true);
  });

  it("a deleted particle's cross-field errors go away; a dangling index is reported", () => {
    const ed = example();
    ed.scene.edges.push({ i: 0, j: 7, radius: 0.1 });
    ed.deleteEdge(0);
    expect(ed.scene.forces).toEqual([]);
    expect(ed.message("edges.0.j")).toMatch(/no particle 7/);
  });

  it("moves a particle, sets its velocity, and adds a spring at rest length", () => {
    const ed = example();
    ed.moveParticle(1, 2, 0);
    ed.setVelocity(1, 0.5, -1);
    expect(ed.scene.particles[1]).toMatchObject({ px: 2, py: 0, vx: 0.5, vy: -1 });
    const i = ed.addParticle(defaultParticle(2, 3));
    const f = ed.addSpring(1, i);
    expect(ed.scene.edges.at(-1)).toEqual({ i: 1, j: 2, radius: 0.015 });
    expect(ed.scene.forces[f]).toEqual({ type: "springforce", edge: 1, k: 1, l0: 3, b: 0 });
  });

  it("collision settings appear with the original's defaults and are validated", () => {
    const ed = example();
    ed.setChoice("collision.type", "hybrid");
    expect(ed.scene.collision).toEqual({ type: "hybrid", COR: 1, k: 10, thickness: 0.1, maxiters: 10 });
    ed.setField("collision.COR", "1.2");
    expect(ed.message("collision.COR")).toBe("must be between 0 and 1, got 1.2");
    ed.setChoice("collision.type", "none");
    expect(ed.scene.collision).toBeNull();
    expect(ed.valid).toBe(true);
  });

  it("a new force gets its declared defaults", () => {
    const ed = example();
    const k = ed.addForce("springforce");
    expect(ed.scene.forces[k]).toEqual({ type: "springforce", edge: 0, k: 0, l0: 0, b: 0 });
  });

  it("shows the server's problems at their fields until the next edit", () => {
    const ed = example();
    ed.setServerErrors(new Map([["particles.1.radius", "radius must be >= 0"]]));
    expect(ed.message("particles.1.radius")).toBe("radius must be >= 0");
    expect(ed.valid).toBe(true); // still sendable once fixed elsewhere
    ed.setField("particles.1.radius", "0.5");
    expect(ed.message("particles.1.radius")).toBeNull();
  });

  it("notifies listeners, saying whether the lists changed", () => {
    const ed = example();
    const seen: boolean[] = [];
    ed.onChange((structural) => seen.push(structural));
    ed.setField("particles.0.px", "1");
    ed.addHalfplane();
    ed.deleteHalfplane(0);
    expect(seen).toEqual([false, true, true]);
  });
});
