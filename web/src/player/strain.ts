/**
 * Colours for strain: a diverging map, blue where a triangle is compressed,
 * white at rest, red where it is stretched, over a symmetric range [-R, R].
 *
 * The range follows the largest |strain| the run has reached, rounded up to
 * 1, 2 or 5 times a power of ten (never below MIN_RANGE), so that the colour
 * bar's numbers stay put while the run plays and scrubbing back shows the
 * early frames on the same scale.
 */

import type { RGB } from "./drawing";

/** Smallest range shown: 1 % strain (below that every triangle would look white). */
export const MIN_RANGE = 0.01;
/** The ends of the map (compressed, stretched) and its middle (at rest). */
export const COMPRESSED: RGB = [0.129, 0.4, 0.675];
export const AT_REST: RGB = [1, 1, 1];
export const STRETCHED: RGB = [0.698, 0.094, 0.169];

/** The range R for a run whose largest |strain| so far is `maxAbs`. */
export function strainRange(maxAbs: number): number {
  if (!(maxAbs > MIN_RANGE)) return MIN_RANGE;
  const power = 10 ** Math.floor(Math.log10(maxAbs));
  for (const m of [1, 2, 5, 10]) {
    // A little slack so that 0.2 stays 0.2 despite float rounding.
    if (maxAbs <= m * power * (1 + 1e-9)) return m * power;
  }
  return 10 * power;
}

/** Write the colour of strain `s` on [-range, range] at out[at..at+3) (clamped; NaN is at rest). */
function writeColor(s: number, range: number, out: { [k: number]: number }, at: number): void {
  const u = Number.isFinite(s) ? Math.max(-1, Math.min(1, s / range)) : 0;
  const end = u < 0 ? COMPRESSED : STRETCHED;
  const a = Math.abs(u);
  for (let c = 0; c < 3; c++) out[at + c] = AT_REST[c]! + a * (end[c]! - AT_REST[c]!);
}

/** The colour of strain `s` on the range [-range, range] (clamped at the ends; NaN is at rest). */
export function strainColor(s: number, range: number): RGB {
  const c: RGB = [0, 0, 0];
  writeColor(s, range, c, 0);
  return c;
}

/** Per-vertex colours (9T float32: each triangle's colour three times) of `strain` (T). */
export function triangleColors(strain: Float32Array, range: number, out = new Float32Array(9 * strain.length)): Float32Array {
  for (let t = 0; t < strain.length; t++) {
    writeColor(strain[t]!, range, out, 9 * t); // no allocation per triangle
    out.copyWithin(9 * t + 3, 9 * t, 9 * t + 3);
    out.copyWithin(9 * t + 6, 9 * t, 9 * t + 3);
  }
  return out;
}

/** A CSS linear-gradient (left = -range, right = +range) drawn from the same map. */
export function colorBarGradient(stops = 11): string {
  const parts: string[] = [];
  for (let k = 0; k < stops; k++) {
    const u = -1 + (2 * k) / (stops - 1);
    const [r, g, b] = strainColor(u, 1).map((c) => Math.round(255 * c));
    parts.push(`rgb(${r}, ${g}, ${b}) ${((100 * k) / (stops - 1)).toFixed(1)}%`);
  }
  return `linear-gradient(to right, ${parts.join(", ")})`;
}

/** A strain as the colour bar writes it: a signed percentage ("−10 %", "0", "+2.5 %"). */
export function formatStrain(s: number): string {
  if (s === 0) return "0";
  const pct = Number((100 * Math.abs(s)).toPrecision(3));
  return `${s < 0 ? "−" : "+"}${pct} %`;
}
