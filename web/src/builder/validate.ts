/**
 * Per-field validation of the scene builder: every field is checked as it is
 * typed, and a bad value gets a message at the field. The rules are the core's
 * (`fosssim.scene.check` and the forces' Param rules); the server checks again
 * on load, and its problems are shown at the fields too (`problemPath`).
 */

import type { ParamInfo, Problem, Scene } from "../protocol";

export type FieldKind = ParamInfo["kind"];
/** The force parameters' rules, and [0, 1] for the coefficient of restitution. */
export type FieldRule = ParamInfo["rule"] | "unit_interval";

export interface FieldSpec {
  kind: FieldKind;
  rule: FieldRule;
}

export interface Counts {
  particle: number;
  edge: number;
}

export type Parsed = { ok: true; value: number | boolean } | { ok: false; message: string };

const RULE_TEXT: Record<FieldRule, string> = {
  any: "",
  positive: "must be greater than 0",
  nonnegative: "must be 0 or more",
  below_one: "must be less than 1",
  unit_interval: "must be between 0 and 1",
};

function ruleOk(rule: FieldRule, v: number): boolean {
  switch (rule) {
    case "positive":
      return v > 0;
    case "nonnegative":
      return v >= 0;
    case "below_one":
      return v < 1;
    case "unit_interval":
      return v >= 0 && v <= 1;
    default:
      return true;
  }
}

/** A number as a person types it: "1", "-4", "2.5e-3", " 3 ". Not "", "1,5", "0x10", "1 2". */
export function parseNumber(text: string): number | null {
  const t = text.trim();
  if (!/^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/.test(t)) return null;
  const v = Number(t);
  return Number.isFinite(v) ? v : null;
}

/** Check one field's text against its kind and rule; indices against the scene's counts. */
export function parseField(text: string, spec: FieldSpec, counts: Counts): Parsed {
  if (spec.kind === "bool") {
    const t = text.trim().toLowerCase();
    if (["true", "1", "yes", "on"].includes(t)) return { ok: true, value: true };
    if (["false", "0", "no", "off"].includes(t)) return { ok: true, value: false };
    return { ok: false, message: `expected yes or no, got "${text}"` };
  }
  if (text.trim() === "") return { ok: false, message: "required: enter a number" };
  const v = parseNumber(text);
  if (v === null) return { ok: false, message: `"${text.trim()}" is not a number` };
  if (spec.kind !== "float" && !Number.isInteger(v)) return { ok: false, message: `expected a whole number, got ${v}` };
  if (spec.kind === "particle" || spec.kind === "edge") {
    const count = counts[spec.kind];
    if (v < 0 || v >= count) {
      const range = count > 0 ? ` (0..${count - 1})` : "";
      return { ok: false, message: `there is no ${spec.kind} ${v}: the scene has ${count} ${spec.kind}s${range}` };
    }
    return { ok: true, value: v };
  }
  if (!ruleOk(spec.rule, v)) return { ok: false, message: `${RULE_TEXT[spec.rule]}, got ${v}` };
  return { ok: true, value: v };
}

/** The fields of the scene's fixed elements, by field name. */
export const PARTICLE_FIELDS: Record<string, FieldSpec> = {
  px: { kind: "float", rule: "any" },
  py: { kind: "float", rule: "any" },
  vx: { kind: "float", rule: "any" },
  vy: { kind: "float", rule: "any" },
  m: { kind: "float", rule: "positive" },
  radius: { kind: "float", rule: "nonnegative" },
  fixed: { kind: "bool", rule: "any" },
};

export const EDGE_FIELDS: Record<string, FieldSpec> = {
  i: { kind: "particle", rule: "any" },
  j: { kind: "particle", rule: "any" },
  radius: { kind: "float", rule: "nonnegative" },
};

export const HALFPLANE_FIELDS: Record<string, FieldSpec> = {
  px: { kind: "float", rule: "any" },
  py: { kind: "float", rule: "any" },
  nx: { kind: "float", rule: "any" },
  ny: { kind: "float", rule: "any" },
};

export const SIMULATION_FIELDS: Record<string, FieldSpec> = {
  "integrator.dt": { kind: "float", rule: "positive" },
  duration: { kind: "float", rule: "nonnegative" },
  "collision.COR": { kind: "float", rule: "unit_interval" },
  "collision.k": { kind: "float", rule: "nonnegative" },
  "collision.thickness": { kind: "float", rule: "nonnegative" },
  "collision.maxiters": { kind: "int", rule: "nonnegative" },
};

/**
 * The builder's field path of a problem the server reported, e.g.
 * `particles.3.m`, `forces.2.k` (the server names forces by type and index
 * among that type), `integrator.dt`; null when it names no field.
 */
export function problemPath(problem: Problem, scene: Scene): string | null {
  const { kind, index, attribute } = problem;
  if (attribute === null) return null;
  const lists: Record<string, string> = { particle: "particles", edge: "edges", halfplane: "halfplanes" };
  if (kind in lists && index !== null) return `${lists[kind]}.${index}.${attribute}`;
  if (kind === "integrator") return `integrator.${attribute}`;
  if (kind === "duration") return "duration";
  if (kind === "collision") return `collision.${attribute}`;
  if (index !== null) {
    let seen = 0;
    for (let k = 0; k < scene.forces.length; k++) {
      if (scene.forces[k]!.type !== kind) continue;
      if (seen === index) return `forces.${k}.${attribute}`;
      seen++;
    }
  }
  return null;
}
