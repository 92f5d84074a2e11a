/**
 * The code panel: the user's Python module, run in the session's sandbox.
 *
 * Run (or Ctrl/Cmd+Enter) sends the text as a `code` message; the server
 * answers `code_loaded` (the builder then offers the code's forces and
 * integrators, and the scene restarts) or `code_error` (the previous code and
 * the frames so far stay). The panel marks errors in the editor, lists the
 * traceback, shows derivative checks and what the code printed, keeps the
 * text in the browser's storage and, with a workspace, in a .py file there.
 */

import { $, h } from "../dom";
import { ProblemsError, SAVE_EXISTS } from "../io/files";
import { CODE_MAX_CHARS, type CheckDerivativesMessage, type CodeErrorMessage, type CodeLoadedMessage, type CodeMessage, type CodeProblem, type DerivativesMessage, type InfoResponse, type OutputMessage, type SandboxInfo } from "../protocol";
import { CodeEditor } from "./editor";
import { listCodeFiles, readCodeFile, writeCodeFile } from "./files";
import { Catalog, OutputBuffer, describeCodeProblem, describeLoaded, entryName, formatNumber, limitText, problemLine, problemWhere, quantityName } from "./logic";

const STORAGE_KEY = "fosssim.code";
const LAYOUT_KEY = "fosssim.codePanel";
const STORE_DEBOUNCE_MS = 400;
const FILE_DEBOUNCE_MS = 1000;
/** The module's name in tracebacks when it is not a workspace file. */
const UNSAVED_NAME = "user.py";
const DEFAULT_FILE = "forces.py";
const WIDTH_MIN = 300;

/** What the browser keeps of the code between visits. */
interface Stored {
  source: string;
  /** Whether this text was the one running: it runs again when the page comes back. */
  running: boolean;
  /** The workspace file it is autosaved to, and which workspace that was. */
  file: string | null;
  workspace: string | null;
}

/** What the server will answer; each answer names the request by its `id`. */
type Asked = { kind: "code"; source: string; id: number } | { kind: "check"; id: number };

type Tab = "problems" | "derivatives" | "output";

export interface PanelHost {
  /** Send a message; false while disconnected. */
  send(message: CodeMessage | CheckDerivativesMessage): boolean;
  /** The force types or integrators the builder offers changed. */
  catalogChanged(): void;
}

export class CodePanel {
  readonly catalog = new Catalog();
  readonly editor: CodeEditor;
  private readonly root = $("#code-panel");
  private readonly status = $("#code-status");
  private readonly output = new OutputBuffer();
  private readonly asked: Asked[] = [];
  private nextId = 1;
  /** The source the server runs (null: none, the built-ins only). */
  private running: string | null = null;
  private stub = "";
  private workspace: string | null = null;
  /** The workspace file the editor opened or saved; edits are autosaved to it. */
  private file: string | null = null;
  private fileSaved = true;
  private storeTimer: ReturnType<typeof setTimeout> | null = null;
  private fileTimer: ReturnType<typeof setTimeout> | null = null;
  private restored: Stored | null;
  private tab: Tab = "problems";
  /** Where the text is kept in the browser: the free code's key, or an exercise's (`switchStorage`). */
  private storageKey = STORAGE_KEY;

  constructor(private readonly host: PanelHost) {
    this.editor = new CodeEditor($("#code-editor"), { run: () => this.run(), changed: () => this.edited() });
    this.restored = readStored();
    if (this.restored) {
      this.editor.setText(this.restored.source);
      // It ran when the page was left: it runs again as soon as the connection opens.
      if (this.restored.running) this.running = this.restored.source;
    }
    this.bind();
    this.restoreLayout();
  }

  // --- start ----------------------------------------------------------------------------

  /** The server's description: built-ins, the starting module, the workspace and the sandbox. */
  setInfo(info: InfoResponse): void {
    this.catalog.setBuiltins(info.forces, info.integrators);
    this.stub = info.code_stub;
    this.workspace = info.workspace;
    if (!this.restored) this.editor.setText(this.stub);
    this.showSandbox(info.sandbox);
    $("#code-files", this.root).hidden = !this.workspace;
    this.showFileState();
    if (this.workspace) {
      const r = this.restored;
      // A file of another folder served before is not this workspace's.
      if (r?.file && r.workspace === this.workspace) void this.rebind(r.file, r.source);
      else void this.refreshFiles();
    }
    this.host.catalogChanged();
  }

  private showSandbox(s: SandboxInfo): void {
    const pill = $("#code-sandbox", this.root);
    pill.hidden = false;
    pill.textContent = !s.enabled ? "not sandboxed" : s.missing.length ? "partly sandboxed" : "sandboxed";
    pill.classList.toggle("bad", !s.enabled || s.missing.length > 0);
    const lines = [...(s.layers.length ? ["In force:", ...s.layers.map((l) => `• ${l}`)] : []), ...(s.missing.length ? ["Missing here:", ...s.missing.map((l) => `• ${l}`)] : [])];
    pill.title = lines.join("\n") || (s.enabled ? "Your code runs in a sandboxed worker" : "Your code is not sandboxed on this machine");
  }

  // --- running --------------------------------------------------------------------------

  /** Send the editor's text to run in place of the last code. */
  run(source = this.editor.text): void {
    if (source.length > CODE_MAX_CHARS) {
      this.setStatus(`The code is too long to run: ${source.length} characters, at most ${CODE_MAX_CHARS}.`, "bad");
      return;
    }
    const id = this.nextId++;
    const message: CodeMessage = { type: "code", source, filename: this.file ?? UNSAVED_NAME, id };
    if (!this.host.send(message)) {
      this.setStatus("Not connected to the server: run again once it is back.", "bad");
      return;
    }
    this.asked.push({ kind: "code", source, id });
    this.showBusy();
    this.setStatus(source.trim() ? "Running…" : "Back to the built-ins…", "busy");
  }

  /** Stop using the code (the text stays in the editor). */
  useBuiltins(): void {
    this.run("");
  }

  checkDerivatives(): void {
    const id = this.nextId++;
    if (!this.host.send({ type: "check_derivatives", id })) {
      this.setStatus("Not connected to the server.", "bad");
      return;
    }
    this.asked.push({ kind: "check", id });
    this.renderPane("derivatives", h("p", { class: "muted" }, "Checking…"));
    this.showTab("derivatives");
  }

  /** The message that makes a fresh session run what ran before (after a reconnect), or null. */
  resend(): CodeMessage | null {
    this.asked.length = 0;
    if (!this.running) return null;
    const id = this.nextId++;
    this.asked.push({ kind: "code", source: this.running, id });
    this.showBusy();
    return { type: "code", source: this.running, filename: this.file ?? UNSAVED_NAME, id };
  }

  /** The connection dropped: what was asked will not be answered. */
  disconnected(): void {
    if (this.asked.some((a) => a.kind === "code")) this.setStatus("The connection dropped before the code ran: run it again once connected.", "bad");
    this.asked.length = 0;
    this.showBusy();
  }

  /** Take the request with this `id` off the list (null: an answer to nothing asked here). */
  private answered(id: number | null): Asked | null {
    const k = id === null ? -1 : this.asked.findIndex((a) => a.id === id);
    if (k === -1) return null;
    const [done] = this.asked.splice(k, 1);
    this.showBusy();
    return done ?? null;
  }

  /** The Run button says so while the server has code to run (loading can take up to its time limit). */
  private showBusy(): void {
    const busy = this.asked.some((a) => a.kind === "code");
    const run = $("#code-run", this.root);
    run.textContent = busy ? "◌ Running…" : "▶ Run";
    run.setAttribute("aria-busy", String(busy));
  }

  onCodeLoaded(m: CodeLoadedMessage): void {
    const asked = this.answered(m.id);
    this.running = asked?.kind === "code" && asked.source.trim() ? asked.source : null;
    this.catalog.apply(m);
    this.editor.clearProblem();
    this.renderProblems(null);
    this.setStatus(this.running === null ? "Built-in forces and integrators only." : describeLoaded(m), "good");
    this.store(true);
    this.host.catalogChanged();
  }

  onCodeError(m: CodeErrorMessage): void {
    // The answer to a Run or a check, or (id null) a failure while stepping or loading a scene.
    const asked = this.answered(m.id);
    const p = m.problem;
    const after = asked?.kind === "code" ? (this.running !== null ? "The previous code keeps running." : "The built-ins keep running.") : "The animation keeps its last good state.";
    this.setStatus(describeCodeProblem(p), "bad", after);
    const line = problemLine(p);
    if (line !== null) this.editor.showProblem(line, p.line !== null ? p.column : null, p.message);
    else this.editor.clearProblem();
    this.renderProblems(p);
    if (asked?.kind === "check") this.renderPane("derivatives", h("p", { class: "bad" }, "The check stopped at an error in the code: see Problems."));
    this.showTab("problems");
  }

  onOutput(m: OutputMessage): void {
    const pre = $("#code-output", this.root);
    const atEnd = pre.scrollTop + pre.clientHeight >= pre.scrollHeight - 4;
    const first = this.output.empty;
    this.output.append(m.text);
    pre.textContent = this.output.text;
    if (atEnd) pre.scrollTop = pre.scrollHeight;
    // The first words printed are shown, unless an error is being read; later ones are signalled.
    if (first && !this.problemShown) this.showTab("output");
    else if (this.tab !== "output") this.setCount("output", "•");
  }

  onDerivatives(m: DerivativesMessage): void {
    this.answered(m.id);
    const checked = m.checked.length ? h("ul", { class: "checked" }, ...m.checked.map((c) => h("li", {}, c))) : null;
    if (m.ok) {
      this.renderPane("derivatives", h("p", { class: "good" }, "✓ Every derivative agrees with its finite difference."), checked);
    } else {
      const head: [string, string][] = [["force", "the force type"], ["#", "the instance, counted within its type"], ["quantity", ""], ["entry", "row (and column) of the entry"], ["expected", "the finite difference"], ["got", "what the code computed"], ["error", "|got − expected| relative to the instance's own scale"]];
      const rows = m.problems.map((p) =>
        h("tr", {}, h("td", {}, p.force), h("td", { class: "num" }, String(p.instance)), h("td", {}, quantityName(p.quantity)), h("td", { class: "entry" }, entryName(p)),
          h("td", { class: "num" }, formatNumber(p.expected, 4)), h("td", { class: "num" }, formatNumber(p.got, 4)), h("td", { class: "num bad" }, formatNumber(p.error, 2))));
      this.renderPane(
        "derivatives",
        h("p", { class: "bad" }, `✗ ${m.problems.length} entr${m.problems.length === 1 ? "y disagrees" : "ies disagree"} with finite differences (worst first):`),
        h("table", { class: "deriv-table" }, h("thead", {}, h("tr", {}, ...head.map(([c, title]) => h("th", { title: title || undefined, class: c === "entry" || c === "force" || c === "quantity" ? undefined : "num" }, c)))), h("tbody", {}, ...rows)),
        checked,
      );
    }
    this.setStatus(m.ok ? "Derivatives check: all agree." : `Derivatives check: ${m.problems.length} disagree.`, m.ok ? "good" : "bad");
    this.showTab("derivatives");
  }

  // --- problems -------------------------------------------------------------------------

  private problemShown = false;

  private renderProblems(p: CodeProblem | null): void {
    this.problemShown = p !== null;
    this.setCount("problems", p ? "1" : "");
    if (!p) {
      this.renderPane("problems", h("p", { class: "muted" }, "No problems."));
      return;
    }
    const line = problemLine(p);
    const where = problemWhere(p);
    const go = (l: number, c: number | null) => () => this.editor.goTo(l, c);
    this.renderPane(
      "problems",
      h("div", { class: "problem" },
        h("button", { class: "problem-message link", "data-line": line ?? "", onclick: line !== null ? go(line, p.line !== null ? p.column : null) : undefined, disabled: line === null }, p.message || "(no message)"),
        h("div", { class: "muted" }, [p.during, where].filter(Boolean).join(", ")),
        p.limit ? h("div", { class: "limit" }, `The sandbox stopped it, by ${limitText(p.limit)}.`) : null),
      p.traceback.length
        ? h("ol", { class: "traceback", "aria-label": "traceback, innermost last" },
            ...p.traceback.map((t) => h("li", {}, h("button", { class: "link", "data-line": t.line, title: `Go to line ${t.line}`, onclick: go(t.line, null) }, h("span", { class: "tb-where" }, `line ${t.line}, in ${t.function}`), t.text ? h("code", {}, t.text.trim()) : null))))
        : null,
    );
  }

  // --- storage and files ----------------------------------------------------------------

  /**
   * Keep the editor's text under `key` from now on (an exercise's own code; null: the
   * free code's), after keeping the text so far under the key it belongs to. The editor
   * then shows what was kept under `key`, or `initial` the first time. An exercise's code
   * is never autosaved into a workspace file.
   */
  switchStorage(key: string | null, initial: string): void {
    this.store(true);
    const next = key ?? STORAGE_KEY;
    if (next === this.storageKey) return;
    this.storageKey = next;
    const kept = readStored(next);
    this.editor.setText(kept?.source ?? initial);
    this.file = key === null && kept?.file && kept.workspace === this.workspace ? kept.file : null;
    this.fileSaved = this.file !== null;
    if (this.file) $<HTMLInputElement>("#code-name", this.root).value = this.file;
    this.showFileState();
    this.renderProblems(null);
    this.editor.clearProblem();
    this.store(true);
  }

  private edited(): void {
    this.fileSaved = false;
    this.showFileState();
    this.store(false);
    if (this.file) this.saveFileSoon();
  }

  /** Keep the text in the browser (debounced; `now` for a change in what runs). */
  private store(now: boolean): void {
    if (this.storeTimer !== null) clearTimeout(this.storeTimer);
    const go = () => {
      this.storeTimer = null;
      const source = this.editor.text;
      const data: Stored = { source, running: this.running !== null && this.running === source, file: this.file, workspace: this.workspace };
      try {
        localStorage.setItem(this.storageKey, JSON.stringify(data));
      } catch {
        // Storage full or disabled: the code is still in the page.
      }
      this.restored = data;
    };
    if (now) go();
    else this.storeTimer = setTimeout(go, STORE_DEBOUNCE_MS);
  }

  private saveFileSoon(): void {
    if (this.fileTimer !== null) clearTimeout(this.fileTimer);
    this.fileTimer = setTimeout(() => void this.autosaveFile(), FILE_DEBOUNCE_MS);
  }

  /** Write the text to the bound file: it is this editor's own, so no question is asked. */
  private async autosaveFile(): Promise<void> {
    this.fileTimer = null;
    const name = this.file;
    if (!name) return;
    const source = this.editor.text;
    try {
      await writeCodeFile(name, source, true);
      if (this.file === name && this.editor.text === source) this.fileSaved = true;
    } catch (err) {
      this.setStatus(`Could not save ${name}: ${errorText(err)}`, "bad");
    }
    this.showFileState();
  }

  /**
   * Autosave to the file of the last visit again, if it still holds what the
   * editor shows; changed on disk since, it is left alone (the user opens or saves over it).
   */
  private async rebind(name: string, source: string): Promise<void> {
    try {
      const file = await readCodeFile(name);
      if (file.source === source) this.bindFile(name, true);
      else this.setStatus(`${name} changed in the workspace since this page last saved it; the editor keeps your text, unsaved: open ${name} from the list, or save over it.`, "");
    } catch {
      // Gone from the workspace: the text stays in the browser only.
    }
    await this.refreshFiles();
  }

  private bindFile(name: string | null, saved: boolean): void {
    this.file = name;
    this.fileSaved = saved;
    if (name) $<HTMLInputElement>("#code-name", this.root).value = name;
    this.showFileState();
    this.store(true);
  }

  private showFileState(): void {
    const el = $("#code-file-state", this.root);
    if (!this.workspace) el.textContent = "";
    else if (!this.file) el.textContent = "not saved";
    else el.textContent = this.fileSaved ? `✓ ${this.file}` : `● ${this.file}`;
    el.title = this.file ? `Edits are saved to ${this.file} in the workspace as you type${this.fileSaved ? "" : " (a second after the last)"}` : "Save to keep the code in the workspace folder";
  }

  private async refreshFiles(selected: string | null = this.file): Promise<void> {
    const picker = $<HTMLSelectElement>("#code-picker", this.root);
    let files: string[];
    try {
      files = await listCodeFiles();
    } catch (err) {
      this.setStatus(`Could not list the workspace's Python files: ${errorText(err)}`, "bad");
      return;
    }
    picker.replaceChildren(
      h("option", { value: "" }, files.length ? "— open a .py file —" : "— no .py files yet —"),
      ...files.map((f) => h("option", { value: f }, f)),
    );
    picker.value = selected !== null && files.includes(selected) ? selected : "";
  }

  /** Whether replacing the text would lose code kept nowhere else: then ask. */
  private mayReplace(what: string): boolean {
    const text = this.editor.text;
    if (text === this.stub || !text.trim() || (this.file && this.fileSaved)) return true;
    return confirm(`Replace the code in the editor with ${what}? It is not saved in a file.`);
  }

  private async open(name: string): Promise<void> {
    if (!this.mayReplace(name)) {
      $<HTMLSelectElement>("#code-picker", this.root).value = this.file ?? "";
      return;
    }
    try {
      const file = await readCodeFile(name);
      this.editor.setText(file.source);
      this.bindFile(name, true);
      this.renderProblems(null);
      this.setStatus(`Opened ${name}: Run (Ctrl+Enter) to use it.`, "");
    } catch (err) {
      this.setStatus(`Could not open ${name}: ${errorText(err)}`, "bad");
    }
  }

  /** Save as the name in the field; a file other than the editor's own is replaced only if the user says so. */
  async save(): Promise<void> {
    const name = $<HTMLInputElement>("#code-name", this.root).value.trim() || DEFAULT_FILE;
    const source = this.editor.text;
    try {
      let saved: string;
      try {
        saved = await writeCodeFile(name, source, name === this.file);
      } catch (err) {
        if (!(err instanceof ProblemsError && err.status === SAVE_EXISTS)) throw err;
        if (!confirm(`${name} exists already in the workspace. Replace it?`)) return;
        saved = await writeCodeFile(name, source, true);
      }
      this.bindFile(saved, this.editor.text === source);
      this.setStatus(`Saved ${saved}; later edits are saved to it as you type.`, "good");
      await this.refreshFiles(saved);
    } catch (err) {
      this.setStatus(`Not saved: ${errorText(err)}`, "bad");
    }
  }

  private example(): void {
    if (!this.mayReplace("the example")) return;
    this.editor.setText(this.stub);
    this.bindFile(null, false);
    $<HTMLSelectElement>("#code-picker", this.root).value = "";
    this.setStatus("The example module: Run (Ctrl+Enter) to use it.", "");
  }

  // --- layout ---------------------------------------------------------------------------

  private bind(): void {
    $("#code-toggle", this.root).addEventListener("click", () => this.setOpen(!this.isOpen));
    $("#code-run", this.root).addEventListener("click", () => this.run());
    $("#code-check", this.root).addEventListener("click", () => this.checkDerivatives());
    $("#code-builtins", this.root).addEventListener("click", () => this.useBuiltins());
    $("#code-save", this.root).addEventListener("click", () => void this.save());
    $("#code-example", this.root).addEventListener("click", () => this.example());
    $("#code-clear", this.root).addEventListener("click", () => {
      this.output.clear();
      $("#code-output", this.root).textContent = "";
      this.setCount("output", "");
    });
    $<HTMLSelectElement>("#code-picker", this.root).addEventListener("change", (e) => {
      const name = (e.target as HTMLSelectElement).value;
      if (name) void this.open(name);
    });
    $<HTMLInputElement>("#code-name", this.root).addEventListener("keydown", (e) => {
      if (e.key === "Enter") void this.save();
    });
    for (const tab of this.root.querySelectorAll<HTMLElement>("[data-tab]")) tab.addEventListener("click", () => this.showTab(tab.dataset.tab as Tab));
    this.bindResize();
  }

  get isOpen(): boolean {
    return this.root.classList.contains("open");
  }

  setOpen(open: boolean): void {
    this.root.classList.toggle("open", open);
    $("#code-toggle", this.root).setAttribute("aria-expanded", String(open));
    this.saveLayout();
    if (open) this.editor.view.requestMeasure();
  }

  private bindResize(): void {
    const handle = $("#code-resize", this.root);
    handle.addEventListener("pointerdown", (e) => {
      e.preventDefault();
      handle.setPointerCapture(e.pointerId);
      const left = this.root.getBoundingClientRect().left;
      const move = (ev: PointerEvent) => this.setWidth(ev.clientX - left);
      const up = () => {
        handle.removeEventListener("pointermove", move);
        handle.removeEventListener("pointerup", up);
        this.saveLayout();
      };
      handle.addEventListener("pointermove", move);
      handle.addEventListener("pointerup", up);
    });
    handle.addEventListener("dblclick", () => {
      this.root.style.removeProperty("--code-width");
      this.saveLayout();
    });
  }

  /** The open panel's width in pixels; the player keeps at least a third of the window. */
  private setWidth(px: number): void {
    const max = Math.max(WIDTH_MIN, window.innerWidth * 0.6);
    this.root.style.setProperty("--code-width", `${Math.round(Math.min(max, Math.max(WIDTH_MIN, px)))}px`);
  }

  private saveLayout(): void {
    try {
      localStorage.setItem(LAYOUT_KEY, JSON.stringify({ open: this.isOpen, width: this.root.style.getPropertyValue("--code-width") || null }));
    } catch {
      // Not kept: the panel opens closed next time.
    }
  }

  private restoreLayout(): void {
    try {
      const saved = JSON.parse(localStorage.getItem(LAYOUT_KEY) ?? "null") as { open?: boolean; width?: string | null } | null;
      if (saved?.width) this.root.style.setProperty("--code-width", saved.width);
      if (saved?.open) this.setOpen(true);
    } catch {
      // A bad entry is ignored.
    }
  }

  private showTab(tab: Tab): void {
    this.tab = tab;
    for (const t of this.root.querySelectorAll<HTMLElement>("[data-tab]")) t.setAttribute("aria-selected", String(t.dataset.tab === tab));
    for (const p of this.root.querySelectorAll<HTMLElement>("[data-pane]")) p.hidden = p.dataset.pane !== tab;
    $("#code-clear", this.root).hidden = tab !== "output";
    if (tab === "output") this.setCount("output", "");
  }

  private renderPane(pane: "problems" | "derivatives", ...children: (Node | null)[]): void {
    $(`#code-${pane}`, this.root).replaceChildren(...children.filter((c): c is Node => c !== null));
  }

  private setCount(tab: Tab, text: string): void {
    const el = this.root.querySelector<HTMLElement>(`[data-count="${tab}"]`);
    if (el) el.textContent = text;
  }

  /** The status line: what happened, and (muted) what that means for the run. */
  private setStatus(text: string, kind: "good" | "bad" | "busy" | "", note = ""): void {
    this.status.replaceChildren(text, note ? h("span", { class: "note" }, ` ${note}`) : "");
    this.status.className = `code-status ${kind}`.trim();
  }

  /** What tests read. */
  get state(): { running: string | null; file: string | null; fileSaved: boolean; status: string; cursorLine: number; marked: CodeEditor["marked"] } {
    return { running: this.running, file: this.file, fileSaved: this.fileSaved, status: this.status.textContent ?? "", cursorLine: this.editor.cursorLine, marked: this.editor.marked };
  }
}

function readStored(key = STORAGE_KEY): Stored | null {
  try {
    const s = JSON.parse(localStorage.getItem(key) ?? "null") as Stored | null;
    return s && typeof s.source === "string" ? s : null;
  } catch {
    return null;
  }
}

function errorText(err: unknown): string {
  return err instanceof ProblemsError ? err.problems.map((p) => (p.line !== null ? `line ${p.line}: ${p.message}` : p.message)).join("; ") : String(err);
}
