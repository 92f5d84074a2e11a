/**
 * The rigid-body page (rigid.html): a builder for rigid-body scenes (boxes, regular and
 * free polygons, springs, forces, contact response), the bodies drawn as the server
 * steps them (one session per tab, frames of kind FRAME_KIND_RIGID), a player with a
 * timeline over every frame received, and energy and momentum plots.
 *
 * The page owns the scene being edited; every valid edit is sent as a `load` (the
 * server checks it with `check_rigid_scene`), a bad field keeps its text and its
 * message beside it while the last valid scene stays. `window.__rigid` exposes the
 * state for the browser tests.
 */

import "../../style.css";
import "./rigid.css";
import type { Connection } from "../../connection";
import { $, h } from "../../dom";
import type { Problem, ServerMessage } from "../../protocol";
import { pageConnection, problemLines, showConnection } from "../status";
import { bodyState, decodeRigidFrame, type RigidFrame } from "./codec";
import { drawPreview, drawScene, fitView, framePoses, toWorldPoint, worldPolygon, type View } from "./draw";
import {
  addBody, addSpring, bodyGeometry, boxPoints, cloneScene, emptyRigidScene, bounds, parseField,
  pointInPolygon, problemField, regularPolygon, removeBody, sceneProblems, translateBody, initialPoses,
  type BodyGeometry, type Point, type Pose, type Response, type RigidSceneJSON,
} from "./model";
import { RigidPlots, RigidSeries } from "./plots";

/** Ends the message of a field the server's check found bad (cleared by the next valid load). */
const SERVER_MARK = " (the server's check)";
/** Edits that can be undone. */
const UNDO_DEPTH = 200;
/** Frames kept for the timeline; older ones are dropped first. */
const MAX_FRAMES = 60_000;
type Tool = "select" | "box" | "polygon" | "free" | "spring";
const TOOL_HINTS: Record<Tool, string> = {
  select: "Click a body to edit it; drag it to move it. Scroll to zoom, drag empty space to pan.",
  box: "Drag a rectangle to make a box (mass, r and fixed from 'New bodies').",
  polygon: "Click where the centre of a regular polygon goes (sides and radius from 'New bodies').",
  free: "Click the vertices, in either order; click the first one again or press Enter to close it (Escape cancels, Backspace takes the last back).",
  spring: "Drag from a body (or empty space: a point of the world) to another body.",
};

interface Summary { name: string; title: string; source: string }

class RigidPage {
  private readonly canvas = $<HTMLCanvasElement>("#rb-canvas");
  private readonly ctx = this.canvas.getContext("2d")!;
  private readonly connection: Connection;
  private scene: RigidSceneJSON = emptyRigidScene();
  private geometry: BodyGeometry[] = [];
  private sceneName = "untitled";
  private sceneVersion: string | null = null;
  private workspace: string | null = null;
  /** Bodies the server's frames describe (from `rigid_loaded`); 0 until then. */
  private n = 0;
  private numSteps = 0;
  private frames: RigidFrame[] = [];
  private readonly series = new RigidSeries();
  private readonly plots: RigidPlots;
  private shown = -1;
  private follow = true;
  private playing = false;
  private playAfterLoad = false;
  private received = 0;
  private loads = 0;
  private drawnContacts = 0;
  private dirty = true;
  private view: View;
  private tool: Tool = "select";
  private selected: number | null = null;
  private draft: Point[] = [];
  private cursor: Point | null = null;
  private drag: { kind: "box" | "spring" | "move" | "pan"; start: Point; startScreen: Point; body: number; last: Point } | null = null;
  private readonly badFields = new Map<string, string>();
  /** Scenes before each edit (undo) and after each undone one (redo), newest last. */
  private undoStack: RigidSceneJSON[] = [];
  private redoStack: RigidSceneJSON[] = [];
  private serverProblems: string[] = [];

  constructor() {
    this.view = { cx: 0, cy: 0, scale: 80, width: this.canvas.width, height: this.canvas.height };
    this.plots = new RigidPlots($("#rb-energy"), $("#rb-momentum"), this.series);
    this.connection = pageConnection({
      onOpen: () => this.onOpen(),
      onMessage: (m) => this.onMessage(m),
      onBinary: (b) => this.onFrame(b),
    });
    this.bind();
    this.renderForms();
    this.connection.connect();
    requestAnimationFrame(this.loop);
    (window as unknown as { __rigid: unknown }).__rigid = {
      ready: false,
      received: () => this.received,
      loads: () => this.loads,
      frames: () => this.frames.length,
      step: () => this.latest()?.step ?? -1,
      t: () => this.latest()?.t ?? 0,
      n: () => this.n,
      playing: () => this.playing,
      bodies: () => {
        const f = this.latest();
        return f ? Array.from({ length: f.n }, (_, b) => bodyState(f, b)) : [];
      },
      energy: () => {
        const f = this.latest();
        return f ? { translational: f.translational, rotational: f.rotational, potential: f.potential, angular: f.angular, px: f.momentumX, py: f.momentumY } : null;
      },
      contacts: () => this.latest()?.k ?? 0,
      drawnContacts: () => this.drawnContacts,
      scene: () => cloneScene(this.scene),
      selected: () => this.selected,
      view: () => ({ ...this.view }),
      problems: () => $("#rb-problems").hidden ? "" : $("#rb-problems").textContent,
      fieldErrors: () => Object.fromEntries(this.badFields),
    };
    void this.start();
  }

  // --- start, scenes, files ----------------------------------------------------------

  private async start(): Promise<void> {
    try {
      const info = (await (await fetch("api/info")).json()) as { workspace: string | null };
      this.workspace = info.workspace;
      ($<HTMLButtonElement>("#rb-save")).disabled = !this.workspace;
      ($<HTMLButtonElement>("#rb-save-as")).disabled = !this.workspace;
      const list = (await (await fetch("api/rigid/scenes")).json()) as { scenes: Summary[] };
      const picker = $<HTMLSelectElement>("#rb-picker");
      picker.replaceChildren(
        h("option", { value: "" }, "— choose a scene —"),
        ...list.scenes.map((s) => h("option", { value: s.name }, `${s.source === "demo" ? "Demo" : "File"}: ${s.title || s.name}`)),
        h("option", { value: "*new" }, "New empty scene"),
      );
      const wanted = new URLSearchParams(location.search).get("scene");
      const first = list.scenes.find((s) => s.name === wanted) ?? list.scenes[0];
      if (first) await this.openNamed(first.name, true);
    } catch (err) {
      this.setProblems([`Could not reach the server: ${String(err)}`]);
    }
    (window as unknown as { __rigid: { ready: boolean } }).__rigid.ready = true;
  }

  private async openNamed(name: string, play: boolean): Promise<void> {
    if (name === "*new") {
      this.replaceScene(emptyRigidScene(), "untitled", false, null);
      return;
    }
    const response = await fetch(`api/rigid/scenes/${encodeURIComponent(name)}`);
    const body = (await response.json()) as { scene?: RigidSceneJSON; version?: string | null; problems?: Problem[] };
    if (!response.ok || !body.scene) {
      this.setProblems([`${name} could not be opened:`, ...problemLines(body.problems ?? [])]);
      return;
    }
    this.replaceScene(body.scene, name, play, body.version ?? null);
  }

  private replaceScene(scene: RigidSceneJSON, name: string, play: boolean, version: string | null): void {
    this.scene = scene;
    this.sceneName = name;
    this.sceneVersion = version;
    this.selected = null;
    this.draft = [];
    this.undoStack = [];
    this.redoStack = [];
    $("#rb-name").textContent = name;
    const picker = $<HTMLSelectElement>("#rb-picker");
    picker.value = [...picker.options].some((o) => o.value === name) ? name : "";
    for (const input of document.querySelectorAll<HTMLInputElement>("input[data-field]")) this.setFieldError(input, null);
    this.renderForms();
    this.fit();
    this.playAfterLoad = play;
    this.send();
  }

  private async openFile(file: File): Promise<void> {
    const text = await file.text();
    const format = file.name.toLowerCase().endsWith(".json") ? "json" : "xml";
    const response = await fetch("api/rigid/parse", {
      method: "POST", headers: { "Content-Type": "application/json" },
      body: JSON.stringify({ text, format, filename: file.name }),
    });
    const body = (await response.json()) as { scene?: RigidSceneJSON; problems?: Problem[] };
    if (!response.ok || !body.scene) {
      this.setProblems([`${file.name} could not be opened:`, ...problemLines(body.problems ?? [])]);
      return;
    }
    this.replaceScene(body.scene, file.name, false, null);
  }

  /** Refuse to write a scene while a field is bad: its text is not in the scene. */
  private refuseWhileBad(): boolean {
    if (this.badFields.size === 0) return false;
    this.setProblems(["Fix these fields first (the scene does not have their text yet):",
      ...[...this.badFields].map(([f, m]) => `${f}: ${m}`)]);
    return true;
  }

  private async exportFile(format: "xml" | "json"): Promise<void> {
    if (this.refuseWhileBad()) return;
    const response = await fetch("api/rigid/export", {
      method: "POST", headers: { "Content-Type": "application/json" },
      body: JSON.stringify({ scene: this.scene, format }),
    });
    if (!response.ok) {
      const body = (await response.json()) as { problems?: Problem[] };
      this.setProblems(["The scene could not be exported:", ...problemLines(body.problems ?? [])]);
      return;
    }
    const blob = new Blob([await response.text()], { type: format === "xml" ? "application/xml" : "application/json" });
    const a = h("a", { href: URL.createObjectURL(blob), download: `${baseName(this.sceneName)}.${format}` });
    document.body.append(a);
    a.click();
    a.remove();
  }

  private async save(asNew: boolean): Promise<void> {
    if (!this.workspace || this.refuseWhileBad()) return;
    const isFile = this.sceneVersion !== null;
    let name = this.sceneName;
    if (asNew || !isFile) {
      const given = prompt("Save into the workspace as (a name ending in .xml or .json):", isFile ? name : `${baseName(name)}.xml`);
      if (!given) return;
      name = given;
    }
    const format = name.toLowerCase().endsWith(".json") ? "json" : "xml";
    const put = async (overwrite: boolean) => fetch(`api/rigid/scenes/${encodeURIComponent(name)}`, {
      method: "PUT", headers: { "Content-Type": "application/json" },
      body: JSON.stringify({ scene: this.scene, format, overwrite, base_version: name === this.sceneName ? this.sceneVersion : null }),
    });
    let response = await put(!asNew && isFile);
    if (response.status === 412 && confirm(`${name} exists in the workspace. Replace it?`)) response = await put(true);
    const body = (await response.json()) as { name?: string; version?: string | null; problems?: Problem[] };
    if (!response.ok) {
      this.setProblems([`${name} was not saved:`, ...problemLines(body.problems ?? [])]);
      return;
    }
    this.sceneName = body.name ?? name;
    this.sceneVersion = body.version ?? null;
    $("#rb-name").textContent = `${this.sceneName} (saved)`;
    this.setProblems([]);
  }

  // --- the server ------------------------------------------------------------------------

  private onOpen(): void {
    showConnection(true);
    if (this.scene.bodies.length > 0) {
      this.playAfterLoad = this.playAfterLoad || this.playing;
      this.send();
    }
  }

  /** Send the scene (when it can run); the server answers `rigid_loaded` and frame 0, or `problems`. */
  private send(): void {
    this.geometry = bodyGeometry(this.scene);
    this.dirty = true;
    const problems = sceneProblems(this.scene);
    if (problems.length > 0) {
      this.serverProblems = [];
      this.setProblems(problems);
      this.frames = [];
      this.series.clear();
      this.shown = -1;
      return;
    }
    this.connection.send({ type: "load", scene: this.scene as never });
  }

  private onMessage(m: ServerMessage): void {
    const msg = m;
    switch (msg.type) {
      case "rigid_loaded":
        this.loads++;
        this.n = msg.n;
        this.numSteps = msg.num_steps;
        this.scene = msg.scene as unknown as RigidSceneJSON;
        this.geometry = bodyGeometry(this.scene);
        this.frames = [];
        this.series.clear();
        this.shown = -1;
        this.follow = true;
        this.serverProblems = [];
        this.setProblems([]);
        for (const input of document.querySelectorAll<HTMLInputElement>("input[aria-invalid]")) {
          if (this.badFields.get(this.fieldKey(input))?.endsWith(SERVER_MARK)) this.setFieldError(input, null);
        }
        this.renderForms();
        this.applySpeed();
        if (this.playAfterLoad) this.connection.send({ type: "play" });
        this.playAfterLoad = false;
        break;
      case "state":
        this.playing = msg.playing;
        $("#rb-play").textContent = msg.playing ? "❚❚ Pause" : "▶ Play";
        break;
      case "problems":
        for (const p of msg.problems) {
          const field = problemField(p, this.selected);
          const input = field ? document.querySelector<HTMLInputElement>(`input[data-field="${field}"]:not([data-index])`) : null;
          if (input) this.setFieldError(input, `${p.message}${SERVER_MARK}`);
        }
        this.serverProblems = problemLines(msg.problems);
        this.setProblems(["The server refused the scene (the last valid one goes on):", ...this.serverProblems]);
        this.playAfterLoad = false;
        break;
      case "error":
        this.setProblems([msg.message]);
        break;
      default:
        break; // messages of the particle page do not come here
    }
  }

  private onFrame(buffer: ArrayBuffer): void {
    if (!this.n) return;
    let f: RigidFrame;
    try {
      f = decodeRigidFrame(buffer, this.n);
    } catch {
      return; // a frame of the scene before the last edit
    }
    if (f.step === 0) {
      this.frames = [];
      this.series.clear();
      this.follow = true;
    }
    this.frames.push(f);
    this.series.push(f);
    if (this.frames.length > MAX_FRAMES) {
      // drop the oldest in a batch, so that the plots' columns are rebuilt rarely
      const drop = Math.max(1000, this.frames.length - MAX_FRAMES);
      this.frames.splice(0, drop);
      this.shown = Math.max(0, this.shown - drop);
      this.series.clear();
      for (const g of this.frames) this.series.push(g);
    }
    this.received++;
    if (this.follow) this.shown = this.frames.length - 1;
    this.dirty = true;
  }

  private latest(): RigidFrame | null {
    return this.frames.length ? this.frames[this.frames.length - 1]! : null;
  }

  private shownFrame(): RigidFrame | null {
    if (this.shown < 0 || this.shown >= this.frames.length) return this.latest();
    return this.frames[this.shown]!;
  }

  /** Speed as a multiple of real time: steps per frame and frames per second to ask for. */
  private applySpeed(): void {
    const speed = Number($<HTMLSelectElement>("#rb-speed").value);
    const dt = this.scene.dt;
    const spf = Math.max(1, Math.round(speed / (60 * dt)));
    const fps = Math.max(0.1, Math.min(60, speed / (dt * spf)));
    this.connection.send({ type: "speed", steps_per_frame: Math.min(1000, spf) });
    this.connection.send({ type: "rate", fps });
  }

  // --- problems and fields ------------------------------------------------------------------

  private setProblems(lines: string[]): void {
    const el = $("#rb-problems");
    el.hidden = lines.length === 0;
    el.textContent = lines.join("\n");
  }

  private errorElement(input: HTMLInputElement): HTMLElement {
    const id = `err-${input.dataset.field}${input.dataset.index !== undefined ? `-${input.dataset.index}` : ""}`;
    let el = document.getElementById(id);
    if (!el) {
      el = h("span", { id, class: "field-error", role: "alert" });
      (input.closest("label") ?? input).after(el);
    }
    return el;
  }

  private fieldKey(input: HTMLInputElement): string {
    const f = input.dataset.field!;
    return input.dataset.index !== undefined ? `${f} #${input.dataset.index}` : f;
  }

  private setFieldError(input: HTMLInputElement, message: string | null): void {
    const el = this.errorElement(input);
    el.textContent = message ?? "";
    el.hidden = message === null;
    input.classList.toggle("bad", message !== null);
    if (message === null) {
      input.removeAttribute("aria-invalid");
      this.badFields.delete(this.fieldKey(input));
    } else {
      input.setAttribute("aria-invalid", "true");
      input.setAttribute("aria-describedby", el.id);
      this.badFields.set(this.fieldKey(input), message);
    }
  }

  /** A number of the 'New bodies' form, or null (its error shown) when it is bad. */
  private newValue(field: string): number | null {
    const input = document.querySelector<HTMLInputElement>(`input[data-field="${field}"]`)!;
    const r = parseField(field, input.value);
    if ("error" in r) {
      this.setFieldError(input, r.error);
      input.focus();
      return null;
    }
    this.setFieldError(input, null);
    return r.value as number;
  }

  private newBodyOptions(): { m: number; r: number; fixed: boolean } | null {
    const m = this.newValue("new.m"), r = this.newValue("new.r");
    if (m === null || r === null) return null;
    return { m, r, fixed: $<HTMLInputElement>("#rb-new-fixed").checked };
  }

  private onField(input: HTMLInputElement): void {
    const field = input.dataset.field!;
    const result = parseField(field, input.value);
    if ("error" in result) {
      this.setFieldError(input, result.error);
      return;
    }
    this.setFieldError(input, null);
    if (field.startsWith("new.")) return; // read when a body or spring is made
    const value = result.value;
    const index = input.dataset.index !== undefined ? Number(input.dataset.index) : null;
    this.edit((s) => {
      const num = value as number;
      switch (field) {
        case "description": s.description = String(value); break;
        case "duration": s.duration = num; break;
        case "dt": s.dt = num; break;
        case "gravity.fx": case "gravity.fy":
          if (s.gravity.length === 0) s.gravity.push({ fx: 0, fy: -9.81 });
          s.gravity[0]![field === "gravity.fx" ? "fx" : "fy"] = num;
          break;
        case "wind.beta": case "wind.fx": case "wind.fy": case "wind.pointsperedge": {
          if (s.winds.length === 0) s.winds.push(defaultWind());
          const w = s.winds[0]!;
          if (field === "wind.beta") w.beta = num;
          else if (field === "wind.fx") w.fx = num;
          else if (field === "wind.fy") w.fy = num;
          else w.pointsperedge = num;
          break;
        }
        case "body.m": case "body.r": case "body.vx": case "body.vy": case "body.omega": {
          const b = this.selected;
          if (b === null || !s.bodies[b]) return "no body is selected";
          const body = s.bodies[b]!;
          if (field === "body.m") for (const i of body.vertices) s.vertices[i]!.m = num;
          else if (field === "body.r") body.r = num;
          else if (field === "body.vx") body.vx = num;
          else if (field === "body.vy") body.vy = num;
          else body.omega = num;
          break;
        }
        case "spring.k": case "spring.l0": {
          const sp = index !== null ? s.springs[index] : undefined;
          if (!sp) return "no such spring";
          if (field === "spring.k") sp.k = num;
          else sp.l0 = num;
          break;
        }
        default:
          return `unknown field ${field}`;
      }
      return undefined;
    });
  }

  /** Apply an edit to a copy of the scene; a string returned is why it was not made. */
  private edit(fn: (s: RigidSceneJSON) => string | undefined | void): boolean {
    const next = cloneScene(this.scene);
    const why = fn(next);
    if (typeof why === "string") {
      this.hint(why, true);
      return false;
    }
    this.undoStack.push(this.scene);
    if (this.undoStack.length > UNDO_DEPTH) this.undoStack.shift();
    this.redoStack = [];
    this.scene = next;
    this.renderForms();
    this.send();
    return true;
  }

  /** Back to the scene before the last edit (or forward again); false when there is none. */
  private undo(redo = false): boolean {
    const from = redo ? this.redoStack : this.undoStack;
    const to = redo ? this.undoStack : this.redoStack;
    const scene = from.pop();
    if (!scene) return false;
    to.push(this.scene);
    this.scene = scene;
    if (this.selected !== null && this.selected >= scene.bodies.length) this.selected = null;
    this.renderForms();
    this.send();
    this.hint(redo ? "Redone." : "Undone (Ctrl+Shift+Z redoes it).");
    return true;
  }

  private hint(text: string, bad = false): void {
    const el = $("#rb-hint");
    el.textContent = text;
    el.classList.toggle("bad", bad);
  }

  // --- forms -------------------------------------------------------------------------

  private setInput(field: string, value: number | string, force = false): void {
    const input = document.querySelector<HTMLInputElement>(`input[data-field="${field}"]:not([data-index])`);
    if (!input) return;
    if (!force && this.badFields.has(field)) return; // keep the text the user is fixing
    input.value = String(value);
  }

  private renderForms(): void {
    const s = this.scene;
    $("#rb-description").textContent = s.description || "";
    this.setInput("description", s.description);
    this.setInput("duration", s.duration);
    this.setInput("dt", s.dt);
    $<HTMLSelectElement>("#rb-integrator").value = s.integrator;
    $<HTMLSelectElement>("#rb-response").value = s.collision ? s.collision.response : "";
    const g = s.gravity[0];
    $<HTMLInputElement>("#rb-gravity-on").checked = !!g;
    this.setInput("gravity.fx", g ? g.fx : 0);
    this.setInput("gravity.fy", g ? g.fy : -9.81);
    const w = s.winds[0] ?? defaultWind();
    $<HTMLInputElement>("#rb-wind-on").checked = s.winds.length > 0;
    this.setInput("wind.beta", w.beta);
    this.setInput("wind.fx", w.fx);
    this.setInput("wind.fy", w.fy);
    this.setInput("wind.pointsperedge", w.pointsperedge);
    // bodies
    const list = $("#rb-bodies");
    list.replaceChildren(...s.bodies.map((b, k) => {
      const g0 = this.geometry[k];
      const mass = g0 ? g0.mass : 0;
      return h("button", {
        type: "button", class: `rb-item${this.selected === k ? " selected" : ""}`, "data-body": k,
        onclick: () => this.select(k),
      }, `Body ${k}: ${b.vertices.length} vertices, ${fmt(mass)} kg${b.fixed ? ", fixed" : ""}`);
    }));
    if (s.bodies.length === 0) list.append(h("p", { class: "hint" }, "No bodies yet: draw one on the canvas or add a box."));
    const form = $("#rb-body-form");
    const b = this.selected !== null ? s.bodies[this.selected] : undefined;
    form.hidden = !b;
    if (b && this.selected !== null) {
      $("#rb-body-title").textContent = `Body ${this.selected}`;
      this.setInput("body.m", s.vertices[b.vertices[0]!]!.m);
      this.setInput("body.r", b.r);
      this.setInput("body.vx", b.vx);
      this.setInput("body.vy", b.vy);
      this.setInput("body.omega", b.omega);
      $<HTMLInputElement>("#rb-body-fixed").checked = b.fixed;
    }
    // springs
    const springs = $("#rb-springs");
    springs.replaceChildren(...s.springs.map((sp, k) => {
      const end = (i: number) => (i < 0 ? "world" : `body ${i}`);
      const input = (field: string, value: number) => {
        const el = h("input", { "data-field": field, "data-index": k, inputmode: "decimal", value: String(value) });
        el.addEventListener("change", () => this.onField(el));
        return el;
      };
      return h("div", { class: "rb-spring", "data-spring": k },
        h("span", {}, `Spring ${k}: ${end(sp.i)} → ${end(sp.j)}`),
        h("label", {}, "k ", input("spring.k", sp.k)),
        h("label", {}, "l0 ", input("spring.l0", sp.l0)),
        h("button", { type: "button", class: "danger", onclick: () => this.edit((t) => { t.springs.splice(k, 1); }) }, "✕"));
    }));
    if (s.springs.length === 0) springs.append(h("p", { class: "hint" }, "No springs: drag one with the Spring tool."));
  }

  private select(b: number | null): void {
    this.selected = b;
    for (const input of document.querySelectorAll<HTMLInputElement>("#rb-body-form input[data-field]")) this.setFieldError(input, null);
    this.renderForms();
    this.dirty = true;
  }

  // --- the canvas ----------------------------------------------------------------------

  private poses(): Pose[] {
    const f = this.shownFrame();
    if (f && f.n === this.scene.bodies.length && this.n === f.n) return framePoses(f);
    return initialPoses(this.scene);
  }

  private fit(): void {
    const vp = this.scene.viewport as { cx: number; cy: number; size: number } | null | undefined;
    const b = bounds(this.scene);
    // the scene's viewport first (the course's: size is half the canvas's smaller side)
    if (vp && vp.size > 0) this.view = { cx: vp.cx, cy: vp.cy, scale: Math.min(this.canvas.width, this.canvas.height) / (2 * vp.size), width: this.canvas.width, height: this.canvas.height };
    else if (b) this.view = fitView(b, this.canvas.width, this.canvas.height);
    else this.view = { cx: 0, cy: 1, scale: 80, width: this.canvas.width, height: this.canvas.height };
    this.dirty = true;
  }

  private worldAt(e: MouseEvent): Point {
    const r = this.canvas.getBoundingClientRect();
    const sx = ((e.clientX - r.left) * this.canvas.width) / r.width;
    const sy = ((e.clientY - r.top) * this.canvas.height) / r.height;
    return toWorldPoint(this.view, sx, sy);
  }

  private screenAt(e: MouseEvent): Point {
    const r = this.canvas.getBoundingClientRect();
    return [((e.clientX - r.left) * this.canvas.width) / r.width, ((e.clientY - r.top) * this.canvas.height) / r.height];
  }

  /** The topmost body under a world point (or within a few pixels of its outline), or -1. */
  private bodyAt(p: Point): number {
    const poses = this.poses();
    for (let b = this.geometry.length - 1; b >= 0; b--) {
      const pose = poses[b];
      if (!pose) continue;
      const g = this.geometry[b]!;
      if (pointInPolygon(worldPolygon(g, pose), p[0], p[1], g.r + 3 / this.view.scale)) return b;
    }
    return -1;
  }

  private onPointerDown(e: PointerEvent): void {
    this.canvas.focus();
    const p = this.worldAt(e);
    const s = this.screenAt(e);
    const body = this.bodyAt(p);
    if (this.tool === "select") {
      if (body >= 0) this.select(body);
      this.drag = { kind: body >= 0 ? "move" : "pan", start: p, startScreen: s, body, last: p };
    } else if (this.tool === "box") {
      this.drag = { kind: "box", start: p, startScreen: s, body: -1, last: p };
    } else if (this.tool === "spring") {
      this.drag = { kind: "spring", start: p, startScreen: s, body, last: p };
    } else if (this.tool === "polygon") {
      const n = this.newValue("new.sides"), radius = this.newValue("new.radius"), opts = this.newBodyOptions();
      if (n === null || radius === null || !opts) return;
      this.addNewBody(regularPolygon(p, n, radius), opts);
      return;
    } else if (this.tool === "free") {
      const first = this.draft[0];
      if (first && this.draft.length >= 3) {
        const [fx, fy] = [(first[0] - p[0]) * this.view.scale, (first[1] - p[1]) * this.view.scale];
        if (Math.hypot(fx, fy) < 10) {
          this.closeDraft();
          return;
        }
      }
      this.draft.push(p);
      this.hint(`${this.draft.length} vertices; click the first one again or press Enter to close.`);
      this.dirty = true;
      return;
    }
    this.canvas.setPointerCapture(e.pointerId);
  }

  private onPointerMove(e: PointerEvent): void {
    const p = this.worldAt(e);
    this.cursor = p;
    const d = this.drag;
    if (d?.kind === "pan") {
      this.view = { ...this.view, cx: this.view.cx - (p[0] - d.last[0]), cy: this.view.cy - (p[1] - d.last[1]) };
      // the world point under the cursor stays: recompute it in the moved view
      d.last = this.worldAt(e);
    } else if (d) {
      d.last = p;
    }
    if (d || this.tool === "free") this.dirty = true;
  }

  private onPointerUp(e: PointerEvent): void {
    const d = this.drag;
    this.drag = null;
    if (!d) return;
    const p = this.worldAt(e);
    const s = this.screenAt(e);
    const moved = Math.hypot(s[0] - d.startScreen[0], s[1] - d.startScreen[1]);
    if (d.kind === "move" && moved > 3) {
      this.edit((t) => translateBody(t, d.body, p[0] - d.start[0], p[1] - d.start[1]));
    } else if (d.kind === "pan" && moved <= 3) {
      this.select(null);
    } else if (d.kind === "box") {
      if (moved < 6) {
        this.hint("Drag farther to make a box (or use the Box form).", true);
      } else {
        const opts = this.newBodyOptions();
        if (opts) this.addNewBody(boxPoints(d.start, p), opts);
      }
    } else if (d.kind === "spring") {
      const to = this.bodyAt(p);
      if (d.body < 0 && to < 0) this.hint("A spring needs a body at one end at least: start or end it on a body.", true);
      else if (d.body === to) this.hint("Both ends are on the same body: end the spring on another body or in empty space.", true);
      else {
        const k = this.newValue("new.k");
        const l0Input = document.querySelector<HTMLInputElement>('input[data-field="new.l0"]')!;
        const l0 = l0Input.value.trim() === "" ? null : this.newValue("new.l0");
        if (k === null || (l0 === null && l0Input.value.trim() !== "")) return;
        const poses = this.poses();
        this.edit((t) => { addSpring(t, { body: d.body, at: d.start }, { body: to, at: p }, poses, k, l0); });
        this.hint(`Spring from ${d.body < 0 ? "the world" : `body ${d.body}`} to ${to < 0 ? "the world" : `body ${to}`} added.`);
      }
    }
    this.dirty = true;
  }

  private addNewBody(points: Point[], opts: { m: number; r: number; fixed: boolean }): void {
    let made = -1;
    if (this.edit((t) => { made = addBody(t, points, opts); })) {
      this.select(made);
      this.hint(`Body ${made} added (${points.length} vertices, clockwise).`);
    }
  }

  private closeDraft(): void {
    if (this.draft.length < 3) {
      this.hint("A polygon needs at least 3 vertices.", true);
      return;
    }
    const opts = this.newBodyOptions();
    if (!opts) return;
    const pts = this.draft;
    this.draft = [];
    this.addNewBody(pts, opts);
  }

  private onKey(e: KeyboardEvent): void {
    const target = e.target as HTMLElement;
    if (target.tagName === "INPUT" || target.tagName === "SELECT" || target.tagName === "TEXTAREA") return;
    if ((e.ctrlKey || e.metaKey) && e.key.toLowerCase() === "z") {
      this.undo(e.shiftKey);
      e.preventDefault();
      return;
    }
    if (this.tool === "free" && this.draft.length > 0) {
      if (e.key === "Enter") { this.closeDraft(); e.preventDefault(); return; }
      if (e.key === "Escape") { this.draft = []; this.hint("Polygon cancelled."); this.dirty = true; return; }
      if (e.key === "Backspace") { this.draft.pop(); this.dirty = true; e.preventDefault(); return; }
    }
    if (e.key === " ") { $("#rb-play").click(); e.preventDefault(); }
    else if (e.key === "s") $("#rb-step").click();
    else if (e.key === "r") $("#rb-reset").click();
    else if (e.key === "Delete" && this.selected !== null) $("#rb-body-delete").click();
  }

  // --- wiring -----------------------------------------------------------------------------

  private bind(): void {
    $("#rb-play").addEventListener("click", () => {
      if (this.scene.bodies.length === 0) return;
      this.follow = true;
      this.connection.send({ type: this.playing ? "pause" : "play" });
    });
    $("#rb-step").addEventListener("click", () => { this.follow = true; this.connection.send({ type: "step", count: 1 }); });
    $("#rb-reset").addEventListener("click", () => this.connection.send({ type: "reset" }));
    $("#rb-speed").addEventListener("change", () => this.applySpeed());
    $("#rb-contacts").addEventListener("change", () => (this.dirty = true));
    $("#rb-fit").addEventListener("click", () => this.fit());
    const timeline = $<HTMLInputElement>("#rb-timeline");
    timeline.addEventListener("input", () => {
      this.shown = Number(timeline.value);
      this.follow = this.shown >= this.frames.length - 1;
      this.dirty = true;
    });
    $<HTMLSelectElement>("#rb-picker").addEventListener("change", (e) => {
      const name = (e.target as HTMLSelectElement).value;
      if (name) void this.openNamed(name, name !== "*new");
    });
    $("#rb-open").addEventListener("click", () => $<HTMLInputElement>("#rb-file").click());
    $<HTMLInputElement>("#rb-file").addEventListener("change", (e) => {
      const input = e.target as HTMLInputElement;
      const file = input.files?.[0];
      if (file) void this.openFile(file);
      input.value = "";
    });
    $("#rb-export-xml").addEventListener("click", () => void this.exportFile("xml"));
    $("#rb-export-json").addEventListener("click", () => void this.exportFile("json"));
    $("#rb-save").addEventListener("click", () => void this.save(false));
    $("#rb-save-as").addEventListener("click", () => void this.save(true));
    for (const input of document.querySelectorAll<HTMLInputElement>("input[data-field]")) {
      input.addEventListener("change", () => this.onField(input));
    }
    $<HTMLSelectElement>("#rb-integrator").addEventListener("change", (e) => {
      const v = (e.target as HTMLSelectElement).value as RigidSceneJSON["integrator"];
      this.edit((s) => { s.integrator = v; });
    });
    $<HTMLSelectElement>("#rb-response").addEventListener("change", (e) => {
      const v = (e.target as HTMLSelectElement).value;
      this.edit((s) => { s.collision = v ? { detection: "all-pairs", response: v as Response } : null; });
    });
    $<HTMLInputElement>("#rb-gravity-on").addEventListener("change", (e) => {
      const on = (e.target as HTMLInputElement).checked;
      const fx = parseField("gravity.fx", $<HTMLInputElement>('input[data-field="gravity.fx"]').value);
      const fy = parseField("gravity.fy", $<HTMLInputElement>('input[data-field="gravity.fy"]').value);
      this.edit((s) => {
        s.gravity = on ? [{ fx: "value" in fx ? (fx.value as number) : 0, fy: "value" in fy ? (fy.value as number) : -9.81 }] : [];
      });
    });
    $<HTMLInputElement>("#rb-wind-on").addEventListener("change", (e) => {
      const on = (e.target as HTMLInputElement).checked;
      const read = (f: string, d: number) => {
        const r = parseField(f, $<HTMLInputElement>(`input[data-field="${f}"]`).value);
        return "value" in r ? (r.value as number) : d;
      };
      this.edit((s) => {
        s.winds = on ? [{ beta: read("wind.beta", 1), fx: read("wind.fx", 2), fy: read("wind.fy", 0), pointsperedge: read("wind.pointsperedge", 3) }] : [];
      });
    });
    $<HTMLInputElement>("#rb-body-fixed").addEventListener("change", (e) => {
      const fixed = (e.target as HTMLInputElement).checked;
      const b = this.selected;
      if (b !== null) this.edit((s) => { s.bodies[b]!.fixed = fixed; });
    });
    $("#rb-body-delete").addEventListener("click", () => {
      const b = this.selected;
      if (b === null) return;
      this.selected = null;
      this.edit((s) => removeBody(s, b));
    });
    $("#rb-add-box").addEventListener("click", () => {
      const cx = this.newValue("new.box.cx"), cy = this.newValue("new.box.cy");
      const w = this.newValue("new.box.w"), hh = this.newValue("new.box.h");
      const opts = this.newBodyOptions();
      if (cx === null || cy === null || w === null || hh === null || !opts) return;
      this.addNewBody(boxPoints([cx - w / 2, cy - hh / 2], [cx + w / 2, cy + hh / 2]), opts);
    });
    $("#rb-add-polygon").addEventListener("click", () => {
      const n = this.newValue("new.sides"), radius = this.newValue("new.radius");
      const cx = this.newValue("new.poly.cx"), cy = this.newValue("new.poly.cy");
      const opts = this.newBodyOptions();
      if (n === null || radius === null || cx === null || cy === null || !opts) return;
      this.addNewBody(regularPolygon([cx, cy], n, radius), opts);
    });
    for (const radio of document.querySelectorAll<HTMLInputElement>('input[name="tool"]')) {
      radio.addEventListener("change", () => {
        this.tool = radio.value as Tool;
        this.draft = [];
        this.hint(TOOL_HINTS[this.tool]);
        this.canvas.dataset.tool = this.tool;
        this.dirty = true;
      });
    }
    const c = this.canvas;
    c.addEventListener("pointerdown", (e) => this.onPointerDown(e));
    c.addEventListener("pointermove", (e) => this.onPointerMove(e));
    c.addEventListener("pointerup", (e) => this.onPointerUp(e));
    c.addEventListener("pointercancel", () => (this.drag = null));
    c.addEventListener("pointerleave", () => { this.cursor = null; this.dirty = true; });
    c.addEventListener("wheel", (e) => {
      e.preventDefault();
      const before = this.worldAt(e);
      const scale = this.view.scale * Math.exp(-e.deltaY * 0.0015);
      this.view = { ...this.view, scale: Math.max(2, Math.min(5000, scale)) };
      const after = this.worldAt(e);
      this.view = { ...this.view, cx: this.view.cx + before[0] - after[0], cy: this.view.cy + before[1] - after[1] };
      this.dirty = true;
    }, { passive: false });
    document.addEventListener("keydown", (e) => this.onKey(e));
    const resize = () => this.plots.resize(($(".rb-plots").clientWidth - 16) / 2);
    window.addEventListener("resize", resize);
    resize();
  }

  private readonly loop = (now: number): void => {
    if (this.dirty) {
      this.dirty = false;
      this.draw();
    }
    const f = this.shownFrame();
    this.plots.update(now, f ? f.t : null);
    requestAnimationFrame(this.loop);
  };

  private draw(): void {
    const f = this.shownFrame();
    const poses = this.poses();
    const counts = drawScene(this.ctx, this.view, this.scene, this.geometry, poses,
      f && f.n === this.geometry.length ? f : null,
      { contacts: $<HTMLInputElement>("#rb-contacts").checked, selected: this.selected });
    this.drawnContacts = counts.contacts;
    const d = this.drag;
    if (d?.kind === "box") drawPreview(this.ctx, this.view, boxPoints(d.start, d.last), true, null);
    else if (d?.kind === "spring") drawPreview(this.ctx, this.view, [d.start, d.last], false, null);
    else if (d?.kind === "move") {
      const g = this.geometry[d.body], pose = poses[d.body];
      if (g && pose) drawPreview(this.ctx, this.view, worldPolygon(g, { ...pose, x: pose.x + d.last[0] - d.start[0], y: pose.y + d.last[1] - d.start[1] }), true, null);
    } else if (this.tool === "free" && this.draft.length) drawPreview(this.ctx, this.view, this.draft, false, this.cursor);
    const timeline = $<HTMLInputElement>("#rb-timeline");
    timeline.max = String(Math.max(0, this.frames.length - 1));
    timeline.value = String(Math.max(0, this.shown));
    $("#rb-readout").textContent = f
      ? `t = ${f.t.toFixed(3)} s · step ${f.step} of ${this.numSteps} · ${f.k} contact${f.k === 1 ? "" : "s"} · ` +
        `energy ${fmt(f.translational + f.rotational + f.potential)} J · L = ${fmt(f.angular)} kg·m²/s`
      : this.scene.bodies.length ? "t = 0 s" : "no bodies yet";
  }
}

function defaultWind() {
  return { beta: 1, fx: 2, fy: 0, pointsperedge: 3 };
}

function fmt(x: number): string {
  return Math.abs(x) >= 1e4 || (Math.abs(x) < 1e-3 && x !== 0) ? x.toExponential(2) : x.toFixed(3);
}

function baseName(name: string): string {
  return (name.split("/").pop() ?? name).replace(/\.(xml|json)$/i, "") || "scene";
}

new RigidPage();
