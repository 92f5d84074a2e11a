/**
 * Scenes shared by link: the whole scene (and the user's code, if any) in the
 * page address's fragment, `#s=` then the JSON compressed with deflate-raw and
 * written in base64url. A fragment is never sent to any server: the link is the
 * only copy, and opening it with any `fosssim serve` shows the same scene.
 *
 * The JSON is `{"v": 1, "scene": Scene, "code"?: string}`. A link longer than
 * `SHARE_MAX_CHARS` (fragment characters) is refused: browsers, chat programs
 * and mail cut long addresses, and a scene that big is better saved as a file.
 */

import type { Scene } from "../protocol";

/** What a link carries. */
export interface SharedScene {
  scene: Scene;
  /** The Python module the scene runs with (its forces, integrators), if any. */
  code?: string;
}

/** The fragment's key: `#s=...`. */
export const SHARE_PREFIX = "#s=";
/** The format's version, in the JSON. */
export const SHARE_VERSION = 1;
/** The longest fragment (characters, with `#s=`) a link may have: 32 KB. */
export const SHARE_MAX_CHARS = 32 * 1024;
/** A decompressed link bigger than this (bytes) is not read: no link makes that much honestly. */
export const SHARE_MAX_JSON_BYTES = 16 * 1024 * 1024;

/** A link that cannot be made (too big) or read (corrupt); the message says what and why. */
export class ShareError extends Error {
  constructor(message: string, readonly kind: "too-big" | "corrupt") {
    super(message);
  }
}

/** base64url (RFC 4648 section 5, no padding) of `bytes`. */
export function toBase64Url(bytes: Uint8Array): string {
  let binary = "";
  for (let i = 0; i < bytes.length; i += 0x8000) binary += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  return btoa(binary).replace(/\+/g, "-").replace(/\//g, "_").replace(/=+$/, "");
}

/** The bytes of base64url text; ShareError for characters outside its alphabet. */
export function fromBase64Url(text: string): Uint8Array {
  if (!/^[A-Za-z0-9_-]*$/.test(text)) {
    const bad = text.match(/[^A-Za-z0-9_-]/)?.[0] ?? "?";
    throw new ShareError(`the link's data has a character that cannot be in it (${JSON.stringify(bad)}): it was cut or changed on its way`, "corrupt");
  }
  if (text.length % 4 === 1) throw new ShareError("the link's data is cut short (its length is not possible)", "corrupt");
  const padded = text.replace(/-/g, "+").replace(/_/g, "/") + "=".repeat((4 - (text.length % 4)) % 4);
  const binary = atob(padded);
  const out = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; i++) out[i] = binary.charCodeAt(i);
  return out;
}

async function pipe(bytes: Uint8Array, stream: CompressionStream | DecompressionStream, limit = Infinity): Promise<Uint8Array> {
  const writer = stream.writable.getWriter();
  const written = writer.write(bytes as Uint8Array<ArrayBuffer>).then(() => writer.close());
  written.catch(() => undefined); // the reader reports the failure
  const reader = stream.readable.getReader();
  const parts: Uint8Array[] = [];
  let total = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    total += value.length;
    if (total > limit) {
      await reader.cancel();
      throw new ShareError(`the link unpacks to more than ${limit / (1024 * 1024)} MB: it is not a scene`, "corrupt");
    }
    parts.push(value);
  }
  await written;
  const out = new Uint8Array(total);
  let at = 0;
  for (const p of parts) {
    out.set(p, at);
    at += p.length;
  }
  return out;
}

/** The fragment (`#s=...`) of a link to `shared`; ShareError "too-big" past SHARE_MAX_CHARS. */
export async function encodeShare(shared: SharedScene): Promise<string> {
  const json = JSON.stringify({ v: SHARE_VERSION, scene: shared.scene, ...(shared.code ? { code: shared.code } : {}) });
  const packed = await pipe(new TextEncoder().encode(json), new CompressionStream("deflate-raw"));
  const fragment = SHARE_PREFIX + toBase64Url(packed);
  if (fragment.length > SHARE_MAX_CHARS) {
    const kb = (n: number) => `${Math.ceil(n / 1024)} KB`;
    throw new ShareError(`this scene is too big for a link: its link would be ${kb(fragment.length)}, more than the ${kb(SHARE_MAX_CHARS)} a link may carry. Save it as a file instead.`, "too-big");
  }
  return fragment;
}

/** Whether an address's fragment (`location.hash`) holds a shared scene. */
export function isShareFragment(hash: string): boolean {
  return hash.startsWith(SHARE_PREFIX);
}

/**
 * The scene (and code) of a fragment made by `encodeShare`; ShareError "corrupt",
 * saying what is wrong, for anything else. The scene's own fields are checked by
 * the server when the page loads it, as for a file.
 */
export async function decodeShare(hash: string): Promise<SharedScene> {
  if (!isShareFragment(hash)) throw new ShareError(`the link's fragment does not start with ${SHARE_PREFIX}`, "corrupt");
  if (hash.length > SHARE_MAX_CHARS) throw new ShareError(`the link is longer (${hash.length} characters) than any this page makes (${SHARE_MAX_CHARS})`, "corrupt");
  const packed = fromBase64Url(hash.slice(SHARE_PREFIX.length));
  if (packed.length === 0) throw new ShareError("the link carries no scene (nothing after #s=)", "corrupt");
  let bytes: Uint8Array;
  try {
    bytes = await pipe(packed, new DecompressionStream("deflate-raw"), SHARE_MAX_JSON_BYTES);
  } catch (err) {
    if (err instanceof ShareError) throw err;
    throw new ShareError("the link's data does not unpack (it was cut or changed on its way)", "corrupt");
  }
  let data: unknown;
  try {
    data = JSON.parse(new TextDecoder("utf-8", { fatal: true }).decode(bytes));
  } catch {
    throw new ShareError("the link unpacks to something that is not JSON text", "corrupt");
  }
  if (typeof data !== "object" || data === null || Array.isArray(data)) throw new ShareError("the link's JSON is not an object with a scene", "corrupt");
  const record = data as Record<string, unknown>;
  if (record.v !== SHARE_VERSION) throw new ShareError(`the link is of format version ${JSON.stringify(record.v)}; this page reads version ${SHARE_VERSION}`, "corrupt");
  const scene = record.scene;
  if (typeof scene !== "object" || scene === null || Array.isArray(scene) || !Array.isArray((scene as { particles?: unknown }).particles)) {
    throw new ShareError("the link's JSON has no scene (an object with a list of particles)", "corrupt");
  }
  if (record.code !== undefined && typeof record.code !== "string") throw new ShareError("the link's code is not text", "corrupt");
  return { scene: scene as Scene, ...(typeof record.code === "string" && record.code ? { code: record.code } : {}) };
}

/** The whole address of a link to `shared` from a page at `base` (its fragment replaced). */
export async function shareUrl(base: string, shared: SharedScene): Promise<string> {
  const url = new URL(base);
  url.hash = "";
  return url.toString().replace(/#$/, "") + (await encodeShare(shared));
}
