import { describe, expect, it } from "vitest";
import { ErrorSeries, firstOver, frameError, referenceAt, referenceOf, tolerance, type Frames } from "../src/exercises/compare";
import { renderInstructions } from "../src/exercises/markdown";
import { PROGRESS_KEY, Progress, codeKey, type KeyValueStorage } from "../src/exercises/progress";

class MapStorage implements KeyValueStorage {
  readonly map = new Map<string, string>();
  getItem(key: string): string | null {
    return this.map.get(key) ?? null;
  }
  setItem(key: string, value: string): void {
    this.map.set(key, value);
  }
}

describe("instructions", () => {
  it("renders Markdown with inline and display maths through KaTeX", () => {
    const html = renderInstructions("# Explicit Euler\n\nStep $x_{n+1} = x_n + h v_n$ and\n\n$$v_{n+1} = v_n + h M^{-1} F$$\n\n- one\n- **two**\n");
    expect(html).toContain("<h1>Explicit Euler</h1>");
    expect(html).toContain("<li><strong>two</strong></li>");
    // Inline maths: a katex span (not display); display maths: katex-display.
    expect(html).toMatch(/<span class="katex">/);
    expect(html).toContain("katex-display");
    // The TeX is typeset (MathML annotation keeps the source), not left as dollar text.
    expect(html).toContain('<annotation encoding="application/x-tex">x_{n+1} = x_n + h v_n</annotation>');
    expect(html).not.toContain("$x_{n+1}");
  });

  it("shows raw HTML as text, never as markup", () => {
    const html = renderInstructions('Hello <script>alert(1)</script> <img src=x onerror="alert(2)">\n\n<div onclick="x()">block</div>\n');
    expect(html).not.toMatch(/<script|<img|<div/);
    expect(html).toContain("&lt;script&gt;alert(1)&lt;/script&gt;");
    expect(html).toContain("&lt;div onclick=&quot;x()&quot;&gt;");
  });

  it("makes no link of javascript: addresses, opens others in a new tab", () => {
    const html = renderInstructions("[bad](javascript:alert(1)) and [good](https://example.org/)");
    expect(html).not.toContain('href="javascript');
    expect(html).toContain('<a href="https://example.org/" target="_blank" rel="noopener noreferrer">good</a>');
  });

  it("runs KaTeX untrusted and shows a formula that does not parse as its source", () => {
    const html = renderInstructions("$\\href{javascript:alert(1)}{x}$ and $\\frac{1}{$");
    expect(html).not.toContain('href="javascript');
    expect(html).toContain("katex-error");
  });
});

describe("progress", () => {
  it("keeps which exercises passed in the storage, across page loads", () => {
    const storage = new MapStorage();
    const p = new Progress(storage);
    expect(p.passed("t1")).toBe(false);
    p.record("t1", false, new Date("2026-01-01T10:00:00Z"));
    expect(p.passed("t1")).toBe(false);
    p.record("t1", true, new Date("2026-01-01T10:05:00Z"));
    p.record("t2", false);
    const again = new Progress(storage);
    expect(again.passed("t1")).toBe(true);
    expect(again.passed("t2")).toBe(false);
    expect(again.passedNames).toEqual(["t1"]);
    expect(again.get("t1")?.passedAt).toBe("2026-01-01T10:05:00.000Z");
  });

  it("keeps the tick after a later failing check, and says the last result", () => {
    const p = new Progress(new MapStorage());
    p.record("t1", true);
    p.record("t1", false);
    expect(p.passed("t1")).toBe(true);
    expect(p.get("t1")?.lastPassed).toBe(false);
  });

  it("drops bad entries and survives a storage that fails", () => {
    const storage = new MapStorage();
    storage.setItem(PROGRESS_KEY, JSON.stringify({ good: { passed: true }, bad: { passed: "yes" }, worse: 3 }));
    const p = new Progress(storage);
    expect(p.passedNames).toEqual(["good"]);
    storage.setItem(PROGRESS_KEY, "{not json");
    expect(new Progress(storage).passedNames).toEqual([]);
    const failing: KeyValueStorage = { getItem: () => null, setItem: () => { throw new Error("quota"); } };
    const q = new Progress(failing);
    q.record("t1", true);
    expect(q.passed("t1")).toBe(true);
    expect(new Progress(null).passed("t1")).toBe(false);
  });

  it("gives each exercise's code a key of its own", () => {
    expect(codeKey("t1-explicit-euler")).toBe("fosssim.exercise.t1-explicit-euler.code");
    expect(codeKey("a")).not.toBe(codeKey("b"));
  });
});

/** Two particles: the reference moves particle 1 along x by 0.1 a step, particle 0 stays. */
function reference(steps: number) {
  const positions: number[] = [];
  for (let s = 0; s <= steps; s++) positions.push(0, 0, 1 + 0.1 * s, 2);
  return referenceOf({ n: 2, steps, positions });
}

function frames(list: { step: number; xy: number[] }[]): Frames {
  return { count: list.length, positions: (k) => Float32Array.from(list[k]!.xy), stepAt: (k) => list[k]!.step };
}

describe("error per frame", () => {
  it("is the largest particle distance to the reference at the frame's step", () => {
    const ref = reference(10);
    // Particle 1 off by (0.3, 0.4): distance 0.5; particle 0 off by 0.1.
    expect(frameError(Float32Array.from([0.1, 0, 1.3 + 0.3, 2.4]), ref, 3)).toBeCloseTo(0.5, 6);
    expect(frameError(Float32Array.from([0, 0, 1.5, 2]), ref, 5)).toBeCloseTo(0, 6);
    expect(frameError(Float32Array.from([0, 0, 1.5, 2]), ref, 11)).toBeNull(); // past the reference
    expect(frameError(Float32Array.from([0, 0]), ref, 1)).toBeNull(); // another particle count
    expect(frameError(Float32Array.from([NaN, 0, 1, 2]), ref, 0)).toBe(Infinity);
  });

  it("reads the reference at a step as float32, null past its end", () => {
    const ref = reference(4);
    expect(Array.from(referenceAt(ref, 2)!)).toEqual([0, 0, Math.fround(1.2), 2]);
    expect(referenceAt(ref, 5)).toBeNull();
    expect(referenceAt(ref, -1)).toBeNull();
    expect(() => referenceOf({ n: 2, steps: 4, positions: [1, 2, 3] })).toThrow(/20 expected/);
  });

  it("follows the frames as they arrive, by step (frames may skip steps), and finds the first over tolerance", () => {
    const ref = reference(20);
    expect(tolerance(ref)).toBeCloseTo(1e-5 * 3, 12); // the extent is 3 (1 + 0.1 * 20)
    const list: { step: number; xy: number[] }[] = [];
    const series = new ErrorSeries(ref);
    // Every second step; the user's particle 1 drifts by 1e-3 a frame from frame 3 on.
    for (let k = 0; k < 8; k++) {
      const s = 2 * k;
      list.push({ step: s, xy: [0, 0, 1 + 0.1 * s + (k >= 3 ? 1e-3 * (k - 2) : 0), 2] });
      expect(series.update(frames(list))).toBe(true);
    }
    expect(series.update(frames(list))).toBe(false); // nothing new
    expect(series.errors.length).toBe(8);
    expect(series.errors[2]).toBeLessThan(1e-6); // float32 rounding only
    expect(series.errors[5]).toBeCloseTo(3e-3, 5);
    expect(series.firstOver()).toBe(3);
    // A cleared store (a new run) is compared afresh.
    expect(series.update(frames(list.slice(0, 2)))).toBe(true);
    expect(series.errors.length).toBe(2);
    expect(series.firstOver()).toBe(-1);
  });

  it("firstOver ignores NaN and finds nothing under the tolerance", () => {
    expect(firstOver([NaN, 0.1, 2, 3], 1)).toBe(2);
    expect(firstOver([0, 0.5], 1)).toBe(-1);
  });
});
