/**
 * Drawing a comparison, in one of two ways:
 * - side by side: one small canvas per run in a grid over the player's stage,
 *   each with a WebGL renderer of its own, all through ONE view (the player's:
 *   pan, zoom and fit move every panel), each under its run's label;
 * - overlaid: the player's own canvas draws the first run as the scene looks,
 *   and every run goes over it, translucent in its colour, as overlay tracks
 *   (`player/overlays.ts`, labels "compare:K").
 * The grid also takes the pointer while comparing (drag pans, wheel zooms),
 * so that clicks never edit the scene under it.
 */

import { h } from "../dom";
import type { Drawing } from "../player/drawing";
import { Renderer } from "../player/renderer";
import type { View } from "../player/view";
import { RUN_COLOURS, runCss, type CompareRuns } from "./runs";

export type CompareLayout = "side-by-side" | "overlaid";

/** Opacity of the runs' tracks in the overlaid drawing. */
const OVERLAY_ALPHA = 0.55;
const TRACK_PREFIX = "compare:";

interface Panel {
  cell: HTMLElement;
  canvas: HTMLCanvasElement;
  label: HTMLElement;
  renderer: Renderer;
  drawing: Drawing | null;
}

export class CompareView {
  layout: CompareLayout = "side-by-side";
  /** The grid over the stage (panels, and the pointer's surface in both layouts). */
  readonly grid = h("div", { id: "compare-grid", class: "compare-grid", hidden: true });
  private readonly panels: Panel[] = [];
  private shown = 0;
  private cellSize: [number, number] = [1, 1];
  private drag: { x: number; y: number } | null = null;

  constructor(
    stage: HTMLElement,
    private readonly view: View,
    private readonly main: Renderer,
    private readonly redraw: () => void,
  ) {
    stage.appendChild(this.grid);
    new ResizeObserver(() => this.measure()).observe(this.grid);
    this.grid.addEventListener("pointerdown", (e) => {
      this.drag = { x: e.clientX, y: e.clientY };
      this.grid.setPointerCapture(e.pointerId);
    });
    this.grid.addEventListener("pointermove", (e) => {
      if (!this.drag) return;
      this.view.panPixels(e.clientX - this.drag.x, e.clientY - this.drag.y);
      this.drag = { x: e.clientX, y: e.clientY };
      this.redraw();
    });
    this.grid.addEventListener("pointerup", () => (this.drag = null));
    this.grid.addEventListener("wheel", (e) => {
      e.preventDefault();
      const cell = (e.target as HTMLElement).closest(".compare-cell") ?? this.grid;
      const r = cell.getBoundingClientRect();
      this.view.zoomAt(e.clientX - r.left, e.clientY - r.top, Math.exp(-e.deltaY * 0.0015));
      this.redraw();
    }, { passive: false });
  }

  /** Show these runs (null: the comparison ended; the overlay tracks go). */
  show(runs: CompareRuns | null): void {
    this.removeTracks();
    if (!runs) {
      this.grid.hidden = true;
      return;
    }
    this.grid.hidden = false;
    const count = runs.variants.length;
    while (this.panels.length < count) this.panels.push(this.makePanel());
    this.shown = count;
    this.panels.forEach((p, k) => {
      p.cell.hidden = k >= count;
      p.drawing = null;
    });
    this.grid.dataset.count = String(count);
    for (const v of runs.variants) {
      const p = this.panels[v.index]!;
      p.label.textContent = v.label;
      p.label.style.borderColor = runCss(v.index);
    }
    // Every run as a translucent track over the player's canvas (drawn when overlaid).
    for (const v of runs.variants) {
      this.main.overlays.set({
        label: TRACK_PREFIX + v.index,
        colour: RUN_COLOURS[v.index % RUN_COLOURS.length]!,
        alpha: OVERLAY_ALPHA,
        positions: (k) => runs.positions(v.index, k),
      });
    }
    this.setLayout(this.layout);
  }

  setLayout(layout: CompareLayout): void {
    this.layout = layout;
    this.grid.classList.toggle("overlaid", layout === "overlaid");
    for (let k = 0; k < this.shown; k++) this.main.overlays.setShown(TRACK_PREFIX + k, layout === "overlaid");
    this.measure();
  }

  /** The size the shared view has now: a panel's, or the whole stage's when overlaid. */
  viewSize(): [number, number] {
    if (this.layout === "overlaid") return [this.grid.clientWidth || 1, this.grid.clientHeight || 1];
    return this.cellSize;
  }

  private measure(): void {
    const first = this.panels[0];
    if (this.layout === "side-by-side" && first && !this.grid.hidden) {
      this.cellSize = [first.canvas.clientWidth || 1, first.canvas.clientHeight || 1];
      const dpr = window.devicePixelRatio || 1;
      for (const p of this.panels.slice(0, this.shown)) p.renderer.resize(this.cellSize[0], this.cellSize[1], dpr);
    }
    this.redraw();
  }

  private makePanel(): Panel {
    const canvas = h("canvas", { class: "compare-canvas" });
    const label = h("div", { class: "compare-label" });
    const cell = h("div", { class: "compare-cell" }, canvas, label);
    this.grid.appendChild(cell);
    return { cell, canvas, label, renderer: new Renderer(canvas, null), drawing: null };
  }

  /**
   * Draw comparison frame k. `paths(variant, k)` gives a run's particle paths
   * at its frame; the overlaid layout draws on the player's renderer, which the
   * caller has given `drawing`.
   */
  draw(runs: CompareRuns, drawing: Drawing, k: number, paths: (variant: number, frame: number) => Float32Array[]): void {
    const [w, hgt] = this.viewSize();
    this.view.resize(w, hgt);
    if (this.layout === "overlaid") {
      const first = runs.positions(0, k);
      if (first) this.main.draw(first, this.view, paths(0, runs.frameOf(0, k)), null, k);
      return;
    }
    for (const v of runs.variants) {
      const p = this.panels[v.index]!;
      if (p.drawing !== drawing) {
        p.renderer.setDrawing(drawing);
        p.drawing = drawing;
      }
      const xy = runs.positions(v.index, k);
      if (xy) p.renderer.draw(xy, this.view, paths(v.index, runs.frameOf(v.index, k)));
      p.cell.classList.toggle("failed", runs.failures[v.index] !== null);
    }
  }

  private removeTracks(): void {
    for (const t of [...this.main.overlays.all]) if (t.label.startsWith(TRACK_PREFIX)) this.main.overlays.remove(t.label);
  }
}
