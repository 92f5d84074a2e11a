import { afterEach, describe, expect, it, vi } from "vitest";
import { ProblemsError, exportText, sceneNameProblem } from "../src/io/files";
import { emptyScene } from "../src/builder/model";

describe("sceneNameProblem", () => {
  it("accepts relative scene paths", () => {
    for (const name of ["a.xml", "sub/b.json", "x/y/Z.XML"]) expect(sceneNameProblem(name)).toBeNull();
  });

  it("refuses names the server would refuse, before the browser folds their dots", () => {
    expect(sceneNameProblem("")).toMatch(/empty/);
    expect(sceneNameProblem("..")).toMatch(/'\.\.' or hidden parts/);
    expect(sceneNameProblem("a/../b.xml")).toMatch(/'\.\.' or hidden parts/);
    expect(sceneNameProblem(".hidden.json")).toMatch(/hidden/);
    expect(sceneNameProblem("a//b.json")).toMatch(/empty/);
    expect(sceneNameProblem("/tmp/x.json")).toMatch(/relative path/);
    expect(sceneNameProblem("a\\b.json")).toMatch(/relative path/);
    expect(sceneNameProblem("notes.txt")).toMatch(/must end in \.xml or \.json/);
  });
});

describe("requests to the server", () => {
  afterEach(() => vi.unstubAllGlobals());

  it("say that the server cannot be reached, not the browser's TypeError", async () => {
    vi.stubGlobal("fetch", () => Promise.reject(new TypeError("Failed to fetch")));
    const err = await exportText(emptyScene(), "xml").catch((e: unknown) => e);
    expect(err).toBeInstanceOf(ProblemsError);
    expect((err as ProblemsError).problems[0]!.message).toMatch(/could not reach the server/);
  });

  it("carry the server's problems and status", async () => {
    const body = { problems: [{ kind: "particle", index: 0, attribute: "m", line: null, message: "mass must be > 0" }] };
    vi.stubGlobal("fetch", () => Promise.resolve(new Response(JSON.stringify(body), { status: 422 })));
    const err = (await exportText(emptyScene(), "xml").catch((e: unknown) => e)) as ProblemsError;
    expect(err.status).toBe(422);
    expect(err.problems[0]!.message).toBe("mass must be > 0");
  });
});
