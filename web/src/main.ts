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
import { Renderer, type OffThreadMode, type StrainFill } from "./player/renderer";
import type { RasterMode } from "./player/raster";
import { strainRange } from "./player/strain";
import { StrainBar } from "./player/strainbar";
import { View } from "./player/view";
import { Camera, type CameraMode } from "./player/camera";
import { PhaseTimes } from "./player/perf";
import { Plots } from "./plots/plots";
import { CompareMode } from "./compare/mode";
import { isVariantFrame } from "./compare/runs";
import { ShareError, decodeShare, isShareFragment, shareUrl } from "./share/link";
import { StudyPanel } from "./study/panel";
import { ExercisesPanel } from "./exercises/panel";
import { Help } from "./help/overlay";
import type { InfoResponse, LoadedMessage, Scene, ScenesResponse, ServerMessage, OpenRequest, SaveResponse } from "./protocol";

const AUTOSAVE_KEY = "fosssim.autosave";
const LOAD_DEBOUNCE_MS = 150;
/** Scenes at least this large (bytes of JSON) show their upload's progress. */
const UPLOAD_SHOWN_BYTES = 1_000_000;
const DEFAULT_HINT = "Click to add a particle; drag to pan; wheel to zoom. Keys: space, s, r, arrows, + and −; ? for help.";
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
  /** Keeps the motion in sight: the whole run, or following the particles. */
  readonly camera = new Camera(this.view);
  readonly editor = new SceneEditor(emptyScene());
  readonly connection: Connection;
  readonly playback: Playback;
  readonly renderer: Renderer;
  readonly forms: BuilderForms;
  readonly tools: CanvasTools;
  readonly controls: Controls;
  readonly plots: Plots;
  readonly study: StudyPanel;
  readonly strainBar: StrainBar;
  readonly code: CodePanel;
  /** Compare runs: while it is active, the player shows its runs instead of the single run. */
  readonly compare: CompareMode;
  readonly help: Help;
  /** The exercises: picker, instructions, Check, the reference drawn as a ghost. */
  readonly exercises: ExercisesPanel;
  /** The run stopped on an error (a NaN, a solver failure): the next valid edit plays again. */
  private stoppedByError = false;
  /** The problems box holds a notice that a scene's loading must not clear (see showProblems). */
  private stickyProblems = false;
  /** Whether the connection ever opened (the banner is for a server that went away). */
  private everConnected = false;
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
  /** Pictures of a frame other than the one shown before that reached the canvas (frames that reached the screen). */
  framesShown = 0;
  private lastShownStep = -1;
  /** Main-thread time by phase (`player/perf.ts`), for the benchmark. */
  readonly perf = new PhaseTimes();
  readonly frameTimes: number[] = [];
  private lastRaf = 0;
  private lastTick = 0;
  /** When the read-out, timeline and plots were last brought up to date (rAF time, ms). */
  private lastUiUpdate = -Infinity;
  private replacing = false;
  private loadTimer: ReturnType<typeof setTimeout> | null = null;
  private pendingLoad = false;
  private recorder: WebmRecorder | null = null;
  readonly canvas = $<HTMLCanvasElement>("#view");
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
    this.renderer.onShown = (step) => {
      if (step === this.lastShownStep) return;
      this.lastShownStep = step;
      this.framesShown++;
    };
    // ?raster=cpu|gpu forces how thin edges and small discs are drawn (default: auto).
    const raster = new URLSearchParams(location.search).get("raster");
    if (raster === "cpu" || raster === "gpu" || raster === "auto") this.renderer.rasterMode = raster;
    this.overlayCtx = this.overlay.getContext("2d")!;
    this.connection = new Connection(wsUrl(location), {
      onOpen: () => this.onOpen(),
      onClose: () => {
        this.setConnection(false);
        this.code.disconnected();
        this.compare.disconnected();
        this.study?.disconnected();
        this.exercises.disconnected();
      },
      onMessage: (m) => this.onMessage(m),
      onBinary: (b) => this.onFrame(b),
    });
    this.playback = new Playback({ send: (m) => void this.connection.send(m) });
    this.code = new CodePanel({ send: (m) => this.connection.send(m), catalogChanged: () => this.onCatalog() });
    this.forms = new BuilderForms($("#builder"), this.editor, () => this.builderInfo(), () => (this.fitPending = true),
      (text) => this.hint(text), () => this.tools.newParticle());
    this.tools = new CanvasTools(this.overlay, this.editor, {
      view: this.view,
      positions: () => this.shownPositions(),
      radii: () => this.shownRadii(),
      beforeEdit: () => this.rewindForEdit(),
      // The animation loop redraws whenever the view, the frame or a gesture changed;
      // a selection made with the keys changes none of them.
      redraw: () => {
        this.drawnKey = "";
      },
      status: (text) => this.hint(text),
    });
    this.controls = new Controls(this.playback, this.timeline(), this.view, { redraw: () => undefined, fit: () => this.fit(), finished: () => this.finished(), setCameraMode: (m) => this.setCameraMode(m) }, () => this.loaded?.scene.duration ?? this.editor.scene.duration);
    this.strainBar = new StrainBar();
    this.plots = new Plots($("#plot-energy"), $("#plot-momentum"), this.store);
    this.study = new StudyPanel($("#study-panel"), $("#study-toggle"), {
      send: (m) => this.connection.send(m),
      integrators: () => this.info?.integrators ?? [],
      scene: () => ({ integrator: this.editor.scene.integrator.type, duration: this.editor.scene.duration, dt: this.editor.scene.integrator.dt }),
    });
    this.help = new Help($("#help"));
    this.exercises = new ExercisesPanel({
      send: (m) => this.connection.send(m),
      code: this.code,
      overlays: this.renderer.overlays,
      frames: this.store,
      openScene: (scene, name) => this.replaceScene(scene, name, false),
      sceneName: () => this.sceneName,
      seek: (k) => this.playback.scrub(k, this.store.count),
    });
    this.compare = new CompareMode({
      send: (m) => this.connection.send(m),
      integrators: () => this.code.catalog.integrators,
      scene: () => this.loaded?.scene ?? this.editor.scene,
      drawing: () => this.drawing,
      problem: (lines, title) => this.showProblems(lines, title),
      leave: () => {
        this.resize();
        this.draw(true);
      },
    }, this.playback, this.view, this.renderer);
    this.editor.onChange((structural) => this.onEdit(structural));
    this.bindMenus();
    this.bindDrop();
    new ResizeObserver(() => this.resize()).observe($("#stage"));
    this.resize();
  }

  // --- start ------------------------------------------------------------------------

  async start(): Promise<void> {
    // A shared link (#s=...) opens its scene instead of the gallery's first.
    const shared = isShareFragment(location.hash) ? location.hash : null;
    if (!shared) this.offerAutosave();
    this.connection.connect();
    try {
      this.info = (await (await fetch("api/info")).json()) as InfoResponse;
      this.code.setInfo(this.info);
      // Only the folder's own name: the bar has room for it, the tooltip has the whole path.
      $("#workspace").textContent = this.info.workspace ? `Workspace: ${this.info.workspace.replace(/[\\/]+$/, "").split(/[\\/]/).pop()}` : "Built-in gallery";
      $("#workspace").title = this.info.workspace ?? "";
      ($("#save") as HTMLButtonElement).disabled = !this.info.workspace;
      ($("#save-as") as HTMLButtonElement).disabled = !this.info.workspace;
      const scenes = await this.refreshPicker(null);
      const first = scenes.scenes[0];
      if (shared && (await this.openShared(shared))) {
        // opened from the link
      } else if (first) {
        $<HTMLSelectElement>("#scene-picker").value = first.name;
        await this.openNamed(first.name, true);
      } else {
        this.replaceScene(emptyScene(), "untitled", false);
      }
      await this.exercises.start(); // reopens the exercise of the last visit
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
      // A file is listed by name with its description (the whole of it in the tooltip).
      ...scenes.scenes.map((s) => h("option", { value: s.name, title: s.description || s.title },
        s.source === "demo" ? `Demo: ${s.title || s.name}` : `File: ${s.name}${s.description ? ` — ${s.description}` : ""}`)),
      h("option", { value: "*fluids" }, "Demo: Stable fluids (paint and stir with the mouse)"),
      // rigid bodies have a page of their own, which lists these demos (server/rigid_routes.py)
      h("option", { value: "*rigid:rigid-box-stack" }, "Demo: Rigid bodies: a stack of boxes settling on a slab"),
      h("option", { value: "*rigid:rigid-box-pendulum" }, "Demo: Rigid bodies: a pendulum of boxes on springs"),
      h("option", { value: "*rigid:rigid-windmill" }, "Demo: Rigid bodies: a windmill turned by the wind"),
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
    if (name.startsWith("*rigid:")) {
      location.href = `rigid.html?scene=${encodeURIComponent(name.slice(7))}`; // and so do rigid bodies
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
    this.stoppedByError = false;
    this.controls.resetSpeed(); // a new scene starts at 1x
    // Opening a scene is not an edit: the autosave keeps the last scene the user changed.
    this.replacing = true;
    try {
      this.editor.replace(scene);
    } finally {
      this.replacing = false;
    }
    this.camera.restart(this.editor.scene.viewport, this.editor.scene.halfplanes, false);
    this.sendLoad(true);
  }

  // --- connection ---------------------------------------------------------------------

  private setConnection(up: boolean): void {
    const el = $("#connection");
    el.textContent = up ? "connected" : "reconnecting…";
    el.classList.toggle("bad", !up);
    // Without the server nothing plays: the player says so, greyed, rather than toggling in vain.
    const gone = !up && this.everConnected;
    if (up) this.everConnected = true;
    $("#offline").hidden = !gone;
    document.querySelector(".player")?.classList.toggle("offline-player", gone);
    for (const id of ["#play", "#step", "#reset"]) $<HTMLButtonElement>(id).disabled = gone;
    if (gone) {
      this.playback.playing = false;
      this.hint("The server is not answering; reconnecting…");
      $("#upload").hidden = true;
    } else if (up) {
      this.hint(DEFAULT_HINT);
    }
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
      const particles = scene.particles.length; // now: the progress is reported after edits may follow
      this.pendingLoad = this.connection.send({ type: "load", scene }, (sent, total) => this.uploadProgress(sent, total, particles));
    };
    if (now) go();
    else this.loadTimer = setTimeout(go, LOAD_DEBOUNCE_MS);
  }

  /**
   * A large scene takes seconds to send and to build: say how far it is, and
   * that the scene shown is the new one's draft until the server has it.
   */
  private uploadProgress(sent: number, total: number, particles: number): void {
    const box = $("#upload");
    if (total < UPLOAD_SHOWN_BYTES) return;
    box.hidden = false;
    const mb = (total / 1e6).toFixed(1);
    $<HTMLProgressElement>("#upload-progress").value = sent / total;
    $("#upload-text").textContent = sent < total
      ? `Sending the scene (${particles.toLocaleString("en")} particles, ${mb} MB): ${Math.round((100 * sent) / total)}%`
      : `The server is building the scene (${particles.toLocaleString("en")} particles)…`;
  }

  /** The scene's own words (its description) above the player. */
  private showDescription(): void {
    const el = $("#scene-description");
    const text = this.editor.scene.description.trim();
    if (el.textContent !== text) el.textContent = text;
    el.title = text; // the whole of it, where two lines cut it
    el.hidden = text === "";
  }

  private onMessage(m: ServerMessage): void {
    switch (m.type) {
      case "loaded":
        this.pendingLoad = false;
        this.codeFailed = false;
        this.loaded = m;
        this.drawing = drawingOf(m.scene, m.triangles);
        this.store.clear(m.n, m.triangles.length);
        this.exercises.sceneLoaded();
        $("#upload").hidden = true;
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
        // Comparing: the server stops by itself at the end, or when every run has failed.
        if (this.compare.runs) {
          if (!m.playing && this.playback.following && (this.compare.runs.finished() || m.step >= this.compare.runs.info.num_steps)) this.playback.playing = false;
          break;
        }
        // The server stops by itself at the end of the scene's duration; other
        // `state`s (after load, pause) answer the page's own requests.
        // A `state` sent before the server took a load the page has sent ends the previous
        // scene's run: it must not stop the new scene from playing.
        if (!m.playing && this.loaded && !this.pendingLoad && this.loadTimer === null
            && m.step >= this.loaded.num_steps && this.playback.following) this.playback.playing = false;
        if (!m.playing && this.codeFailed) this.playback.playing = false;
        this.codeFailed = false;
        break;
      case "error":
        this.playback.playing = false;
        this.stoppedByError = this.loaded !== null;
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
      case "exercise_checked":
        this.exercises.onChecked(m);
        break;
      case "derivatives":
        this.code.onDerivatives(m);
        break;
      case "fluid_loaded":
        this.pendingLoad = false;
        this.showProblems(["stable-fluids scenes play on the fluids page (Demo: Stable fluids)"], "This is a fluid scene");
        break;
      case "rigid_loaded":
        this.pendingLoad = false;
        this.showProblems(["rigid-body scenes play on the rigid-body page (Demo: Rigid bodies)"], "This is a rigid-body scene");
        break;
      case "study_progress":
        this.study.onProgress(m);
        break;
      case "study_result":
        this.study.onResult(m);
        break;
      case "compare_loaded":
        this.compare.onLoaded(m);
        break;
      case "variant_failed":
        this.compare.onFailed(m);
        break;
      case "compare_ended":
        this.compare.onEnded(m);
        break;
      default: {
        const unknown: never = m;
        console.warn("unknown message from the server", unknown);
      }
    }
  }

  private onFrame(buffer: ArrayBuffer): void {
    if (!this.loaded) return;
    const t0 = performance.now();
    this.framesReceived++;
    try {
      if (isVariantFrame(buffer)) {
        this.compare.onFrame(buffer); // a comparison's run (or a late one of a comparison ended)
        return;
      }
      const n = this.loaded.n;
      // Decoded straight into the store's memory (100,000 particles: no 0.8 MB array a frame).
      const into = this.store.n === n ? this.store.nextPositions() : undefined;
      this.store.push(decodeFrame(buffer, n, this.loaded.triangles.length, into));
    } catch (err) {
      this.showProblems([String(err)], "A frame from the server could not be read");
    } finally {
      this.perf.add("message", t0);
    }
  }

  /**
   * What the timeline, the read-out and the play button read: the single run's
   * frames, or while comparing the comparison's clock (every run's frame k).
   */
  private timeline(): Pick<FrameStore, "count" | "t" | "stepAt" | "dropped"> {
    const app = this;
    const active = () => app.compare?.runs ?? app.store;
    return {
      get count() { return active().count; },
      get t() { return active().t; },
      get dropped() { return active().dropped; },
      stepAt: (k: number) => active().stepAt(k),
    };
  }

  // --- share by link (share/link.ts) ---------------------------------------------------

  /** The address Copy link made last (also put in the address bar), or null. */
  lastShared: string | null = null;

  /** Put the scene (and the code that runs) in a link: the clipboard and the address bar. */
  private async copyLink(): Promise<void> {
    if (this.refuseInvalid("No link made")) return;
    const code = this.code.state.running ?? undefined;
    let url: string;
    try {
      url = await shareUrl(location.href, { scene: this.editor.scene, ...(code ? { code } : {}) });
    } catch (err) {
      if (err instanceof ShareError && err.kind === "too-big") {
        this.shareBanner(err.message, true);
        return;
      }
      throw err;
    }
    history.replaceState(null, "", url);
    this.lastShared = url;
    try {
      await navigator.clipboard.writeText(url);
      this.hint(`Link copied (${url.length} characters): it holds the whole scene${code ? " and your code" : ""}; no server keeps it.`);
    } catch {
      this.hint("The link is in the address bar (the browser did not let the page write the clipboard): copy it from there.");
    }
  }

  /** The banner under the top bar, with "Download the scene as a file" when the scene was too big. */
  private shareBanner(text: string, offerFile: boolean): void {
    $("#share-text").textContent = text;
    $("#share-save").hidden = !offerFile;
    $("#share-banner").hidden = false;
  }

  /**
   * Open the scene of a link, paused at t = 0; its code goes into the editor,
   * not run. False (and a message; the user's own work untouched) for a link
   * that cannot be read.
   */
  private async openShared(hash: string): Promise<boolean> {
    try {
      const shared = await decodeShare(hash);
      this.replaceScene(shared.scene, "shared scene", false);
      if (shared.code !== undefined) {
        this.code.editor.setText(shared.code);
        this.code.setOpen(true);
        this.shareBanner("This link brings Python code: it is in the editor and has not run. Running code from a link is your choice: read it, then press Run.", false);
      }
      return true;
    } catch (err) {
      const why = err instanceof ShareError ? err.message : String(err);
      this.showProblems([`${why}.`, "Your own work is as you left it."], "This link's scene could not be opened", true);
      history.replaceState(null, "", location.pathname + location.search);
      this.offerAutosave();
      return false;
    }
  }

  // --- editing ------------------------------------------------------------------------

  private onEdit(structural: boolean): void {
    if (structural) this.forms.render();
    else this.forms.refreshErrors();
    this.updateUndoButtons();
    this.draftDrawing = drawingOf(this.editor.scene);
    this.draftPositions = initialPositions(this.editor.scene);
    if (!this.replacing) this.camera.restart(this.editor.scene.viewport, this.editor.scene.halfplanes, true);
    if (!this.replacing) this.autosave();
    this.showDescription();
    // After a run stopped on an error, a valid edit plays again ("edits play at once").
    if (this.editor.valid && this.stoppedByError && !this.replacing) {
      this.stoppedByError = false;
      this.playback.playing = true;
    }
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

  /**
   * Show problems in the box under the top bar. A `sticky` notice (a link that could not be
   * opened) stays until the user dismisses it or other problems replace it: the scene loaded
   * right after it would otherwise clear it before it is read.
   */
  showProblems(lines: string[], title = "Problem", sticky = false): void {
    const box = $("#problems");
    box.hidden = false;
    this.stickyProblems = sticky;
    box.replaceChildren(h("strong", {}, title), h("ul", {}, ...lines.map((l) => h("li", {}, l))), h("button", { class: "icon", "aria-label": "dismiss", onclick: () => { box.hidden = true; this.stickyProblems = false; } }, "×"));
  }

  /** Hide the problems of the previous scene (a sticky notice stays). */
  clearProblems(): void {
    if (!this.stickyProblems) $("#problems").hidden = true;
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
    $("#share-link").addEventListener("click", () => void this.copyLink());
    $("#share-dismiss").addEventListener("click", () => ($("#share-banner").hidden = true));
    $("#share-save").addEventListener("click", () => {
      $("#share-banner").hidden = true;
      void this.exportScene("json");
    });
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
    const el = $("#canvas-hint");
    el.textContent = text;
    el.title = text;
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
      const blob = await recordGif(this.canvas, this.store.count, (k) => this.drawFrame(k, true), {
        onProgress: (done, total) => (button.textContent = `GIF ${Math.round((100 * done) / total)}%`),
      });
      download(blob, `${this.baseName()}.gif`);
    } finally {
      button.textContent = "GIF";
      button.disabled = false;
      this.renderer.singleCanvas = false;
      this.drawFrame(shown, true);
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
    this.compare?.resize($("#plots").clientWidth - 16);
  }

  fit(): void {
    if (this.compare.active) {
      this.compare.fit();
      return;
    }
    if (!this.editing()) this.camera.absorb(this.store, this.drawing?.radii ?? new Float32Array(0));
    this.camera.fit(this.shownPositions(), this.shownRadii());
    this.controls.showCameraMode("run");
  }

  /** The radii of the particles drawn now (the draft's or the simulated scene's). */
  shownRadii(): Float32Array {
    return (this.editing() ? this.draftDrawing : this.drawing)?.radii ?? new Float32Array(0);
  }

  setCameraMode(mode: CameraMode): void {
    this.camera.setMode(mode);
  }

  /** The positions drawn now: the draft's while an edit is on its way, else the playhead's frame. */
  shownPositions(): Float32Array {
    if (this.editing()) return this.draftPositions;
    return this.store.positions(Math.min(this.playback.index, this.store.count - 1));
  }

  /** Stored frame `k` drawn; `now`: on the canvas when this returns (else a big scene's picture may come a moment later, from the painting worker). */
  private drawFrame(k: number, now = false): void {
    if (!this.drawing || k >= this.store.count) return;
    const paths = this.drawing.paths.map((p) => this.store.trail(k, p.particle, p.points));
    this.renderer.draw(this.store.positions(k), this.view, paths, this.strainFill(k), k, { step: this.store.stepAt(k), now });
  }

  /** Whether the run has reached the scene's duration: the newest frame is its last step. */
  private finished(): boolean {
    if (this.compare.runs) return this.compare.runs.finished();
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
    return `${this.renderer.overlays.version}|${strain}|${frame}|${first}|${this.store.count > 0 ? this.store.stepAt(Math.min(frame, this.store.count - 1)) : -1}|${v.cx}|${v.cy}|${v.half}|${v.width}|${v.height}|${this.canvas.width}|${this.canvas.height}`;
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
      this.drawFrame(this.playback.index, force);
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
    const start = performance.now();
    if (this.lastRaf > 0) {
      this.frameTimes.push(now - this.lastRaf);
      if (this.frameTimes.length > FRAME_TIMES_KEPT) this.frameTimes.splice(0, this.frameTimes.length - FRAME_TIMES_KEPT);
    }
    this.lastRaf = now;
    const dt = this.lastTick > 0 ? now - this.lastTick : 0;
    this.lastTick = now;
    const comparing = this.compare.active;
    this.playback.tick(comparing ? this.compare.runs! : this.store);
    if (this.fitPending && (this.store.count > 0 || this.editor.scene.particles.length === 0)) {
      this.fitPending = false;
      this.fit();
    }
    // Frames still arriving from the scene before an edit are not the new scene's run.
    let t0 = performance.now();
    if (!this.editing()) this.camera.absorb(this.store, this.drawing?.radii ?? new Float32Array(0));
    this.perf.add("absorb", t0);
    t0 = performance.now();
    // A gesture in progress works in the view it started in.
    if (this.tools.gesture.kind === "none" && !comparing) this.camera.tick(this.shownPositions(), this.shownRadii(), dt);
    this.perf.add("camera", t0);
    t0 = performance.now();
    if (comparing) this.compare.draw(this.playback.index);
    else this.draw();
    this.perf.add("draw", t0);
    // A film of the run ends with it.
    if (this.recorder && !this.playback.playing && this.finished()) void this.toggleWebm();
    if (!this.playback.playing || now - this.lastUiUpdate >= PLAYING_UI_MS) {
      t0 = performance.now();
      this.lastUiUpdate = now;
      this.controls.update();
      this.strainBar.update(this.hasTriangles() && !this.editing(), this.strainRange());
      if (comparing) this.compare.update(now, this.playback.index);
      else this.plots.update(now, this.playback.index);
      this.perf.add("ui", t0);
    }
    this.perf.add("loop", start);
    requestAnimationFrame(this.loop);
  };

  /** What tests and benchmarks read (and the name agreed in the project notes). */
  expose(): void {
    const app = this;
    (window as unknown as { __fosssim: unknown }).__fosssim = {
      get frameTimes() { return app.frameTimes; },
      get framesReceived() { return app.framesReceived; },
      /** Animation frames that drew a newer (or other) frame than the one before. */
      get framesShown() { return app.framesShown; },
      /** Main-thread ms and calls per phase since `resetPerf()` (player/perf.ts). */
      get perf() { return app.perf.snapshot(); },
      resetPerf: () => app.perf.reset(),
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
      /** The camera: its mode, whether the user took the view over, the run's box so far. */
      get camera() { return { mode: app.camera.mode, manual: app.camera.manual, run: app.camera.runBounds }; },
      setCameraMode: (mode: CameraMode) => app.setCameraMode(mode),
      /** The plots' y tick labels as drawn, and which plot is shown larger. */
      get plotTicks() { return app.plots.tickLabels(); },
      get plotEnlarged() { return app.plots.enlarged; },
      /** How many particles of the shown frame are not wholly on the canvas. */
      outOfView: () => {
        const xy = app.shownPositions();
        const radii = app.shownRadii();
        let out = 0;
        for (let i = 0; i < xy.length / 2; i++) {
          const [sx, sy] = app.view.worldToScreen(xy[2 * i]!, xy[2 * i + 1]!);
          const r = (radii[i] ?? 0) * app.view.scale;
          if (!(sx - r >= -0.5 && sx + r <= app.view.width + 0.5 && sy - r >= -0.5 && sy + r <= app.view.height + 0.5)) out++;
        }
        return out;
      },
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
      /**
       * The picture as drawn now, read back from the canvas that shows it (the WebGL one, or
       * the CPU one when the whole picture is drawn there): RGB rows from the top, base64.
       * `redraw` false: what is on the canvas, as painted last (by the painting worker, maybe).
       */
      readPicture: (redraw = true) => {
        if (redraw) app.draw(true);
        const r = app.renderer;
        const cpu = $<HTMLCanvasElement>("#view-cpu");
        const w = app.canvas.width;
        const hgt = app.canvas.height;
        let rgba: Uint8Array | Uint8ClampedArray;
        if (r.lastCpu.whole) {
          rgba = cpu.getContext("2d")!.getImageData(0, 0, w, hgt).data;
        } else {
          const raw = new Uint8Array(4 * w * hgt);
          r.gl.readPixels(0, 0, w, hgt, r.gl.RGBA, r.gl.UNSIGNED_BYTE, raw); // in this task: the buffer is still there
          rgba = new Uint8Array(raw.length);
          for (let y = 0; y < hgt; y++) rgba.set(raw.subarray((hgt - 1 - y) * 4 * w, (hgt - y) * 4 * w), y * 4 * w);
        }
        let bin = "";
        for (let i = 0; i < rgba.length; i += 0x8000) bin += String.fromCharCode(...rgba.subarray(i, i + 0x8000));
        return { width: w, height: hgt, data: btoa(bin) };
      },
      get connected() { return app.connection.open; },
      /** How thin edges and small discs are drawn: the mode (settable), the GL renderer, and what the last frame did. */
      get raster() {
        const r = app.renderer;
        return {
          mode: r.rasterMode, renderer: r.rendererName, software: r.software, cpuEdges: r.lastCpu.edges, cpuDiscs: r.lastCpu.discs,
          cpuCanvas: r.lastCpu.whole, offThread: r.lastCpu.offThread, offThreadMode: r.offThreadMode, painting: r.painting,
        };
      },
      /** When whole CPU pictures are painted in the worker: "auto" (big scenes), "on", "off". */
      setOffThread: (mode: OffThreadMode) => {
        app.renderer.offThreadMode = mode;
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
      /** Compare runs: whether it runs, the layout, each run (label, frames, failure, total energies) and the plotted lines. */
      get compare() {
        const runs = app.compare.runs;
        return {
          active: runs !== null,
          layout: app.compare.view.layout,
          /** The time and reference step of the comparison's frame under the playhead. */
          t: runs && runs.count ? runs.t.data[Math.min(app.playback.index, runs.count - 1)] : null,
          step: runs && runs.count ? runs.stepAt(Math.min(app.playback.index, runs.count - 1)) : null,
          runs: runs ? runs.variants.map((v) => ({ label: v.label, frames: runs.stores[v.index]!.count, failure: runs.failures[v.index]?.message ?? null, total: Array.from(runs.stores[v.index]!.total.view()) })) : [],
          plotted: app.compare.energy.plotted(),
        };
      },
      /** The banner a shared link shows, and what the last Copy link did. */
      get share() { return { banner: $("#share-banner").hidden ? null : $("#share-text").textContent, copied: app.lastShared }; },
      /** The exercise open, its scene, whether a check runs, the ghost, the compare view's errors and mark. */
      get exercises() { return app.exercises.state; },
    };
  }
}

const app = new App();
app.expose();
requestAnimationFrame(app.loop);
void app.start();
