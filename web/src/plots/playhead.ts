/** The playhead line over a chart, for the particle and rigid-body pages' plots. */

import type uPlot from "uplot";

/**
 * The playhead: a line element over the chart's plotting area, moved by a CSS
 * transform. Moving it repaints nothing: redrawing a chart (all its points) at
 * every frame while playing would cost more than the rest of the page in a
 * browser without a GPU.
 */
export class PlayheadLine {
  readonly el = document.createElement("div");
  /**
   * The plotting area's width (CSS px), read when the chart is drawn: read at every frame,
   * just after the line last moved, it would make the browser lay the page out each time.
   */
  private width = 0;
  /** Where the line was put last (CSS px, to a quarter pixel; null: hidden; NaN: not yet). */
  private at: number | null = NaN;

  constructor(private readonly plot: uPlot) {
    this.el.className = "playhead";
    plot.over.appendChild(this.el);
  }

  /** Read the plotting area's size again (after the chart was drawn or resized). */
  measure(): void {
    this.width = this.plot.over.clientWidth;
    this.at = NaN;
  }

  /**
   * Put the line at time `t` (seconds), or hide it (no time). While playing,
   * the playhead runs up to a few refreshes ahead of the plotted data: the
   * line then waits at the chart's right end, where the data ends. The page
   * is only touched when the line moves by a quarter pixel or more (a long
   * run's frames move it less than that).
   */
  place(t: number | null): void {
    const x = t === null ? NaN : this.plot.valToPos(t, "x");
    const at = Number.isFinite(x) ? Math.round(4 * Math.max(0, Math.min(this.width, x))) / 4 : null;
    if (at === this.at) return;
    this.at = at;
    this.el.hidden = at === null;
    if (at !== null) this.el.style.transform = `translateX(${at}px)`;
  }
}
