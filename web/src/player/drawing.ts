/**
 * What the renderer needs from a scene, as flat arrays: radii and colours of
 * particles and edges, halfplanes, background, particle paths. Built once per
 * scene (never per frame) and never changed by drawing.
 */

import type { Scene } from "../protocol";

export const DEFAULT_PARTICLE_COLOR: RGB = [0.651, 0.294, 0.0];
export const DEFAULT_EDGE_COLOR: RGB = [0.0, 0.388, 0.388];
export const DEFAULT_HALFPLANE_COLOR: RGB = [0.0, 0.0, 0.0];
export const DEFAULT_BACKGROUND_COLOR: RGB = [1.0, 1.0, 1.0];

export type RGB = [number, number, number];

export interface PathSpec {
  particle: number;
  /** Points in the line strip: ceil(duration / dt). */
  points: number;
  color: RGB;
}

export interface HalfplaneSpec {
  px: number;
  py: number;
  nx: number;
  ny: number;
  color: RGB;
}

export interface Drawing {
  n: number;
  /** (N,) particle radii. */
  radii: Float32Array;
  /** (3N,) particle colours. */
  colors: Float32Array;
  /** (2E,) particle indices of edge ends. */
  edges: Uint32Array;
  /** (E,) edge radii. */
  edgeRadii: Float32Array;
  /** (3E,) edge colours. */
  edgeColors: Float32Array;
  halfplanes: HalfplaneSpec[];
  background: RGB;
  paths: PathSpec[];
  dt: number;
  /** (3T,) particle indices of the constant strain triangles drawn filled by their strain. */
  triangles: Uint32Array;
}

function fill(count: number, color: RGB): Float32Array {
  const out = new Float32Array(3 * count);
  for (let k = 0; k < count; k++) out.set(color, 3 * k);
  return out;
}

/**
 * The drawing data of a scene, with the course's default colours where it sets
 * none; `triangles` are those of the `loaded` message (in the frames' strain order).
 */
export function drawingOf(scene: Scene, triangles: [number, number, number][] = []): Drawing {
  const n = scene.particles.length;
  const radii = Float32Array.from(scene.particles, (p) => p.radius);
  const colors = fill(n, DEFAULT_PARTICLE_COLOR);
  for (const c of scene.particlecolors) if (c.i >= 0 && c.i < n) colors.set([c.r, c.g, c.b], 3 * c.i);
  const e = scene.edges.length;
  const edges = new Uint32Array(2 * e);
  scene.edges.forEach((edge, k) => {
    edges[2 * k] = edge.i;
    edges[2 * k + 1] = edge.j;
  });
  const edgeRadii = Float32Array.from(scene.edges, (edge) => edge.radius);
  const edgeColors = fill(e, DEFAULT_EDGE_COLOR);
  for (const c of scene.edgecolors) if (c.i >= 0 && c.i < e) edgeColors.set([c.r, c.g, c.b], 3 * c.i);
  const halfplanes = scene.halfplanes.map((h) => ({ ...h, color: [...DEFAULT_HALFPLANE_COLOR] as RGB }));
  for (const c of scene.halfplanecolors) {
    const h = halfplanes[c.i];
    if (h) h.color = [c.r, c.g, c.b];
  }
  const bg = scene.backgroundcolor;
  const dt = scene.integrator.dt;
  return {
    n,
    radii,
    colors,
    edges,
    edgeRadii,
    edgeColors,
    halfplanes,
    background: bg ? [bg.r, bg.g, bg.b] : [...DEFAULT_BACKGROUND_COLOR],
    paths: scene.particlepaths
      .filter((p) => p.i >= 0 && p.i < n)
      .map((p) => ({ particle: p.i, points: Math.ceil(p.duration / dt), color: [p.r, p.g, p.b] as RGB })),
    dt,
    triangles: Uint32Array.from(triangles.flat()),
  };
}

/** Particle `i`'s initial positions as a flat float32 xy array (what is drawn before frame 0 arrives). */
export function initialPositions(scene: Scene): Float32Array {
  const out = new Float32Array(2 * scene.particles.length);
  scene.particles.forEach((p, i) => {
    out[2 * i] = p.px;
    out[2 * i + 1] = p.py;
  });
  return out;
}
