import { describe, expect, it } from "vitest";
import { FRAME_KIND_RIGID } from "../src/protocol";
import { bodyState, decodeRigidFrame, rigidFrameBytes } from "../src/kinds/rigid/codec";
import {
  addBody, addSpring, bodyGeometry, boxPoints, centreOfMass, clockwise, emptyRigidScene, initialPoses,
  parseField, pointInPolygon, regularPolygon, removeBody, sceneProblems, signedArea2, springEnds,
  toBodySpace, toWorld, type Point,
} from "../src/kinds/rigid/model";
import { fitView, toScreen, toWorldPoint } from "../src/kinds/rigid/draw";

/** What src/fosssim/kinds/rigid/frames.py writes for a known state (tests/kinds/rigid/test_rigid_frames.py
 * checks that it still does): 2 bodies, 1 contact. */
const KNOWN_HEX =
  "0400000003000000000000000000d03f000000000000fa3f00000000000000c0" +
  "000000000000000000000000000008c0000000000000f23f000000000000e03f" +
  "000000000000fc3f0000803f000000c00000003e000000000000c0bf0000403f" +
  "0000003f00008040000080bf000000400000000000000000010000000000003f" +
  "00000000000000000000803f0000000001000000";

function bytes(hex: string): ArrayBuffer {
  const out = new Uint8Array(hex.length / 2);
  for (let i = 0; i < out.length; i++) out[i] = parseInt(hex.slice(2 * i, 2 * i + 2), 16);
  return out.buffer;
}

describe("rigid-body frames", () => {
  it("decode the Python encoder's bytes field by field", () => {
    const f = decodeRigidFrame(bytes(KNOWN_HEX), 2);
    expect(FRAME_KIND_RIGID).toBe(4);
    expect([f.step, f.t, f.kinetic, f.potential, f.momentumX, f.momentumY]).toEqual([3, 0.25, 1.625, -2, 0, -3]);
    expect([f.translational, f.rotational, f.angular]).toEqual([1.125, 0.5, 1.75]);
    expect(bodyState(f, 0)).toEqual({ x: 1, y: -2, theta: 0.125, vx: 0, vy: -1.5, omega: 0.75 });
    expect(bodyState(f, 1)).toEqual({ x: 0.5, y: 4, theta: -1, vx: 2, vy: 0, omega: 0 });
    expect(f.k).toBe(1);
    expect(Array.from(f.contacts)).toEqual([0.5, 0, 0, 1]);
    expect(Array.from(f.pairs)).toEqual([0, 1]);
    expect(rigidFrameBytes(2, 1)).toBe(KNOWN_HEX.length / 2);
  });

  it("refuse frames of another kind, body count or size, saying which", () => {
    const good = bytes(KNOWN_HEX);
    expect(() => decodeRigidFrame(good, 3)).toThrow(/of 3 bodies/);
    expect(() => decodeRigidFrame(good.slice(0, good.byteLength - 4), 2)).toThrow(/2 bodies and 1 contacts has 148 bytes, got 144/);
    const other = good.slice(0);
    new DataView(other).setUint32(0, 1, true);
    expect(() => decodeRigidFrame(other, 2)).toThrow(/not a rigid-body frame \(kind 1\)/);
  });
});

describe("the rigid-body builder's model", () => {
  it("keeps every body clockwise, whichever way its points were clicked", () => {
    const ccw: Point[] = [[0, 0], [1, 0], [1, 1], [0, 1]];
    expect(signedArea2(ccw)).toBe(2);
    expect(clockwise(ccw)).toEqual([[0, 1], [1, 1], [1, 0], [0, 0]]);
    expect(signedArea2(boxPoints([2, 3], [0, 1]))).toBeLessThan(0);
    for (const n of [3, 4, 5, 8]) {
      const p = regularPolygon([1, 2], n, 0.5);
      expect(p).toHaveLength(n);
      expect(signedArea2(p)).toBeLessThan(0);
      for (const [x, y] of p) expect(Math.hypot(x - 1, y - 2)).toBeCloseTo(0.5, 12);
    }
    const s = emptyRigidScene();
    const b = addBody(s, ccw, { m: 2, r: 0.1, fixed: false });
    expect(b).toBe(0);
    const pts = s.bodies[0]!.vertices.map((i) => [s.vertices[i]!.x, s.vertices[i]!.y] as Point);
    expect(signedArea2(pts)).toBeLessThan(0);
    expect(centreOfMass(s, 0)).toEqual({ mass: 8, x: 0.5, y: 0.5 });
    expect(sceneProblems(s)).toEqual([]);
  });

  it("removes a body with its vertices and springs, renumbering the rest", () => {
    const s = emptyRigidScene();
    addBody(s, boxPoints([0, 0], [1, 1]), { m: 1, r: 0.05, fixed: true });
    addBody(s, boxPoints([0, 2], [1, 3]), { m: 1, r: 0.05, fixed: false });
    addBody(s, regularPolygon([3, 3], 3, 1), { m: 1, r: 0.05, fixed: false });
    const poses = initialPoses(s);
    addSpring(s, { body: 0, at: [0.5, 1] }, { body: 1, at: [0.5, 2] }, poses, 10, null);
    addSpring(s, { body: -1, at: [3, 5] }, { body: 2, at: [3, 4] }, poses, 10, 0.5);
    addSpring(s, { body: 1, at: [1, 3] }, { body: 2, at: [2, 3] }, poses, 10, 0);
    expect(s.springs[0]!.l0).toBeCloseTo(1, 12); // as drawn
    removeBody(s, 1);
    expect(s.bodies).toHaveLength(2);
    expect(s.vertices).toHaveLength(7);
    expect(s.bodies[1]!.vertices).toEqual([4, 5, 6]);
    expect(s.springs.map((sp) => [sp.i, sp.j])).toEqual([[-1, 1]]); // the others held body 1
    expect(sceneProblems(s)).toEqual([]);
  });

  it("ties springs to body-space offsets that follow the body as it turns", () => {
    const pose = { x: 1, y: 2, theta: 0.7 };
    const p: Point = [1.5, 2.25];
    const b = toBodySpace(pose, p);
    const back = toWorld(pose, b);
    expect(back[0]).toBeCloseTo(p[0], 12);
    expect(back[1]).toBeCloseTo(p[1], 12);
    const s = emptyRigidScene();
    addBody(s, boxPoints([0, 0], [2, 2]), { m: 1, r: 0.05, fixed: false });
    addSpring(s, { body: -1, at: [1, 5] }, { body: 0, at: [1, 2] }, [pose], 100, null);
    const [world, onBody] = springEnds(s, 0, [pose]);
    expect(world).toEqual([1, 5]);
    expect(onBody[0]).toBeCloseTo(1, 12);
    expect(onBody[1]).toBeCloseTo(2, 12);
    // the stored offset is relative to the body at theta = 0: turned back, it is X + offset
    const sp = s.springs[0]!;
    const [, atRest] = springEnds(s, 0, [{ x: 1, y: 2, theta: 0 }]);
    expect(atRest).toEqual([1 + sp.pjx, 2 + sp.pjy]);
    // a quarter turn later the same body point has turned with the body
    const [, turned] = springEnds(s, 0, [{ x: 1, y: 2, theta: Math.PI / 2 }]);
    expect(turned[0]).toBeCloseTo(1 - sp.pjy, 12);
    expect(turned[1]).toBeCloseTo(2 + sp.pjx, 12);
    const g = bodyGeometry(s)[0]!;
    expect(g.vertices).toEqual([[-1, 1], [1, 1], [1, -1], [-1, -1]]);
  });

  it("checks fields by the spec's rules, in words", () => {
    expect(parseField("body.r", "0.1")).toEqual({ value: 0.1 });
    expect(parseField("body.r", "-1")).toEqual({ error: "must be greater than 0 (got -1)" });
    expect(parseField("dt", "0")).toEqual({ error: "must be greater than 0 (got 0)" });
    expect(parseField("spring.l0", "0")).toEqual({ value: 0 });
    expect(parseField("spring.k", "-2")).toEqual({ error: "must be 0 or more (got -2)" });
    expect(parseField("wind.pointsperedge", "1")).toEqual({ error: "must be a whole number, at least 2 (got 1)" });
    expect(parseField("body.vx", "abc")).toEqual({ error: "'abc' is not a number" });
    expect(parseField("body.vx", "")).toEqual({ error: "a number is needed here" });
    expect(parseField("body.vx", "1e400")).toEqual({ error: "1e400 is too large" });
    expect(parseField("description", "  a stack ")).toEqual({ value: "  a stack " });
    const s = emptyRigidScene();
    expect(sceneProblems(s)[0]).toMatch(/no bodies yet/);
    s.vertices.push({ x: 0, y: 0, m: 1 }, { x: 1, y: 0, m: 1 }, { x: 1, y: 1, m: 1 });
    s.bodies.push({ vertices: [0, 1, 2], vx: 0, vy: 0, omega: 0, r: 0.1, fixed: false });
    expect(sceneProblems(s)).toEqual(["body 0's vertices run counter-clockwise; they must be clockwise"]);
  });

  it("finds bodies under the pointer, with the collision radius as margin", () => {
    const sq = boxPoints([0, 0], [1, 1]);
    expect(pointInPolygon(sq, 0.5, 0.5)).toBe(true);
    expect(pointInPolygon(sq, 1.05, 0.5)).toBe(false);
    expect(pointInPolygon(sq, 1.05, 0.5, 0.1)).toBe(true);
  });

  it("maps the view both ways and fits a box", () => {
    const v = fitView({ x0: -2, y0: 0, x1: 2, y1: 1 }, 800, 400);
    const s = toScreen(v, [-2, 1]);
    const w = toWorldPoint(v, s[0], s[1]);
    expect(w[0]).toBeCloseTo(-2, 12);
    expect(w[1]).toBeCloseTo(1, 12);
    expect(s[0]).toBeGreaterThan(0);
    expect(s[1]).toBeGreaterThan(0);
    expect(toScreen(v, [0, 0.5])).toEqual([400, 200]);
  });
});

describe("the server's problems", () => {
  it("are put at the page's fields where it has one", async () => {
    const { problemField } = await import("../src/kinds/rigid/model");
    expect(problemField({ kind: "rigidbodyintegrator", index: null, attribute: "dt" }, null)).toBe("dt");
    expect(problemField({ kind: "rigidbodywindforce", index: 0, attribute: "beta" }, null)).toBe("wind.beta");
    expect(problemField({ kind: "rigidbody", index: 2, attribute: "r" }, 2)).toBe("body.r");
    expect(problemField({ kind: "rigidbody", index: 2, attribute: "r" }, 1)).toBeNull(); // not the one shown
    expect(problemField({ kind: "rigidbodyvertex", index: 0, attribute: "m" }, null)).toBeNull();
  });
});
