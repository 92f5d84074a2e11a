/**
 * The rigid-body page's plots (uPlot): energy (translational, rotational, potential,
 * total) and momentum (linear x, y and angular about the origin) against time, over
 * every frame received, with a line at the shown frame. Redrawn at most five times a
 * second while frames arrive.
 */

import uPlot from "uplot";
import "uplot/dist/uPlot.min.css";
import { PlayheadLine } from "../../plots/playhead";
import type { RigidFrame } from "./codec";

const REFRESH_MS = 200;

/** One column per plotted quantity, in frame order. */
export class RigidSeries {
  t: number[] = [];
  translational: number[] = [];
  rotational: number[] = [];
  potential: number[] = [];
  total: number[] = [];
  px: number[] = [];
  py: number[] = [];
  angular: number[] = [];

  push(f: RigidFrame): void {
    this.t.push(f.t);
    this.translational.push(f.translational);
    this.rotational.push(f.rotational);
    this.potential.push(f.potential);
    this.total.push(f.translational + f.rotational + f.potential);
    this.px.push(f.momentumX);
    this.py.push(f.momentumY);
    this.angular.push(f.angular);
  }

  clear(): void {
    for (const c of [this.t, this.translational, this.rotational, this.potential, this.total, this.px, this.py, this.angular]) c.length = 0;
  }

  get count(): number {
    return this.t.length;
  }
}

export class RigidPlots {
  private readonly energy: uPlot;
  private readonly momentum: uPlot;
  private lastRefresh = 0;
  private lastCount = -1;
  private readonly marks: PlayheadLine[];
  private markT: number | null = null;

  constructor(energyEl: HTMLElement, momentumEl: HTMLElement, private readonly series: RigidSeries) {
    // After each redraw (new data, a resize) the scale may have changed: put the lines again.
    const plugin: uPlot.Plugin = { hooks: { draw: () => this.placeMarks(true) } };
    const common = (title: string, lines: uPlot.Series[]): uPlot.Options => ({
      title, width: 320, height: 130,
      legend: { show: true, live: false },
      cursor: { drag: { x: false, y: false } },
      scales: { x: { time: false, range: (_u: uPlot, min: number, max: number): uPlot.Range.MinMax => [min, max > min ? max : min + 0.01] } },
      axes: [{ label: "t (s)", size: 34 }, { size: 56 }],
      series: [{ label: "t" }, ...lines],
      plugins: [plugin],
    });
    this.energy = new uPlot(common("Energy (J)", [
      { label: "translational", stroke: "#2e86de", width: 1.5, points: { show: false } },
      { label: "rotational", stroke: "#e67e22", width: 1.5, points: { show: false } },
      { label: "potential", stroke: "#27ae60", width: 1.5, points: { show: false } },
      { label: "total", stroke: "#222", width: 2, points: { show: false } },
    ]), [[], [], [], [], []], energyEl);
    this.momentum = new uPlot(common("Momentum", [
      { label: "px (kg·m/s)", stroke: "#8e44ad", width: 1.5, points: { show: false } },
      { label: "py (kg·m/s)", stroke: "#c0392b", width: 1.5, points: { show: false } },
      { label: "L (kg·m²/s)", stroke: "#16a085", width: 1.5, points: { show: false } },
    ]), [[], [], [], []], momentumEl);
    this.marks = [this.energy, this.momentum].map((p) => new PlayheadLine(p));
    for (const line of this.marks) line.measure();
    this.placeMarks();
  }

  /** Put the lines at the shown frame's time; with `measure`, after reading the charts' sizes again. */
  private placeMarks(measure = false): void {
    // During construction the hook may run before the lines exist.
    for (const line of this.marks ?? []) {
      if (measure) line.measure();
      line.place(this.markT);
    }
  }

  resize(width: number): void {
    const w = Math.max(220, Math.floor(width));
    this.energy.setSize({ width: w, height: 130 });
    this.momentum.setSize({ width: w, height: 130 });
  }

  /** Call every animation frame with the time of the shown frame. */
  update(now: number, shownT: number | null, force = false): void {
    const s = this.series;
    const moved = shownT !== this.markT;
    this.markT = shownT;
    if (s.count !== this.lastCount && (force || now - this.lastRefresh > REFRESH_MS || s.count < this.lastCount || s.count < 3)) {
      this.lastRefresh = now;
      this.lastCount = s.count;
      this.energy.setData([s.t, s.translational, s.rotational, s.potential, s.total]);
      this.momentum.setData([s.t, s.px, s.py, s.angular]);
    }
    if (moved) this.placeMarks();
  }
}
