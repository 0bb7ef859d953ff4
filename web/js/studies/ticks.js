// @ts-check
// The ticks of every study figure, on screen and in its SVG/PNG: round values only (1, 2 or 5
// × 10^k apart on a linear axis; 1, 2 and 5 × 10^k on a log axis, or the decades alone when
// those are too many), written with no more decimals than the step needs ("0.25" never comes
// from a 0.2 step, "200" never as "200.0"). One function per job so that the live uPlot plots
// and the exported SVG agree tick for tick, and the figure check can verify them.

import { niceTicks } from './color-scale.js';

/**
 * About `count` round ticks in [lo, hi] (linear axis): color-scale.js's 1-2-5 rule.
 * @param {number} lo
 * @param {number} hi
 * @param {number} [count]
 */
export function linearTicks(lo, hi, count = 5) {
  return niceTicks(lo, hi, Math.max(1, count));
}

/**
 * Ticks of a log axis in [lo, hi] (lo > 0): 1, 2, 5 × 10^k, or only the decades when the
 * range spans more than `maxDecadesWith125` decades.
 * @param {number} lo
 * @param {number} hi
 * @param {number} [maxDecadesWith125]
 */
export function logTicks(lo, hi, maxDecadesWith125 = 2.5) {
  if (!(lo > 0 && hi > lo && Number.isFinite(hi))) return [];
  const mults = Math.log10(hi / lo) > maxDecadesWith125 ? [1] : [1, 2, 5];
  /** @type {number[]} */
  const out = [];
  for (let k = Math.floor(Math.log10(lo)) - 1; k <= Math.ceil(Math.log10(hi)); k++) {
    for (const m of mults) {
      const v = Number((m * 10 ** k).toPrecision(12));
      if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) out.push(v);
    }
  }
  return out;
}

/**
 * The texts of a list of ticks: as many decimals as the finest tick needs, no exponent from
 * 1e-4 to 1e6 ("0.0005", "1000"), the minus sign as U+2212.
 * @param {number[]} ticks
 * @returns {string[]}
 */
export function tickTexts(ticks) {
  const dec = Math.max(0, ...ticks.map(decimalsOf));
  return ticks.map((v) => {
    const a = Math.abs(v);
    const s = a !== 0 && (a < 1e-4 || a >= 1e6) ? v.toExponential(Math.max(0, Math.min(3, decimalsOf(v / 10 ** Math.floor(Math.log10(a)))))) : v.toFixed(Math.min(dec, 12));
    return s.replace(/^-/, '−');
  });
}

/**
 * The decimals a round value needs (0.25 → 2, 200 → 0).
 * @param {number} v
 */
function decimalsOf(v) {
  if (!Number.isFinite(v) || v === 0) return 0;
  for (let d = 0; d <= 12; d++) if (Math.abs(Number(v.toFixed(d)) - v) <= Math.abs(v) * 1e-9) return d;
  return 12;
}

/**
 * Whether a list of tick values is round: on a linear axis every value a whole multiple of one
 * step of 1, 2 or 5 × 10^k; on a log axis every value 1, 2 or 5 × 10^k. (The figure check.)
 * @param {number[]} ticks
 * @param {boolean} log
 */
export function ticksAreRound(ticks, log) {
  /** @param {number} x */
  const is125 = (x) => {
    if (!(x > 0)) return false;
    const m = x / 10 ** Math.floor(Math.log10(x) + 1e-9);
    return [1, 2, 5, 10].some((r) => Math.abs(m - r) < 1e-6);
  };
  if (log) return ticks.every(is125);
  if (ticks.length < 2) return true;
  const step = ticks[1] - ticks[0];
  if (!is125(step)) return false;
  return ticks.every((v, i) => Math.abs(v - ticks[0] - i * step) <= step * 1e-6 && Math.abs(v / step - Math.round(v / step)) < 1e-6);
}
