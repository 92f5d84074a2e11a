/**
 * Import and export of scene files through the server: the page sends the
 * text of a picked or dropped file to /api/parse (the lenient XML reader
 * lives on the server) and gets files to download from /api/export.
 */

import type { Problem, Scene } from "../protocol";

export type Format = "xml" | "json";

export class ProblemsError extends Error {
  constructor(readonly problems: Problem[]) {
    super(problems.map((p) => describeProblem(p)).join("\n"));
  }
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

async function problemsOf(response: Response): Promise<ProblemsError> {
  try {
    const body = (await response.json()) as { problems?: Problem[]; detail?: unknown };
    if (body.problems) return new ProblemsError(body.problems);
    return new ProblemsError([{ kind: "scene", index: null, attribute: null, line: null, message: `server answered ${response.status}: ${JSON.stringify(body.detail ?? body)}` }]);
  } catch {
    return new ProblemsError([{ kind: "scene", index: null, attribute: null, line: null, message: `server answered ${response.status}` }]);
  }
}

export async function parseFile(file: File): Promise<Scene> {
  const format = formatOf(file.name);
  if (!format) throw new ProblemsError([{ kind: "scene", index: null, attribute: null, line: null, message: `${file.name}: expected a .xml or .json scene file` }]);
  const text = await file.text();
  const response = await fetch("api/parse", { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify({ text, format, filename: file.name }) });
  if (!response.ok) throw await problemsOf(response);
  return ((await response.json()) as { scene: Scene }).scene;
}

export async function exportText(scene: Scene, format: Format): Promise<string> {
  const response = await fetch("api/export", { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify({ scene, format }) });
  if (!response.ok) throw await problemsOf(response);
  return response.text();
}

export async function saveToWorkspace(name: string, scene: Scene, format: Format): Promise<string> {
  const response = await fetch(`api/scenes/${encodeURIComponent(name)}`, { method: "PUT", headers: { "content-type": "application/json" }, body: JSON.stringify({ scene, format }) });
  if (!response.ok) throw await problemsOf(response);
  return ((await response.json()) as { name: string }).name;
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
