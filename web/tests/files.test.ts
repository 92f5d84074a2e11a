import { describe, expect, it } from "vitest";
import { sceneNameProblem } from "../src/io/files";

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
