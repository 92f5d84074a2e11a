import { describe, expect, it } from "vitest";
import { SHARE_MAX_CHARS, SHARE_PREFIX, ShareError, decodeShare, encodeShare, fromBase64Url, isShareFragment, shareUrl, toBase64Url } from "../src/share/link";
import type { Scene } from "../src/protocol";

function scene(n: number, seed = 1): Scene {
  // Positions from a small LCG: numbers that deflate as badly as real ones.
  let s = seed;
  const r = () => ((s = (s * 1103515245 + 12345) % 2147483648) / 2147483648) * 10 - 5;
  const particles = Array.from({ length: n }, () => ({ m: 1, px: r(), py: r(), vx: r(), vy: r(), fixed: false, radius: 0.1 }));
  return { description: "shared", duration: 5, integrator: { type: "symplectic-euler", dt: 0.01 }, particles, edges: [], forces: [] } as unknown as Scene;
}

async function corrupt(hash: string): Promise<ShareError> {
  try {
    await decodeShare(hash);
  } catch (err) {
    expect(err).toBeInstanceOf(ShareError);
    expect((err as ShareError).kind).toBe("corrupt");
    return err as ShareError;
  }
  throw new Error(`decoded ${hash.slice(0, 40)}`);
}

describe("share links", () => {
  it("round-trips a scene and its code exactly", async () => {
    const s = scene(20);
    const code = "import fosssim\n\n# a comment with ünïcode and \"quotes\"\n";
    const hash = await encodeShare({ scene: s, code });
    expect(hash.startsWith(SHARE_PREFIX)).toBe(true);
    expect(isShareFragment(hash)).toBe(true);
    expect(hash.slice(3)).toMatch(/^[A-Za-z0-9_-]+$/); // nothing a URL must escape
    const back = await decodeShare(hash);
    expect(back.scene).toEqual(s);
    expect(back.code).toBe(code);
    // Without code there is no code key.
    expect(await decodeShare(await encodeShare({ scene: s }))).toEqual({ scene: s });
  });

  it("is compressed: a repetitive scene's link is much shorter than its JSON", async () => {
    const s = scene(200);
    for (const p of s.particles) Object.assign(p, { px: 1, py: 2, vx: 0, vy: 0 });
    const hash = await encodeShare({ scene: s });
    expect(hash.length).toBeLessThan(JSON.stringify(s).length / 10);
  });

  it("refuses a scene past the limit, saying how big and what to do", async () => {
    // ~100 bytes of random-looking JSON per particle: 1000 particles are well past 32 KB.
    await expect(encodeShare({ scene: scene(1000) })).rejects.toThrow(/too big for a link.*KB.*32 KB.*file/);
    try {
      await encodeShare({ scene: scene(1000) });
    } catch (err) {
      expect((err as ShareError).kind).toBe("too-big");
    }
    // Just under the limit is fine, and decodes.
    const fits = (k: number) => encodeShare({ scene: scene(k) }).then(() => true, () => false);
    let n = 50;
    while (await fits(n + 50)) n += 50;
    expect(n).toBeGreaterThan(100);
    const hash = await encodeShare({ scene: scene(n) });
    expect(hash.length).toBeLessThanOrEqual(SHARE_MAX_CHARS);
    expect((await decodeShare(hash)).scene.particles.length).toBe(n);
  });

  it("gives a clear message for every kind of corrupt link", async () => {
    const good = await encodeShare({ scene: scene(5) });
    expect((await corrupt("#x=abc")).message).toMatch(/does not start with #s=/);
    expect((await corrupt("#s=")).message).toMatch(/no scene/);
    expect((await corrupt("#s=ab$cd")).message).toMatch(/character.*"\$"/);
    expect((await corrupt("#s=abcde")).message).toMatch(/cut short/);
    expect((await corrupt(good.slice(0, good.length - 8))).message).toMatch(/does not unpack|not JSON/);
    // Valid deflate of things that are not a shared scene.
    const pack = async (text: string) => encodeRaw(text);
    expect((await corrupt(await pack("not json"))).message).toMatch(/not JSON/);
    expect((await corrupt(await pack("[1, 2]"))).message).toMatch(/not an object/);
    expect((await corrupt(await pack('{"v": 2, "scene": {"particles": []}}'))).message).toMatch(/version 2.*version 1/);
    expect((await corrupt(await pack('{"v": 1, "scene": {"forces": []}}'))).message).toMatch(/no scene/);
    expect((await corrupt(await pack('{"v": 1, "scene": {"particles": []}, "code": 5}'))).message).toMatch(/code is not text/);
    expect((await corrupt("#s=" + "A".repeat(SHARE_MAX_CHARS))).message).toMatch(/longer/);
  });

  it("does not unpack a small link into a huge text (a deflate bomb)", async () => {
    const bomb = await encodeRaw(" ".repeat(20 * 1024 * 1024));
    expect(bomb.length).toBeLessThan(SHARE_MAX_CHARS);
    expect((await corrupt(bomb)).message).toMatch(/more than 16 MB/);
  });

  it("writes and reads base64url without padding", () => {
    for (let len = 0; len < 40; len++) {
      const bytes = Uint8Array.from({ length: len }, (_, k) => (k * 37 + 251) % 256);
      const text = toBase64Url(bytes);
      expect(text).not.toMatch(/[+/=]/);
      expect(Array.from(fromBase64Url(text))).toEqual(Array.from(bytes));
    }
  });

  it("builds the whole address, replacing any fragment", async () => {
    const url = await shareUrl("http://127.0.0.1:8000/?raster=cpu#s=old", { scene: scene(2) });
    expect(url.startsWith("http://127.0.0.1:8000/?raster=cpu#s=")).toBe(true);
    expect((await decodeShare(new URL(url).hash)).scene.particles.length).toBe(2);
  });
});

/** `#s=` and deflate-raw + base64url of any text (for links this page would not make). */
async function encodeRaw(text: string): Promise<string> {
  const stream = new Blob([text]).stream().pipeThrough(new CompressionStream("deflate-raw"));
  return SHARE_PREFIX + toBase64Url(new Uint8Array(await new Response(stream).arrayBuffer()));
}
