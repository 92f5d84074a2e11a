/**
 * What the browser keeps about exercises: which ones passed a check (the picker
 * shows a tick), and each exercise's code, under a key of its own, so that
 * going from one exercise to another never loses the code of either.
 */

/** The part of `localStorage` used here (a test passes a Map-backed one). */
export interface KeyValueStorage {
  getItem(key: string): string | null;
  setItem(key: string, value: string): void;
}

export const PROGRESS_KEY = "fosssim.exercises.progress";

/** The storage key of an exercise's code (the code panel keeps its text there while it is open). */
export function codeKey(exercise: string): string {
  return `fosssim.exercise.${exercise}.code`;
}

/** One exercise's record: whether it ever passed, and its last check. */
export interface ExerciseProgress {
  passed: boolean;
  /** ISO time of the first check that passed, or null. */
  passedAt: string | null;
  lastPassed: boolean;
  lastCheckedAt: string;
}

export class Progress {
  private records: Record<string, ExerciseProgress>;

  /** `storage` null (or failing): progress is kept in the page only. */
  constructor(private readonly storage: KeyValueStorage | null) {
    this.records = read(storage);
  }

  /** Whether the exercise passed a check (once passed, later failing checks keep the tick). */
  passed(exercise: string): boolean {
    return this.records[exercise]?.passed ?? false;
  }

  get(exercise: string): ExerciseProgress | null {
    return this.records[exercise] ?? null;
  }

  /** The names of the exercises that passed. */
  get passedNames(): string[] {
    return Object.keys(this.records).filter((k) => this.records[k]!.passed).sort();
  }

  /** A check's result. */
  record(exercise: string, passed: boolean, at: Date = new Date()): void {
    const before = this.records[exercise];
    const when = at.toISOString();
    this.records[exercise] = {
      passed: (before?.passed ?? false) || passed,
      passedAt: before?.passedAt ?? (passed ? when : null),
      lastPassed: passed,
      lastCheckedAt: when,
    };
    try {
      this.storage?.setItem(PROGRESS_KEY, JSON.stringify(this.records));
    } catch {
      // Storage full or disabled: the page still knows.
    }
  }
}

function read(storage: KeyValueStorage | null): Record<string, ExerciseProgress> {
  try {
    const data = JSON.parse(storage?.getItem(PROGRESS_KEY) ?? "{}") as unknown;
    if (typeof data !== "object" || data === null || Array.isArray(data)) return {};
    const out: Record<string, ExerciseProgress> = {};
    for (const [name, r] of Object.entries(data as Record<string, Partial<ExerciseProgress>>)) {
      if (typeof r !== "object" || r === null || typeof r.passed !== "boolean") continue; // a bad entry is dropped
      out[name] = {
        passed: r.passed,
        passedAt: typeof r.passedAt === "string" ? r.passedAt : null,
        lastPassed: typeof r.lastPassed === "boolean" ? r.lastPassed : r.passed,
        lastCheckedAt: typeof r.lastCheckedAt === "string" ? r.lastCheckedAt : "",
      };
    }
    return out;
  } catch {
    return {};
  }
}
