import { describe, expect, it } from "vitest";
import { parseField, parseNumber, problemPath } from "../src/builder/validate";
import { emptyScene } from "../src/builder/model";

const counts = { particle: 2, edge: 1 };

describe("parseNumber", () => {
  it("reads numbers as people type them", () => {
    expect(["1", "-4", " 2.5 ", "1e-3", ".5", "+3", "4."].map(parseNumber)).toEqual([1, -4, 2.5, 0.001, 0.5, 3, 4]);
  });
  it("refuses anything else", () => {
    for (const t of ["", " ", "abc", "1,5", "0x10", "1 2", "--1", "1e", "Infinity", "NaN", "1e999"]) expect(parseNumber(t)).toBeNull();
  });
});

describe("parseField", () => {
  it("says a blank field needs a number", () => {
    expect(parseField("  ", { kind: "float", rule: "any" }, counts)).toEqual({ ok: false, message: "required: enter a number" });
  });
  it("says what is not a number", () => {
    expect(parseField("abc", { kind: "float", rule: "any" }, counts)).toEqual({ ok: false, message: '"abc" is not a number' });
  });
  it("refuses a negative mass and a zero dt (rule positive)", () => {
    expect(parseField("-1", { kind: "float", rule: "positive" }, counts)).toEqual({ ok: false, message: "must be greater than 0, got -1" });
    expect(parseField("0", { kind: "float", rule: "positive" }, counts)).toEqual({ ok: false, message: "must be greater than 0, got 0" });
  });
  it("refuses an index that does not exist, naming the range", () => {
    expect(parseField("2", { kind: "particle", rule: "any" }, counts)).toEqual({ ok: false, message: "there is no particle 2: the scene has 2 particles (0..1)" });
    expect(parseField("0", { kind: "edge", rule: "any" }, { particle: 2, edge: 0 })).toEqual({ ok: false, message: "there is no edge 0: the scene has 0 edges" });
    expect(parseField("1.5", { kind: "particle", rule: "any" }, counts)).toEqual({ ok: false, message: "expected a whole number, got 1.5" });
  });
  it("accepts good values", () => {
    expect(parseField("1", { kind: "particle", rule: "any" }, counts)).toEqual({ ok: true, value: 1 });
    expect(parseField("0", { kind: "float", rule: "nonnegative" }, counts)).toEqual({ ok: true, value: 0 });
    expect(parseField("0.99", { kind: "float", rule: "below_one" }, counts)).toEqual({ ok: true, value: 0.99 });
    expect(parseField("true", { kind: "bool", rule: "any" }, counts)).toEqual({ ok: true, value: true });
    expect(parseField("1", { kind: "float", rule: "unit_interval" }, counts)).toEqual({ ok: true, value: 1 });
    expect(parseField("1.5", { kind: "float", rule: "unit_interval" }, counts)).toEqual({ ok: false, message: "must be between 0 and 1, got 1.5" });
  });
});

describe("problemPath", () => {
  it("maps the server's problems to the builder's fields", () => {
    const scene = emptyScene();
    scene.forces = [{ type: "simplegravity" }, { type: "springforce" }, { type: "springforce" }];
    const p = (kind: string, index: number | null, attribute: string | null) => problemPath({ kind, index, attribute, message: "", line: null }, scene);
    expect(p("particle", 3, "m")).toBe("particles.3.m");
    expect(p("integrator", null, "dt")).toBe("integrator.dt");
    expect(p("duration", null, "time")).toBe("duration");
    expect(p("collision", null, "COR")).toBe("collision.COR");
    expect(p("springforce", 1, "k")).toBe("forces.2.k");
    expect(p("springforce", 5, "k")).toBeNull();
    expect(p("scene", null, null)).toBeNull();
  });
});
