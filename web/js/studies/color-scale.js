// @ts-check
// The colour scale of the heatmaps (the sweep's speed × damping maps, the Campbell
// spectrograms): viridis, sampled at nine stops and interpolated linearly in sRGB. It is
// perceptually ordered and its luminance rises monotonically from dark violet to light yellow,
// so the order of the cells reads in greyscale and under every colour-vision deficiency, like
// the plots' palette (js/palette.js). Values outside the domain take the end colours; a value
// that is not finite (a cell that failed, a bin with no power) has no colour (null).

/** viridis at 0, 1/8, …, 1 (matplotlib's table, rounded to bytes). */
const STOPS = [
  [68, 1, 84],
  [71, 44, 122],
  [59, 81, 139],
  [44, 113, 142],
  [33, 144, 141],
  [39, 173, 129],
  [92, 200, 99],
  [170, 220, 50],
  [253, 231, 37],
];

/**
 * The colour of t in [0, 1] (clamped).
 * @param {number} t
 * @returns {[number, number, number]}
 */
export function viridis(t) {
  const x = Math.min(1, Math.max(0, t)) * (STOPS.length - 1);
  const i = Math.min(STOPS.length - 2, Math.floor(x));
  const f = x - i;
  const a = STOPS[i];
  const b = STOPS[i + 1];
  /** @param {number} k */
  const mix = (k) => Math.round(a[k] + (b[k] - a[k]) * f);
  return [mix(0), mix(1), mix(2)];
}

/** @param {[number, number, number]} rgb */
export function rgbHex(rgb) {
  return '#' + rgb.map((c) => c.toString(16).padStart(2, '0')).join('');
}

/**
 * The domain of a scale: the smallest and largest finite value, or null when there is none. A
 * constant field gets a domain of width 1 around its value (every cell the middle colour).
 * @param {Iterable<number | null | undefined>} values
 * @param {number} [topSpan] keep only the top `topSpan` of the range (e.g. 60 for the top 60 dB)
 * @returns {[number, number] | null}
 */
export function domainOf(values, topSpan) {
  let lo = Infinity;
  let hi = -Infinity;
  for (const v of values) {
    if (typeof v !== 'number' || !Number.isFinite(v)) continue;
    if (v < lo) lo = v;
    if (v > hi) hi = v;
  }
  if (lo > hi) return null;
  if (topSpan !== undefined && hi - lo > topSpan) lo = hi - topSpan;
  if (lo === hi) return [lo - 0.5, hi + 0.5];
  return [lo, hi];
}

/**
 * Maps values to colours over a domain.
 * @param {[number, number]} domain
 * @returns {(v: number | null | undefined) => [number, number, number] | null}
 */
export function colorScale(domain) {
  const [lo, hi] = domain;
  const span = hi - lo;
  return (v) => (typeof v === 'number' && Number.isFinite(v) ? viridis(span > 0 ? (v - lo) / span : 0.5) : null);
}

/**
 * About `count` round tick values inside [lo, hi] (steps of 1, 2 or 5 × 10^k), for the colour
 * legend.
 * @param {number} lo
 * @param {number} hi
 * @param {number} [count]
 * @returns {number[]}
 */
export function niceTicks(lo, hi, count = 5) {
  if (!(Number.isFinite(lo) && Number.isFinite(hi)) || hi <= lo) return Number.isFinite(lo) ? [lo] : [];
  const raw = (hi - lo) / Math.max(1, count);
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw) ?? 10 * mag;
  const out = [];
  for (let k = Math.ceil(lo / step); k * step <= hi + step * 1e-9; k++) {
    // k * step, not an accumulated sum: 0.1 + 0.2 must print as 0.3.
    out.push(Number((k * step).toPrecision(12)));
  }
  return out;
}
