/**
 * The compare view's plot: per frame, the largest distance of a particle from
 * the reference (scene units) against time, with the tolerance as a dashed
 * line. Shown under the energy plot while an exercise's scene plays.
 */

import uPlot from "uplot";
import "uplot/dist/uPlot.min.css";

export class ErrorPlot {
  private readonly plot: uPlot;
  private tol = 0;

  constructor(readonly el: HTMLElement) {
    this.plot = new uPlot(
      {
        title: "Distance from the reference",
        width: 300,
        height: 116,
        legend: { show: true, live: false },
        cursor: { drag: { x: false, y: false } },
        scales: {
          x: { time: false, range: (_u: uPlot, min: number, max: number): uPlot.Range.MinMax => [min, max > min ? max : min + 0.01] },
          y: { range: (_u: uPlot, _min: number, max: number): uPlot.Range.MinMax => [0, Math.max(max, 2 * this.tol, 1e-12)] },
        },
        axes: [{ label: "t (s)", size: 36 }, { size: 64 }],
        series: [
          { label: "t" },
          { label: "max |x − x_ref|", stroke: "#d35400", width: 1.5, spanGaps: false },
          { label: "tolerance", stroke: "#7f8c8d", width: 1, dash: [4, 4] },
        ],
      },
      [[], [], []],
      el,
    );
  }

  /** The errors (NaN: no comparison) at times `t`, and the tolerance line. */
  setData(t: ArrayLike<number>, errors: ArrayLike<number>, tol: number): void {
    this.tol = tol;
    const x = Array.from(t);
    const y = Array.from(errors, (e) => (Number.isFinite(e) ? e : null));
    this.plot.setData([x, y, x.map(() => tol)] as unknown as uPlot.AlignedData);
  }

  resize(width: number): void {
    this.plot.setSize({ width: Math.max(200, Math.floor(width)), height: 116 });
  }
}
