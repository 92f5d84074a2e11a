/**
 * The rigid-body scene being edited, as the JSON the server reads
 * (`fosssim.kinds.rigid.RigidScene`), and every edit the builder makes to it:
 * bodies from boxes, regular polygons and clicked points (always stored clockwise,
 * as the course's bodies must be), springs between bodies or to the world, and
 * the checks of each field before anything is sent. Pure functions: no DOM.
 *
 * Units: metres, kilograms (per vertex), seconds, radians.
 */

export type Point = [number, number];

export interface RigidVertex { x: number; y: number; m: number }
export interface RigidBody { vertices: number[]; vx: number; vy: number; omega: number; r: number; fixed: boolean }
/** i or j = -1: that end is the world point (pix, piy) / (pjx, pjy); else a body-space offset. */
export interface RigidSpring { i: number; pix: number; piy: number; j: number; pjx: number; pjy: number; k: number; l0: number }
export interface RigidGravity { fx: number; fy: number }
export interface RigidWind { beta: number; fx: number; fy: number; pointsperedge: number }
export const RESPONSES = ["lcp", "velocity-projection", "gr-lcp", "gr-velocity-projection"] as const;
export type Response = (typeof RESPONSES)[number];
export interface RigidCollision { detection: "all-pairs"; response: Response }
export const INTEGRATORS = ["explicit-euler", "symplectic-euler"] as const;

export interface RigidSceneJSON {
  simtype: "rigid-body";
  description: string;
  duration: number;
  integrator: (typeof INTEGRATORS)[number];
  dt: number;
  vertices: RigidVertex[];
  bodies: RigidBody[];
  gravity: RigidGravity[];
  springs: RigidSpring[];
  winds: RigidWind[];
  collision: RigidCollision | null;
  [extra: string]: unknown;
}

export function emptyRigidScene(): RigidSceneJSON {
  return {
    simtype: "rigid-body", description: "A rigid-body scene built in the page", duration: 10,
    integrator: "symplectic-euler", dt: 0.002, vertices: [], bodies: [], gravity: [{ fx: 0, fy: -9.81 }],
    springs: [], winds: [], collision: { detection: "all-pairs", response: "lcp" },
  };
}

export function cloneScene(s: RigidSceneJSON): RigidSceneJSON {
  return JSON.parse(JSON.stringify(s)) as RigidSceneJSON;
}

// --- geometry ----------------------------------------------------------------------

/** Twice the signed area (shoelace, y up): > 0 counter-clockwise, < 0 clockwise. */
export function signedArea2(points: Point[]): number {
  let a = 0;
  for (let i = 0; i < points.length; i++) {
    const [x0, y0] = points[i]!;
    const [x1, y1] = points[(i + 1) % points.length]!;
    a += x0 * y1 - x1 * y0;
  }
  return a;
}

/** The points in clockwise order: reversed when they run counter-clockwise. */
export function clockwise(points: Point[]): Point[] {
  return signedArea2(points) > 0 ? [...points].reverse() : [...points];
}

/** The corners of the box spanned by two opposite corners, clockwise from the top-left. */
export function boxPoints(a: Point, b: Point): Point[] {
  const x0 = Math.min(a[0], b[0]), x1 = Math.max(a[0], b[0]);
  const y0 = Math.min(a[1], b[1]), y1 = Math.max(a[1], b[1]);
  return [[x0, y1], [x1, y1], [x1, y0], [x0, y0]];
}

/** A regular polygon of `n` sides inscribed in a circle of `radius` about `centre`, clockwise,
 * a vertex straight up when n is odd, a flat top when even. */
export function regularPolygon(centre: Point, n: number, radius: number): Point[] {
  const out: Point[] = [];
  const start = Math.PI / 2 + (n % 2 === 0 ? Math.PI / n : 0);
  for (let k = 0; k < n; k++) {
    const a = start - (2 * Math.PI * k) / n; // decreasing angle: clockwise
    out.push([centre[0] + radius * Math.cos(a), centre[1] + radius * Math.sin(a)]);
  }
  return out;
}

/** Body `b`'s vertices as the scene places them (t = 0). */
export function bodyPoints(s: RigidSceneJSON, b: number): Point[] {
  return s.bodies[b]!.vertices.map((i) => [s.vertices[i]!.x, s.vertices[i]!.y] as Point);
}

/** Body `b`'s mass (kg) and centre of mass at t = 0, as the course computes them. */
export function centreOfMass(s: RigidSceneJSON, b: number): { mass: number; x: number; y: number } {
  let m = 0, x = 0, y = 0;
  for (const i of s.bodies[b]!.vertices) {
    const v = s.vertices[i]!;
    m += v.m;
    x += v.m * v.x;
    y += v.m * v.y;
  }
  return { mass: m, x: m > 0 ? x / m : NaN, y: m > 0 ? y / m : NaN };
}

/** Whether (x, y) is inside the polygon (even-odd rule) or within `margin` of its outline. */
export function pointInPolygon(points: Point[], x: number, y: number, margin = 0): boolean {
  let inside = false;
  for (let i = 0, j = points.length - 1; i < points.length; j = i++) {
    const [xi, yi] = points[i]!;
    const [xj, yj] = points[j]!;
    if ((yi > y) !== (yj > y) && x < ((xj - xi) * (y - yi)) / (yj - yi) + xi) inside = !inside;
  }
  if (inside || margin <= 0) return inside;
  for (let i = 0; i < points.length; i++) {
    if (segmentDistance(points[i]!, points[(i + 1) % points.length]!, [x, y]) <= margin) return true;
  }
  return false;
}

export function segmentDistance(a: Point, b: Point, p: Point): number {
  const ex = b[0] - a[0], ey = b[1] - a[1];
  const ee = ex * ex + ey * ey;
  const t = ee > 0 ? Math.max(0, Math.min(1, ((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / ee)) : 0;
  return Math.hypot(p[0] - a[0] - t * ex, p[1] - a[1] - t * ey);
}

/** What drawing and hit tests need of a body: vertices in body space (offsets from the centre
 * of mass at theta = 0), mass (kg), collision radius (m), fixed. */
export interface BodyGeometry { vertices: Point[]; mass: number; r: number; fixed: boolean }

/** Every body's geometry, computed from the scene as the course does (X = sum m x / M). */
export function bodyGeometry(s: RigidSceneJSON): BodyGeometry[] {
  return s.bodies.map((body, b) => {
    const c = centreOfMass(s, b);
    return {
      vertices: bodyPoints(s, b).map(([x, y]) => [x - c.x, y - c.y] as Point),
      mass: c.mass, r: body.r, fixed: body.fixed,
    };
  });
}

/** A body's pose: centre of mass and angle. */
export interface Pose { x: number; y: number; theta: number }

/** World point -> the body-space offset from the centre of mass at theta = 0 (a spring's end). */
export function toBodySpace(pose: Pose, p: Point): Point {
  const c = Math.cos(pose.theta), s = Math.sin(pose.theta);
  const dx = p[0] - pose.x, dy = p[1] - pose.y;
  return [c * dx + s * dy, -s * dx + c * dy];
}

/** Body-space offset -> world point. */
export function toWorld(pose: Pose, b: Point): Point {
  const c = Math.cos(pose.theta), s = Math.sin(pose.theta);
  return [pose.x + c * b[0] - s * b[1], pose.y + s * b[0] + c * b[1]];
}

/** The poses of every body at t = 0 (theta = 0). */
export function initialPoses(s: RigidSceneJSON): Pose[] {
  return s.bodies.map((_, b) => {
    const c = centreOfMass(s, b);
    return { x: c.x, y: c.y, theta: 0 };
  });
}

/** The two world ends of spring `k` with the bodies at `poses`. */
export function springEnds(s: RigidSceneJSON, k: number, poses: Pose[]): [Point, Point] {
  const sp = s.springs[k]!;
  const end = (body: number, x: number, y: number): Point =>
    body < 0 || !poses[body] ? [x, y] : toWorld(poses[body]!, [x, y]);
  return [end(sp.i, sp.pix, sp.piy), end(sp.j, sp.pjx, sp.pjy)];
}

/** A box holding every body at t = 0 whatever its angle (its centre of mass, the reach of its
 * farthest vertex and its radius) and the world spring anchors; null when empty. */
export function bounds(s: RigidSceneJSON): { x0: number; y0: number; x1: number; y1: number } | null {
  const xs: number[] = [], ys: number[] = [];
  s.bodies.forEach((b, k) => {
    const c = centreOfMass(s, k);
    if (!Number.isFinite(c.x)) return;
    const reach = b.r + Math.max(0, ...b.vertices.map((i) => Math.hypot(s.vertices[i]!.x - c.x, s.vertices[i]!.y - c.y)));
    xs.push(c.x - reach, c.x + reach);
    ys.push(c.y - reach, c.y + reach);
  });
  for (const sp of s.springs) {
    if (sp.i < 0) { xs.push(sp.pix); ys.push(sp.piy); }
    if (sp.j < 0) { xs.push(sp.pjx); ys.push(sp.pjy); }
  }
  if (xs.length === 0) return null;
  return { x0: Math.min(...xs), y0: Math.min(...ys), x1: Math.max(...xs), y1: Math.max(...ys) };
}

// --- edits ---------------------------------------------------------------------------

export interface NewBody { m: number; r: number; fixed: boolean; vx?: number; vy?: number; omega?: number }

/** Append a body of `points` (reordered clockwise), each vertex of mass `m`; its index. */
export function addBody(s: RigidSceneJSON, points: Point[], opts: NewBody): number {
  const start = s.vertices.length;
  for (const [x, y] of clockwise(points)) s.vertices.push({ x, y, m: opts.m });
  s.bodies.push({
    vertices: points.map((_, k) => start + k), vx: opts.vx ?? 0, vy: opts.vy ?? 0,
    omega: opts.omega ?? 0, r: opts.r, fixed: opts.fixed,
  });
  return s.bodies.length - 1;
}

/** Remove body `b`, its vertices (others renumbered) and the springs that held it. */
export function removeBody(s: RigidSceneJSON, b: number): void {
  const gone = new Set(s.bodies[b]!.vertices);
  const renumber = new Map<number, number>();
  const kept: RigidVertex[] = [];
  s.vertices.forEach((v, i) => {
    if (gone.has(i)) return;
    renumber.set(i, kept.length);
    kept.push(v);
  });
  s.vertices = kept;
  s.bodies.splice(b, 1);
  for (const body of s.bodies) body.vertices = body.vertices.map((i) => renumber.get(i)!);
  s.springs = s.springs
    .filter((sp) => sp.i !== b && sp.j !== b)
    .map((sp) => ({ ...sp, i: sp.i > b ? sp.i - 1 : sp.i, j: sp.j > b ? sp.j - 1 : sp.j }));
}

/** Move body `b`'s vertices by (dx, dy). */
export function translateBody(s: RigidSceneJSON, b: number, dx: number, dy: number): void {
  for (const i of s.bodies[b]!.vertices) {
    s.vertices[i]!.x += dx;
    s.vertices[i]!.y += dy;
  }
}

/** A spring from `a` to `c`, each a body (with its pose now) or the world (body -1).
 * Rest length `l0`, or the present distance when null. */
export function addSpring(s: RigidSceneJSON, a: { body: number; at: Point }, c: { body: number; at: Point },
  poses: Pose[], k: number, l0: number | null): number {
  const end = (e: { body: number; at: Point }): Point => (e.body < 0 ? e.at : toBodySpace(poses[e.body]!, e.at));
  const [pix, piy] = end(a);
  const [pjx, pjy] = end(c);
  const length = Math.hypot(c.at[0] - a.at[0], c.at[1] - a.at[1]);
  s.springs.push({ i: a.body, pix, piy, j: c.body, pjx, pjy, k, l0: l0 ?? length });
  return s.springs.length - 1;
}

// --- checks ----------------------------------------------------------------------------

export type Rule = "positive" | "nonnegative" | "any" | "count2" | "text";

/** The rule of each editable field (the spec's: dt, duration, m, r > 0; k, l0, beta >= 0;
 * points per edge an integer >= 2). */
export const FIELD_RULES: Record<string, Rule> = {
  duration: "positive", dt: "positive", description: "text",
  "body.m": "positive", "body.r": "positive", "body.vx": "any", "body.vy": "any", "body.omega": "any",
  "spring.k": "nonnegative", "spring.l0": "nonnegative",
  "gravity.fx": "any", "gravity.fy": "any",
  "wind.beta": "nonnegative", "wind.fx": "any", "wind.fy": "any", "wind.pointsperedge": "count2",
  "new.m": "positive", "new.r": "positive", "new.sides": "count2", "new.radius": "positive",
  "new.k": "nonnegative", "new.l0": "nonnegative", "new.box.w": "positive", "new.box.h": "positive",
  "new.box.cx": "any", "new.box.cy": "any", "new.poly.cx": "any", "new.poly.cy": "any",
};

/** `text` read as the field's value, or the message saying what was expected. */
export function parseField(field: string, text: string): { value: number | string } | { error: string } {
  const rule = FIELD_RULES[field] ?? "any";
  if (rule === "text") return { value: text };
  const t = text.trim();
  // The course's number syntax: digits, optional sign, point and exponent.
  if (!/^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/.test(t)) {
    return { error: t === "" ? "a number is needed here" : `'${t}' is not a number` };
  }
  const v = Number(t);
  if (!Number.isFinite(v)) return { error: `${t} is too large` };
  if (rule === "positive" && !(v > 0)) return { error: `must be greater than 0 (got ${t})` };
  if (rule === "nonnegative" && !(v >= 0)) return { error: `must be 0 or more (got ${t})` };
  if (rule === "count2" && !(Number.isInteger(v) && v >= 2)) return { error: `must be a whole number, at least 2 (got ${t})` };
  if (field === "new.sides" && v > 64) return { error: `at most 64 sides (got ${t})` };
  return { value: v };
}

/** Problems of the scene as a whole, in words (what the fields cannot say on their own). */
export function sceneProblems(s: RigidSceneJSON): string[] {
  const out: string[] = [];
  if (s.bodies.length === 0) out.push("the scene has no bodies yet: draw a box or a polygon");
  s.bodies.forEach((b, k) => {
    if (b.vertices.length < 2) out.push(`body ${k} has ${b.vertices.length} vertices; at least 2 are needed`);
    const pts = bodyPoints(s, k);
    if (pts.length >= 3 && signedArea2(pts) > 0) out.push(`body ${k}'s vertices run counter-clockwise; they must be clockwise`);
  });
  s.springs.forEach((sp, k) => {
    for (const e of [sp.i, sp.j]) if (e < -1 || e >= s.bodies.length) out.push(`spring ${k} names body ${e}, but the scene has ${s.bodies.length} bodies`);
    if (sp.i === -1 && sp.j === -1) out.push(`spring ${k} joins the world to itself`);
  });
  return out;
}

/** The page's field for a problem the server found (element, index, attribute), or null.
 * Body fields are only shown for the selected body. */
export function problemField(p: { kind: string; index: number | null; attribute: string | null }, selected: number | null): string | null {
  const a = p.attribute;
  switch (p.kind) {
    case "duration": return "duration";
    case "rigidbodyintegrator": return a === "dt" ? "dt" : null;
    case "rigidbodygravityforce": return p.index === 0 && (a === "fx" || a === "fy") ? `gravity.${a}` : null;
    case "rigidbodywindforce":
      return p.index === 0 && (a === "beta" || a === "fx" || a === "fy" || a === "pointsperedge") ? `wind.${a}` : null;
    case "rigidbody":
      return p.index === selected && (a === "r" || a === "vx" || a === "vy" || a === "omega") ? `body.${a}` : null;
    default: return null;
  }
}
