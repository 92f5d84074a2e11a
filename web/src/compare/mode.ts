/**
 * Compare runs: what the page does between "Compare runs" and "Exit compare".
 *
 * The user picks 2 to 4 variants of the scene (integrator and/or dt; by
 * default the scene's integrator against another); the server runs them in
 * lock-step (`compare` message) and sends frames tagged with their variant.
 * While comparing, the player's buttons, timeline and keys act on every run
 * at once (the session routes play, pause, step and reset to the comparison),
 * the runs are drawn side by side or overlaid (`view.ts`), one energy plot
 * shows every run's total energy (`energy.ts`), and a legend names the runs in
 * their colours with their energy drift and, for a run that stopped, why.
 * Exit (or an edit of the scene) goes back to the single run, where it was.
 */

import { $, h } from "../dom";
import type { Drawing } from "../player/drawing";
import type { Playback } from "../player/playback";
import type { Renderer } from "../player/renderer";
import type { View } from "../player/view";
import { fitView } from "../player/view";
import { COMPARE_MAX, COMPARE_MIN, type ClientMessage, type CompareEndedMessage, type CompareLoadedMessage, type Scene, type Variant, type VariantFailedMessage } from "../protocol";
import { CompareEnergyPlot } from "./energy";
import { CompareRuns, decodeVariantFrame, defaultOther, runCss } from "./runs";
import { CompareView, type CompareLayout } from "./view";

export interface CompareHost {
  send(message: ClientMessage): boolean;
  /** The integrators the session knows (built-ins and the user's code's). */
  integrators(): string[];
  /** The scene being edited (its integrator and dt are the defaults). */
  scene(): Scene;
  /** How the scene is drawn (null before the server loaded it). */
  drawing(): Drawing | null;
  /** A message for the user in the player's problem box. */
  problem(lines: string[], title: string): void;
  /** The single run is shown again: redraw it, sized to the whole stage. */
  leave(): void;
}

export class CompareMode {
  runs: CompareRuns | null = null;
  /** Asked for, not yet started (waiting for `compare_loaded`). */
  private starting = false;
  private readonly setup = $("#compare-setup");
  private readonly rowsEl = $("#compare-rows");
  private readonly bar = $("#compare-bar");
  private readonly legend = $("#compare-legend");
  private readonly button = $<HTMLButtonElement>("#compare");
  readonly view: CompareView;
  readonly energy: CompareEnergyPlot;
  private legendKey = "";

  constructor(
    private readonly host: CompareHost,
    private readonly playback: Playback,
    private readonly sharedView: View,
    mainRenderer: Renderer,
  ) {
    this.view = new CompareView($("#stage"), sharedView, mainRenderer, () => undefined);
    this.energy = new CompareEnergyPlot($("#plot-compare"));
    this.energy.show(null);
    this.button.addEventListener("click", () => (this.active ? this.exit() : this.openSetup()));
    $("#compare-add").addEventListener("click", () => this.addRow(null));
    $("#compare-start").addEventListener("click", () => this.start());
    $("#compare-cancel").addEventListener("click", () => (this.setup.hidden = true));
    $("#compare-exit").addEventListener("click", () => this.exit());
    for (const input of document.querySelectorAll<HTMLInputElement>("input[name=compare-layout]")) {
      input.addEventListener("change", () => {
        if (input.checked) this.setLayout(input.value as CompareLayout);
      });
    }
  }

  get active(): boolean {
    return this.runs !== null;
  }

  // --- choosing the variants ------------------------------------------------------------

  openSetup(): void {
    const scene = this.host.scene();
    this.rowsEl.replaceChildren();
    this.addRow({ integrator: scene.integrator.type, dt: scene.integrator.dt });
    this.addRow({ integrator: defaultOther(scene.integrator.type, this.host.integrators()), dt: scene.integrator.dt });
    this.setup.hidden = false;
    $("#compare-error").textContent = "";
  }

  private addRow(v: { integrator: string; dt: number } | null): void {
    const rows = this.rowsEl.children.length;
    if (rows >= COMPARE_MAX) return;
    const scene = this.host.scene();
    const chosen = v ?? { integrator: scene.integrator.type, dt: scene.integrator.dt / 2 };
    const known = this.host.integrators();
    const select = h("select", { class: "compare-integrator", "aria-label": `run ${rows + 1} integrator` },
      ...[...new Set([...known, chosen.integrator])].map((name) => h("option", { value: name }, name)));
    select.value = chosen.integrator;
    const dt = h("input", { class: "compare-dt", type: "number", step: "any", min: "0", value: String(chosen.dt), "aria-label": `run ${rows + 1} dt` });
    const row = h("div", { class: "compare-row" },
      h("span", { class: "swatch", style: `background:${runCss(rows)}` }),
      select, h("label", {}, "dt ", dt),
      h("button", { class: "icon", title: "Remove this run", "aria-label": "remove this run", onclick: () => this.removeRow(row) }, "×"));
    this.rowsEl.appendChild(row);
    this.refreshRows();
  }

  private removeRow(row: HTMLElement): void {
    if (this.rowsEl.children.length <= COMPARE_MIN) return;
    row.remove();
    this.refreshRows();
  }

  private refreshRows(): void {
    const rows = [...this.rowsEl.children] as HTMLElement[];
    rows.forEach((r, k) => ($(".swatch", r).style.background = runCss(k)));
    $<HTMLButtonElement>("#compare-add").disabled = rows.length >= COMPARE_MAX;
  }

  /** The variants the rows say, or a message naming the row that is wrong. */
  variants(): Variant[] | string {
    const out: Variant[] = [];
    const rows = [...this.rowsEl.children] as HTMLElement[];
    for (const [k, row] of rows.entries()) {
      const text = $<HTMLInputElement>(".compare-dt", row).value.trim();
      const dt = Number(text);
      if (!text || !Number.isFinite(dt) || dt <= 0) return `run ${k + 1}: dt must be a number above 0 (seconds), not "${text}"`;
      out.push({ integrator: $<HTMLSelectElement>(".compare-integrator", row).value, dt });
    }
    return out;
  }

  private start(): void {
    const variants = this.variants();
    if (typeof variants === "string") {
      $("#compare-error").textContent = variants;
      return;
    }
    if (!this.host.send({ type: "compare", variants })) {
      $("#compare-error").textContent = "Not connected to the server.";
      return;
    }
    this.starting = true;
    $("#compare-error").textContent = "Starting…";
  }

  exit(): void {
    if (!this.active) return;
    this.host.send({ type: "compare_end" });
    this.stop();
  }

  private setLayout(layout: CompareLayout): void {
    this.view.setLayout(layout);
    if (layout === "side-by-side") this.fit();
  }

  // --- the server's answers --------------------------------------------------------------

  onLoaded(m: CompareLoadedMessage): void {
    this.starting = false;
    this.setup.hidden = true;
    this.runs = new CompareRuns(m);
    this.playback.playing = false;
    this.playback.loaded();
    this.view.show(this.runs);
    this.energy.show(this.runs);
    this.bar.hidden = false;
    this.button.textContent = "Exit compare";
    this.button.classList.add("active");
    document.body.classList.add("comparing");
    this.legendKey = "";
    this.fit();
  }

  onFailed(m: VariantFailedMessage): void {
    this.runs?.fail(m);
  }

  onEnded(m: CompareEndedMessage): void {
    if (this.starting) {
      // Refused: the setup stays open with the reason.
      this.starting = false;
      $("#compare-error").textContent = m.reason;
      return;
    }
    if (!this.active) return;
    this.stop();
    if (m.reason !== "the scene changed") this.host.problem([m.reason], "Compare runs ended");
  }

  /** A variant's frame (binary message); false when it is not for this comparison. */
  onFrame(buffer: ArrayBuffer): boolean {
    const runs = this.runs;
    if (!runs) return false;
    const { variant, frame } = decodeVariantFrame(buffer, runs.info.n, runs.info.triangles);
    runs.push(variant, frame);
    return true;
  }

  /** The connection dropped: the new session will know no comparison; back to the single run. */
  disconnected(): void {
    this.starting = false;
    if (this.active) this.stop();
  }

  private stop(): void {
    this.runs = null;
    this.view.show(null);
    this.energy.show(null);
    this.bar.hidden = true;
    this.button.textContent = "Compare runs";
    this.button.classList.remove("active");
    document.body.classList.remove("comparing");
    this.playback.playing = false;
    this.playback.loaded();
    this.host.leave();
  }

  // --- drawing and the page ----------------------------------------------------------------

  fit(): void {
    const runs = this.runs;
    if (!runs) return;
    const [w, hgt] = this.view.viewSize();
    this.sharedView.resize(w, hgt);
    const scene = this.host.scene();
    this.sharedView.set(fitView(scene.viewport, runs.positions(0, 0) ?? new Float32Array(0), scene.particles, w / hgt));
  }

  draw(k: number): void {
    const runs = this.runs;
    const drawing = this.host.drawing();
    if (!runs || !drawing) return;
    this.view.draw(runs, drawing, k, (v, f) => (f < 0 ? [] : drawing.paths.map((p) => runs.stores[v]!.trail(f, p.particle, p.points))));
  }

  /** The legend and the energy plot (a few times a second while playing). */
  update(now: number, k: number): void {
    const runs = this.runs;
    if (!runs) return;
    this.energy.update(now, k);
    const items = runs.variants.map((v) => {
      const failed = runs.failures[v.index];
      const drift = runs.drift(v.index, k);
      const driftText = drift === null ? "" : `ΔE/E₀ ${drift >= 0 ? "+" : ""}${(100 * drift).toFixed(drift !== 0 && Math.abs(drift) < 0.01 ? 3 : 1)}%`;
      return { v, failed, text: failed ? `stopped at step ${failed.step}: ${failed.message}` : driftText };
    });
    const key = items.map((i) => `${i.v.label}|${i.text}`).join("\n");
    if (key === this.legendKey) return;
    this.legendKey = key;
    this.legend.replaceChildren(...items.map((i) => h("li", { class: i.failed ? "failed" : "", "data-variant": i.v.index },
      h("span", { class: "swatch", style: `background:${runCss(i.v.index)}` }),
      h("strong", {}, i.v.label), " ", h("span", { class: "compare-status" }, i.text))));
  }

  resize(width: number): void {
    this.energy.resize(width);
  }
}
