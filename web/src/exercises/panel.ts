/**
 * Exercises in the page: the picker (by theme, a tick on those passed), the
 * exercise's panel beside the code editor (its instructions, its scenes, Check,
 * Reset to stub, the check's table), and the compare view (the reference run
 * drawn as a ghost over the user's particles, the distance plot, the first
 * frame over tolerance marked on the timeline).
 *
 * Picking an exercise puts its code in the editor: what the user wrote for it
 * before (kept per exercise in the browser), else its stub; the free code is
 * kept too and comes back on leaving. Check sends `check_exercise`; the server
 * checks the code on every scene in the sandbox and answers `exercise_checked`.
 */

import "katex/dist/katex.min.css";
import { $, h } from "../dom";
import type { CodePanel } from "../editor/panel";
import { cssColour, type Overlays } from "../player/overlays";
import type { CheckExerciseMessage, ExerciseCheckedMessage, ExerciseReport, ExerciseResponse, ExercisesResponse, ExerciseSummary, ReferenceResponse, Scene, SceneCheckResult } from "../protocol";
import { ErrorSeries, referenceAt, referenceOf, type Frames, type Reference } from "./compare";
import { ErrorPlot } from "./errorplot";
import { renderInstructions } from "./markdown";
import { Progress, codeKey } from "./progress";

/** The ghost's colour and opacity: a blue apart from the course's default orange particles. */
const GHOST = { label: "reference", colour: [0.16, 0.45, 0.85] as [number, number, number], alpha: 0.38 };
const COMPARE_MS = 250;
const CURRENT_KEY = "fosssim.exercises.current";

export interface ExerciseHost {
  send(message: CheckExerciseMessage): boolean;
  readonly code: CodePanel;
  readonly overlays: Overlays;
  /** The frames received (the compare view reads their positions, steps and times). */
  readonly frames: Frames & { readonly t: { view(): Float64Array } };
  /** Show `scene` (paused at its start) under `name`. */
  openScene(scene: Scene, name: string): void;
  /** The name of the scene shown now. */
  sceneName(): string;
  /** Move the playhead to frame `index` (pausing). */
  seek(index: number): void;
}

type RefState = { kind: "loading" } | { kind: "ready"; ref: Reference; series: ErrorSeries } | { kind: "failed"; message: string };

export class ExercisesPanel {
  readonly progress: Progress;
  private list: ExerciseSummary[] = [];
  /** The exercise open now, and which of its scenes is shown. */
  current: ExerciseResponse | null = null;
  private sceneIndex = 0;
  private readonly references = new Map<string, RefState>();
  private checking: number | null = null;
  private nextId = 1;
  /** The last check's report of the current exercise. */
  report: ExerciseReport | null = null;
  private readonly picker = $<HTMLSelectElement>("#exercise-picker");
  private readonly root = $("#exercise-panel");
  private readonly plotBox = $("#plot-error");
  /** Made when first needed: a page without exercises open has only its own plots. */
  private plot: ErrorPlot | null = null;
  private readonly mark: HTMLButtonElement;
  private markedFrame = -1;
  private plottedCount = -1;

  constructor(private readonly host: ExerciseHost) {
    this.progress = new Progress(safeStorage());
    this.mark = h("button", { id: "exercise-mark", class: "fail-mark", hidden: true, title: "The first frame where the run leaves the reference: click to go there" }, "▲");
    this.mark.addEventListener("click", () => {
      if (this.markedFrame >= 0) host.seek(this.markedFrame);
    });
    $("#timeline").parentElement!.append(this.mark);
    this.picker.addEventListener("change", () => {
      const name = this.picker.value;
      if (name === "*leave") this.leave();
      else if (name) void this.open(name);
    });
    host.overlays.onChange(() => this.syncGhostToggle());
    setInterval(() => this.updateCompare(), COMPARE_MS);
  }

  // --- list and picking ---------------------------------------------------------------

  /** Fill the picker from the server; reopen the exercise of the last visit. */
  async start(): Promise<void> {
    try {
      const r = await fetch("api/exercises");
      if (!r.ok) throw new Error(await problemText(r));
      this.list = ((await r.json()) as ExercisesResponse).exercises;
    } catch (err) {
      this.list = [];
      this.picker.title = `The exercises could not be listed: ${String(err)}`;
    }
    this.renderPicker();
    const last = safeStorage()?.getItem(CURRENT_KEY);
    if (last && this.list.some((e) => e.name === last)) await this.open(last);
  }

  private renderPicker(): void {
    const themes = new Map<string, ExerciseSummary[]>();
    for (const e of this.list) themes.set(e.theme, [...(themes.get(e.theme) ?? []), e]);
    this.picker.replaceChildren(
      h("option", { value: "" }, this.list.length ? "Exercises…" : "No exercises"),
      ...[...themes].map(([theme, items]) =>
        h("optgroup", { label: theme }, ...items.map((e) => h("option", { value: e.name, "data-passed": this.progress.passed(e.name) ? "true" : "false" }, `${this.progress.passed(e.name) ? "✓" : "○"} ${e.title}`)))),
      ...(this.current ? [h("option", { value: "*leave" }, "Leave the exercise")] : []),
    );
    this.picker.value = this.current?.name ?? "";
  }

  async open(name: string): Promise<void> {
    let ex: ExerciseResponse;
    try {
      const r = await fetch(`api/exercises/${encodeURIComponent(name)}`);
      if (!r.ok) throw new Error(await problemText(r));
      ex = (await r.json()) as ExerciseResponse;
    } catch (err) {
      this.setStatus(`Could not open the exercise ${name}: ${String(err)}`, "bad");
      this.root.hidden = false;
      return;
    }
    this.current = ex;
    this.report = null;
    this.references.clear();
    this.sceneIndex = 0;
    try {
      safeStorage()?.setItem(CURRENT_KEY, name);
    } catch {
      // Not kept: the next visit starts without it.
    }
    // The editor takes the exercise's own code (or its stub); the free code is kept.
    this.host.code.switchStorage(codeKey(name), ex.stub);
    this.host.code.setOpen(true);
    this.render();
    this.renderPicker();
    this.showScene(0);
  }

  /** Back to free work: the free code returns to the editor; the ghost goes. */
  leave(): void {
    this.current = null;
    this.report = null;
    this.host.overlays.remove(GHOST.label);
    this.host.code.switchStorage(null, "");
    this.root.hidden = true;
    this.plotBox.hidden = true;
    this.mark.hidden = true;
    try {
      safeStorage()?.setItem(CURRENT_KEY, "");
    } catch {
      // Nothing kept.
    }
    this.renderPicker();
  }

  // --- the panel --------------------------------------------------------------------------

  private render(): void {
    const ex = this.current;
    if (!ex) return;
    this.root.hidden = false;
    const scenes = h("select", { id: "exercise-scene", "aria-label": "the exercise's scene" },
      ...ex.scenes.map((s, k) => h("option", { value: String(k) }, s.name)));
    scenes.addEventListener("change", () => this.showScene(Number(scenes.value)));
    const ghost = h("input", { id: "exercise-ghost", type: "checkbox", checked: true });
    ghost.addEventListener("change", () => this.host.overlays.setShown(GHOST.label, ghost.checked));
    ghost.checked = this.host.overlays.isShown(GHOST.label) || !this.host.overlays.get(GHOST.label);
    const instructions = h("div", { id: "exercise-instructions", class: "exercise-instructions" });
    // Safe: markdown-it escapes the instructions' raw HTML and KaTeX runs untrusted.
    instructions.innerHTML = renderInstructions(ex.instructions);
    this.root.replaceChildren(
      h("div", { class: "exercise-head" },
        h("span", { class: "pill" }, ex.theme),
        h("h2", { id: "exercise-title" }, ex.title),
        h("span", { class: "spacer" }),
        h("button", { class: "icon", title: "Leave the exercise (your code for it is kept)", onclick: () => this.leave() }, "✕")),
      h("div", { class: "exercise-tools", role: "toolbar", "aria-label": "exercise" },
        h("button", { id: "exercise-check", class: "primary", title: "Check your code against the reference on every scene of the exercise", onclick: () => this.check() }, "Check"),
        h("label", { title: "The scene the player shows (Check runs them all)" }, "Scene ", scenes),
        h("label", { class: "toggle", title: "Draw the reference run over your particles, translucent" }, ghost, " Ghost ",
          h("span", { class: "ghost-swatch", style: `background: ${cssColour(GHOST.colour, GHOST.alpha)}` })),
        h("span", { class: "spacer" }),
        h("button", { id: "exercise-reset", title: "Put the exercise's stub back in the editor (asks first)", onclick: () => this.resetToStub() }, "Reset to stub")),
      h("div", { id: "exercise-status", class: "exercise-status", role: "status", "aria-live": "polite" }, "Write your code, Run it to see it play, Check it against the reference."),
      h("div", { id: "exercise-result", class: "exercise-result" }),
      instructions,
    );
  }

  private showScene(k: number): void {
    const ex = this.current;
    const entry = ex?.scenes[k];
    if (!ex || !entry) return;
    this.sceneIndex = k;
    const select = this.root.querySelector<HTMLSelectElement>("#exercise-scene");
    if (select) select.value = String(k);
    if (!entry.scene) {
      this.setStatus(`${entry.name} cannot be shown: ${entry.problems.map((p) => p.message).join("; ")}. Check runs it all the same.`, "bad");
      return;
    }
    this.host.openScene(entry.scene, this.sceneLabel(ex.name, entry.name));
    this.setGhost();
    void this.loadReference(ex.name, entry.name);
  }

  private sceneLabel(exercise: string, scene: string): string {
    return `${exercise}/${scene}`;
  }

  /** Whether the player shows the current exercise's scene now. */
  private active(): { ex: ExerciseResponse; scene: string } | null {
    const ex = this.current;
    const entry = ex?.scenes[this.sceneIndex];
    if (!ex || !entry) return null;
    return this.host.sceneName() === this.sceneLabel(ex.name, entry.name) ? { ex, scene: entry.name } : null;
  }

  private resetToStub(): void {
    const ex = this.current;
    if (!ex) return;
    if (this.host.code.editor.text !== ex.stub && !confirm("Replace your code for this exercise with the stub? What you wrote is lost.")) return;
    // As an edit (not setText): it is kept like typing, and Ctrl+Z brings the code back.
    const view = this.host.code.editor.view;
    view.dispatch({ changes: { from: 0, to: view.state.doc.length, insert: ex.stub } });
    this.setStatus("The stub is back in the editor (Ctrl+Z undoes it).", "");
  }

  // --- Check ----------------------------------------------------------------------------

  check(): void {
    const ex = this.current;
    if (!ex || this.checking !== null) return;
    const id = this.nextId++;
    if (!this.host.send({ type: "check_exercise", id, exercise: ex.name, source: this.host.code.editor.text })) {
      this.setStatus("Not connected to the server: check again once it is back.", "bad");
      return;
    }
    this.checking = id;
    this.showChecking(true);
    this.setStatus(`Checking on ${ex.scenes.length} scene${ex.scenes.length === 1 ? "" : "s"}…`, "busy");
  }

  /** The connection dropped: the check's answer will not come. */
  disconnected(): void {
    if (this.checking === null) return;
    this.checking = null;
    this.showChecking(false);
    this.setStatus("The connection dropped during the check: check again once it is back.", "bad");
  }

  onChecked(m: ExerciseCheckedMessage): void {
    if (m.id !== this.checking) return; // an answer to a check of an exercise left since
    this.checking = null;
    this.showChecking(false);
    if (m.report) {
      this.progress.record(m.report.exercise, m.report.passed);
      this.renderPicker();
    }
    const ex = this.current;
    if (!m.report || !ex || ex.name !== m.report.exercise) {
      this.setStatus(m.message || "The check could not run.", "bad");
      return;
    }
    this.report = m.report;
    const passed = m.report.scenes.filter((s) => s.passed).length;
    this.setStatus(m.report.passed ? `✓ Passed: every scene (${passed}) agrees with the reference.` : `✗ Not yet: ${passed} of ${m.report.scenes.length} scenes agree with the reference.`, m.report.passed ? "good" : "bad");
    this.renderReport(m.report);
  }

  private showChecking(on: boolean): void {
    const button = this.root.querySelector<HTMLButtonElement>("#exercise-check");
    if (!button) return;
    button.disabled = on;
    button.setAttribute("aria-busy", String(on));
    button.textContent = on ? "◌ Checking…" : "Check";
  }

  private renderReport(report: ExerciseReport): void {
    const head = ["scene", "result", "steps", "max |Δx|", "max |Δv|", "Σ |Δx|", "Σ |Δv|", "first failing step"];
    const rows = report.scenes.map((s) => h("tr", { class: s.passed ? "pass" : "fail", "data-scene": s.scene },
      h("td", {}, s.scene),
      h("td", { class: s.passed ? "good" : "bad" }, s.passed ? "✓ pass" : "✗ fail"),
      h("td", { class: "num" }, String(s.steps)),
      h("td", { class: "num" }, residual(s.max_position_residual)),
      h("td", { class: "num" }, residual(s.max_velocity_residual)),
      h("td", { class: "num" }, residual(s.accumulated_position_residual)),
      h("td", { class: "num" }, residual(s.accumulated_velocity_residual)),
      h("td", { class: "num" }, s.first_failing_step === null ? "—" : String(s.first_failing_step))));
    const notes = report.scenes.filter((s) => !s.passed).map((s) => this.sceneNote(s));
    $("#exercise-result", this.root).replaceChildren(
      h("table", { class: "exercise-table" }, h("thead", {}, h("tr", {}, ...head.map((c) => h("th", {}, c)))), h("tbody", {}, ...rows)),
      ...notes,
    );
  }

  /** What failed in a scene: the code's error (a button to its line), and what differs. */
  private sceneNote(s: SceneCheckResult): HTMLElement {
    const line = s.error_line;
    const error = s.error
      ? h("button", { class: "link problem-message", "data-line": line ?? "", disabled: line === null, title: line !== null ? `Go to line ${line}` : undefined,
          onclick: line !== null ? () => this.goToLine(line, s.error ?? "") : undefined }, s.error)
      : null;
    return h("div", { class: "exercise-note" }, h("strong", {}, `${s.scene}: `), error, s.detail ? h("span", { class: "detail" }, s.detail) : null);
  }

  private goToLine(line: number, message: string): void {
    const code = this.host.code;
    code.setOpen(true);
    code.editor.showProblem(line, null, message);
    code.editor.goTo(line, null);
  }

  // --- compare view -----------------------------------------------------------------------

  /** A scene was loaded (a new run): its frames are compared afresh. */
  sceneLoaded(): void {
    for (const state of this.references.values()) if (state.kind === "ready") state.series.reset();
    this.plottedCount = -1;
  }

  private async loadReference(exercise: string, scene: string): Promise<void> {
    const key = this.sceneLabel(exercise, scene);
    if (this.references.has(key)) return;
    this.references.set(key, { kind: "loading" });
    try {
      const r = await fetch(`api/exercises/${encodeURIComponent(exercise)}/reference/${encodeURIComponent(scene)}`);
      if (!r.ok) throw new Error(await problemText(r));
      const ref = referenceOf((await r.json()) as ReferenceResponse);
      this.references.set(key, { kind: "ready", ref, series: new ErrorSeries(ref) });
    } catch (err) {
      this.references.set(key, { kind: "failed", message: String(err) });
      if (this.current?.name === exercise) this.setStatus(`The reference run could not be computed: ${String(err)}`, "bad");
    }
    this.plottedCount = -1;
    this.setGhost();
  }

  private referenceNow(): (RefState & { kind: "ready" }) | null {
    const a = this.active();
    const state = a ? this.references.get(this.sceneLabel(a.ex.name, a.scene)) : undefined;
    return state?.kind === "ready" ? state : null;
  }

  /** The ghost track: the reference at each frame's step, while the exercise's scene is shown. */
  private setGhost(): void {
    this.host.overlays.set({
      ...GHOST,
      positions: (k) => {
        const state = this.referenceNow();
        return state && k < this.host.frames.count ? referenceAt(state.ref, this.host.frames.stepAt(k)) : null;
      },
    });
  }

  private syncGhostToggle(): void {
    const box = this.root.querySelector<HTMLInputElement>("#exercise-ghost");
    if (box && this.host.overlays.get(GHOST.label)) box.checked = this.host.overlays.isShown(GHOST.label);
  }

  /** Compare new frames, redraw the plot and place the mark (a few times a second). */
  updateCompare(): void {
    const state = this.referenceNow();
    this.plotBox.hidden = state === null;
    if (!state) {
      this.mark.hidden = true;
      this.markedFrame = -1;
      return;
    }
    const frames = this.host.frames;
    const changed = state.series.update(frames);
    if (changed || this.plottedCount !== frames.count) {
      this.plottedCount = frames.count;
      this.plot ??= new ErrorPlot(this.plotBox);
      this.plot.resize(this.plotBox.clientWidth - 4);
      this.plot.setData(frames.t.view(), state.series.errors, state.series.tol);
    }
    this.markedFrame = state.series.firstOver();
    this.placeMark(this.markedFrame, frames.count);
  }

  private placeMark(k: number, count: number): void {
    this.mark.hidden = k < 0;
    if (k < 0) return;
    const timeline = $<HTMLInputElement>("#timeline");
    // The range input's thumb travels from half a thumb in to half a thumb from the end.
    const thumb = 16;
    const frac = count > 1 ? k / (count - 1) : 0;
    const x = timeline.offsetLeft + thumb / 2 + frac * Math.max(0, timeline.offsetWidth - thumb);
    this.mark.style.left = `${Math.round(x)}px`;
    this.mark.dataset.frame = String(k);
  }

  private setStatus(text: string, kind: "good" | "bad" | "busy" | ""): void {
    const el = this.root.querySelector<HTMLElement>("#exercise-status");
    if (!el) return;
    el.textContent = text;
    el.className = `exercise-status ${kind}`.trim();
  }

  /** What tests read. */
  get state(): { exercise: string | null; scene: string | null; checking: boolean; ghost: boolean; ghostDrawn: boolean; markedFrame: number; errors: number[]; tolerance: number | null; passed: string[] } {
    const ref = this.referenceNow();
    return {
      exercise: this.current?.name ?? null,
      scene: this.current?.scenes[this.sceneIndex]?.name ?? null,
      checking: this.checking !== null,
      ghost: this.host.overlays.isShown(GHOST.label),
      ghostDrawn: ref !== null && this.host.overlays.isShown(GHOST.label),
      markedFrame: this.markedFrame,
      errors: ref ? [...ref.series.errors] : [],
      tolerance: ref ? ref.series.tol : null,
      passed: this.progress.passedNames,
    };
  }
}

function residual(x: number | null): string {
  return x === null ? "not finite" : x === 0 ? "0" : x.toExponential(2);
}

async function problemText(r: Response): Promise<string> {
  try {
    const body = (await r.json()) as { problems?: { message: string }[] };
    return body.problems?.map((p) => p.message).join("; ") || `HTTP ${r.status}`;
  } catch {
    return `HTTP ${r.status}`;
  }
}

function safeStorage(): Storage | null {
  try {
    return window.localStorage;
  } catch {
    return null;
  }
}
