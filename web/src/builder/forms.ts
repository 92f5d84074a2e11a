/**
 * The scene builder's forms: simulation settings, particles, edges,
 * halfplanes and forces. The force forms are generated from the server's
 * force descriptions (`/api/info`), so a new force type needs no change here.
 * Every input is validated as typed; its message appears under it.
 */

import { h } from "../dom";
import type { ForceSpec, InfoResponse, ParamInfo, Particle } from "../protocol";
import { MeshForm } from "./mesh";
import { describeRemoval, type CollisionField, type SceneEditor } from "./model";

/**
 * Rows (or force cards) per page of a list. Every field on the page costs the
 * browser work at each animation frame while a scene plays, so long lists are
 * paged rather than rendered whole.
 */
const PAGE = 50;

type Paged = "particles" | "edges" | "forces";

const PARTICLE_COLUMNS: [string, string, string][] = [
  ["px", "x", "position x"],
  ["py", "y", "position y"],
  ["vx", "vx", "velocity x"],
  ["vy", "vy", "velocity y"],
  ["m", "m", "mass (> 0)"],
  ["radius", "r", "radius (>= 0)"],
];

export class BuilderForms {
  private readonly page: Record<Paged, number> = { particles: 0, edges: 0, forces: 0 };
  /** The builder drawn wider than its default (the particle table's digits all show). */
  private wide = false;
  private open = new Set<string>(["simulation", "particles", "edges", "forces"]);
  /** The Mesh form (its state outlives re-renders); `onBody` is told of each body added. */
  readonly mesh: MeshForm;

  constructor(
    private readonly root: HTMLElement,
    private readonly editor: SceneEditor,
    private readonly info: () => InfoResponse | null,
    onBody: () => void = () => undefined,
    /** Says what an action did (a deletion and what went with it). */
    private readonly status: (text: string) => void = () => undefined,
    /** The particle "+ Add particle" adds (placed in free space in view), or the default. */
    private readonly newParticle: (() => Particle) | null = null,
  ) {
    this.mesh = new MeshForm({
      add: (scene, gravity) => {
        this.editor.appendScene(scene, gravity);
        onBody();
      },
    });
    root.addEventListener("input", (e) => this.onInput(e));
    root.addEventListener("change", (e) => this.onInput(e));
  }

  private onInput(e: Event): void {
    if (e.target instanceof HTMLTextAreaElement) {
      if (e.target.dataset.role === "description" && e.type === "input") this.editor.setDescription(e.target.value);
      return;
    }
    const target = e.target as HTMLInputElement | HTMLSelectElement;
    const path = target.dataset.path;
    if (!path) return;
    if (target instanceof HTMLSelectElement) {
      if (e.type === "change") this.editor.setChoice(path as "integrator.type" | "collision.type", target.value);
      return;
    }
    if (target.type === "checkbox") {
      if (e.type === "change") this.editor.setField(path, target.checked ? "true" : "false");
      return;
    }
    if (e.type === "input") this.editor.setField(path, target.value);
  }

  /** Show each field's message (or none) without rebuilding the forms (keeps focus and caret). */
  refreshErrors(): void {
    for (const input of this.root.querySelectorAll<HTMLInputElement>("input[data-path]")) {
      const path = input.dataset.path!;
      // Values changed elsewhere (dragging on the canvas) show up, except in the field being typed in.
      if (input !== document.activeElement) {
        if (input.type === "checkbox") input.checked = this.editor.text(path) === "true";
        else if (input.value !== this.shown(path)) input.value = this.shown(path);
      }
      const msg = this.editor.message(path);
      // The whole value in the tooltip too, where a narrow column cuts it.
      if (input.type !== "checkbox" && input.title !== `${input.dataset.title ?? ""}: ${input.value}`) input.title = `${input.dataset.title ?? ""}: ${input.value}`;
      input.classList.toggle("invalid", msg !== null);
      input.setAttribute("aria-invalid", String(msg !== null));
      const slot = input.parentElement?.querySelector<HTMLElement>(".field-msg");
      if (slot) slot.textContent = msg ?? "";
    }
    const count = this.editor.errors.size + this.editor.crossErrors.size + this.editor.serverErrors.size;
    const status = this.root.querySelector<HTMLElement>(".builder-status");
    if (status) {
      status.textContent = count === 0 ? "Scene is valid: edits play at once." : `${count} field${count > 1 ? "s need" : " needs"} fixing; the last valid scene keeps playing.`;
      status.classList.toggle("bad", count > 0);
    }
  }

  render(): void {
    const scroll = this.root.scrollTop;
    this.root.replaceChildren(
      h("div", { class: "builder-status", role: "status" }),
      this.section("simulation", "Simulation", this.simulation()),
      this.section("particles", `Particles (${this.editor.scene.particles.length})`, this.particles()),
      this.section("edges", `Edges (${this.editor.scene.edges.length})`, this.edges()),
      this.section("halfplanes", `Halfplanes (${this.editor.scene.halfplanes.length})`, this.halfplanes()),
      this.section("mesh", "Elastic body (mesh)", this.mesh.render()),
      this.section("forces", `Forces (${this.editor.scene.forces.length})`, this.forces()),
    );
    this.root.scrollTop = scroll;
    this.refreshErrors();
  }

  private setWide(wide: boolean): void {
    this.wide = wide;
    this.root.closest(".side")?.classList.toggle("wide", wide);
    this.render();
  }

  private section(id: string, title: string, body: HTMLElement): HTMLElement {
    const details = h("details", { class: "section", "data-section": id, open: this.open.has(id) }, h("summary", {}, title), body);
    details.addEventListener("toggle", () => {
      if (details.open) this.open.add(id);
      else this.open.delete(id);
    });
    return details;
  }

  /**
   * A field's text: what was typed while it is bad, else its value in the shorter of plain
   * and exponent form when the plain one is long ("4.4e-5", not "0.000044"); both read back
   * as the same number.
   */
  private shown(path: string): string {
    const text = this.editor.text(path);
    if (this.editor.errors.has(path)) return text;
    return shortNumber(text);
  }

  private input(path: string, label: string, title = label, type = "text"): HTMLElement {
    const value = type === "checkbox" ? this.editor.text(path) : this.shown(path);
    // The message under the field is tied to it, for screen readers.
    const msgId = `msg-${path.replace(/[^A-Za-z0-9_-]/g, "-")}`;
    const attrs: Record<string, string | boolean> = { "data-path": path, "aria-label": `${label} (${path})`, title, "data-title": title, "aria-describedby": msgId, type, inputmode: "decimal", spellcheck: "false", autocomplete: "off" };
    if (type === "checkbox") {
      attrs.checked = value === "true";
      delete attrs.inputmode;
    } else {
      attrs.value = value;
    }
    return h("span", { class: "field" }, h("input", attrs), h("span", { class: "field-msg", id: msgId, role: "alert" }));
  }

  private labelled(label: string, field: HTMLElement): HTMLElement {
    return h("label", { class: "row" }, h("span", { class: "label" }, label), field);
  }

  private select(path: "integrator.type" | "collision.type", options: string[], value: string, label: string): HTMLElement {
    return h("select", { "data-path": path, "aria-label": label }, ...options.map((o) => h("option", { value: o, selected: o === value }, o)));
  }

  private simulation(): HTMLElement {
    const s = this.editor.scene;
    const info = this.info();
    const integrators = info?.integrators ?? [s.integrator.type];
    const collisions = info?.collision_types ?? ["none"];
    return h(
      "div",
      { class: "grid2" },
      h("label", { class: "row wide" }, h("span", { class: "label" }, "Description (what should happen)"),
        h("textarea", { "data-role": "description", rows: 2, "aria-label": "scene description", placeholder: "e.g. A particle drops onto a floor and bounces back up.", spellcheck: "true" }, s.description)),
      this.labelled("Integrator", this.select("integrator.type", integrators.includes(s.integrator.type) ? integrators : [s.integrator.type, ...integrators], s.integrator.type, "integrator")),
      this.labelled("Time step dt", this.input("integrator.dt", "dt", "time step in seconds (> 0)")),
      this.labelled("Duration", this.input("duration", "duration", "seconds of simulation (>= 0)")),
      this.labelled("Collisions", this.select("collision.type", collisions, s.collision?.type ?? "none", "collision handling")),
      ...(s.collision ? this.editor.collisionFields().map((f) => this.collisionField(f)) : []),
    );
  }

  private collisionField(f: CollisionField): HTMLElement {
    switch (f) {
      case "COR":
        return this.labelled("Restitution COR", this.input("collision.COR", "COR", "coefficient of restitution, 0 (no bounce) to 1 (elastic)"));
      case "k":
        return this.labelled("Penalty stiffness k", this.input("collision.k", "collision k", "penalty and hybrid: stiffness (>= 0)"));
      case "thickness":
        return this.labelled("Thickness", this.input("collision.thickness", "thickness", "penalty and hybrid: contact thickness (>= 0)"));
      case "maxiters":
        return this.labelled("Max iterations", this.input("collision.maxiters", "maxiters", "hybrid: iterations before the fail-safe (whole number >= 0)"));
    }
  }

  private deleteButton(label: string, action: () => void): HTMLElement {
    return h("button", { class: "icon danger", title: label, "aria-label": label, onclick: action }, "×");
  }

  /** The shown page of list `list` of `total` items: its first index and its pager (null for one page). */
  private paged(list: Paged, total: number): { start: number; end: number; pager: HTMLElement | null } {
    const pages = Math.max(1, Math.ceil(total / PAGE));
    this.page[list] = Math.min(this.page[list], pages - 1);
    const start = this.page[list] * PAGE;
    const end = Math.min(total, start + PAGE);
    const pager =
      pages > 1
        ? h(
            "div",
            { class: "pager" },
            h("button", { disabled: this.page[list] === 0, onclick: () => { this.page[list]--; this.render(); } }, "‹ previous"),
            ` ${list} ${start}–${end - 1} of ${total} `,
            h("button", { disabled: this.page[list] >= pages - 1, onclick: () => { this.page[list]++; this.render(); } }, "next ›"),
          )
        : null;
    return { start, end, pager };
  }

  /** Show the last page of `list` (where an item about to be added appears). */
  private toLastPage(list: Paged, total: number): void {
    this.page[list] = Math.floor(total / PAGE);
  }

  private particles(): HTMLElement {
    const ps = this.editor.scene.particles;
    const { start, end, pager } = this.paged("particles", ps.length);
    const rows = ps.slice(start, end).map((_, k) => {
      const i = start + k;
      return h(
        "tr",
        { "data-particle": i },
        h("td", { class: "index" }, String(i)),
        ...PARTICLE_COLUMNS.map(([name, label, title]) => h("td", {}, this.input(`particles.${i}.${name}`, `particle ${i} ${label}`, title))),
        h("td", { class: "check" }, this.input(`particles.${i}.fixed`, `particle ${i} fixed`, "fixed in place", "checkbox")),
        h("td", {}, this.deleteButton(`delete particle ${i}`, () => this.status(describeRemoval(`particle ${i}`, this.editor.deleteParticle(i))))),
      );
    });
    return h(
      "div",
      {},
      h("p", { class: "hint" }, "Or on the canvas: click empty space to add; drag a particle to move it; Shift+drag it (or drag from a large particle's centre) to set its velocity, or onto another particle to join them with a spring."),
      ps.length
        ? h("table", { class: "table" }, h("thead", {}, h("tr", {}, h("th", {}, "#"), ...PARTICLE_COLUMNS.map(([, l, t]) => h("th", { title: t }, l)), h("th", { title: "fixed in place", class: "check" }, "fixed"), h("th", {}))), h("tbody", {}, ...rows))
        : null,
      pager,
      h("button", { class: "add", "data-action": "add-particle", title: "Add a particle in free space in the view", onclick: () => { this.toLastPage("particles", ps.length); this.editor.addParticle(this.newParticle?.() ?? undefined); } }, "+ Add particle"),
      h("button", { class: "add widen", "data-action": "widen", "aria-pressed": String(this.wide), title: "A wider builder, where every digit of the table shows", onclick: () => this.setWide(!this.wide) }, this.wide ? "⇥ Narrower builder" : "⇤ Wider builder"),
    );
  }

  private edges(): HTMLElement {
    const es = this.editor.scene.edges;
    const { start, end, pager } = this.paged("edges", es.length);
    const rows = es.slice(start, end).map((_, j) => {
      const k = start + j;
      return h("tr", {}, h("td", { class: "index" }, String(k)), h("td", {}, this.input(`edges.${k}.i`, `edge ${k} i`, "first particle")), h("td", {}, this.input(`edges.${k}.j`, `edge ${k} j`, "second particle")), h("td", {}, this.input(`edges.${k}.radius`, `edge ${k} radius`, "radius (>= 0)")), h("td", {}, this.deleteButton(`delete edge ${k}`, () => this.status(describeRemoval(`edge ${k}`, this.editor.deleteEdge(k))))));
    });
    return h(
      "div",
      {},
      es.length
        ? h(
            "table",
            { class: "table" },
            h("thead", {}, h("tr", {}, h("th", {}, "#"), h("th", { title: "first particle" }, "i"), h("th", { title: "second particle" }, "j"), h("th", { title: "radius (>= 0)" }, "r"), h("th", {}))),
            h("tbody", {}, ...rows),
          )
        : null,
      pager,
      h("button", { class: "add", "data-action": "add-edge", onclick: () => { this.toLastPage("edges", es.length); this.editor.addEdge(0, Math.min(1, Math.max(0, this.editor.scene.particles.length - 1))); } }, "+ Add edge"),
    );
  }

  private halfplanes(): HTMLElement {
    const hs = this.editor.scene.halfplanes;
    return h(
      "div",
      {},
      h("p", { class: "hint" }, "A wall through (px, py); the normal (nx, ny) points out of the solid side."),
      hs.length
        ? h(
            "table",
            { class: "table" },
            h("thead", {}, h("tr", {}, h("th", {}, "#"), ...["px", "py", "nx", "ny"].map((n) => h("th", {}, n)), h("th", {}))),
            h("tbody", {}, ...hs.map((_, k) => h("tr", {}, h("td", { class: "index" }, String(k)), ...["px", "py", "nx", "ny"].map((n) => h("td", {}, this.input(`halfplanes.${k}.${n}`, `halfplane ${k} ${n}`))), h("td", {}, this.deleteButton(`delete halfplane ${k}`, () => this.editor.deleteHalfplane(k)))))),
          )
        : null,
      h("button", { class: "add", "data-action": "add-halfplane", onclick: () => this.editor.addHalfplane() }, "+ Add halfplane"),
    );
  }

  private forces(): HTMLElement {
    const types = this.info()?.forces ?? [];
    const picker = h("select", { "aria-label": "force type to add", "data-role": "force-type" }, ...types.map((t) => h("option", { value: t.type, title: t.description }, t.type)));
    const fs = this.editor.scene.forces;
    const { start, end, pager } = this.paged("forces", fs.length);
    return h(
      "div",
      {},
      ...fs.slice(start, end).map((f, j) => this.forceCard(f, start + j)),
      pager,
      h("div", { class: "add-force" }, picker, h("button", { class: "add", "data-action": "add-force", onclick: () => { if (!picker.value) return; this.toLastPage("forces", fs.length); this.editor.addForce(picker.value); } }, "+ Add force")),
    );
  }

  private forceCard(f: ForceSpec, k: number): HTMLElement {
    const type = this.editor.forceType(f.type);
    const params: ParamInfo[] = type?.params ?? [];
    return h(
      "div",
      { class: "force", "data-force": k },
      h("div", { class: "force-head" }, h("strong", {}, `${k}: ${f.type}`), h("span", { class: "hint" }, type?.description ?? "(a force this server does not know)"), this.deleteButton(`delete force ${k}`, () => this.editor.deleteForce(k))),
      h(
        "div",
        { class: "grid2" },
        ...params.map((p) =>
          this.labelled(p.name, this.input(`forces.${k}.${p.name}`, `force ${k} ${p.name}`, `${p.doc}${p.kind === "particle" || p.kind === "edge" ? ` (${p.kind} index)` : ""}${p.required ? "" : `, default ${p.default}`}`, p.kind === "bool" ? "checkbox" : "text")),
        ),
      ),
    );
  }
}

/** `text` (a number as String() writes it) in exponent form when that is shorter and the plain form is long. */
export function shortNumber(text: string): string {
  const v = Number(text);
  if (text.length <= 6 || text.trim() === "" || !Number.isFinite(v)) return text;
  const exp = v.toExponential().replace("e+", "e");
  return exp.length < text.length ? exp : text;
}
