/**
 * What the code panel decides without a page: which force types and
 * integrators the builder offers once the user's code runs, how the server's
 * reports on that code read in words, where an error sits in the source, and
 * the bounded output console's text.
 */

import { CODE_SUFFIX, type CodeLoadedMessage, type CodeProblem, type DerivativeProblem, type ForceType } from "../protocol";

// --- force types and integrators ------------------------------------------------------

/** The built-in types with the user's in place of those of the same `type`; new ones after them. */
export function mergeForceTypes(builtins: readonly ForceType[], user: readonly ForceType[]): ForceType[] {
  const mine = new Map(user.map((f) => [f.type, f]));
  const merged = builtins.map((f) => mine.get(f.type) ?? f);
  const known = new Set(builtins.map((f) => f.type));
  return [...merged, ...user.filter((f) => !known.has(f.type))];
}

/**
 * The force types and integrators the scene builder offers: the server's
 * built-ins, and on top of them what the code that ran last defines.
 */
export class Catalog {
  private user: ForceType[] = [];
  private allIntegrators: string[] | null = null;

  constructor(
    private builtinForces: readonly ForceType[] = [],
    private builtinIntegrators: readonly string[] = [],
  ) {}

  setBuiltins(forces: readonly ForceType[], integrators: readonly string[]): void {
    this.builtinForces = forces;
    this.builtinIntegrators = integrators;
  }

  /** The code ran: its forces join (or replace) the built-ins; its session's integrators are the choices. */
  apply(m: CodeLoadedMessage): void {
    this.user = m.forces;
    // Code that defines nothing (an empty module) brings back the built-in list exactly.
    this.allIntegrators = m.forces.length === 0 && m.integrators.length === 0 ? null : m.all_integrators;
  }

  /** The force types of the user's code, as the server's file requests want them. */
  get userForces(): ForceType[] {
    return this.user;
  }

  get forces(): ForceType[] {
    return mergeForceTypes(this.builtinForces, this.user);
  }

  get integrators(): string[] {
    return [...(this.allIntegrators ?? this.builtinIntegrators)];
  }
}

// --- reports in words -----------------------------------------------------------------

type Limit = NonNullable<CodeProblem["limit"]>;

/** Each sandbox limit: its name, and what the code did to hit it. */
const LIMITS: Record<Limit, [string, string]> = {
  time: ["the time limit", "it ran too long"],
  memory: ["the memory limit", "it asked for too much memory"],
  processes: ["the process limit", "it tried to start another process"],
  "file size": ["the file size limit", "it wrote too large a file"],
  files: ["the open files limit", "it opened too many files"],
  network: ["the network ban", "it tried to reach the network"],
  crash: ["a crash of its worker", "the worker running it crashed"],
};

/** A sandbox limit in words: "the memory limit: it asked for too much memory". */
export function limitText(limit: Limit): string {
  const [name, why] = LIMITS[limit];
  return `${name}: ${why}`;
}

/** The limit's own text without the kind the server may put first ("time: the code ran..."). */
function limitMessage(p: CodeProblem): string {
  const prefix = `${p.limit}:`;
  return p.message.startsWith(prefix) ? p.message.slice(prefix.length).trim() : p.message;
}

function names(list: readonly string[]): string {
  return list.join(", ");
}

/** What a `code_loaded` says, for the status line. */
export function describeLoaded(m: CodeLoadedMessage): string {
  if (m.forces.length === 0 && m.integrators.length === 0) return "The code ran; it defines no forces or integrators, so the built-ins run.";
  const replaced = new Set(m.replaced);
  const parts: string[] = [];
  const added = (kind: string, list: string[]) => {
    const fresh = list.filter((n) => !replaced.has(n));
    const swapped = list.filter((n) => replaced.has(n));
    const kinds = (n: number) => (n === 1 ? kind : `${kind}s`);
    if (fresh.length) parts.push(`adds ${kinds(fresh.length)} ${names(fresh)}`);
    if (swapped.length) parts.push(`replaces ${kinds(swapped.length)} ${names(swapped)}`);
  };
  added("force", m.forces.map((f) => f.type));
  added("integrator", m.integrators);
  return `Your code runs: it ${parts.join("; ")}.`;
}

/** Where a problem is: "line 3, column 5", "line 3", or "". */
export function problemWhere(p: CodeProblem): string {
  const line = problemLine(p);
  if (line === null) return "";
  return p.column !== null && p.line !== null ? `line ${line}, column ${p.column}` : `line ${line}`;
}

/** The problem in one line: when, where, what: "Step 12, line 5: ZeroDivisionError: division by zero". */
export function describeCodeProblem(p: CodeProblem): string {
  const during = p.during ? p.during[0]!.toUpperCase() + p.during.slice(1) : "";
  const head = [during, problemWhere(p)].filter(Boolean).join(", ");
  // The server's text of a limit says what happened; without one, the limit's own words do.
  const what = p.limit ? `stopped by ${p.message ? `${LIMITS[p.limit][0]}: ${limitMessage(p)}` : limitText(p.limit)}` : p.message;
  return head ? `${head}: ${what}` : what;
}

/** The line to mark: the problem's own, else the innermost frame of the traceback. */
export function problemLine(p: CodeProblem): number | null {
  return p.line ?? p.traceback[p.traceback.length - 1]?.line ?? null;
}

// --- where in the source --------------------------------------------------------------

export interface Span {
  from: number;
  to: number;
}

/** Offsets of every line's start in `text` (line k, 1-based, starts at starts[k - 1]). */
function lineStarts(text: string): number[] {
  const starts = [0];
  for (let k = 0; k < text.length; k++) if (text[k] === "\n") starts.push(k + 1);
  return starts;
}

/**
 * The span of `text` to underline for a 1-based `line` (and 1-based
 * `column`, for syntax errors): from the column to the end of the word there
 * (at least one character), else the line without its indentation. Lines past
 * the end fall on the last line (the text may have changed since it ran).
 */
export function problemSpan(text: string, line: number, column: number | null = null): Span {
  const starts = lineStarts(text);
  const k = Math.min(Math.max(1, line), starts.length) - 1;
  const start = starts[k]!;
  const end = k + 1 < starts.length ? starts[k + 1]! - 1 : text.length;
  const content = text.slice(start, end);
  if (column !== null) {
    const c = Math.min(Math.max(0, column - 1), content.length);
    const word = /^\w+/.exec(content.slice(c))?.[0].length ?? 0;
    if (c >= content.length) return content.length > 0 ? { from: end - 1, to: end } : { from: start, to: end };
    return { from: start + c, to: start + c + Math.max(1, word) };
  }
  const indent = content.length - content.trimStart().length;
  const body = content.trimEnd().length;
  return body > indent ? { from: start + indent, to: start + body } : { from: start, to: end };
}

// --- derivatives ----------------------------------------------------------------------

/** A degree of freedom as the course lays them out: "particle 3 y" (row 2i is x, 2i + 1 is y). */
export function dofName(dof: number): string {
  return `particle ${Math.floor(dof / 2)} ${dof % 2 === 0 ? "x" : "y"}`;
}

/** The entry of a derivative problem: "particle 1 x" for a gradient, "particle 0 x, particle 1 y" for a Hessian. */
export function entryName(p: DerivativeProblem): string {
  return p.col === null ? dofName(p.row) : `${dofName(p.row)}, ${dofName(p.col)}`;
}

const QUANTITY: Record<DerivativeProblem["quantity"], string> = {
  gradient: "gradient",
  hess_x: "∂²U/∂x²",
  hess_v: "−∂F/∂v",
};

export function quantityName(q: DerivativeProblem["quantity"]): string {
  return QUANTITY[q];
}

/**
 * A number in a table: `digits` significant digits, exponents for the very
 * large and small; null (the server's word for NaN or infinite) as such.
 */
export function formatNumber(x: number | null, digits = 6): string {
  if (x === null) return "not finite";
  if (!Number.isFinite(x)) return String(x);
  if (x === 0) return "0";
  const a = Math.abs(x);
  return a >= 1e5 || a < 1e-4 ? x.toExponential(Math.max(0, digits - 3)) : String(Number(x.toPrecision(digits)));
}

// --- output console -------------------------------------------------------------------

export const DROPPED_NOTE = "[earlier output dropped]\n";

/** The console's text: what was printed, its oldest part dropped past `max` characters. */
export class OutputBuffer {
  private chunks = "";
  private droppedAny = false;

  constructor(readonly max = 100_000) {}

  append(text: string): void {
    this.chunks += text;
    if (this.chunks.length > this.max) {
      // Cut at a line break where one is near, so the first line shown is whole.
      let cut = this.chunks.length - this.max;
      const nl = this.chunks.indexOf("\n", cut);
      if (nl !== -1 && nl - cut < 200) cut = nl + 1;
      this.chunks = this.chunks.slice(cut);
      this.droppedAny = true;
    }
  }

  clear(): void {
    this.chunks = "";
    this.droppedAny = false;
  }

  get text(): string {
    return (this.droppedAny ? DROPPED_NOTE : "") + this.chunks;
  }

  get empty(): boolean {
    return this.chunks.length === 0 && !this.droppedAny;
  }
}

// --- code files -----------------------------------------------------------------------

/** Why `name` cannot name a code file in the workspace, or null: the server's rule, checked first. */
export function codeNameProblem(name: string): string | null {
  if (!name.trim()) return "the name is empty";
  if (name.startsWith("/") || name.includes("\\")) return `'${name}' is not a file name: expected a relative path like 'forces.py'`;
  if (name.split("/").some((part) => part === "" || part.startsWith("."))) return `'${name}' is not a file name: no empty, '.', '..' or hidden parts are allowed`;
  if (!name.toLowerCase().endsWith(CODE_SUFFIX)) return `'${name}' is not a Python file name: it must end in ${CODE_SUFFIX}`;
  return null;
}
