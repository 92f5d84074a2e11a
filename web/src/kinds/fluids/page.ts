/**
 * The stable-fluids page: a builder form for a fluid scene, the fluid drawn as a
 * colour map (dye, pressure or speed) with velocity arrows, and the mouse painting
 * dye and pushing the fluid while it runs. The server simulates (one session per
 * tab, as the particle page); this page draws the latest frame and sends `paint`.
 */

import "../../style.css";
import type { Connection } from "../../connection";
import { $ } from "../../dom";
import { pageConnection, problemLines, showConnection } from "../status";
import type { FluidScene, ServerMessage } from "../../protocol";
import { decodeFluidFrame, dyeStats, type FluidFrame } from "./codec";
import { colourMap, drawArrows, type Layer } from "./draw";

/** The demo: the course's pattern 3 on its 64-grid, a blob of dye, a little vorticity confinement. */
export function sceneFromForm(form: HTMLFormElement): FluidScene {
  const f = new FormData(form);
  const num = (k: string, d: number) => {
    const v = Number(f.get(k));
    return Number.isFinite(v) ? v : d;
  };
  const n = num("n", 64);
  return {
    simtype: "stable-fluids",
    description: "Stable fluids in the page",
    duration: 3600,
    pattern: num("pattern", 3),
    diff: Math.max(0, num("diff", 0)),
    visc: Math.max(0, num("visc", 0)),
    advect: f.get("advect") !== null,
    project: f.get("project") !== null,
    n,
    dt: 0.01,
    iterations: Math.max(1, Math.round(num("iterations", 20))),
    vorticity: Math.max(0, num("vorticity", 0)),
    dye: f.get("blob") !== null ? [{ x: 0.5, y: 0.55, radius: 0.15, amount: 1 }] : [],
    sources: f.get("source") !== null ? [{ x: 0.5, y: 0.92, radius: 0.05, dye: 3, u: 0, v: -4 }] : [],
  };
}

class FluidPage {
  private readonly canvas = $<HTMLCanvasElement>("#fluid-canvas");
  private readonly ctx = this.canvas.getContext("2d")!;
  private readonly picture = document.createElement("canvas");
  private readonly connection: Connection;
  private readonly form = $<HTMLFormElement>("#fluid-form");
  private scene: FluidScene;
  private n = 0;
  private latest: FluidFrame | null = null;
  private dirty = false;
  private playing = true;
  private received = 0;
  private drawn = 0;
  private receivedTimes: number[] = [];
  private pointer: { x: number; y: number; t: number } | null = null;
  private pending: { x: number; y: number; du: number; dv: number } | null = null;

  constructor() {
    this.scene = sceneFromForm(this.form);
    this.connection = pageConnection({
      onOpen: () => this.onOpen(),
      onMessage: (m) => this.onMessage(m),
      onBinary: (b) => this.onFrame(b),
    });
    this.bind();
    this.connection.connect();
    requestAnimationFrame(this.loop);
    (window as unknown as { __fluid: unknown }).__fluid = {
      received: () => this.received,
      drawn: () => this.drawn,
      step: () => this.latest?.step ?? -1,
      n: () => this.n,
      dye: () => (this.latest ? dyeStats(this.latest) : null),
      framesPerSecond: () => this.framesPerSecond(),
    };
  }

  private onOpen(): void {
    showConnection(true);
    this.load();
  }

  private load(): void {
    this.connection.send({ type: "load", scene: this.scene as never });
    if (this.playing) this.connection.send({ type: "play" });
  }

  private onMessage(m: ServerMessage): void {
    switch (m.type) {
      case "fluid_loaded":
        this.n = m.n;
        this.latest = null;
        this.problems([]);
        break;
      case "state":
        this.playing = m.playing;
        $("#fluid-play").textContent = m.playing ? "❚❚ Pause" : "▶ Play";
        break;
      case "problems":
        this.problems(problemLines(m.problems));
        break;
      case "error":
        this.problems([m.message]);
        break;
      default:
        break; // particle-scene messages do not come to this page
    }
  }

  private onFrame(buffer: ArrayBuffer): void {
    if (!this.n) return;
    try {
      this.latest = decodeFluidFrame(buffer, this.n);
    } catch (err) {
      this.problems([String(err)]);
      return;
    }
    this.received++;
    const now = performance.now();
    this.receivedTimes.push(now);
    while (this.receivedTimes.length && this.receivedTimes[0]! < now - 1000) this.receivedTimes.shift();
    this.dirty = true;
  }

  private framesPerSecond(): number {
    return this.receivedTimes.length;
  }

  private problems(lines: string[]): void {
    const el = $("#fluid-problems");
    el.hidden = lines.length === 0;
    el.textContent = lines.join("\n");
  }

  private bind(): void {
    $("#fluid-play").addEventListener("click", () => {
      this.connection.send({ type: this.playing ? "pause" : "play" });
    });
    $("#fluid-step").addEventListener("click", () => this.connection.send({ type: "step", count: 1 }));
    $("#fluid-reset").addEventListener("click", () => this.connection.send({ type: "reset" }));
    for (const id of ["#fluid-layer", "#fluid-arrows"]) $(id).addEventListener("change", () => (this.dirty = true));
    this.form.addEventListener("submit", (e) => {
      e.preventDefault();
      this.scene = sceneFromForm(this.form);
      this.playing = true;
      this.load();
    });
    const c = this.canvas;
    c.addEventListener("pointerdown", (e) => {
      c.setPointerCapture(e.pointerId);
      this.pointer = { ...this.boxPoint(e), t: performance.now() };
      this.queuePaint(this.pointer.x, this.pointer.y, 0, 0);
    });
    c.addEventListener("pointermove", (e) => {
      if (!this.pointer) return;
      const p = this.boxPoint(e);
      const now = performance.now();
      const dt = Math.max(0.008, (now - this.pointer.t) / 1000);
      // the field's velocity unit is one box per second: the mouse's own speed
      const clamp = (x: number) => Math.max(-10, Math.min(10, x));
      this.queuePaint(p.x, p.y, clamp((p.x - this.pointer.x) / dt), clamp((p.y - this.pointer.y) / dt));
      this.pointer = { ...p, t: now };
    });
    const up = () => (this.pointer = null);
    c.addEventListener("pointerup", up);
    c.addEventListener("pointercancel", up);
  }

  private boxPoint(e: PointerEvent): { x: number; y: number } {
    const r = this.canvas.getBoundingClientRect();
    const clamp = (x: number) => Math.max(0, Math.min(1, x));
    return { x: clamp((e.clientX - r.left) / r.width), y: clamp((e.clientY - r.top) / r.height) };
  }

  /** Paint messages go at most once per drawn frame; the last position and push win. */
  private queuePaint(x: number, y: number, du: number, dv: number): void {
    const p = this.pending;
    this.pending = p ? { x, y, du: Math.abs(du) > Math.abs(p.du) ? du : p.du, dv: Math.abs(dv) > Math.abs(p.dv) ? dv : p.dv } : { x, y, du, dv };
  }

  private flushPaint(): void {
    const p = this.pending;
    if (!p) return;
    this.pending = null;
    const brush = $<HTMLSelectElement>("#fluid-brush").value;
    this.connection.send({
      type: "paint",
      x: p.x,
      y: p.y,
      radius: 0.05,
      dye: brush === "push" ? 0 : 0.5,
      du: brush === "dye" ? 0 : p.du,
      dv: brush === "dye" ? 0 : p.dv,
    });
  }

  private readonly loop = (): void => {
    this.flushPaint();
    if (this.dirty && this.latest) {
      this.dirty = false;
      this.draw(this.latest);
    }
    requestAnimationFrame(this.loop);
  };

  private draw(f: FluidFrame): void {
    this.drawn++;
    const layer = $<HTMLSelectElement>("#fluid-layer").value as Layer;
    if (this.picture.width !== f.n) {
      this.picture.width = f.n;
      this.picture.height = f.n;
    }
    const pctx = this.picture.getContext("2d")!;
    const image = pctx.createImageData(f.n, f.n);
    colourMap(f, layer, image.data);
    pctx.putImageData(image, 0, 0);
    const size = this.canvas.width;
    this.ctx.imageSmoothingEnabled = true;
    this.ctx.drawImage(this.picture, 0, 0, size, size);
    if ($<HTMLInputElement>("#fluid-arrows").checked) {
      const stride = Math.max(1, Math.round(f.n / 24));
      drawArrows(this.ctx, f, size, stride, 0.25 * size);
    }
    $("#fluid-readout").textContent =
      `t = ${f.t.toFixed(2)} s, step ${f.step}, ${f.n}x${f.n} cells, ` +
      `kinetic energy ${f.kinetic.toPrecision(3)}, ${this.framesPerSecond()} frames/s`;
  }
}

new FluidPage();
