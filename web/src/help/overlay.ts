/**
 * Help where it is needed: the "?" button (and the ? key) opens a short
 * overlay saying what each control does, the keys, and how to build a scene
 * with the mouse; a first visit shows three one-line hints until they are
 * dismissed once (remembered in the browser's storage). While the overlay is
 * open it keeps the keyboard: Tab and Shift+Tab cycle through its buttons, and
 * closing it (Esc, ?, ×, Close) gives the focus back to what had it, the "?"
 * button when that was nothing in particular.
 */

import { $, h } from "../dom";

export const HINTS_KEY = "fosssim.hints.dismissed";

/** The keys of the player and the canvas, as the overlay lists them. */
export const KEYS: [string, string][] = [
  ["space", "play / pause"],
  ["s or .", "one frame forward (computes a step at the newest frame)"],
  [",", "one frame back"],
  ["r", "back to the start"],
  ["arrows", "pan the view"],
  ["+ and −", "zoom in and out"],
  ["f", "fit the whole run in view"],
  ["?", "this help; Esc closes it"],
  ["Ctrl+Z, Ctrl+Shift+Z", "undo, redo an edit"],
  ["Ctrl+S", "save into the workspace"],
];

/** Keys when the canvas has the keyboard focus (Tab to it). */
export const CANVAS_KEYS: [string, string][] = [
  ["n, Shift+n", "select the next / previous particle"],
  ["arrows", "move the selected particle (Alt: finer)"],
  ["Shift+arrows", "change its velocity"],
  ["Delete", "delete it"],
  ["Esc", "select none (arrows pan again)"],
];

const CONTROLS: [string, string][] = [
  ["▶ Play", "runs the scene on the server and shows each frame as it comes"],
  ["Step, Reset", "one step; back to the start"],
  ["Speed", "steps per shown frame (1× is 60 steps a second)"],
  ["Timeline", "every frame computed so far: drag to look back"],
  ["Fit view, View", "the whole run in view, or a view that follows the particles"],
  ["Plots", "energy and momentum against time; hover for values, ⤢ to enlarge"],
  ["Scene builder", "every number of the scene; a bad value is marked and the last good scene keeps playing"],
  ["Code", "your own forces and integrators in Python"],
];

const MOUSE: string[] = [
  "Click empty space: add a particle there.",
  "Drag a particle: move it (big particles: by the rim).",
  "Drag from a big particle's centre, or Shift+drag any particle: set its velocity (the arrow is 1 s of motion).",
  "Release that drag on another particle: join the two with a spring.",
  "Drag empty space: pan; wheel: zoom about the pointer.",
];

function table(rows: [string, string][]): HTMLElement {
  return h("table", { class: "help-table" }, h("tbody", {}, ...rows.map(([k, v]) => h("tr", {}, h("th", {}, k), h("td", {}, v)))));
}

/** What Tab can reach inside `root`, in document order (visible, enabled). */
export function focusables(root: HTMLElement): HTMLElement[] {
  const all = root.querySelectorAll<HTMLElement>("button, [href], input, select, textarea, [tabindex]:not([tabindex='-1'])");
  return Array.from(all).filter((e) => !(e as HTMLButtonElement).disabled && e.getClientRects().length > 0);
}

/**
 * Where Tab (forward) or Shift+Tab (back) goes from `current` in a cycle of
 * `count` elements: -1 (outside the cycle) enters it at its first or last.
 */
export function cycleIndex(current: number, count: number, back: boolean): number {
  if (count === 0) return -1;
  if (current < 0) return back ? count - 1 : 0;
  return (current + (back ? count - 1 : 1)) % count;
}

export class Help {
  readonly dialog: HTMLElement;
  private opener: HTMLElement | null = null;

  constructor(private readonly button: HTMLElement, private readonly storage: Storage | null = safeStorage()) {
    this.dialog = h(
      "div",
      { id: "help-dialog", class: "help", role: "dialog", "aria-modal": "true", "aria-labelledby": "help-title", hidden: true, tabindex: "-1" },
      h(
        "div",
        { class: "help-card" },
        h("div", { class: "help-head" }, h("h2", { id: "help-title" }, "How to use fosssim"), h("button", { class: "icon", id: "help-close", "aria-label": "close the help", onclick: () => this.close() }, "×")),
        h("div", { class: "help-cols" },
          h("section", {}, h("h3", {}, "Controls"), table(CONTROLS)),
          h("section", {}, h("h3", {}, "Keys"), table(KEYS), h("h3", {}, "On the focused canvas"), table(CANVAS_KEYS)),
          h("section", {}, h("h3", {}, "Building a scene with the mouse"), h("ul", {}, ...MOUSE.map((m) => h("li", {}, m))),
            h("p", { class: "hint" }, "Every edit restarts the run from the scene's new first frame. Save keeps the scene in the workspace folder; XML and JSON download it."))),
        h("div", { class: "help-foot" }, h("button", { class: "primary", id: "help-done", onclick: () => this.close() }, "Close")),
      ),
    );
    this.dialog.addEventListener("click", (e) => {
      if (e.target === this.dialog) this.close(); // a click beside the card
    });
    this.dialog.addEventListener("keydown", (e) => {
      if (e.key === "Escape" || e.key === "?") {
        e.preventDefault();
        this.close();
      } else if (e.key === "Tab") {
        // The page under the overlay is out of reach: Tab goes round the overlay's buttons.
        e.preventDefault();
        const items = focusables(this.dialog);
        const next = cycleIndex(items.indexOf(document.activeElement as HTMLElement), items.length, e.shiftKey);
        (next < 0 ? this.dialog : items[next]!).focus();
      }
    });
    // Focus that gets out another way (a click under the card, a script) comes back in.
    document.addEventListener("focusin", (e) => {
      if (this.open && e.target instanceof Node && !this.dialog.contains(e.target)) (focusables(this.dialog)[0] ?? this.dialog).focus();
    });
    document.body.append(this.dialog);
    button.addEventListener("click", () => this.toggle());
    window.addEventListener("keydown", (e) => {
      const t = e.target as HTMLElement;
      if (e.key !== "?" || e.defaultPrevented || e.ctrlKey || e.metaKey || e.altKey || t.closest("input, select, textarea, [contenteditable]")) return;
      e.preventDefault();
      this.toggle();
    });
    this.firstVisit();
  }

  get open(): boolean {
    return !this.dialog.hidden;
  }

  toggle(): void {
    if (this.open) this.close();
    else this.show();
  }

  show(): void {
    this.opener = document.activeElement instanceof HTMLElement ? document.activeElement : null;
    this.dialog.hidden = false;
    $("#help-close", this.dialog).focus();
  }

  close(): void {
    if (!this.open) return;
    this.dialog.hidden = true;
    const back = this.opener && this.opener !== document.body && this.opener.isConnected ? this.opener : this.button;
    this.opener = null;
    back.focus();
  }

  /** The three first-visit hints, until "Got it" (once, for this browser). */
  private firstVisit(): void {
    const box = document.querySelector<HTMLElement>("#first-hints");
    if (!box) return;
    let dismissed = false;
    try {
      dismissed = this.storage?.getItem(HINTS_KEY) === "1";
    } catch {
      dismissed = false;
    }
    box.hidden = dismissed;
    $("#first-hints-ok", box).addEventListener("click", () => {
      box.hidden = true;
      try {
        this.storage?.setItem(HINTS_KEY, "1");
      } catch {
        // Storage disabled: the hints come back next time, nothing worse.
      }
    });
  }
}

function safeStorage(): Storage | null {
  try {
    return window.localStorage;
  } catch {
    return null;
  }
}
