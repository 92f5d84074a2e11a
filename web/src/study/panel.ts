/**
 * The Study panel: measured convergence order and largest stable dt of integrators
 * on the current scene. The server runs the study in a process of its own
 * (`study_request`), streams `study_progress` and ends with one `study_result`;
 * Cancel sends `study_cancel`. Errors against dt are drawn on log-log axes
 * (uPlot, log scales), one line per integrator, its order in the legend; the
 * table beside gives the orders and the largest stable dt.
 */

import uPlot from "uplot";
import "uplot/dist/uPlot.min.css";
import { h } from "../dom";
import { STUDY_INTEGRATORS_MAX, STUDY_LEVELS_MAX, type ClientMessage, type StudyProgressMessage, type StudyResultMessage } from "../protocol";

/** What the panel needs from the page. */
export interface StudyHost {
  send(message: ClientMessage): boolean;
  /** The integrators a study can use (the server's built-ins). */
  integrators(): string[];
  /** The scene's own integrator (checked at first) and duration (the default end time). */
  scene(): { integrator: string; duration: number; dt: number };
}

const COLORS = ["#2e86de", "#e67e22", "#27ae60", "#8e44ad", "#c0392b"];

/** The order as printed: three decimals, "–" where none was measured. */
export function formatOrder(order: number | null): string {
  return order === null ? "–" : order.toFixed(3);
}

/** uPlot's aligned data of a result: x = the dts (ascending), one y column per integrator. */
export function chartData(result: StudyResultMessage): { dts: number[]; series: (number | null)[][] } {
  const dts = [...new Set(result.convergence.flatMap((c) => c.points.map((p) => p.dt)))].sort((a, b) => a - b);
  const series = result.convergence.map((c) =>
    dts.map((dt) => {
      const p = c.points.find((q) => q.dt === dt);
      return p && p.error !== null && p.error > 0 ? p.error : null;
    }),
  );
  return { dts, series };
}

export class StudyPanel {
  private nextId = 1;
  private running: number | null = null;
  private chart: uPlot | null = null;
  private readonly checks = h("div", { class: "study-integrators", role: "group", "aria-label": "integrators to study" });
  private readonly levels = h("input", { type: "number", min: 2, max: STUDY_LEVELS_MAX, value: 5, class: "study-levels", "aria-label": "levels" });
  private readonly endTime = h("input", { type: "number", min: 0, step: "any", placeholder: "scene's duration", class: "study-end", "aria-label": "end time" });
  private readonly doConvergence = h("input", { type: "checkbox", checked: true, class: "study-convergence" });
  private readonly doStability = h("input", { type: "checkbox", class: "study-stability" });
  private readonly runButton = h("button", { class: "primary study-run" }, "Run study");
  private readonly cancelButton = h("button", { class: "study-cancel", disabled: true }, "Cancel");
  private readonly progress = h("progress", { class: "study-progress", max: 1, value: 0 });
  private readonly stage = h("span", { class: "study-stage muted", role: "status" }, "");
  private readonly plotEl = h("div", { class: "study-plot" });
  private readonly results = h("div", { class: "study-results" });
  private readonly notes = h("div", { class: "study-notes muted" });
  private shownFor = "";

  constructor(
    private readonly el: HTMLElement,
    toggle: HTMLElement,
    private readonly host: StudyHost,
  ) {
    el.append(
      h("div", { class: "study-head" },
        h("strong", {}, "Study: convergence and stability"),
        h("button", { class: "icon", "aria-label": "close the study panel", onclick: () => this.show(false) }, "×")),
      h("p", { class: "hint" }, "Runs the scene at dt, dt/2, dt/4, … with each integrator and measures the error at the end time against a fine reference: the slope on log-log axes is the order. The stability search bisects for the largest dt that does not blow up."),
      this.checks,
      h("div", { class: "study-options" },
        h("label", {}, "Levels ", this.levels),
        h("label", {}, "End time (s) ", this.endTime),
        h("label", { class: "toggle" }, this.doConvergence, " Convergence"),
        h("label", { class: "toggle" }, this.doStability, " Largest stable dt")),
      h("div", { class: "study-actions" }, this.runButton, this.cancelButton, this.progress, this.stage),
      this.plotEl,
      this.results,
      this.notes,
    );
    toggle.addEventListener("click", () => this.show(this.el.hasAttribute("hidden")));
    this.runButton.addEventListener("click", () => this.run());
    this.cancelButton.addEventListener("click", () => this.cancel());
  }

  show(on: boolean): void {
    this.el.hidden = !on;
    if (on) this.refreshChoices();
  }

  /** The integrator checkboxes, the scene's own checked (kept as ticked while the scene stays). */
  refreshChoices(): void {
    const scene = this.host.scene();
    const key = `${scene.integrator}|${this.host.integrators().join(",")}`;
    if (key === this.shownFor) return;
    this.shownFor = key;
    const ticked = new Set([...this.checks.querySelectorAll<HTMLInputElement>("input:checked")].map((c) => c.value));
    if (ticked.size === 0) ticked.add(scene.integrator);
    this.checks.replaceChildren(
      h("span", { class: "muted" }, "Integrators: "),
      ...this.host.integrators().map((name) =>
        h("label", { class: "toggle" }, h("input", { type: "checkbox", value: name, checked: ticked.has(name) }), ` ${name}`)),
    );
  }

  private chosen(): string[] {
    return [...this.checks.querySelectorAll<HTMLInputElement>("input:checked")].map((c) => c.value);
  }

  private say(text: string, bad = false): void {
    this.stage.textContent = text;
    this.stage.classList.toggle("bad", bad);
  }

  run(): void {
    const integrators = this.chosen();
    if (integrators.length === 0) return this.say("Choose at least one integrator.", true);
    if (integrators.length > STUDY_INTEGRATORS_MAX) return this.say(`At most ${STUDY_INTEGRATORS_MAX} integrators at once.`, true);
    const levels = Number(this.levels.value);
    if (!Number.isInteger(levels) || levels < 2 || levels > STUDY_LEVELS_MAX) return this.say(`Levels: a whole number from 2 to ${STUDY_LEVELS_MAX}.`, true);
    const end = this.endTime.value.trim() === "" ? null : Number(this.endTime.value);
    if (end !== null && !(end > 0)) return this.say("End time: a number of seconds > 0, or empty for the scene's duration.", true);
    if (!this.doConvergence.checked && !this.doStability.checked) return this.say("Choose convergence, stability or both.", true);
    const id = this.nextId++;
    const sent = this.host.send({ type: "study_request", id, integrators, levels, end_time: end, convergence: this.doConvergence.checked, stability: this.doStability.checked });
    if (!sent) return this.say("Not connected to the server.", true);
    this.running = id;
    this.progress.value = 0;
    this.el.dataset.state = "running";
    this.runButton.disabled = true;
    this.cancelButton.disabled = false;
    this.say("Starting…");
  }

  cancel(): void {
    if (this.running === null) return;
    this.host.send({ type: "study_cancel", id: this.running });
    this.say("Cancelling…");
  }

  onProgress(m: StudyProgressMessage): void {
    if (m.id !== this.running) return;
    this.progress.value = m.done;
    this.el.dataset.progress = String(m.done);
    this.say(`${Math.round(100 * m.done)}% — ${m.stage}`);
  }

  onResult(m: StudyResultMessage): void {
    if (m.id !== this.running) return;
    this.running = null;
    this.runButton.disabled = false;
    this.cancelButton.disabled = true;
    this.el.dataset.state = m.status;
    if (m.status === "cancelled") return this.say(`Cancelled${m.message && m.message !== "cancelled" ? `: ${m.message}` : "."}`);
    if (m.status === "failed") return this.say(`The study failed: ${m.message}`, true);
    this.progress.value = 1;
    this.say("Done.");
    this.showResult(m);
  }

  /** The connection dropped: a study in progress ended with its session. */
  disconnected(): void {
    if (this.running === null) return;
    this.running = null;
    this.runButton.disabled = false;
    this.cancelButton.disabled = true;
    this.el.dataset.state = "failed";
    this.say("The connection dropped; the study ended with it. Run it again.", true);
  }

  private showResult(m: StudyResultMessage): void {
    const stab = new Map(m.stability.map((s) => [s.integrator, s]));
    const names = [...new Set([...m.convergence.map((c) => c.integrator), ...m.stability.map((s) => s.integrator)])];
    const stableText = (name: string): string => {
      const s = stab.get(name);
      if (!s) return "–";
      if (s.largest_stable_dt === null) return s.summary;
      return s.smallest_unstable_dt === null ? `≥ ${s.largest_stable_dt.toPrecision(4)} (stable throughout)` : s.largest_stable_dt.toPrecision(4);
    };
    this.results.replaceChildren(
      h("table", { class: "study-table" },
        h("thead", {}, h("tr", {}, h("th", {}, "integrator"), h("th", {}, "order"), h("th", {}, "error at finest dt"), h("th", {}, "largest stable dt"))),
        h("tbody", {}, ...names.map((name) => {
          const c = m.convergence.find((x) => x.integrator === name);
          const last = c?.points[c.points.length - 1];
          return h("tr", { "data-integrator": name },
            h("td", {}, name),
            h("td", { class: "study-order" }, c ? formatOrder(c.order) : "–"),
            h("td", {}, last ? (last.error === null ? `blew up (${last.failure})` : `${last.error.toExponential(3)} at dt ${last.dt}`) : "–"),
            h("td", { class: "study-stable" }, stableText(name)));
        }))),
    );
    this.notes.replaceChildren(
      ...(m.convergence.length ? [h("div", {}, `Error: ${m.norm} at t = ${m.end_time} s; reference: ${m.reference}; order: ${m.fit_rule}.`)] : []),
      ...(m.criterion ? [h("div", {}, `Stability: ${m.criterion}.`)] : []),
    );
    this.drawChart(m, stab);
  }

  private drawChart(m: StudyResultMessage, stab: Map<string, StudyResultMessage["stability"][number]>): void {
    this.chart?.destroy();
    this.chart = null;
    this.plotEl.replaceChildren();
    if (m.convergence.length === 0) return;
    const { dts, series } = chartData(m);
    const label = (k: number): string => {
      const c = m.convergence[k]!;
      const s = stab.get(c.integrator);
      const st = s && s.largest_stable_dt !== null ? `, stable dt ${s.smallest_unstable_dt === null ? "≥" : "≤"} ${s.largest_stable_dt.toPrecision(3)}` : "";
      return `${c.integrator} (order ${formatOrder(c.order)}${st})`;
    };
    this.chart = new uPlot(
      {
        title: "Error at the end time against dt (log-log)",
        width: Math.max(320, this.el.clientWidth - 24),
        height: 240,
        scales: { x: { time: false, distr: 3 }, y: { distr: 3 } },
        axes: [{ label: "dt (s)", size: 40 }, { label: "error", size: 64 }],
        legend: { show: true, live: false },
        cursor: { drag: { x: false, y: false } },
        series: [{ label: "dt" }, ...m.convergence.map((_, k) => ({ label: label(k), stroke: COLORS[k % COLORS.length], width: 2, points: { show: true, size: 6 } }))],
      },
      [dts, ...series] as unknown as uPlot.AlignedData,
      this.plotEl,
    );
  }
}
