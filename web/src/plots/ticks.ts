/**
 * Numbers on the plots: tick labels formatted for their range (every label
 * distinct, short, engineering notation for large and tiny values) and the
 * values the legend shows under the cursor.
 */

/** A tick value with `decimals` digits after the point, in engineering notation when `exp` is not 0. */
function tickText(v: number, decimals: number, exp: number): string {
  if (v === 0) return "0";
  const m = v / 10 ** exp;
  let text = m.toFixed(decimals);
  if (/^-0(\.0*)?$/.test(text)) text = text.slice(1); // no "-0"
  return exp === 0 ? text : `${text}e${exp}`;
}

/**
 * Labels for tick values `splits` (ascending, evenly spaced as uPlot makes
 * them): as many decimals as the spacing needs and no more, so that every
 * label differs ("10.0002", "10.0004" on a small range); above 10^5 or below
 * 10^-3 in engineering notation ("250e3", "1.5e6", "20e-6"), so a label stays
 * short. Never "-0".
 */
export function formatTicks(splits: number[]): string[] {
  const finite = splits.filter((v) => Number.isFinite(v));
  if (finite.length === 0) return splits.map(() => "");
  const big = Math.max(...finite.map(Math.abs));
  let step = Infinity;
  for (let k = 1; k < finite.length; k++) {
    const d = Math.abs(finite[k]! - finite[k - 1]!);
    if (d > 0) step = Math.min(step, d);
  }
  if (!Number.isFinite(step)) step = big > 0 ? big : 1;
  // Engineering notation when the numbers are large or tiny; the exponent is a multiple of 3.
  const exp = big >= 1e5 || (big > 0 && big < 1e-3) ? 3 * Math.floor(Math.log10(big) / 3) : 0;
  const scaled = step / 10 ** exp;
  let decimals = Math.max(0, Math.min(12, Math.ceil(-Math.log10(scaled) - 1e-9)));
  // More digits while a label misstates its tick (0.25 is not "0.3") or two labels are alike.
  const exact = (labels: string[]) => labels.every((l, k) => {
    const v = splits[k]!;
    return !Number.isFinite(v) || Math.abs(Number(l.replace(/e(-?\d+)$/, "")) * 10 ** exp - v) <= 1e-6 * step;
  });
  for (;;) {
    const labels = splits.map((v) => (Number.isFinite(v) ? tickText(v, decimals, exp) : ""));
    if ((new Set(labels).size === labels.length && exact(labels)) || decimals >= 12) return labels;
    decimals++;
  }
}

/** A value under the cursor (the legend): four significant digits, plain or in engineering notation. */
export function formatValue(v: number | null | undefined): string {
  if (v === null || v === undefined || !Number.isFinite(v)) return "—";
  const a = Math.abs(v);
  if (a !== 0 && (a >= 1e5 || a < 1e-3)) {
    const exp = 3 * Math.floor(Math.log10(a) / 3);
    return `${Number((v / 10 ** exp).toPrecision(4))}e${exp}`;
  }
  return String(Number(v.toPrecision(4)));
}

/** Width (CSS pixels) of a y axis whose labels are `values`. */
export function axisWidth(values: string[] | null): number {
  const longest = Math.max(3, ...(values ?? []).map((v) => v.length));
  return Math.ceil(longest * 7.2 + 18);
}
