/**
 * The comparison's one energy plot: the total energy of every run against
 * time, one line per run in its colour, labelled as in the legend, with a line
 * at the playhead. Redrawn a few times a second while frames arrive.
 *
 * A run that blows up would stretch the y axis to its 1e38 and flatten every
 * other line: the axis covers the runs' energies up to where each blew up
 * (`energyRange`), and a failed run's line is dashed and its legend entry says
 * "failed at step N".
 */

import uPlot from "uplot";
import type { CompareRuns } from "./runs";
import { energyRange, runCss } from "./runs";

const REFRESH_MS = 200;
/** The chart's height (px): with its title and legend it fits the 210 px of the plots' row. */
const HEIGHT = 150;

export class CompareEnergyPlot {
  private plot: uPlot | null = null;
  private runs: CompareRuns | null = null;
  private lastRefresh = 0;
  private lastCount = -1;
  private width = 300;
  private readonly playhead = document.createElement("div");
  private playheadT: number | null = null;
  /** The y range of the data last set (null: uPlot's own, from the data). */
  private yRange: [number, number] | null = null;
  /** Which runs the plot shows as failed. */
  private failedShown: boolean[] = [];

  constructor(private readonly el: HTMLElement) {
    this.playhead.className = "playhead";
  }

  /** Plot these runs (a new comparison), or nothing (null). */
  show(runs: CompareRuns | null): void {
    this.plot?.destroy();
    this.plot = null;
    this.runs = runs;
    this.lastCount = -1;
    this.yRange = null;
    this.failedShown = [];
    this.el.hidden = runs === null;
    if (!runs) return;
    this.plot = new uPlot({
      title: "Total energy of each run",
      width: this.width,
      height: HEIGHT,
      legend: { show: true, live: false },
      cursor: { drag: { x: false, y: false } },
      scales: {
        x: { time: false, range: (_u: uPlot, min: number, max: number): uPlot.Range.MinMax => [min, max > min ? max : min + 0.01] },
        y: { range: (_u: uPlot, min: number, max: number): uPlot.Range.MinMax => this.yRange ?? (max > min ? [min, max] : [min - 1, max + 1]) },
      },
      // Ticks 20 px apart: the chart is short, and one tick label would not say the scale.
      axes: [{ label: "t (s)", size: 36 }, { size: 64, space: 20 }],
      series: [{ label: "t" }, ...runs.variants.map((v) => ({ label: v.label, stroke: runCss(v.index), width: 2, spanGaps: false }))],
      plugins: [{ hooks: { draw: () => this.placePlayhead() } }],
    }, [[], ...runs.variants.map(() => [])] as unknown as uPlot.AlignedData, this.el);
    this.plot.over.appendChild(this.playhead);
    this.failedShown = runs.variants.map(() => false);
  }

  resize(width: number): void {
    this.width = Math.max(240, Math.floor(width));
    this.plot?.setSize({ width: this.width, height: HEIGHT });
  }

  /** Every animation frame (while the UI is refreshed): new data now and then, the playhead always. */
  update(now: number, k: number): void {
    const runs = this.runs;
    if (!runs || !this.plot) return;
    const t = runs.count > 0 ? runs.t.data[Math.min(k, runs.count - 1)]! : null;
    const moved = t !== this.playheadT;
    this.playheadT = t;
    const failedNow = runs.failures.some((f, i) => (f !== null) !== this.failedShown[i]);
    if (failedNow || (runs.count !== this.lastCount && (now - this.lastRefresh > REFRESH_MS || runs.count < this.lastCount || runs.count < 3))) {
      this.lastRefresh = now;
      this.lastCount = runs.count;
      const data = runs.energyData();
      this.yRange = energyRange(data.slice(1) as (number | null)[][], runs.failures.map((f) => f !== null));
      if (failedNow) this.markFailed(runs);
      this.plot.setData(data as unknown as uPlot.AlignedData);
    }
    if (moved) this.placePlayhead();
  }

  /** A failed run's line dashed, its legend entry "…: failed at step N"; a run started again, as it was. */
  private markFailed(runs: CompareRuns): void {
    const plot = this.plot!;
    const labels = plot.root.querySelectorAll<HTMLElement>(".u-legend .u-series");
    runs.variants.forEach((v, i) => {
      const failure = runs.failures[i] ?? null;
      const series = plot.series[i + 1]!;
      series.dash = failure ? [6, 4] : undefined;
      series.label = failure ? `${v.label}: failed at step ${failure.step}` : v.label;
      // The legend has a row for t only when it is live: the runs' rows are the last ones.
      const entry = labels[labels.length - runs.variants.length + i];
      if (entry) {
        entry.classList.toggle("failed", failure !== null);
        const text = entry.querySelector(".u-label");
        if (text) text.textContent = String(series.label);
      }
      this.failedShown[i] = failure !== null;
    });
  }

  /** What the plot shows now: its series' labels, which failed, the data and the y axis' range (for tests). */
  plotted(): { labels: string[]; failed: boolean[]; data: (number | null)[][]; y: [number, number] } | null {
    if (!this.plot) return null;
    const y = this.plot.scales["y"]!;
    return {
      labels: this.plot.series.slice(1).map((s) => String(s.label)),
      failed: [...this.failedShown],
      data: this.plot.data.map((col) => Array.from(col as ArrayLike<number | null>)),
      y: [y.min ?? NaN, y.max ?? NaN],
    };
  }

  private placePlayhead(): void {
    const plot = this.plot;
    if (!plot) return;
    const x = this.playheadT === null ? NaN : plot.valToPos(this.playheadT, "x");
    this.playhead.hidden = !Number.isFinite(x);
    if (Number.isFinite(x)) this.playhead.style.transform = `translateX(${Math.max(0, Math.min(plot.over.clientWidth, x))}px)`;
  }
}
