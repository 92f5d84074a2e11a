/**
 * The player's controls: buttons, speed, timeline, time read-out, and the
 * keyboard (space play/pause, s step, "," and "." one frame back and
 * forth, r reset, arrows pan, +/- zoom, f fit), the camera's mode.
 */

import { $ } from "../dom";
import type { FrameStore } from "../frames";
import { SPEEDS, type Playback } from "./playback";
import type { View } from "./view";

export interface ControlsHost {
  redraw(): void;
  fit(): void;
  /** The camera's mode: "run" (the whole run in view) or "follow" (the particles). */
  setCameraMode(mode: "run" | "follow"): void;
  /** Whether the run has reached the scene's duration (the server computes no more). */
  finished(): boolean;
}

export class Controls {
  private readonly playButton = $<HTMLButtonElement>("#play");
  private readonly timeline = $<HTMLInputElement>("#timeline");
  private readonly readout = $<HTMLElement>("#readout");
  private readonly speed = $<HTMLInputElement>("#speed");
  private readonly speedLabel = $<HTMLElement>("#speed-label");
  private readonly cameraMode = $<HTMLSelectElement>("#camera-mode");

  constructor(
    private readonly playback: Playback,
    private readonly store: Pick<FrameStore, "count" | "t" | "stepAt" | "dropped">,
    private readonly view: View,
    private readonly host: ControlsHost,
    private readonly duration: () => number,
  ) {
    this.playButton.addEventListener("click", () => this.playback.toggle(this.store.count, this.host.finished()));
    $("#step").addEventListener("click", () => this.playback.step(this.store.count));
    $("#reset").addEventListener("click", () => this.playback.reset());
    $("#fit").addEventListener("click", () => this.host.fit());
    this.cameraMode.addEventListener("change", () => this.host.setCameraMode(this.cameraMode.value === "follow" ? "follow" : "run"));
    this.timeline.addEventListener("input", () => {
      this.playback.scrub(Number(this.timeline.value), this.store.count);
      this.host.redraw();
    });
    this.speed.max = String(SPEEDS.length - 1);
    this.speed.value = String(SPEEDS.indexOf(1));
    this.speed.addEventListener("input", () => this.applySpeed());
    this.applySpeedLabel();
    window.addEventListener("keydown", (e) => this.key(e));
  }

  private applySpeedLabel(): number {
    const speed = SPEEDS[Number(this.speed.value)] ?? 1;
    this.speedLabel.textContent = `${speed}×`;
    return speed;
  }

  private applySpeed(): void {
    this.playback.setSpeed(this.applySpeedLabel());
  }

  /** Send the chosen speed again (after a reconnect). */
  resendSpeed(): void {
    this.applySpeed();
  }

  /** A new scene starts at 1x. */
  resetSpeed(): void {
    this.speed.value = String(SPEEDS.indexOf(1));
    this.applySpeed();
  }

  /** Show the camera's mode in its menu (it changes when "fit view" is asked for). */
  showCameraMode(mode: "run" | "follow"): void {
    if (this.cameraMode.value !== mode) this.cameraMode.value = mode;
  }

  private key(e: KeyboardEvent): void {
    const target = e.target as HTMLElement;
    if (e.defaultPrevented || target.closest("input, select, textarea, [contenteditable], [role=dialog]") || e.ctrlKey || e.metaKey || e.altKey) return;
    const pan = 60;
    const count = this.store.count;
    switch (e.key) {
      case " ":
        this.playback.toggle(count, this.host.finished());
        break;
      case "s":
        this.playback.step(count);
        break;
      case "r":
        this.playback.reset();
        break;
      case ",":
      case "<":
        this.playback.back(count);
        break;
      case ".":
      case ">":
        this.playback.step(count);
        break;
      case "f":
        this.host.fit();
        break;
      case "ArrowLeft":
        this.view.panPixels(pan, 0);
        break;
      case "ArrowRight":
        this.view.panPixels(-pan, 0);
        break;
      case "ArrowUp":
        this.view.panPixels(0, pan);
        break;
      case "ArrowDown":
        this.view.panPixels(0, -pan);
        break;
      case "+":
      case "=":
        this.view.zoomAt(this.view.width / 2, this.view.height / 2, 1.25);
        break;
      case "-":
      case "_":
        this.view.zoomAt(this.view.width / 2, this.view.height / 2, 1 / 1.25);
        break;
      default:
        return;
    }
    e.preventDefault();
    this.host.redraw();
  }

  /**
   * Bring buttons, timeline and read-out up to date (every animation frame).
   * Only what changed is written: any write to the page costs a layout.
   */
  update(): void {
    const count = this.store.count;
    const k = this.playback.index;
    setText(this.playButton, this.playback.playing ? "❚❚ Pause" : "▶ Play");
    const pressed = String(this.playback.playing);
    if (this.playButton.getAttribute("aria-pressed") !== pressed) this.playButton.setAttribute("aria-pressed", pressed);
    const max = String(Math.max(0, count - 1));
    if (this.timeline.max !== max) this.timeline.max = max;
    const value = String(k);
    if (this.timeline.value !== value && (document.activeElement !== this.timeline || !this.playback.following)) this.timeline.value = value;
    if (count === 0) {
      setText(this.readout, "t = —");
      return;
    }
    const t = this.store.t.data[k]!;
    const step = this.store.stepAt(k);
    const dropped = this.store.dropped > 0 ? ` (first ${this.store.dropped} frames dropped to save memory)` : "";
    setText(this.readout, `t = ${t.toFixed(3)} s of ${this.duration()} · step ${step} · frame ${k + 1}/${count}${dropped}`);
  }
}

function setText(el: HTMLElement, text: string): void {
  if (el.textContent !== text) el.textContent = text;
}
