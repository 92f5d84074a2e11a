import { afterEach, describe, expect, it, vi } from "vitest";
import { emptyScene } from "../src/builder/model";
import { writeCodeFile } from "../src/editor/files";
import { Catalog, DROPPED_NOTE, limitText, OutputBuffer, codeNameProblem, describeCodeProblem, describeLoaded, dofName, entryName, formatNumber, mergeForceTypes, problemLine, problemSpan } from "../src/editor/logic";
import { ProblemsError, SAVE_EXISTS, exportText, saveToWorkspace } from "../src/io/files";
import type { CodeLoadedMessage, CodeProblem, DerivativeProblem, ForceType } from "../src/protocol";

function force(type: string, params: string[] = ["k"], description = ""): ForceType {
  return {
    type,
    description,
    params: params.map((name) => ({ name, kind: "float", required: true, default: null, rule: "any", doc: "" })),
    has_energy: true,
    has_hess_x: true,
    has_hess_v: false,
  };
}

function loaded(forces: ForceType[], integrators: string[] = [], replaced: string[] = [], all: string[] = []): CodeLoadedMessage {
  return { type: "code_loaded", id: 1, forces, integrators, replaced, all_integrators: all };
}

function problem(p: Partial<CodeProblem>): CodeProblem {
  return { message: "", line: null, column: null, traceback: [], limit: null, during: "", ...p };
}

describe("force types of the user's code", () => {
  const builtins = [force("springforce", ["edge", "k", "l0", "b"]), force("simplegravity", ["fx", "fy"])];

  it("replace built-ins of the same type in place and add new ones after them", () => {
    const mine = force("springforce", ["edge", "k", "l0"], "mine");
    const merged = mergeForceTypes(builtins, [force("wind", ["strength"]), mine]);
    expect(merged.map((f) => f.type)).toEqual(["springforce", "simplegravity", "wind"]);
    expect(merged[0]).toBe(mine);
    expect(merged[0]!.params.map((p) => p.name)).toEqual(["edge", "k", "l0"]);
    expect(merged[1]).toBe(builtins[1]);
  });

  it("leave the built-ins alone when the code defines none", () => {
    expect(mergeForceTypes(builtins, [])).toEqual(builtins);
  });

  it("follow the last code that ran, and the built-ins again once it is emptied", () => {
    const c = new Catalog(builtins, ["explicit-euler", "symplectic-euler"]);
    c.apply(loaded([force("wind")], ["my-euler"], [], ["explicit-euler", "symplectic-euler", "my-euler"]));
    expect(c.forces.map((f) => f.type)).toEqual(["springforce", "simplegravity", "wind"]);
    expect(c.userForces.map((f) => f.type)).toEqual(["wind"]);
    expect(c.integrators).toEqual(["explicit-euler", "symplectic-euler", "my-euler"]);
    c.apply(loaded([], [], [], ["explicit-euler", "symplectic-euler"]));
    expect(c.forces).toEqual(builtins);
    expect(c.userForces).toEqual([]);
    expect(c.integrators).toEqual(["explicit-euler", "symplectic-euler"]);
  });

  it("take the built-ins given later (the server's info arrives after the code ran)", () => {
    const c = new Catalog();
    c.apply(loaded([force("springforce", ["edge"])], [], ["springforce"], ["explicit-euler"]));
    c.setBuiltins(builtins, ["explicit-euler"]);
    expect(c.forces.map((f) => [f.type, f.params.length])).toEqual([["springforce", 1], ["simplegravity", 2]]);
  });
});

describe("what the status line says", () => {
  it("names what the code adds and what it replaces", () => {
    expect(describeLoaded(loaded([force("wind"), force("springforce")], ["explicit-euler"], ["springforce", "explicit-euler"]))).toBe(
      "Your code runs: it adds force wind; replaces force springforce; replaces integrator explicit-euler.",
    );
    expect(describeLoaded(loaded([force("a"), force("b")], ["x", "y"]))).toBe("Your code runs: it adds forces a, b; adds integrators x, y.");
    expect(describeLoaded(loaded([], []))).toMatch(/defines no forces or integrators/);
  });

  it("puts when and where before what went wrong", () => {
    expect(describeCodeProblem(problem({ message: "SyntaxError: invalid syntax", line: 3, column: 9, during: "loading the code" }))).toBe(
      "Loading the code, line 3, column 9: SyntaxError: invalid syntax",
    );
    const runtime = problem({ message: "ZeroDivisionError: division by zero", during: "step 12", traceback: [{ line: 4, function: "add_gradient", text: "1/0" }] });
    expect(describeCodeProblem(runtime)).toBe("Step 12, line 4: ZeroDivisionError: division by zero");
    expect(describeCodeProblem(problem({ message: "x" }))).toBe("x");
  });

  it("says a sandbox limit in words", () => {
    const text = describeCodeProblem(problem({ message: "time: the code ran for more than 10 s", limit: "time", during: "step 3" }));
    expect(text).toBe("Step 3: stopped by the time limit: the code ran for more than 10 s");
    expect(describeCodeProblem(problem({ limit: "network" }))).toBe("stopped by the network ban: it tried to reach the network");
    expect(limitText("memory")).toBe("the memory limit: it asked for too much memory");
  });
});

describe("where an error is marked", () => {
  const text = "import fosssim\n\nclass Spring(fosssim.Force):\n    def energy(self, x, v):\n        return 1/0\n";

  it("marks the problem's line, else the innermost frame's", () => {
    expect(problemLine(problem({ line: 2 }))).toBe(2);
    expect(problemLine(problem({ traceback: [{ line: 9, function: "f", text: "" }, { line: 5, function: "g", text: "" }] }))).toBe(5);
    expect(problemLine(problem({}))).toBeNull();
  });

  it("underlines a runtime error's line without its indentation", () => {
    const span = problemSpan(text, 5);
    expect(text.slice(span.from, span.to)).toBe("return 1/0");
  });

  it("underlines the word at a syntax error's column (1-based), at least one character", () => {
    const span = problemSpan(text, 3, 7);
    expect(text.slice(span.from, span.to)).toBe("Spring");
    const paren = problemSpan(text, 3, 13);
    expect(text.slice(paren.from, paren.to)).toBe("(");
  });

  it("falls on the last character of the line when the column is past its end", () => {
    const span = problemSpan("def f(:\n", 1, 99);
    expect(span).toEqual({ from: 6, to: 7 });
  });

  it("falls on the last line when the line is past the end (the text changed since it ran)", () => {
    const span = problemSpan("a = 1\nb = 2", 40);
    expect("a = 1\nb = 2".slice(span.from, span.to)).toBe("b = 2");
  });

  it("takes the whole of an empty line", () => {
    expect(problemSpan("a\n\nb", 2)).toEqual({ from: 2, to: 2 });
  });
});

describe("derivative problems", () => {
  const p: DerivativeProblem = { force: "springforce", instance: 0, quantity: "hess_x", row: 3, col: 0, expected: 1, got: 2, error: 0.5 };

  it("name their entries by particle and coordinate", () => {
    expect(dofName(0)).toBe("particle 0 x");
    expect(dofName(3)).toBe("particle 1 y");
    expect(entryName(p)).toBe("particle 1 y, particle 0 x");
    expect(entryName({ ...p, quantity: "gradient", col: null, row: 2 })).toBe("particle 1 x");
  });

  it("format numbers to six digits, with exponents when very large or small", () => {
    expect(formatNumber(0)).toBe("0");
    expect(formatNumber(1.23456789)).toBe("1.23457");
    expect(formatNumber(-3e-7)).toBe("-3.000e-7");
    expect(formatNumber(2.5e8)).toBe("2.500e+8");
    expect(formatNumber(Number.NaN)).toBe("NaN");
    expect(formatNumber(null)).toBe("not finite");
    expect(formatNumber(0.947881234, 4)).toBe("0.9479");
    expect(formatNumber(1.0000001, 2)).toBe("1");
  });
});

describe("the output console", () => {
  it("keeps what was printed, in order", () => {
    const out = new OutputBuffer(100);
    out.append("a\n");
    out.append("b\n");
    expect(out.text).toBe("a\nb\n");
  });

  it("drops the oldest output past its bound, from a line break, and says so", () => {
    const out = new OutputBuffer(20);
    for (let k = 0; k < 10; k++) out.append(`line ${k}\n`);
    expect(out.text.startsWith(DROPPED_NOTE)).toBe(true);
    const kept = out.text.slice(DROPPED_NOTE.length);
    expect(kept.length).toBeLessThanOrEqual(20);
    expect(kept.endsWith("line 9\n")).toBe(true);
    expect(kept.startsWith("line ")).toBe(true);
    out.clear();
    expect(out.text).toBe("");
    expect(out.empty).toBe(true);
  });
});

describe("code file names", () => {
  it("accept relative .py paths and refuse what the server would", () => {
    expect(codeNameProblem("forces.py")).toBeNull();
    expect(codeNameProblem("lib/spring.py")).toBeNull();
    expect(codeNameProblem("")).toMatch(/empty/);
    expect(codeNameProblem("../x.py")).toMatch(/'\.\.'/);
    expect(codeNameProblem("/etc/x.py")).toMatch(/relative/);
    expect(codeNameProblem("scene.xml")).toMatch(/must end in \.py/);
  });
});

describe("requests with the user's force types", () => {
  afterEach(() => vi.unstubAllGlobals());

  /** Stub fetch; the requests made are kept in `calls`. */
  function stubFetch(status: number, body: unknown): { url: string; init: RequestInit }[] {
    const calls: { url: string; init: RequestInit }[] = [];
    vi.stubGlobal("fetch", (url: string, init: RequestInit) => {
      calls.push({ url, init });
      return Promise.resolve(new Response(typeof body === "string" ? body : JSON.stringify(body), { status }));
    });
    return calls;
  }

  it("send them with export and save, so files may use them", async () => {
    const wind = force("wind", ["strength"]);
    const calls = stubFetch(200, { name: "a.json" });
    await exportText(emptyScene(), "xml", [wind]);
    await saveToWorkspace("a.json", emptyScene(), "json", false, [wind]);
    for (const c of calls) expect(JSON.parse(String(c.init.body)).forces).toEqual([wind]);
  });

  it("write code files under api/code, refusing names the server would refuse", async () => {
    const calls = stubFetch(200, { name: "lib/forces.py" });
    expect(await writeCodeFile("lib/forces.py", "x = 1\n", false)).toBe("lib/forces.py");
    expect(calls[0]!.url).toBe("api/code/lib/forces.py");
    expect(calls[0]!.init.method).toBe("PUT");
    expect(JSON.parse(String(calls[0]!.init.body))).toEqual({ name: "lib/forces.py", source: "x = 1\n", overwrite: false });
    const err = (await writeCodeFile("../x.py", "", true).catch((e: unknown) => e)) as ProblemsError;
    expect(err).toBeInstanceOf(ProblemsError);
    expect(calls).toHaveLength(1);
  });

  it("say that a code file exists with the status a confirmation waits for", async () => {
    stubFetch(SAVE_EXISTS, { problems: [{ kind: "scene", index: null, attribute: null, line: null, message: "forces.py exists" }] });
    const err = (await writeCodeFile("forces.py", "", false).catch((e: unknown) => e)) as ProblemsError;
    expect(err.status).toBe(SAVE_EXISTS);
    expect(err.problems[0]!.message).toBe("forces.py exists");
  });
});
