/**
 * The workspace's Python files through the server: list, read, write. Errors
 * come back as ProblemsError, as for scene files; a write refused because the
 * file exists has status SAVE_EXISTS (412).
 */

import { ProblemsError, fileUrl, problemsOf, sceneProblem, serverFetch } from "../io/files";
import type { CodeFile, CodeFilesResponse } from "../protocol";
import { codeNameProblem } from "./logic";

export async function listCodeFiles(): Promise<string[]> {
  const response = await serverFetch("api/code", { method: "GET" });
  if (!response.ok) throw await problemsOf(response);
  return ((await response.json()) as CodeFilesResponse).files;
}

export async function readCodeFile(name: string): Promise<CodeFile> {
  const response = await serverFetch(fileUrl("code", name), { method: "GET" });
  if (!response.ok) throw await problemsOf(response);
  return (await response.json()) as CodeFile;
}

/** Write `source` as `name`; an existing file is replaced only with `overwrite`. Returns the name written. */
export async function writeCodeFile(name: string, source: string, overwrite: boolean): Promise<string> {
  const bad = codeNameProblem(name);
  if (bad) throw new ProblemsError([sceneProblem(bad)]);
  const body: CodeFile = { name, source, overwrite };
  const response = await serverFetch(fileUrl("code", name), { method: "PUT", headers: { "content-type": "application/json" }, body: JSON.stringify(body) });
  if (!response.ok) throw await problemsOf(response);
  return ((await response.json()) as { name: string }).name;
}
