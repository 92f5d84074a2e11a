/**
 * Energy and momentum against time, beside the player, with a line at the
 * playhead. Both charts read the frame store's columns (no copies) and are
 * redrawn a few times a second, not at every frame; the playhead line moves
 * without redrawing them.
 */

import uPlot from "uplot";
import "uplot/dist/uPlot.min.css";
import type { FrameStore } from "../frames";
import { PlayheadLine } from "./playhead";
import { axisWidth, formatTicks, formatValue } from "./ticks";

/** Seconds between data refreshes while frames arrive. */
const REFRESH_MS = 200;
/** Height of a chart beside the player (CSS pixels). */
const HEIGHT = 160;

export class Plots {
  private readonly energy: uPlot;
  private readonly momentum: uPlot;
  private lastRefresh = 0;
  private lastCount = -1;
  private playheadT: number | null = null;
  private readonly lines: PlayheadLine[];
  private width = 300;
  /** Whether the pointer is over a chart (its legend then follows the pointer), and the frame the legend shows otherwise. */
  private hovered = false;
  private legendAt: number | null = null;
  /** The chart shown larger, over the page (null: none). */
  private big: uPlot | null = null;

  constructor(
    energyEl: HTMLElement,
    momentumEl: HTMLElement,
    private readonly store: FrameStore,
  ) {
    // After each redraw (new data, a resize) the scale may have changed: put the line again.
    const plugin: uPlot.Plugin = { hooks: { draw: () => this.placeLines(true) } };
    const common = (title: string, series: uPlot.Series[]): uPlot.Options => ({
      title,
      width: 300,
      height: 160,
      // Hovering shows the values at that time in the legend.
      legend: { show: true, live: true },
      cursor: { drag: { x: false, y: false } },
      // With one or two points uPlot would guess a range of 0..100 s: keep to the data.
      scales: { x: { time: false, range: (_u: uPlot, min: number, max: number): uPlot.Range.MinMax => [min, max > min ? max : min + 0.01] } },
      axes: [
        { label: "t (s)", size: 36, values: (_u: uPlot, splits: number[]) => formatTicks(splits) },
        // Ticks at least 22 px apart (uPlot's 30 leaves a short chart one label).
        { size: (_u: uPlot, values: string[] | null) => axisWidth(values), space: 22, values: (_u: uPlot, splits: number[]) => formatTicks(splits) },
      ],
      series: [{ label: "t (s)", value: (_u: uPlot, v: number | null) => formatValue(v) },
        ...series.map((s) => ({ ...s, value: (_u: uPlot, v: number | null) => formatValue(v) }))],
      plugins: [plugin],
    });
    this.energy = new uPlot(
      common("Energy", [
        { label: "kinetic", stroke: "#2e86de", width: 1.5 },
        { label: "potential", stroke: "#27ae60", width: 1.5 },
        { label: "total", stroke: "#222", width: 2 },
      ]),
      [[], [], [], []],
      energyEl,
    );
    this.momentum = new uPlot(
      common("Linear momentum", [
        { label: "px", stroke: "#8e44ad", width: 1.5 },
        { label: "py", stroke: "#c0392b", width: 1.5 },
      ]),
      [[], [], []],
      momentumEl,
    );
    this.lines = [new PlayheadLine(this.energy), new PlayheadLine(this.momentum)];
    for (const line of this.lines) line.measure();
    for (const [el, plot, name] of [[energyEl, this.energy, "energy"], [momentumEl, this.momentum, "momentum"]] as const) {
      const button = document.createElement("button");
      button.className = "icon plot-enlarge";
      button.dataset.plot = name;
      button.title = `Show the ${name} plot larger (Esc: back)`;
      button.setAttribute("aria-label", `show the ${name} plot larger`);
      button.setAttribute("aria-pressed", "false");
      button.textContent = "⤢";
      button.addEventListener("click", () => this.enlarge(this.big === plot ? null : plot));
      el.append(button);
    }
    window.addEventListener("keydown", (e) => {
      if (e.key === "Escape" && this.big) this.enlarge(null);
    });
    for (const p of [this.energy, this.momentum]) {
      p.over.addEventListener("mouseenter", () => (this.hovered = true));
      p.over.addEventListener("mouseleave", () => {
        this.hovered = false;
        this.legendAt = null; // back to the playhead's values at the next update
      });
    }
  }

  /** Show `plot` larger, over the page (null: both back beside the player). */
  enlarge(plot: uPlot | null): void {
    this.big = plot;
    for (const p of [this.energy, this.momentum]) {
      const el = p.root.parentElement!;
      const big = p === plot;
      el.classList.toggle("plot-big", big);
      el.querySelector(".plot-enlarge")?.setAttribute("aria-pressed", String(big));
      const button = el.querySelector<HTMLElement>(".plot-enlarge");
      if (button) button.textContent = big ? "×" : "⤢";
    }
    this.resize(this.width);
  }

  /** The y axes' tick labels as last drawn (for the tests): energy's, then momentum's. */
  tickLabels(): { energy: string[]; momentum: string[] } {
    // uPlot keeps an axis's last labels in `_values` (not in its typings).
    const of = (u: uPlot) => [...(((u.axes[1] as unknown as { _values?: string[] })._values) ?? [])];
    return { energy: of(this.energy), momentum: of(this.momentum) };
  }

  /** Whether a chart is shown larger, and which. */
  get enlarged(): "energy" | "momentum" | null {
    return this.big === this.energy ? "energy" : this.big === this.momentum ? "momentum" : null;
  }

  /** Put the playhead lines where the playhead is; with `measure`, after reading the charts' sizes again. */
  private placeLines(measure = false): void {
    // During construction the hook may run before the lines exist.
    for (const line of this.lines ?? []) {
      if (measure) line.measure();
      line.place(this.playheadT);
    }
  }

  resize(width: number): void {
    this.width = width;
    const w = Math.max(200, Math.floor(width));
    for (const p of [this.energy, this.momentum]) {
      if (p === this.big) {
        const el = p.root.parentElement!;
        p.setSize({ width: Math.max(300, el.clientWidth - 16), height: Math.max(200, el.clientHeight - 70) });
      } else {
        p.setSize({ width: w, height: HEIGHT });
      }
    }
  }

  /** Call every animation frame; refreshes data when frames came in, the playhead line always. */
  update(now: number, playheadIndex: number): void {
    const s = this.store;
    const t = s.count > 0 ? s.t.data[Math.min(playheadIndex, s.count - 1)]! : null;
    const moved = t !== this.playheadT;
    this.playheadT = t;
    if (s.count !== this.lastCount && (now - this.lastRefresh > REFRESH_MS || s.count < this.lastCount || s.count < 3)) {
      this.lastRefresh = now;
      this.lastCount = s.count;
      const x = s.t.view();
      this.energy.setData([x, s.kinetic.view(), s.potential.view(), s.total.view()] as unknown as uPlot.AlignedData);
      this.momentum.setData([x, s.momentumX.view(), s.momentumY.view()] as unknown as uPlot.AlignedData);
    }
    if (moved) this.placeLines();
    // Not hovered, the legend gives the values at the playhead.
    const k = t === null ? null : Math.min(playheadIndex, s.count - 1);
    // A playhead on a frame the plots do not hold yet (their data is refreshed every
    // REFRESH_MS) waits for that refresh: marking it done before left the legend stale.
    if (k !== this.legendAt && !this.hovered && (k === null || k < this.lastCount)) {
      this.legendAt = k;
      if (k !== null) for (const p of [this.energy, this.momentum]) p.setLegend({ idx: k });
    }
  }
}
