/**
 * Import and export of scene files through the server: the page sends the
 * text of a picked or dropped file to /api/parse (the lenient XML reader
 * lives on the server) and gets files to download from /api/export.
 */

import type { ExportRequest, ForceType, ParseRequest, Problem, SaveRequest, SaveResponse, Scene } from "../protocol";

export type Format = "xml" | "json";

export class ProblemsError extends Error {
  /** `status`: the server's HTTP status, when the problems came from it. */
  constructor(readonly problems: Problem[], readonly status: number | null = null) {
    super(problems.map((p) => describeProblem(p)).join("\n"));
  }
}

/** A problem that is not about one place in a scene. */
export function sceneProblem(message: string): Problem {
  return { kind: "scene", index: null, attribute: null, line: null, message };
}

/**
 * Why `name` cannot name a file in the workspace, or null when it can: the
 * server's rule, checked here first because a browser folds "a/../b" in a URL
 * before sending it.
 */
export function sceneNameProblem(name: string): string | null {
  if (!name.trim()) return "the name is empty";
  if (name.startsWith("/") || name.includes("\\")) return `'${name}' is not a scene name: expected a relative path like 'folder/scene.xml'`;
  if (name.split("/").some((part) => part === "" || part.startsWith("."))) {
    return `'${name}' is not a scene name: no empty, '.', '..' or hidden parts are allowed`;
  }
  if (!formatOf(name)) return `'${name}' is not a scene name: it must end in .xml or .json`;
  return null;
}

/** "line 3, <particle> #1, attribute 'm': mass must be > 0" — where first, then what. */
export function describeProblem(p: Problem): string {
  const where: string[] = [];
  if (p.line !== null) where.push(`line ${p.line}`);
  where.push(`<${p.kind}>${p.index !== null ? ` #${p.index}` : ""}`);
  if (p.attribute !== null) where.push(`attribute '${p.attribute}'`);
  return `${where.join(", ")}: ${p.message}`;
}

export function formatOf(filename: string): Format | null {
  const lower = filename.toLowerCase();
  if (lower.endsWith(".xml")) return "xml";
  if (lower.endsWith(".json")) return "json";
  return null;
}

/** fetch, with a network failure said as a problem a user can act on. */
export async function serverFetch(url: string, init: RequestInit): Promise<Response> {
  try {
    return await fetch(url, init);
  } catch {
    throw new ProblemsError([sceneProblem("could not reach the server: is 'fosssim serve' still running? Your scene is kept in this page")]);
  }
}

export async function problemsOf(response: Response): Promise<ProblemsError> {
  try {
    const body = (await response.json()) as { problems?: Problem[]; detail?: unknown };
    if (body.problems) return new ProblemsError(body.problems, response.status);
    return new ProblemsError([sceneProblem(`server answered ${response.status}: ${JSON.stringify(body.detail ?? body)}`)], response.status);
  } catch {
    return new ProblemsError([sceneProblem(`server answered ${response.status}`)], response.status);
  }
}

/**
 * `forces`, in every request below: the force types of the user's code (from
 * `code_loaded`), so that files using them are read, checked and written.
 */
export async function parseFile(file: File, forces: ForceType[] = []): Promise<Scene> {
  const format = formatOf(file.name);
  if (!format) throw new ProblemsError([sceneProblem(`${file.name}: expected a .xml or .json scene file`)]);
  const body: ParseRequest = { text: await file.text(), format, filename: file.name, forces };
  const response = await serverFetch("api/parse", { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(body) });
  if (!response.ok) throw await problemsOf(response);
  return ((await response.json()) as { scene: Scene }).scene;
}

export async function exportText(scene: Scene, format: Format, forces: ForceType[] = []): Promise<string> {
  const body: ExportRequest = { scene, format, forces };
  const response = await serverFetch("api/export", { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(body) });
  if (!response.ok) throw await problemsOf(response);
  return response.text();
}

/** Status of a save refused because the file exists and `overwrite` was not set. */
export const SAVE_EXISTS = 412;
/** Status of a save refused because the file changed on disk since its `baseVersion`. */
export const SAVE_CHANGED = 409;

/**
 * Save into the workspace as `name`; an existing file is replaced only with `overwrite`,
 * and with a `baseVersion` only if it still holds that version (what was opened).
 */
export async function saveToWorkspace(name: string, scene: Scene, format: Format, overwrite: boolean, forces: ForceType[] = [], baseVersion: string | null = null): Promise<SaveResponse> {
  const bad = sceneNameProblem(name);
  if (bad) throw new ProblemsError([sceneProblem(bad)]);
  const body: SaveRequest = { scene, format, overwrite, forces, base_version: baseVersion };
  const response = await serverFetch(fileUrl("scenes", name), { method: "PUT", headers: { "content-type": "application/json" }, body: JSON.stringify(body) });
  if (!response.ok) throw await problemsOf(response);
  return (await response.json()) as SaveResponse;
}

/** The URL of a workspace file under `api/{root}/`, each part of its path encoded. */
export function fileUrl(root: string, name: string): string {
  return `api/${root}/${name.split("/").map(encodeURIComponent).join("/")}`;
}

export function download(blob: Blob, filename: string): void {
  const url = URL.createObjectURL(blob);
  const a = document.createElement("a");
  a.href = url;
  a.download = filename;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}
