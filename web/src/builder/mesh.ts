/**
 * The scene builder's Mesh form: an elastic body (a triangulated rectangle,
 * disc or polygon of constant strain triangles, or a rod with bending) made by
 * the server's mesher (`POST /api/mesh`) and appended to the scene.
 *
 * Each field is checked as it is typed (message at the field); the server
 * checks again and its problems are shown at their fields too. Nothing is
 * added to the scene unless the server made the body.
 */

import { h } from "../dom";
import { MESH_SIDES, type MeshRequest, type Problem, type Scene } from "../protocol";
import { parseField, parseNumber, type FieldSpec } from "./validate";

export type Shape = MeshRequest["shape"];
type Side = MeshRequest["fixed"][number];

/** A field of the form: its label, hint and rule. */
interface MeshField {
  name: string;
  label: string;
  title: string;
  spec: FieldSpec | "points" | "poisson" | "optional_count";
}

const F = (name: string, label: string, title: string, spec: MeshField["spec"]): MeshField => ({ name, label, title, spec });
const float = (rule: FieldSpec["rule"]): FieldSpec => ({ kind: "float", rule });
const count: FieldSpec = { kind: "int", rule: "positive" };

const SHEET_MATERIAL = [
  F("youngsmodulus", "Young's modulus E", "stiffness, energy per area (>= 0)", float("nonnegative")),
  F("poissonratio", "Poisson ratio ν", "between -1 and 1 (0.3: most solids)", "poisson"),
  F("density", "Density", "mass per area (> 0)", float("positive")),
];
const PLACEMENT = [F("cx", "Offset x", "moves the body by this much in x", float("any")), F("cy", "Offset y", "moves the body by this much in y", float("any"))];

/** The fields of each shape, in the form's order. */
export const SHAPE_FIELDS: Record<Shape, MeshField[]> = {
  rectangle: [
    F("width", "Width", "scene units (> 0)", float("positive")),
    F("height", "Height", "scene units (> 0)", float("positive")),
    F("nx", "Cells across", "whole number >= 1", count),
    F("ny", "Cells up", "whole number >= 1", count),
    ...SHEET_MATERIAL,
    ...PLACEMENT,
  ],
  disc: [F("radius", "Radius", "scene units (> 0)", float("positive")), F("rings", "Rings", "whole number >= 1 (ring k has 6k particles)", count), ...SHEET_MATERIAL, ...PLACEMENT],
  polygon: [
    F("points", "Corners x y; x y; …", "at least 3 corners in order around the polygon, e.g. 0 0; 2 0; 1 1.5", "points"),
    F("spacing", "Spacing", "distance between particles (> 0)", float("positive")),
    ...SHEET_MATERIAL,
    ...PLACEMENT,
  ],
  rod: [
    F("points", "Points x y; x y; …", "the rod's polyline, at least 2 points, e.g. 0 0; 2 0", "points"),
    F("segments", "Segments", "whole number >= 1; empty: one particle per point", "optional_count"),
    F("stretch", "Stretching stiffness", "springs' alpha (>= 0)", float("nonnegative")),
    F("bend", "Bending stiffness", "hinges' alpha (>= 0)", float("nonnegative")),
    F("density", "Density", "mass per length (> 0)", float("positive")),
    ...PLACEMENT,
  ],
};

export const DEFAULT_TEXT: Record<string, string> = {
  width: "2", height: "1", nx: "12", ny: "6", radius: "1", rings: "5", points: "0 0; 2 0; 2 1; 0 1", spacing: "0.2",
  segments: "10", stretch: "100", bend: "1", youngsmodulus: "1000", poissonratio: "0.3", density: "1", cx: "0", cy: "0",
};

/** "x y; x y; …" (commas between coordinates allowed) as points, or a message. */
export function parsePoints(text: string, least: number): { ok: true; value: [number, number][] } | { ok: false; message: string } {
  const parts = text.split(/[;\n]/).map((p) => p.trim()).filter((p) => p !== "");
  const points: [number, number][] = [];
  for (const [k, part] of parts.entries()) {
    const xy = part.split(/[\s,]+/).filter((t) => t !== "").map(parseNumber);
    if (xy.length !== 2 || xy[0] === null || xy[1] === null) return { ok: false, message: `point ${k + 1} ("${part}") is not two numbers x y` };
    points.push([xy[0]!, xy[1]!]);
  }
  if (points.length < least) return { ok: false, message: `expected at least ${least} points "x y" separated by ";", got ${points.length}` };
  return { ok: true, value: points };
}

function checkField(field: MeshField, text: string, shape: Shape): { ok: true; value: unknown } | { ok: false; message: string } {
  const spec = field.spec;
  if (spec === "points") return parsePoints(text, shape === "rod" ? 2 : 3);
  if (spec === "optional_count") {
    if (text.trim() === "") return { ok: true, value: null };
    return parseField(text, count, { particle: 0, edge: 0 });
  }
  if (spec === "poisson") {
    const r = parseField(text, float("any"), { particle: 0, edge: 0 });
    if (r.ok && !((r.value as number) > -1 && (r.value as number) < 1)) return { ok: false, message: `must be between -1 and 1 (not either), got ${r.value}` };
    return r;
  }
  return parseField(text, spec, { particle: 0, edge: 0 });
}

/** The request for `shape` from the fields' texts, or the message of every bad field. */
export function meshRequest(shape: Shape, texts: Record<string, string>, fixed: Side[]): { ok: true; request: Partial<MeshRequest> } | { ok: false; errors: Map<string, string> } {
  const errors = new Map<string, string>();
  const request: Record<string, unknown> = { shape, fixed: [...fixed] };
  for (const field of SHAPE_FIELDS[shape]) {
    const r = checkField(field, texts[field.name] ?? "", shape);
    if (r.ok) request[field.name] = r.value;
    else errors.set(field.name, r.message);
  }
  return errors.size ? { ok: false, errors } : { ok: true, request: request as Partial<MeshRequest> };
}

/** Ask the server for the body: its scene, or its problems by form field. */
export async function requestMesh(request: Partial<MeshRequest>): Promise<{ ok: true; scene: Scene } | { ok: false; errors: Map<string, string>; general: string[] }> {
  let response: Response;
  try {
    response = await fetch("api/mesh", { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(request) });
  } catch (err) {
    return { ok: false, errors: new Map(), general: [`the server could not be reached: ${String(err)}`] };
  }
  const body = (await response.json().catch(() => ({}))) as { scene?: Scene; problems?: Problem[] };
  if (response.ok && body.scene) return { ok: true, scene: body.scene };
  const errors = new Map<string, string>();
  const general: string[] = [];
  for (const p of body.problems ?? []) {
    if (p.attribute && p.attribute in DEFAULT_TEXT && !errors.has(p.attribute)) errors.set(p.attribute, p.message);
    else general.push(p.message);
  }
  if (!errors.size && !general.length) general.push(`the server answered ${response.status}`);
  return { ok: false, errors, general };
}

export interface MeshHost {
  /** Append the body to the scene (adding gravity if asked and missing). */
  add(scene: Scene, gravity: boolean): void;
}

/** The form's state (kept while the builder re-renders) and its elements. */
export class MeshForm {
  shape: Shape = "rectangle";
  readonly texts: Record<string, string> = { ...DEFAULT_TEXT };
  fixed = new Set<Side>(["left"]);
  gravity = true;
  errors = new Map<string, string>();
  general: string[] = [];
  status = "";
  private busy = false;
  private root: HTMLElement | null = null;

  constructor(private readonly host: MeshHost) {}

  /** The form as it stands (a new element each time the builder renders). */
  render(): HTMLElement {
    const shapes: Shape[] = ["rectangle", "disc", "polygon", "rod"];
    const fields = SHAPE_FIELDS[this.shape].map((f) =>
      h(
        "label",
        { class: "row" },
        h("span", { class: "label" }, f.label),
        h("span", { class: "field" }, h("input", { type: "text", "data-mesh": f.name, "aria-label": `mesh ${f.name}`, title: f.title, value: this.texts[f.name] ?? "", spellcheck: "false", autocomplete: "off" }), h("span", { class: "field-msg", role: "alert" })),
      ),
    );
    const sides = MESH_SIDES.map((side) =>
      h("label", { class: "toggle" }, h("input", { type: "checkbox", "data-mesh-fixed": side, "aria-label": `fix ${side} side`, checked: this.fixed.has(side as Side) }), ` ${side}`),
    );
    this.root = h(
      "div",
      { class: "mesh-form" },
      h("p", { class: "hint" }, "An elastic body of constant strain triangles (or a rod that bends), meshed by the server and added to the scene. Its triangles are coloured by strain while it plays."),
      h("label", { class: "row" }, h("span", { class: "label" }, "Shape"), h("select", { "data-mesh-shape": "", "aria-label": "mesh shape" }, ...shapes.map((s) => h("option", { value: s, selected: s === this.shape }, s)))),
      h("div", { class: "grid2" }, ...fields),
      h("div", { class: "row" }, h("span", { class: "label" }, "Fix the particles on the body's"), h("span", { class: "sides" }, ...sides)),
      h("label", { class: "toggle" }, h("input", { type: "checkbox", "data-mesh-gravity": "", checked: this.gravity }), " add gravity (0, −9.81) if the scene has none"),
      h("div", { class: "mesh-general field-msg", role: "alert" }),
      h("button", { class: "add", "data-action": "add-mesh", onclick: () => void this.submit() }, "+ Add elastic body"),
      h("span", { class: "hint mesh-status", role: "status" }),
    );
    this.root.addEventListener("input", (e) => this.onInput(e));
    this.root.addEventListener("change", (e) => this.onInput(e));
    this.refresh();
    return this.root;
  }

  private onInput(e: Event): void {
    const t = e.target as HTMLInputElement | HTMLSelectElement;
    if (t.dataset.meshShape !== undefined && e.type === "change") {
      this.shape = t.value as Shape;
      if (this.shape === "rod" && this.texts.points === DEFAULT_TEXT.points) this.texts.points = "0 0; 2 0";
      if (this.shape === "polygon" && this.texts.points === "0 0; 2 0") this.texts.points = DEFAULT_TEXT.points!;
      this.errors.clear();
      const parent = this.root?.parentElement;
      const fresh = this.render();
      parent?.replaceChild(fresh, parent.querySelector(".mesh-form")!);
      return;
    }
    if (t instanceof HTMLInputElement && t.dataset.meshFixed && e.type === "change") {
      const side = t.dataset.meshFixed as Side;
      if (t.checked) this.fixed.add(side);
      else this.fixed.delete(side);
      this.errors.delete("fixed");
    } else if (t instanceof HTMLInputElement && t.dataset.meshGravity !== undefined && e.type === "change") {
      this.gravity = t.checked;
    } else if (t instanceof HTMLInputElement && t.dataset.mesh && e.type === "input") {
      this.texts[t.dataset.mesh] = t.value;
      const field = SHAPE_FIELDS[this.shape].find((f) => f.name === t.dataset.mesh)!;
      const r = checkField(field, t.value, this.shape);
      if (r.ok) this.errors.delete(field.name);
      else this.errors.set(field.name, r.message);
    } else {
      return;
    }
    this.status = "";
    this.refresh();
  }

  /** Show every field's message and the form's status without rebuilding it. */
  private refresh(): void {
    if (!this.root) return;
    for (const input of this.root.querySelectorAll<HTMLInputElement>("input[data-mesh]")) {
      const msg = this.errors.get(input.dataset.mesh!) ?? null;
      input.classList.toggle("invalid", msg !== null);
      input.setAttribute("aria-invalid", String(msg !== null));
      input.parentElement!.querySelector<HTMLElement>(".field-msg")!.textContent = msg ?? "";
    }
    const fixedMsg = this.errors.get("fixed");
    this.root.querySelector<HTMLElement>(".mesh-general")!.textContent = [...(fixedMsg ? [fixedMsg] : []), ...this.general].join(" ");
    this.root.querySelector<HTMLElement>(".mesh-status")!.textContent = this.status;
    this.root.querySelector<HTMLButtonElement>("[data-action=add-mesh]")!.disabled = this.busy;
  }

  /** Check the form, ask the server for the body and add it; problems go to their fields. */
  async submit(): Promise<boolean> {
    this.general = [];
    const checked = meshRequest(this.shape, this.texts, [...this.fixed]);
    if (!checked.ok) {
      this.errors = checked.errors;
      this.status = "Fix the fields marked above.";
      this.refresh();
      return false;
    }
    this.busy = true;
    this.status = "Meshing…";
    this.refresh();
    const answer = await requestMesh(checked.request);
    this.busy = false;
    if (!answer.ok) {
      this.errors = answer.errors;
      this.general = answer.general;
      this.status = "The body was not added.";
      this.refresh();
      return false;
    }
    this.errors.clear();
    const n = answer.scene.particles.length;
    this.status = `Added ${n} particles and ${answer.scene.forces.length} forces.`;
    this.host.add(answer.scene, this.gravity);
    this.refresh();
    return true;
  }
}
