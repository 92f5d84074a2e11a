/**
 * The strain colour bar over the player and its toggle in the controls.
 *
 * Shown for scenes with constant strain triangles while "Strain colours" is
 * on (the default); its gradient is drawn from the same colour map as the
 * triangles, its numbers are the map's range.
 */

import { $, h } from "../dom";
import { colorBarGradient, formatStrain } from "./strain";

export class StrainBar {
  private readonly bar = $<HTMLElement>("#strain-bar");
  private readonly toggle = $<HTMLInputElement>("#strain-toggle");
  private readonly toggleLabel = $<HTMLElement>("#strain-toggle-label");
  private readonly ticks: HTMLElement[];
  private shownRange = NaN;

  constructor() {
    this.ticks = [h("span", {}), h("span", {}), h("span", {})];
    this.bar.replaceChildren(
      h("div", { class: "strain-title" }, "strain"),
      h("div", { class: "strain-gradient", style: `background: ${colorBarGradient()}` }),
      h("div", { class: "strain-ticks" }, ...this.ticks),
      h("div", { class: "strain-ends" }, h("span", {}, "compressed"), h("span", {}, "stretched")),
    );
  }

  /** Whether triangles should be filled now (the scene has some and the toggle is on). */
  shown(available: boolean): boolean {
    return available && this.toggle.checked;
  }

  /** Bring the bar and the toggle up to date; writes to the page only what changed. */
  update(available: boolean, range: number): void {
    if (this.toggleLabel.hidden === available) this.toggleLabel.hidden = !available;
    const show = this.shown(available);
    if (this.bar.hidden === show) this.bar.hidden = !show;
    if (show && range !== this.shownRange) {
      this.shownRange = range;
      const labels = [formatStrain(-range), "0", formatStrain(range)];
      this.ticks.forEach((t, k) => (t.textContent = labels[k]!));
    }
  }
}
