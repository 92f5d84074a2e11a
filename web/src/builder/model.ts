/**
 * The scene being edited: the last values typed into each field, which of
 * them are wrong and why, and the edits the forms and the canvas make
 * (add, move, delete particles; edges, springs, halfplanes, forces).
 *
 * A bad field never reaches the scene: the scene keeps the field's last good
 * value, the field keeps the text and a message, and `validScene()` is null
 * until every field is good again, so the player keeps the last valid scene.
 */

import type { ForceSpec, ForceType, Particle, Scene } from "../protocol";
import { EDGE_FIELDS, HALFPLANE_FIELDS, PARTICLE_FIELDS, SIMULATION_FIELDS, parseField, type Counts, type FieldSpec } from "./validate";

export interface FieldError {
  text: string;
  message: string;
}

export function emptyScene(): Scene {
  return {
    description: "",
    simtype: "particle-system",
    duration: 10,
    integrator: { type: "symplectic-euler", dt: 0.01 },
    maxsimfreq: 100,
    viewport: null,
    backgroundcolor: null,
    particles: [],
    edges: [],
    halfplanes: [],
    forces: [],
    collision: null,
    collisiondetection: "allpairs",
    particlecolors: [],
    edgecolors: [],
    halfplanecolors: [],
    particlepaths: [],
    tags: [],
  };
}

export function defaultParticle(px = 0, py = 0): Particle {
  return { m: 1, px, py, vx: 0, vy: 0, fixed: false, radius: 0.1 };
}

type Listener = (structural: boolean) => void;

/** What a deletion took with it: edges (of a deleted particle) and forces (on either). */
export interface Removed {
  edges: number;
  forces: number;
}

/** "Deleted particle 3, with the 2 edges and 2 forces that used it." */
export function describeRemoval(what: string, r: Removed): string {
  const parts: string[] = [];
  if (r.edges > 0) parts.push(`${r.edges} edge${r.edges === 1 ? "" : "s"}`);
  if (r.forces > 0) parts.push(`${r.forces} force${r.forces === 1 ? "" : "s"}`);
  return parts.length ? `Deleted ${what}, with the ${parts.join(" and ")} that used it.` : `Deleted ${what}.`;
}

/** A scene as it was, with the text of its bad fields. */
interface Snapshot {
  scene: Scene;
  errors: Map<string, FieldError>;
}
/** Undo steps kept. */
const HISTORY_KEPT = 200;
/** Edits of one field (or one drag) this close together (ms) are undone as one. */
const COALESCE_MS = 1500;

export type CollisionField = "COR" | "k" | "thickness" | "maxiters";
const ALL_COLLISION_FIELDS: readonly CollisionField[] = ["COR", "k", "thickness", "maxiters"];
/** Which settings each collision type reads: COR for impulses, k and thickness for the penalty force. */
const COLLISION_FIELDS: Record<string, CollisionField[]> = {
  none: [],
  simple: ["COR"],
  "continuous-time": ["COR"],
  penalty: ["k", "thickness"],
  hybrid: ["COR", "k", "thickness", "maxiters"],
};

export class SceneEditor {
  scene: Scene;
  /** Field path ("particles.3.m") -> the bad text and why. */
  readonly errors = new Map<string, FieldError>();
  /** Cross-field problems (edge with one particle twice, zero normal), by field path. */
  readonly crossErrors = new Map<string, string>();
  /** Problems the server found in the scene last sent, by field path, until the next edit. */
  readonly serverErrors = new Map<string, string>();
  private readonly listeners: Listener[] = [];

  constructor(
    scene: Scene,
    private forceTypes: ForceType[] = [],
  ) {
    this.scene = { ...emptyScene(), ...structuredClone(scene) };
    this.recheck();
  }

  /** The force types fields are checked against; the scene's forces are checked again. */
  setForceTypes(types: ForceType[]): void {
    this.forceTypes = types;
    this.recheck();
  }

  onChange(listener: Listener): void {
    this.listeners.push(listener);
  }

  private changed(structural: boolean): void {
    this.serverErrors.clear();
    this.recheck();
    for (const l of this.listeners) l(structural);
  }

  // --- undo and redo ----------------------------------------------------------------

  /** Scenes (with their bad fields' text) before each edit, newest last; and those undone. */
  private readonly past: Snapshot[] = [];
  private readonly undone: Snapshot[] = [];
  /** The last checkpoint's key and time: edits of one field or one drag in a row are one step. */
  private lastKey: string | null = null;
  private lastTime = 0;
  /** Inside an edit made of edits (a spring: an edge and a force), only the outer one counts. */
  private nested = 0;

  private snapshot(): Snapshot {
    return { scene: structuredClone(this.scene), errors: new Map(this.errors) };
  }

  /**
   * Remember the scene before an edit. Edits with the same `key` (typing in
   * one field, dragging one particle) within COALESCE_MS of each other are one step.
   */
  private checkpoint(key: string | null): void {
    if (this.nested > 0) return;
    const now = Date.now();
    if (key !== null && key === this.lastKey && now - this.lastTime < COALESCE_MS) {
      this.lastTime = now;
      return;
    }
    this.past.push(this.snapshot());
    if (this.past.length > HISTORY_KEPT) this.past.shift();
    this.undone.length = 0;
    this.lastKey = key;
    this.lastTime = now;
  }

  get canUndo(): boolean {
    return this.past.length > 0;
  }

  get canRedo(): boolean {
    return this.undone.length > 0;
  }

  /** Back to the scene before the last edit; false when there is none. */
  undo(): boolean {
    return this.travel(this.past, this.undone);
  }

  /** Again the edit last undone; false when there is none. */
  redo(): boolean {
    return this.travel(this.undone, this.past);
  }

  private travel(from: Snapshot[], to: Snapshot[]): boolean {
    const target = from.pop();
    if (!target) return false;
    to.push(this.snapshot());
    this.scene = target.scene;
    this.errors.clear();
    for (const [k, v] of target.errors) this.errors.set(k, v);
    this.lastKey = null;
    this.changed(true);
    return true;
  }

  get counts(): Counts {
    return { particle: this.scene.particles.length, edge: this.scene.edges.length };
  }

  forceType(type: string): ForceType | undefined {
    return this.forceTypes.find((f) => f.type === type);
  }

  /** The rule of the field at `path`, or null for a path the builder does not edit. */
  specOf(path: string): FieldSpec | null {
    if (path.startsWith("collision.") && this.scene.collision === null) return null;
    if (path in SIMULATION_FIELDS) return SIMULATION_FIELDS[path]!;
    const [list, index, name] = path.split(".");
    if (name === undefined || index === undefined) return null;
    if (list === "particles") return PARTICLE_FIELDS[name] ?? null;
    if (list === "edges") return EDGE_FIELDS[name] ?? null;
    if (list === "halfplanes") return HALFPLANE_FIELDS[name] ?? null;
    if (list === "forces") {
      const force = this.scene.forces[Number(index)];
      const param = force && this.forceType(force.type)?.params.find((p) => p.name === name);
      return param ? { kind: param.kind, rule: param.rule } : null;
    }
    return null;
  }

  /** The current value of a field as the form shows it: the bad text if it is bad. */
  text(path: string): string {
    const bad = this.errors.get(path);
    if (bad) return bad.text;
    const v = this.value(path);
    return v === undefined ? "" : String(v);
  }

  value(path: string): unknown {
    let node: unknown = this.scene;
    for (const key of path.split(".")) {
      if (node === null || typeof node !== "object") return undefined;
      node = (node as Record<string, unknown>)[key];
    }
    return node;
  }

  /** The message shown at a field, or null when it is fine. */
  message(path: string): string | null {
    return this.errors.get(path)?.message ?? this.crossErrors.get(path) ?? this.serverErrors.get(path) ?? null;
  }

  /** Show the server's problems with the scene at their fields (kept until the next edit). */
  setServerErrors(byPath: Map<string, string>): void {
    this.serverErrors.clear();
    for (const [k, v] of byPath) this.serverErrors.set(k, v);
  }

  /** The scene's description (what should happen), as typed: any text is good. */
  setDescription(text: string): void {
    if (this.scene.description === text) return;
    this.checkpoint("field:description");
    this.scene.description = text;
    this.changed(false);
  }

  /** Type into a field: a good value goes into the scene, a bad one is kept with its message. */
  setField(path: string, text: string): boolean {
    const spec = this.specOf(path);
    if (!spec) throw new Error(`no such field: ${path}`);
    this.checkpoint(`field:${path}`);
    const parsed = parseField(text, spec, this.counts);
    if (!parsed.ok) {
      this.errors.set(path, { text, message: parsed.message });
    } else {
      this.errors.delete(path);
      this.assign(path, parsed.value);
    }
    this.changed(false);
    return parsed.ok;
  }

  /** The collision settings that matter for the scene's collision type (the others are not shown). */
  collisionFields(): CollisionField[] {
    return COLLISION_FIELDS[this.scene.collision?.type ?? "none"] ?? [...ALL_COLLISION_FIELDS];
  }

  /** Set a field that is not typed (selects): integrator type, collision type. */
  setChoice(path: "integrator.type" | "collision.type", value: string): void {
    this.checkpoint(null);
    if (path === "integrator.type") this.scene.integrator.type = value;
    else if (value === "none") {
      this.scene.collision = null;
      this.forgetErrors("collision.");
    }
    else {
      // The original's defaults: hybrid has its own stiffness and thickness.
      const defaults = value === "hybrid" ? { COR: 1, k: 10, thickness: 0.1, maxiters: 10 } : { COR: 1, k: 100, thickness: 0.01, maxiters: 10 };
      this.scene.collision = { ...defaults, ...(this.scene.collision ?? {}), type: value };
      // A bad value in a setting the new type does not use would block the scene, unseen.
      const used = new Set<string>(this.collisionFields());
      for (const f of ALL_COLLISION_FIELDS) if (!used.has(f)) this.forgetErrors(`collision.${f}`);
    }
    this.changed(true);
  }

  private assign(path: string, value: number | boolean): void {
    const keys = path.split(".");
    let node = this.scene as unknown as Record<string, unknown>;
    for (const key of keys.slice(0, -1)) node = node[key] as Record<string, unknown>;
    node[keys[keys.length - 1]!] = value;
  }

  get valid(): boolean {
    return this.errors.size === 0 && this.crossErrors.size === 0;
  }

  /** "particles.3.m: mass must be > 0" for every field marked bad (not counting the server's). */
  problems(): string[] {
    return [
      ...[...this.errors].map(([path, e]) => `${path}: ${e.message}`),
      ...[...this.crossErrors].filter(([path]) => !this.errors.has(path)).map(([path, m]) => `${path}: ${m}`),
    ];
  }

  /**
   * The scene to simulate, or null while any field is bad: the editor's own, not a copy
   * (a 100,000-particle cloth's copy took a second), to be read at once (sent, saved) and
   * not changed or kept: the next edit changes it.
   */
  validScene(): Readonly<Scene> | null {
    return this.valid ? this.scene : null;
  }

  /**
   * Replace the whole scene (opened file, gallery): forgets every bad field.
   * Lists and settings the scene leaves out get the defaults.
   */
  replace(scene: Partial<Scene>): void {
    this.scene = { ...emptyScene(), ...structuredClone(scene) };
    this.errors.clear();
    // Another scene: the edits of the last one cannot be undone into it.
    this.past.length = 0;
    this.undone.length = 0;
    this.lastKey = null;
    this.changed(true);
  }

  // --- index rules across fields --------------------------------------------------

  private recheck(): void {
    this.crossErrors.clear();
    const counts = this.counts;
    const index = (path: string, value: number, kind: "particle" | "edge") => {
      if (this.errors.has(path)) return;
      const r = parseField(String(value), { kind, rule: "any" }, counts);
      if (!r.ok) this.crossErrors.set(path, r.message);
    };
    this.scene.edges.forEach((e, k) => {
      index(`edges.${k}.i`, e.i, "particle");
      index(`edges.${k}.j`, e.j, "particle");
      if (e.i === e.j && !this.crossErrors.has(`edges.${k}.j`)) {
        this.crossErrors.set(`edges.${k}.j`, `an edge needs two different particles, both ends are ${e.i}`);
      }
    });
    this.scene.halfplanes.forEach((h, k) => {
      if (h.nx === 0 && h.ny === 0) this.crossErrors.set(`halfplanes.${k}.nx`, "the normal (nx, ny) must not be zero");
    });
    this.scene.forces.forEach((f, k) => {
      const type = this.forceType(f.type);
      if (!type) return;
      for (const p of type.params) {
        const path = `forces.${k}.${p.name}`;
        if (p.kind === "particle" || p.kind === "edge") index(path, Number(f[p.name]), p.kind);
        if (p.required && f[p.name] === undefined && !this.errors.has(path)) this.crossErrors.set(path, "required: enter a number");
      }
    });
  }

  // --- structural edits -----------------------------------------------------------

  /** Errors of a list are forgotten when its indices shift: the form shows the scene's values again. */
  private forgetErrors(prefix: string): void {
    for (const key of [...this.errors.keys()]) if (key.startsWith(prefix)) this.errors.delete(key);
  }

  addParticle(p: Particle = defaultParticle()): number {
    this.checkpoint(null);
    this.scene.particles.push({ ...p });
    this.changed(true);
    return this.scene.particles.length - 1;
  }

  moveParticle(i: number, px: number, py: number): void {
    const p = this.scene.particles[i];
    if (!p) return;
    this.checkpoint(`move:${i}`);
    p.px = px;
    p.py = py;
    this.errors.delete(`particles.${i}.px`);
    this.errors.delete(`particles.${i}.py`);
    this.changed(false);
  }

  setVelocity(i: number, vx: number, vy: number): void {
    const p = this.scene.particles[i];
    if (!p) return;
    this.checkpoint(`velocity:${i}`);
    p.vx = vx;
    p.vy = vy;
    this.errors.delete(`particles.${i}.vx`);
    this.errors.delete(`particles.${i}.vy`);
    this.changed(false);
  }

  /**
   * Delete particle i: edges and forces that name it go too, and every later
   * index (in edges, forces, colours, paths) moves down by one.
   */
  deleteParticle(i: number): Removed {
    const s = this.scene;
    if (i < 0 || i >= s.particles.length) return { edges: 0, forces: 0 };
    this.checkpoint(null);
    const forcesBefore = s.forces.length;
    s.particles.splice(i, 1);
    const goneEdges: number[] = [];
    s.edges.forEach((e, k) => {
      if (e.i === i || e.j === i) goneEdges.push(k);
    });
    for (const k of goneEdges.reverse()) this.removeEdge(k);
    s.edges.forEach((e) => {
      if (e.i > i) e.i--;
      if (e.j > i) e.j--;
    });
    s.forces = s.forces.filter((f) => !this.names(f, "particle", i));
    s.forces.forEach((f) => this.shift(f, "particle", i));
    const shiftList = <T extends { i: number }>(list: T[]) => list.filter((c) => c.i !== i).map((c) => (c.i > i ? { ...c, i: c.i - 1 } : c));
    s.particlecolors = shiftList(s.particlecolors);
    s.particlepaths = shiftList(s.particlepaths);
    this.forgetErrors("particles.");
    this.forgetErrors("edges.");
    this.forgetErrors("forces.");
    this.changed(true);
    return { edges: goneEdges.length, forces: forcesBefore - s.forces.length };
  }

  addEdge(i: number, j: number, radius = 0.015): number {
    this.checkpoint(null);
    this.scene.edges.push({ i, j, radius });
    this.changed(true);
    return this.scene.edges.length - 1;
  }

  deleteEdge(k: number): Removed {
    if (k < 0 || k >= this.scene.edges.length) return { edges: 0, forces: 0 };
    this.checkpoint(null);
    const forcesBefore = this.scene.forces.length;
    this.removeEdge(k);
    this.forgetErrors("edges.");
    this.forgetErrors("forces.");
    this.changed(true);
    return { edges: 0, forces: forcesBefore - this.scene.forces.length };
  }

  /** Remove edge k, the forces acting along it and its colour; later edge indices move down. */
  private removeEdge(k: number): void {
    const s = this.scene;
    s.edges.splice(k, 1);
    s.forces = s.forces.filter((f) => !this.names(f, "edge", k));
    s.forces.forEach((f) => this.shift(f, "edge", k));
    s.edgecolors = s.edgecolors.filter((c) => c.i !== k).map((c) => (c.i > k ? { ...c, i: c.i - 1 } : c));
  }

  /** Whether force f has a parameter of `kind` equal to `index`. */
  private names(f: ForceSpec, kind: "particle" | "edge", index: number): boolean {
    const type = this.forceType(f.type);
    return !!type?.params.some((p) => p.kind === kind && Number(f[p.name]) === index);
  }

  private shift(f: ForceSpec, kind: "particle" | "edge", removed: number): void {
    const type = this.forceType(f.type);
    for (const p of type?.params ?? []) {
      if (p.kind === kind && typeof f[p.name] === "number" && (f[p.name] as number) > removed) f[p.name] = (f[p.name] as number) - 1;
    }
  }

  /** Add a spring between particles i and j at rest at their current distance (k = 1, b = 0). */
  addSpring(i: number, j: number, k = 1): number {
    const a = this.scene.particles[i]!;
    const b = this.scene.particles[j]!;
    this.checkpoint(null);
    this.nested++;
    try {
      const edge = this.addEdge(i, j);
      const l0 = Math.hypot(b.px - a.px, b.py - a.py);
      return this.addForce("springforce", { edge, k, l0: Number(l0.toPrecision(6)), b: 0 });
    } finally {
      this.nested--;
    }
  }

  addHalfplane(px = 0, py = 0, nx = 0, ny = 1): number {
    this.checkpoint(null);
    this.scene.halfplanes.push({ px, py, nx, ny });
    this.changed(true);
    return this.scene.halfplanes.length - 1;
  }

  deleteHalfplane(k: number): void {
    const s = this.scene;
    if (k < 0 || k >= s.halfplanes.length) return;
    this.checkpoint(null);
    s.halfplanes.splice(k, 1);
    s.halfplanecolors = s.halfplanecolors.filter((c) => c.i !== k).map((c) => (c.i > k ? { ...c, i: c.i - 1 } : c));
    this.forgetErrors("halfplanes.");
    this.changed(true);
  }

  /**
   * Add a force of `type` with its declared defaults. A required parameter
   * without a value starts at 0, except particle indices, which name different
   * particles in turn (0, 1, 2...: a force between a particle and itself is
   * refused), and a rest length `l0`, which starts at the distance between the
   * first two particles named.
   */
  addForce(type: string, values: Record<string, number | boolean> = {}): number {
    this.checkpoint(null);
    const desc = this.forceType(type);
    const force: ForceSpec = { type };
    const n = this.scene.particles.length;
    const named: number[] = [];
    for (const p of desc?.params ?? []) {
      if (p.name in values) force[p.name] = values[p.name];
      else if (p.default !== null) force[p.name] = p.default;
      else if (p.kind === "particle") force[p.name] = Math.min(named.length, Math.max(0, n - 1));
      else force[p.name] = p.kind === "bool" ? false : 0;
      if (p.kind === "particle") named.push(Number(force[p.name]));
    }
    const [a, b] = [this.scene.particles[named[0] ?? -1], this.scene.particles[named[1] ?? -1]];
    if ("l0" in force && !("l0" in values) && force.l0 === 0 && a && b && named[0] !== named[1]) {
      force.l0 = Number(Math.hypot(b.px - a.px, b.py - a.py).toPrecision(6));
    }
    for (const [k, v] of Object.entries(values)) if (!(k in force)) force[k] = v;
    this.scene.forces.push(force);
    this.changed(true);
    return this.scene.forces.length - 1;
  }

  /**
   * Append another scene's particles, edges, forces, colours and paths (an
   * elastic body from the mesher), their indices moved past this scene's.
   * Into an empty scene the body also brings its settings (integrator, time
   * step, duration); the view is fitted to the particles. With `gravity`, a simplegravity force of
   * (0, -9.81) is added unless the scene has one. Returns the first new particle.
   */
  appendScene(body: Scene, gravity = false): number {
    this.checkpoint(null);
    const s = this.scene;
    const dp = s.particles.length;
    const de = s.edges.length;
    if (dp === 0) {
      s.integrator = { ...body.integrator };
      s.duration = body.duration;
      if (!s.description) s.description = body.description;
    }
    s.particles.push(...body.particles.map((p) => ({ ...p })));
    s.edges.push(...body.edges.map((e) => ({ ...e, i: e.i + dp, j: e.j + dp })));
    for (const f of body.forces) {
      const moved: ForceSpec = { ...f };
      for (const p of this.forceType(f.type)?.params ?? []) {
        const v = moved[p.name];
        if (typeof v !== "number") continue;
        if (p.kind === "particle") moved[p.name] = v + dp;
        else if (p.kind === "edge") moved[p.name] = v + de;
      }
      s.forces.push(moved);
    }
    s.particlecolors.push(...body.particlecolors.map((c) => ({ ...c, i: c.i + dp })));
    s.edgecolors.push(...body.edgecolors.map((c) => ({ ...c, i: c.i + de })));
    s.particlepaths.push(...body.particlepaths.map((c) => ({ ...c, i: c.i + dp })));
    if (gravity && !s.forces.some((f) => f.type === "simplegravity")) s.forces.push({ type: "simplegravity", fx: 0, fy: -9.81 });
    this.changed(true);
    return dp;
  }

  deleteForce(k: number): void {
    if (k < 0 || k >= this.scene.forces.length) return;
    this.checkpoint(null);
    this.scene.forces.splice(k, 1);
    this.forgetErrors("forces.");
    this.changed(true);
  }
}
