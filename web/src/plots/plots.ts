/**
 * Energy and momentum against time, beside the player, with a line at the
 * playhead. Both charts read the frame store's columns (no copies) and are
 * redrawn a few times a second, not at every frame; the playhead line moves
 * without redrawing them.
 */

import uPlot from "uplot";
import "uplot/dist/uPlot.min.css";
import type { FrameStore } from "../frames";

/** Seconds between data refreshes while frames arrive. */
const REFRESH_MS = 200;

/**
 * The playhead: a line element over the chart's plotting area, moved by a CSS
 * transform. Moving it repaints nothing: redrawing a chart (all its points) at
 * every frame while playing would cost more than the rest of the page in a
 * browser without a GPU.
 */
class PlayheadLine {
  readonly el = document.createElement("div");

  constructor(private readonly plot: uPlot) {
    this.el.className = "playhead";
    plot.over.appendChild(this.el);
  }

  /**
   * Put the line at time `t` (seconds), or hide it (no time). While playing,
   * the playhead runs up to a few refreshes ahead of the plotted data: the
   * line then waits at the chart's right end, where the data ends.
   */
  place(t: number | null): void {
    const x = t === null ? NaN : this.plot.valToPos(t, "x");
    const shown = Number.isFinite(x);
    this.el.hidden = !shown;
    if (shown) this.el.style.transform = `translateX(${Math.max(0, Math.min(this.plot.over.clientWidth, x))}px)`;
  }
}

export class Plots {
  private readonly energy: uPlot;
  private readonly momentum: uPlot;
  private lastRefresh = 0;
  private lastCount = -1;
  private playheadT: number | null = null;
  private readonly lines: PlayheadLine[];

  constructor(
    energyEl: HTMLElement,
    momentumEl: HTMLElement,
    private readonly store: FrameStore,
  ) {
    // After each redraw (new data, a resize) the scale may have changed: put the line again.
    const plugin: uPlot.Plugin = { hooks: { draw: () => this.placeLines() } };
    const common = (title: string, series: uPlot.Series[]): uPlot.Options => ({
      title,
      width: 300,
      height: 160,
      legend: { show: true, live: false },
      cursor: { drag: { x: false, y: false } },
      // With one or two points uPlot would guess a range of 0..100 s: keep to the data.
      scales: { x: { time: false, range: (_u: uPlot, min: number, max: number): uPlot.Range.MinMax => [min, max > min ? max : min + 0.01] } },
      axes: [{ label: "t (s)", size: 36 }, { size: 56 }],
      series: [{ label: "t" }, ...series],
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
  }

  private placeLines(): void {
    // During construction the hook may run before the lines exist.
    for (const line of this.lines ?? []) line.place(this.playheadT);
  }

  resize(width: number): void {
    const w = Math.max(200, Math.floor(width));
    this.energy.setSize({ width: w, height: 160 });
    this.momentum.setSize({ width: w, height: 160 });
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
  }
}
