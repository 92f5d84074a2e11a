import { describe, expect, it } from "vitest";
import { DISC_SEGMENTS, Overlays, cssColour, discTriangles, edgeQuads, tracksAt, type OverlayTrack } from "../src/player/overlays";

const track = (label: string, xy: number[] | null): OverlayTrack => ({ label, colour: [0, 0.5, 1], alpha: 0.4, positions: () => (xy ? Float32Array.from(xy) : null) });

describe("overlay tracks", () => {
  it("are set, replaced by label, hidden, removed, and say when they change", () => {
    const o = new Overlays();
    let changes = 0;
    o.onChange(() => changes++);
    o.set(track("ghost", [0, 0]));
    o.set(track("run 2", [1, 1]));
    o.set(track("ghost", [2, 2])); // replaces, keeps its place
    expect(o.all.map((t) => t.label)).toEqual(["ghost", "run 2"]);
    expect(Array.from(o.get("ghost")!.positions(0)!)).toEqual([2, 2]);
    o.setShown("ghost", false);
    expect(o.shown.map((t) => t.label)).toEqual(["run 2"]);
    expect(o.isShown("ghost")).toBe(false);
    o.set(track("ghost", [3, 3])); // still hidden
    expect(o.isShown("ghost")).toBe(false);
    o.remove("run 2");
    o.setShown("ghost", true);
    expect(o.shown.map((t) => t.label)).toEqual(["ghost"]);
    expect(changes).toBe(7);
    const v = o.version;
    o.setShown("ghost", true); // no change
    o.remove("nothing");
    expect(o.version).toBe(v);
    o.clear();
    expect(o.all.length).toBe(0);
  });

  it("tracksAt reads each shown track at the frame, with the scene's radii and edges by default", () => {
    const o = new Overlays();
    o.set(track("a", [0, 0, 1, 0]));
    o.set(track("none", null));
    o.set({ ...track("own", [5, 5]), radii: Float32Array.from([2]), edges: new Uint32Array(0) });
    const scene = { radii: Float32Array.from([0.1, 0.2]), edges: Uint32Array.from([0, 1]), edgeRadii: Float32Array.from([0.05]) };
    const frames = tracksAt(o, 3, scene);
    expect(frames.map((f) => f.track.label)).toEqual(["a", "own"]);
    expect(frames[0]!.radii).toBe(scene.radii);
    expect(frames[0]!.edgeRadii).toBe(scene.edgeRadii);
    expect(Array.from(frames[1]!.radii)).toEqual([2]);
    expect(frames[1]!.edgeRadii).toBeNull();
    expect(tracksAt(o, -1, scene)).toEqual([]);
  });
});

describe("overlay geometry", () => {
  it("draws each disc as a fan of triangles on its circle", () => {
    const tris = discTriangles(Float32Array.from([1, 2, NaN, 0]), Float32Array.from([0.5, 1]), 0.01);
    expect(tris.length).toBe(6 * DISC_SEGMENTS); // the NaN particle is left out
    for (let k = 0; k < tris.length; k += 6) {
      expect([tris[k], tris[k + 1]]).toEqual([1, 2]); // the centre
      for (const j of [2, 4]) expect(Math.hypot(tris[k + j]! - 1, tris[k + j + 1]! - 2)).toBeCloseTo(0.5, 5);
    }
    // Fans cover the disc: the triangles' areas add up to the polygon's.
    let area = 0;
    for (let k = 0; k < tris.length; k += 6) {
      area += Math.abs((tris[k + 2]! - tris[k]!) * (tris[k + 5]! - tris[k + 1]!) - (tris[k + 4]! - tris[k]!) * (tris[k + 3]! - tris[k + 1]!)) / 2;
    }
    expect(area).toBeCloseTo(0.5 * DISC_SEGMENTS * 0.25 * Math.sin((2 * Math.PI) / DISC_SEGMENTS), 5);
    // Tiny radii are drawn at the minimum.
    const tiny = discTriangles(Float32Array.from([0, 0]), Float32Array.from([0]), 0.2, 4);
    expect(Math.hypot(tiny[2]!, tiny[3]!)).toBeCloseTo(0.2, 6);
  });

  it("draws each edge as a quad of its width around the segment", () => {
    const q = edgeQuads(Float32Array.from([0, 0, 2, 0, 5, 5]), Uint32Array.from([0, 1, 1, 1, 0, 9]), [0.1, 0.1, 0.1]);
    expect(q.length).toBe(12); // the zero-length and out-of-range edges are left out
    const ys = [1, 3, 5, 7, 9, 11].map((k) => q[k]!);
    const xs = [0, 2, 4, 6, 8, 10].map((k) => q[k]!);
    expect(Math.min(...ys)).toBeCloseTo(-0.1, 6);
    expect(Math.max(...ys)).toBeCloseTo(0.1, 6);
    expect(Math.min(...xs)).toBe(0);
    expect(Math.max(...xs)).toBe(2);
    expect(edgeQuads(Float32Array.from([0, 0, 0, 1]), Uint32Array.from([0, 1]), 0, 0.3)[0]).toBeCloseTo(-0.3, 6);
  });

  it("gives CSS colours with the track's opacity, clamped", () => {
    expect(cssColour([0, 0.5, 1], 0.4)).toBe("rgba(0, 128, 255, 0.4)");
    expect(cssColour([2, -1, 0], 3)).toBe("rgba(255, 0, 0, 1)");
  });
});
