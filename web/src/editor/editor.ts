/**
 * The Python editor: a CodeMirror view with highlighting, indentation,
 * bracket matching, search (Ctrl/Cmd+F), a run key (Ctrl/Cmd+Enter), and the
 * server's error shown where it is: underlined, with a gutter marker and its
 * whole line tinted.
 */

import { indentWithTab } from "@codemirror/commands";
import { python } from "@codemirror/lang-python";
import { indentUnit } from "@codemirror/language";
import { forEachDiagnostic, lintGutter, setDiagnostics, type Diagnostic } from "@codemirror/lint";
import { EditorSelection, Prec, StateEffect, StateField, type Extension } from "@codemirror/state";
import { Decoration, EditorView, keymap, type DecorationSet } from "@codemirror/view";
import { basicSetup } from "codemirror";
import { problemSpan } from "./logic";

export interface EditorHooks {
  /** Ctrl/Cmd+Enter. */
  run(): void;
  /** The text changed (typed, pasted, undone), not when set by `setText`. */
  changed(): void;
}

/** The line of the error (1-based), or null: tinted as a whole. */
const setErrorLine = StateEffect.define<number | null>();

const errorLine = StateField.define<DecorationSet>({
  create: () => Decoration.none,
  update(lines, tr) {
    let next = lines.map(tr.changes);
    for (const e of tr.effects) {
      if (!e.is(setErrorLine)) continue;
      if (e.value === null) next = Decoration.none;
      else {
        const line = tr.state.doc.line(Math.min(Math.max(1, e.value), tr.state.doc.lines));
        next = Decoration.set([Decoration.line({ class: "cm-error-line" }).range(line.from)]);
      }
    }
    return next;
  },
  provide: (f) => EditorView.decorations.from(f),
});

export class CodeEditor {
  readonly view: EditorView;
  /** True while `setText` writes, so that its change is not taken for the user's. */
  private setting = false;

  constructor(parent: HTMLElement, hooks: EditorHooks, extra: Extension[] = []) {
    this.view = new EditorView({
      parent,
      extensions: [
        basicSetup,
        python(),
        indentUnit.of("    "),
        // Above the default keymap, where Mod-Enter inserts a blank line.
        Prec.highest(keymap.of([{ key: "Mod-Enter", run: () => (hooks.run(), true), preventDefault: true }])),
        keymap.of([indentWithTab]),
        lintGutter(),
        errorLine,
        // The panel is narrow beside the player: long lines wrap rather than hide.
        EditorView.lineWrapping,
        EditorView.contentAttributes.of({ "aria-label": "Python code", spellcheck: "false" }),
        EditorView.updateListener.of((u) => {
          if (u.docChanged && !this.setting) hooks.changed();
        }),
        ...extra,
      ],
    });
  }

  get text(): string {
    return this.view.state.doc.toString();
  }

  /** Replace the whole text (a file opened, the stub); the cursor goes to the start. */
  setText(text: string): void {
    this.setting = true;
    try {
      this.view.dispatch({ changes: { from: 0, to: this.view.state.doc.length, insert: text }, selection: EditorSelection.cursor(0) });
    } finally {
      this.setting = false;
    }
    // To the top-left directly: a scrollIntoView effect, measured while the panel is closed
    // (no width), would scroll sideways.
    this.view.scrollDOM.scrollTop = 0;
    this.view.scrollDOM.scrollLeft = 0;
    this.clearProblem();
  }

  /** Mark the error at a 1-based line (and column): underline, gutter marker, tinted line. */
  showProblem(line: number, column: number | null, message: string): void {
    const span = problemSpan(this.text, line, column);
    const diagnostic: Diagnostic = { from: span.from, to: span.to, severity: "error", message, source: "Python" };
    this.view.dispatch(setDiagnostics(this.view.state, [diagnostic]));
    this.view.dispatch({ effects: setErrorLine.of(this.view.state.doc.lineAt(span.from).number) });
  }

  clearProblem(): void {
    this.view.dispatch(setDiagnostics(this.view.state, []));
    this.view.dispatch({ effects: setErrorLine.of(null) });
  }

  /** Put the cursor at the start of a 1-based line's code, scrolled into view, and focus. */
  goTo(line: number, column: number | null = null): void {
    const span = problemSpan(this.text, line, column);
    this.view.dispatch({ selection: EditorSelection.cursor(span.from), effects: EditorView.scrollIntoView(span.from, { y: "center" }) });
    this.view.focus();
  }

  /** The errors marked now: their 1-based line, the text underlined and the message. */
  get marked(): { line: number; text: string; message: string }[] {
    const out: { line: number; text: string; message: string }[] = [];
    const state = this.view.state;
    forEachDiagnostic(state, (d, from, to) => out.push({ line: state.doc.lineAt(from).number, text: state.sliceDoc(from, to), message: d.message }));
    return out;
  }

  /** The 1-based line of the cursor (for tests and the status). */
  get cursorLine(): number {
    return this.view.state.doc.lineAt(this.view.state.selection.main.head).number;
  }
}
