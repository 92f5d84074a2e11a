/**
 * The workspace page: gallery and files, the player with its controls and
 * plots, the scene builder, and the connection that streams frames.
 *
 * The page owns the scene being edited (the builder's SceneEditor); the server
 * owns the simulation of the last valid version of it. Every valid edit is
 * sent as a `load` (debounced); frames come back into the FrameStore, which
 * the player and the plots read. The code panel's Python runs on the server;
 * what it defines joins the force types and integrators the builder offers.
 */

import "./style.css";
import { CanvasTools } from "./builder/canvas";
import { BuilderForms } from "./builder/forms";
import { SceneEditor, emptyScene } from "./builder/model";
import { problemPath } from "./builder/validate";
import { Connection, decodeFrame, wsUrl } from "./connection";
import { $, h } from "./dom";
import { CodePanel } from "./editor/panel";
import { FrameStore } from "./frames";
import { ProblemsError, SAVE_CHANGED, SAVE_EXISTS, describeProblem, download, exportText, formatOf, parseFile, saveToWorkspace, type Format } from "./io/files";
import { WebmRecorder, canvasPng, recordGif } from "./io/media";
import { Controls } from "./player/controls";
import { drawingOf, initialPositions, type Drawing } from "./player/drawing";
import { Playback } from "./player/playback";
import { Renderer, type StrainFill } from "./player/renderer";
import type { RasterMode } from "./player/raster";
import { strainRange } from "./player/strain";
import { StrainBar } from "./player/strainbar";
import { View, fitView } from "./player/view";
import { Plots } from "./plots/plots";
import type { InfoResponse, LoadedMessage, Scene, ScenesResponse, ServerMessage, OpenRequest, SaveResponse } from "./protocol";

const AUTOSAVE_KEY = "fosssim.autosave";
const LOAD_DEBOUNCE_MS = 150;
const FRAME_TIMES_KEPT = 600;
/**
 * While playing, the read-out, the timeline and the plots' playhead lines are
 * written at most this often (ms). Each write costs the page a layout and a
 * repaint; at every frame of a big scene, in a browser drawing on the CPU, that
 * is more than drawing the scene. Paused, stepping or scrubbing, they follow at once.
 */
const PLAYING_UI_MS = 100;

interface Autosave {
  name: string;
  scene: Scene;
  savedAt: string;
}

class App {
  info: InfoResponse | null = null;
  readonly store = new FrameStore();
  readonly view = new View();
  readonly editor = new SceneEditor(emptyScene());
  readonly connection: Connection;
  readonly playback: Playback;
  readonly renderer: Renderer;
  readonly forms: BuilderForms;
  readonly tools: CanvasTools;
  readonly controls: Controls;
  readonly plots: Plots;
  readonly strainBar: StrainBar;
  readonly code: CodePanel;
  /** The scene the server is simulating (from its `loaded`), and how to draw it. */
  loaded: LoadedMessage | null = null;
  drawing: Drawing | null = null;
  /** The draft's positions, drawn while no frame of it has arrived. */
  private draftPositions: Float32Array = new Float32Array(0);
  private draftDrawing: Drawing | null = null;
  sceneName = "untitled";
  /** What the workspace file `sceneName` held when opened or last saved (null: not a workspace file). */
  sceneVersion: string | null = null;
  framesReceived = 0;
  readonly frameTimes: number[] = [];
  private lastRaf = 0;
  /** When the read-out, timeline and plots were last brought up to date (rAF time, ms). */
  private lastUiUpdate = -Infinity;
  private replacing = false;
  private loadTimer: ReturnType<typeof setTimeout> | null = null;
  private pendingLoad = false;
  private recorder: WebmRecorder | null = null;
  private readonly canvas = $<HTMLCanvasElement>("#view");
  private readonly overlay = $<HTMLCanvasElement>("#overlay");
  private readonly overlayCtx: CanvasRenderingContext2D;
  private firstDrawn = false;
  private fitPending = true;
  /**
   * After a `code_error` the next paused `state` is the server stopping the run
   * (user code failed while stepping), not an answer to the page: stop playing too.
   */
  private codeFailed = false;

  constructor() {
    this.renderer = new Renderer(this.canvas, $<HTMLCanvasElement>("#view-cpu"));
    // ?raster=cpu|gpu forces how thin edges and small discs are drawn (default: auto).
    const raster = new URLSearchParams(location.search).get("raster");
    if (raster === "cpu" || raster === "gpu" || raster === "auto") this.renderer.rasterMode = raster;
    this.overlayCtx = this.overlay.getContext("2d")!;
    this.connection = new Connection(wsUrl(location), {
      onOpen: () => this.onOpen(),
      onClose: () => {
        this.setConnection(false);
        this.code.disconnected();
      },
      onMessage: (m) => this.onMessage(m),
      onBinary: (b) => this.onFrame(b),
    });
    this.playback = new Playback({ send: (m) => void this.connection.send(m) });
    this.code = new CodePanel({ send: (m) => this.connection.send(m), catalogChanged: () => this.onCatalog() });
    this.forms = new BuilderForms($("#builder"), this.editor, () => this.builderInfo(), () => (this.fitPending = true),
      (text) => this.hint(text));
    this.tools = new CanvasTools(this.overlay, this.editor, {
      view: this.view,
      positions: () => this.shownPositions(),
      radii: () => (this.editing() ? this.draftDrawing : this.drawing)?.radii ?? new Float32Array(0),
      beforeEdit: () => this.rewindForEdit(),
      // The animation loop redraws whenever the view, the frame or a gesture changed.
      redraw: () => undefined,
      status: (text) => this.hint(text),
    });
    this.controls = new Controls(this.playback, this.store, this.view, { redraw: () => undefined, fit: () => this.fit(), finished: () => this.finished() }, () => this.editor.scene.duration);
    this.strainBar = new StrainBar();
    this.plots = new Plots($("#plot-energy"), $("#plot-momentum"), this.store);
    this.editor.onChange((structural) => this.onEdit(structural));
    this.bindMenus();
    this.bindDrop();
    new ResizeObserver(() => this.resize()).observe($("#stage"));
    this.resize();
  }

  // --- start ------------------------------------------------------------------------

  async start(): Promise<void> {
    this.offerAutosave();
    this.connection.connect();
    try {
      this.info = (await (await fetch("api/info")).json()) as InfoResponse;
      this.code.setInfo(this.info);
      $("#workspace").textContent = this.info.workspace ? `Workspace: ${this.info.workspace}` : "Built-in gallery";
      $("#workspace").title = this.info.workspace ?? "";  // the whole path, where the bar cuts it
      ($("#save") as HTMLButtonElement).disabled = !this.info.workspace;
      ($("#save-as") as HTMLButtonElement).disabled = !this.info.workspace;
      const scenes = await this.refreshPicker(null);
      const first = scenes.scenes[0];
      if (first) {
        $<HTMLSelectElement>("#scene-picker").value = first.name;
        await this.openNamed(first.name, true);
      } else {
        this.replaceScene(emptyScene(), "untitled", false);
      }
    } catch (err) {
      this.showProblems([`Could not reach the server: ${String(err)}`]);
    }
  }

  /** Fill the scene picker from the server's list (demos, workspace files); select `selected`. */
  private async refreshPicker(selected: string | null): Promise<ScenesResponse> {
    const scenes = (await (await fetch("api/scenes")).json()) as ScenesResponse;
    const picker = $<HTMLSelectElement>("#scene-picker");
    picker.replaceChildren(
      h("option", { value: "" }, "— choose a scene —"),
      ...scenes.scenes.map((s) => h("option", { value: s.name }, `${s.source === "demo" ? "Demo" : "File"}: ${s.title || s.name}`)),
      h("option", { value: "*fluids" }, "Demo: Stable fluids (paint and stir with the mouse)"),
      h("option", { value: "*new" }, "New empty scene"),
    );
    if (selected !== null && scenes.scenes.some((s) => s.name === selected)) picker.value = selected;
    return scenes;
  }

  async openNamed(name: string, play: boolean): Promise<void> {
    if (name === "*new") {
      this.replaceScene(emptyScene(), "untitled", false);
      return;
    }
    if (name === "*fluids") {
      location.href = "fluids.html"; // fluids have a page of their own
      return;
    }
    // With the user's force types, the server reads the file knowing them (else they are unknown).
    const forces = this.code.catalog.userForces;
    const response = forces.length
      ? await fetch("api/open", { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify({ name, forces } satisfies OpenRequest) })
      : await fetch(`api/scenes/${encodeURIComponent(name)}`);
    const body = (await response.json()) as { scene?: Scene; version?: string | null; problems?: ProblemsError["problems"] };
    if (!response.ok || !body.scene) {
      this.showProblems((body.problems ?? []).map(describeProblem), `${name} could not be opened`);
      return;
    }
    this.replaceScene(body.scene, name, play);
    this.sceneVersion = body.version ?? null;
  }

  replaceScene(scene: Scene, name: string, play: boolean): void {
    this.sceneName = name;
    this.sceneVersion = null; // openNamed sets it for a workspace file
    $("#scene-name").textContent = name;
    const picker = $<HTMLSelectElement>("#scene-picker");
    picker.value = [...picker.options].some((o) => o.value === name) ? name : "";
    this.playback.playing = play;
    this.fitPending = true;
    // Opening a scene is not an edit: the autosave keeps the last scene the user changed.
    this.replacing = true;
    try {
      this.editor.replace(scene);
    } finally {
      this.replacing = false;
    }
    this.sendLoad(true);
  }

  // --- connection ---------------------------------------------------------------------

  private setConnection(up: boolean): void {
    const el = $("#connection");
    el.textContent = up ? "connected" : "reconnecting…";
    el.classList.toggle("bad", !up);
  }

  private onOpen(): void {
    this.setConnection(true);
    this.controls.resendSpeed();
    // After a reconnect the new session knows nothing: send the code that ran, then the scene
    // (which may use the code's forces).
    const code = this.code.resend();
    if (code) this.connection.send(code);
    if (this.editor.scene.particles.length > 0 || this.loaded) this.sendLoad(true);
  }

  /** The server's description with the force types and integrators of the user's code merged in. */
  private builderInfo(): InfoResponse | null {
    if (!this.info) return null;
    return { ...this.info, forces: this.code.catalog.forces, integrators: this.code.catalog.integrators };
  }

  /** The user's code changed what the builder offers: its forms follow the new declarations. */
  private onCatalog(): void {
    this.editor.setForceTypes(this.code.catalog.forces);
    this.forms.render();
  }

  private sendLoad(now: boolean): void {
    if (this.loadTimer !== null) clearTimeout(this.loadTimer);
    const go = () => {
      this.loadTimer = null;
      const scene = this.editor.validScene();
      if (!scene) return;
      this.pendingLoad = this.connection.send({ type: "load", scene });
    };
    if (now) go();
    else this.loadTimer = setTimeout(go, LOAD_DEBOUNCE_MS);
  }

  private onMessage(m: ServerMessage): void {
    switch (m.type) {
      case "loaded":
        this.pendingLoad = false;
        this.codeFailed = false;
        this.loaded = m;
        this.drawing = drawingOf(m.scene, m.triangles);
        this.store.clear(m.n, m.triangles.length);
        this.playback.loaded();
        this.clearProblems();
        break;
      case "problems": {
        this.pendingLoad = false;
        const atFields = new Map<string, string>();
        const lines = m.problems.map((p) => {
          const path = problemPath(p, this.editor.scene);
          if (path) atFields.set(path, p.message);
          return describeProblem(p) + (path ? ` (field ${path})` : "");
        });
        this.editor.setServerErrors(atFields);
        this.forms.refreshErrors();
        this.showProblems(lines, "The server refused this scene; the last valid scene keeps playing");
        break;
      }
      case "state":
        // The server stops by itself at the end of the scene's duration; other
        // `state`s (after load, pause) answer the page's own requests.
        if (!m.playing && this.loaded && m.step >= this.loaded.num_steps && this.playback.following) this.playback.playing = false;
        if (!m.playing && this.codeFailed) this.playback.playing = false;
        this.codeFailed = false;
        break;
      case "error":
        this.playback.playing = false;
        this.showProblems([m.message], "The simulation stopped");
        break;
      case "code_loaded":
        this.code.onCodeLoaded(m);
        break;
      case "code_error":
        // Frames computed before the failure stay; the last good state remains on screen.
        this.codeFailed = true;
        this.code.onCodeError(m);
        break;
      case "output":
        this.code.onOutput(m);
        break;
      case "derivatives":
        this.code.onDerivatives(m);
        break;
      case "fluid_loaded":
        this.pendingLoad = false;
        this.showProblems(["stable-fluids scenes play on the fluids page (Demo: Stable fluids)"], "This is a fluid scene");
        break;
      default: {
        const unknown: never = m;
        console.warn("unknown message from the server", unknown);
      }
    }
  }

  private onFrame(buffer: ArrayBuffer): void {
    if (!this.loaded) return;
    this.framesReceived++;
    try {
      this.store.push(decodeFrame(buffer, this.loaded.n, this.loaded.triangles.length));
    } catch (err) {
      this.showProblems([String(err)], "A frame from the server could not be read");
    }
  }

  // --- editing ------------------------------------------------------------------------

  private onEdit(structural: boolean): void {
    if (structural) this.forms.render();
    else this.forms.refreshErrors();
    this.updateUndoButtons();
    this.draftDrawing = drawingOf(this.editor.scene);
    this.draftPositions = initialPositions(this.editor.scene);
    if (!this.replacing) this.autosave();
    if (this.editor.valid) this.sendLoad(false);
  }

  /** Whether the canvas should show the draft (an edit not yet simulated) rather than frames. */
  private editing(): boolean {
    return this.pendingLoad || this.loadTimer !== null || this.store.count === 0;
  }

  private rewindForEdit(): void {
    if (this.playback.playing) this.playback.pause();
    this.playback.playing = false;
    this.playback.scrub(0, this.store.count);
  }

  private autosave(): void {
    const data: Autosave = { name: this.sceneName, scene: this.editor.scene, savedAt: new Date().toISOString() };
    try {
      localStorage.setItem(AUTOSAVE_KEY, JSON.stringify(data));
    } catch {
      // Storage full or disabled: the scene is still in the page.
    }
  }

  private offerAutosave(): void {
    let saved: Autosave | null = null;
    try {
      saved = JSON.parse(localStorage.getItem(AUTOSAVE_KEY) ?? "null") as Autosave | null;
    } catch {
      saved = null;
    }
    if (!saved?.scene) return;
    const banner = $("#restore");
    $("#restore-text").textContent = `Restore "${saved.name}" as you last edited it (${new Date(saved.savedAt).toLocaleString()})?`;
    banner.hidden = false;
    $("#restore-yes").onclick = () => {
      banner.hidden = true;
      this.replaceScene(saved!.scene, saved!.name, false);
    };
    $("#restore-no").onclick = () => (banner.hidden = true);
  }

  // --- problems -----------------------------------------------------------------------

  showProblems(lines: string[], title = "Problem"): void {
    const box = $("#problems");
    box.hidden = false;
    box.replaceChildren(h("strong", {}, title), h("ul", {}, ...lines.map((l) => h("li", {}, l))), h("button", { class: "icon", "aria-label": "dismiss", onclick: () => (box.hidden = true) }, "×"));
  }

  clearProblems(): void {
    $("#problems").hidden = true;
  }

  // --- menus, files, export -----------------------------------------------------------

  private bindMenus(): void {
    $<HTMLSelectElement>("#scene-picker").addEventListener("change", (e) => {
      const name = (e.target as HTMLSelectElement).value;
      if (name) void this.openNamed(name, true);
    });
    const fileInput = $<HTMLInputElement>("#file-input");
    $("#open").addEventListener("click", () => fileInput.click());
    fileInput.addEventListener("change", () => {
      const file = fileInput.files?.[0];
      if (file) void this.importFile(file);
      fileInput.value = "";
    });
    $("#save").addEventListener("click", () => void this.save(false));
    $("#save-as").addEventListener("click", () => void this.save(true));
    $("#save-xml").addEventListener("click", () => void this.exportScene("xml"));
    $("#save-json").addEventListener("click", () => void this.exportScene("json"));
    $("#export-png").addEventListener("click", () => void this.exportPng());
    $("#export-gif").addEventListener("click", () => void this.exportGif());
    $("#export-webm").addEventListener("click", () => void this.toggleWebm());
    $("#undo").addEventListener("click", () => this.undo(false));
    $("#redo").addEventListener("click", () => this.undo(true));
    window.addEventListener("keydown", (e) => {
      if (!(e.ctrlKey || e.metaKey) || e.altKey) return;
      // Ctrl+S saves the scene, Ctrl+Shift+S asks for a name; in the code editor it is the editor's.
      if (e.key.toLowerCase() === "s" && !(e.target as HTMLElement).closest("[contenteditable]")) {
        e.preventDefault();
        if (!$<HTMLButtonElement>("#save").disabled) void this.save(e.shiftKey);
        return;
      }
      // In a text field the browser's own undo of its text applies.
      if ((e.target as HTMLElement).closest("input[type=text], textarea, [contenteditable]")) return;
      const key = e.key.toLowerCase();
      if (key !== "z" && key !== "y") return;
      e.preventDefault();
      this.undo(key === "y" || e.shiftKey);
    });
  }

  /** Undo (or redo) an edit of the scene; the simulation starts again from the result. */
  private undo(redo: boolean): void {
    const done = redo ? this.editor.redo() : this.editor.undo();
    this.hint(done ? (redo ? "Redone." : "Undone.") : `Nothing to ${redo ? "redo" : "undo"}.`);
  }

  /** A line under the canvas saying what the last action did. */
  private hint(text: string): void {
    $("#canvas-hint").textContent = text;
  }

  private updateUndoButtons(): void {
    $<HTMLButtonElement>("#undo").disabled = !this.editor.canUndo;
    $<HTMLButtonElement>("#redo").disabled = !this.editor.canRedo;
  }

  private bindDrop(): void {
    const zone = document.body;
    zone.addEventListener("dragover", (e) => {
      e.preventDefault();
      zone.classList.add("dropping");
    });
    zone.addEventListener("dragleave", () => zone.classList.remove("dropping"));
    zone.addEventListener("drop", (e) => {
      e.preventDefault();
      zone.classList.remove("dropping");
      const file = e.dataTransfer?.files[0];
      if (file) void this.importFile(file);
    });
  }

  async importFile(file: File): Promise<void> {
    try {
      const scene = await parseFile(file, this.code.catalog.userForces);
      this.replaceScene(scene, file.name, true);
    } catch (err) {
      if (err instanceof ProblemsError) this.showProblems(err.problems.map(describeProblem), `${file.name} could not be opened`);
      else this.showProblems([String(err)], `${file.name} could not be opened`);
    }
  }

  private baseName(): string {
    return this.sceneName.replace(/\.(xml|json)$/i, "") || "scene";
  }

  private async exportScene(format: Format): Promise<void> {
    if (this.refuseInvalid("Not exported")) return;
    try {
      const text = await exportText(this.editor.scene, format, this.code.catalog.userForces);
      download(new Blob([text], { type: format === "xml" ? "application/xml" : "application/json" }), `${this.baseName()}.${format}`);
    } catch (err) {
      this.showProblems(err instanceof ProblemsError ? err.problems.map(describeProblem) : [String(err)], "Could not export the scene");
    }
  }

  /**
   * Save (Ctrl+S) writes over the file the scene came from, as long as that file still
   * holds what was opened; Save as (Ctrl+Shift+S), or Save of a scene with no file, asks
   * for a name. Replacing any other file, or one changed on disk, asks first.
   */
  private async save(asNew: boolean): Promise<void> {
    if (this.refuseInvalid("Not saved")) return;
    const isFile = formatOf(this.sceneName) !== null;
    // Only a file opened from (or saved into) the workspace has a version: an imported
    // file of the same name in the workspace is another file.
    const own = isFile && this.sceneVersion !== null && !asNew;
    const name = own ? this.sceneName : prompt("Save in the workspace as (name.xml or name.json):", isFile ? this.sceneName : `${this.baseName()}.json`);
    if (!name) return;
    const format = formatOf(name) ?? "json";
    const scene = this.editor.scene;
    const forces = this.code.catalog.userForces;
    try {
      let saved: SaveResponse;
      try {
        saved = await saveToWorkspace(name, scene, format, own, forces, own ? this.sceneVersion : null);
      } catch (err) {
        if (!(err instanceof ProblemsError && (err.status === SAVE_EXISTS || err.status === SAVE_CHANGED))) throw err;
        const why = err.status === SAVE_CHANGED ? "has changed on disk since it was opened" : "exists already in the workspace";
        if (!confirm(`${name} ${why}. Replace it?`)) return;
        saved = await saveToWorkspace(name, scene, format, true, forces, null);
      }
      this.sceneName = saved.name;
      this.sceneVersion = saved.version;
      $("#scene-name").textContent = saved.name;
      this.hint(`Saved ${saved.name}.`);
      await this.refreshPicker(saved.name);
    } catch (err) {
      this.showProblems(err instanceof ProblemsError ? err.problems.map(describeProblem) : [String(err)], "Not saved");
    }
  }

  /**
   * While fields are marked bad the scene in the forms is not the one that
   * plays, and neither may be what the user means to keep: say so, and do not
   * save or export. True when refused.
   */
  private refuseInvalid(title: string): boolean {
    if (this.editor.valid) return false;
    const bad = this.editor.problems();
    this.showProblems([`${bad.length} field${bad.length === 1 ? " has a problem" : "s have problems"} (marked in the scene builder); fix ${bad.length === 1 ? "it" : "them"} first:`,
      ...bad.slice(0, 8), ...(bad.length > 8 ? [`... and ${bad.length - 8} more`] : [])], title);
    return true;
  }

  private async exportPng(): Promise<void> {
    // The exports read the WebGL canvas: the whole picture must be drawn there.
    this.renderer.singleCanvas = true;
    let png: Promise<Blob>;
    try {
      this.draw(true);
      png = canvasPng(this.canvas); // the canvas is read now, in this task
    } finally {
      this.renderer.singleCanvas = false;
      this.draw(true);
    }
    download(await png, `${this.baseName()}.png`);
  }

  private async exportGif(): Promise<void> {
    const button = $<HTMLButtonElement>("#export-gif");
    if (this.store.count === 0) return;
    button.disabled = true;
    const shown = this.playback.index;
    this.renderer.singleCanvas = true;
    try {
      const blob = await recordGif(this.canvas, this.store.count, (k) => this.drawFrame(k), {
        onProgress: (done, total) => (button.textContent = `GIF ${Math.round((100 * done) / total)}%`),
      });
      download(blob, `${this.baseName()}.gif`);
    } finally {
      button.textContent = "GIF";
      button.disabled = false;
      this.renderer.singleCanvas = false;
      this.drawFrame(shown);
    }
  }

  private async toggleWebm(): Promise<void> {
    const button = $("#export-webm");
    if (this.recorder) {
      const recorder = this.recorder;
      this.recorder = null; // before waiting: the loop must not stop it twice
      this.renderer.singleCanvas = false;
      const blob = await recorder.stop();
      button.textContent = "● WebM";
      button.classList.remove("recording");
      download(blob, `${this.baseName()}.webm`);
      return;
    }
    try {
      this.recorder = new WebmRecorder(this.canvas);
      this.renderer.singleCanvas = true;
      button.textContent = "■ Stop recording";
      button.classList.add("recording");
      if (!this.playback.playing) this.playback.play(this.store.count, this.finished());
    } catch (err) {
      this.showProblems([String(err)], "Cannot record");
    }
  }

  // --- drawing ------------------------------------------------------------------------

  private resize(): void {
    const stage = $("#stage");
    const w = stage.clientWidth;
    const hgt = stage.clientHeight;
    const dpr = window.devicePixelRatio || 1;
    this.view.resize(w, hgt);
    this.renderer.resize(w, hgt, dpr);
    this.overlay.width = Math.round(w * dpr);
    this.overlay.height = Math.round(hgt * dpr);
    this.overlayCtx.setTransform(dpr, 0, 0, dpr, 0, 0);
    this.plots.resize($("#plots").clientWidth / 2 - 16);
  }

  fit(): void {
    this.view.set(fitView(this.editor.scene.viewport, this.shownPositions(), this.editor.scene.particles, this.view.width / this.view.height));
  }

  /** The positions drawn now: the draft's while an edit is on its way, else the playhead's frame. */
  shownPositions(): Float32Array {
    if (this.editing()) return this.draftPositions;
    return this.store.positions(Math.min(this.playback.index, this.store.count - 1));
  }

  private drawFrame(k: number): void {
    if (!this.drawing || k >= this.store.count) return;
    const paths = this.drawing.paths.map((p) => this.store.trail(k, p.particle, p.points));
    this.renderer.draw(this.store.positions(k), this.view, paths, this.strainFill(k));
  }

  /** Whether the run has reached the scene's duration: the newest frame is its last step. */
  private finished(): boolean {
    const n = this.store.count;
    return this.loaded !== null && n > 0 && this.store.stepAt(n - 1) >= this.loaded.num_steps;
  }

  /** Whether the drawn scene has constant strain triangles. */
  private hasTriangles(): boolean {
    return (this.drawing?.triangles.length ?? 0) > 0;
  }

  /** The range of the strain colours now: from the largest |strain| of the run so far. */
  strainRange(): number {
    return strainRange(this.store.maxAbsStrain);
  }

  /** How frame k's triangles are filled, or null when strain colours are off or absent. */
  private strainFill(k: number): StrainFill | null {
    if (!this.strainBar.shown(this.hasTriangles())) return null;
    return { strain: this.store.strain(k), range: this.strainRange() };
  }

  /** What the last drawn picture showed; an unchanged picture is not drawn again. */
  private drawnKey = "";

  private pictureKey(editing: boolean): string {
    const v = this.view;
    const frame = editing ? -1 : this.playback.index;
    const first = this.store.count > 0 ? this.store.stepAt(0) : -1;
    const strain = this.strainBar.shown(this.hasTriangles()) ? this.strainRange() : 0;
    return `${strain}|${frame}|${first}|${this.store.count > 0 ? this.store.stepAt(Math.min(frame, this.store.count - 1)) : -1}|${v.cx}|${v.cy}|${v.half}|${v.width}|${v.height}|${this.canvas.width}|${this.canvas.height}`;
  }

  draw(force = false): void {
    const editing = this.editing();
    const drawingNow = editing ? this.draftDrawing : this.drawing;
    const key = this.pictureKey(editing);
    if (!force && key === this.drawnKey && drawingNow === this.uploaded && this.tools.gesture.kind === "none" && !this.recorder && this.overlayClean) return;
    this.drawnKey = key;
    const drawing = editing ? this.draftDrawing : this.drawing;
    if (drawing && drawing !== this.uploaded) {
      this.renderer.setDrawing(drawing);
      this.uploaded = drawing;
    }
    if (editing) {
      if (drawing) this.renderer.draw(this.draftPositions, this.view, []);
    } else {
      this.drawFrame(this.playback.index);
    }
    // The overlay canvas is only touched when it shows something or must be cleared:
    // a canvas written to is painted and composited again, which costs a frame's budget
    // in a browser without a GPU.
    const atStart = editing || (this.playback.index === 0 && !this.playback.playing);
    const shown = this.tools.overlayShown(atStart);
    if (shown || !this.overlayBlank) {
      const ctx = this.overlayCtx;
      ctx.clearRect(0, 0, this.view.width, this.view.height);
      if (shown) this.tools.drawOverlay(ctx, atStart);
      this.overlayBlank = !shown;
    }
    this.overlayClean = this.tools.gesture.kind === "none";
    this.firstDrawn = true;
  }

  /** False while the overlay shows a gesture that has just ended (draw once more to clear it). */
  private overlayClean = true;
  /** Whether the overlay canvas is clear now. */
  private overlayBlank = true;

  /** The Drawing whose arrays are on the GPU now. */
  private uploaded: Drawing | null = null;

  /** The animation loop: playhead, drawing, controls, plots; records frame intervals. */
  loop = (now: number): void => {
    if (this.lastRaf > 0) {
      this.frameTimes.push(now - this.lastRaf);
      if (this.frameTimes.length > FRAME_TIMES_KEPT) this.frameTimes.splice(0, this.frameTimes.length - FRAME_TIMES_KEPT);
    }
    this.lastRaf = now;
    this.playback.tick(this.store);
    if (this.fitPending && (this.store.count > 0 || this.editor.scene.particles.length === 0)) {
      this.fitPending = false;
      this.fit();
    }
    this.draw();
    // A film of the run ends with it.
    if (this.recorder && !this.playback.playing && this.finished()) void this.toggleWebm();
    if (!this.playback.playing || now - this.lastUiUpdate >= PLAYING_UI_MS) {
      this.lastUiUpdate = now;
      this.controls.update();
      this.strainBar.update(this.hasTriangles() && !this.editing(), this.strainRange());
      this.plots.update(now, this.playback.index);
    }
    requestAnimationFrame(this.loop);
  };

  /** What tests and benchmarks read (and the name agreed in the project notes). */
  expose(): void {
    const app = this;
    (window as unknown as { __fosssim: unknown }).__fosssim = {
      get frameTimes() { return app.frameTimes; },
      get framesReceived() { return app.framesReceived; },
      get frames() { return app.store.count; },
      get playhead() { return app.playback.index; },
      get playing() { return app.playback.playing; },
      get step() { return app.store.count ? app.store.stepAt(app.playback.index) : null; },
      get t() { return app.store.count ? app.store.t.data[app.playback.index] : null; },
      get ready() { return app.firstDrawn && app.store.count > 0 && !app.editing(); },
      get scene() { return app.editor.scene; },
      get valid() { return app.editor.valid; },
      get view() { return { cx: app.view.cx, cy: app.view.cy, half: app.view.half, width: app.view.width, height: app.view.height }; },
      positions: () => Array.from(app.shownPositions()),
      worldToScreen: (x: number, y: number) => app.view.worldToScreen(x, y),
      loadScene: (scene: Scene, play = true) => app.replaceScene(scene, "benchmark", play),
      fit: () => app.fit(),
      dropConnection: () => app.connection.drop(),
      /** Mean ms of drawing the shown frame `repeats` times, waiting for the GPU each time. */
      timeDraw: (repeats = 20) => {
        const gl = app.renderer.gl;
        const pixel = new Uint8Array(4);
        const t0 = performance.now();
        for (let k = 0; k < repeats; k++) {
          app.draw(true);
          gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel); // waits for the drawing
        }
        return (performance.now() - t0) / repeats;
      },
      get connected() { return app.connection.open; },
      /** How thin edges and small discs are drawn: the mode (settable), the GL renderer, and what the last frame did. */
      get raster() {
        const r = app.renderer;
        return { mode: r.rasterMode, renderer: r.rendererName, software: r.software, cpuEdges: r.lastCpu.edges, cpuDiscs: r.lastCpu.discs, cpuCanvas: r.lastCpu.whole };
      },
      setRaster: (mode: RasterMode) => {
        app.renderer.rasterMode = mode;
        app.draw(true);
      },
      /** The strain colour map's range (R of [-R, R]) and whether triangles are filled now. */
      get strainRange() { return app.strainRange(); },
      get strainShown() { return app.strainBar.shown((app.drawing?.triangles.length ?? 0) > 0) && !app.editing(); },
      /** Strain (T float32 as numbers) of the frame shown, [] without triangles. */
      strain: () => (app.store.count && app.store.triangles ? Array.from(app.store.strain(Math.min(app.playback.index, app.store.count - 1))) : []),
      get triangles() { return app.loaded?.triangles ?? []; },
      /** The code panel: its text, what runs, its file, the status line and the cursor's line. */
      code: {
        get text() { return app.code.editor.text; },
        get state() { return app.code.state; },
        get forceTypes() { return app.code.catalog.forces.map((f) => f.type); },
        get integrators() { return app.code.catalog.integrators; },
      },
    };
  }
}

const app = new App();
app.expose();
requestAnimationFrame(app.loop);
void app.start();
