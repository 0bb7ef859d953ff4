// @ts-check
// Round ticks on the Run view's uPlot panels, by the study figures' rule (studies/ticks.js):
// a linear axis 1, 2 or 5 × 10^k apart, its texts with the decimals of the step ("0.0, 0.5,
// 1.0"; never "0.25" from uPlot's own 2.5 step); a log axis at 1, 2 and 5 × 10^k where a
// third of a decade has room for a label, else at the decades (every n-th when even those are
// crowded). The panel's SVG export (plot-export.js) writes the same ticks, and
// tests/e2e/figure-check.test.mjs checks them there.

import { linearTicks, logTicks, tickTexts } from './studies/ticks.js';
import { formatLogTick } from './format.js';
/** @typedef {import('../vendor/uPlot.esm.js')} uPlot */

/** Least room between ticks along an x axis (px): uPlot's own default `space` for x. */
const X_SPACING_PX = 50;
/** Least room between ticks along a y axis (px): uPlot's own default `space` for y. */
const Y_SPACING_PX = 30;
/** Least room per log-axis label (px), centre to centre: "200", "10⁻⁶" across; a line up. */
const X_LOG_LABEL_PX = 40;
const Y_LOG_LABEL_PX = 18;

/**
 * The ticks of an axis of `lengthPx` pixels over [min, max], with their texts.
 * @param {number} min
 * @param {number} max
 * @param {boolean} log
 * @param {number} lengthPx
 * @param {number} spacingPx least room per tick (px): a linear axis's count, a log axis's labels
 * @returns {{value: number, text: string}[]}
 */
export function panelTicks(min, max, log, lengthPx, spacingPx) {
  if (log) {
    if (!(min > 0 && max > min && Number.isFinite(max))) return [];
    const decades = Math.log10(max / min);
    const perDecadePx = lengthPx / Math.max(decades, 1e-9);
    // The closest labels of 1, 2, 5, 10 are log10(2) of a decade apart.
    let values = logTicks(min, max, (lengthPx * Math.log10(2)) / spacingPx);
    const every = Math.ceil(spacingPx / perDecadePx);
    if (every > 1) values = values.filter((v) => Math.round(Math.log10(v)) % every === 0);
    return values.map((v) => ({ value: v, text: formatLogTick(v) ?? '' }));
  }
  // The finest 1-2-5 step at least spacingPx apart (uPlot's rule for its own steps).
  let count = Math.max(1, lengthPx / spacingPx);
  let values = linearTicks(min, max, count);
  // A 1-2-5 step can leave one tick in a short range (1.6 to 8 at a step of 5): ask for more.
  while (values.length < 2 && count < 12 && max > min) values = linearTicks(min, max, (count = Math.floor(count) + 1));
  const texts = tickTexts(values);
  return values.map((v, i) => ({ value: v, text: texts[i] }));
}

/**
 * The uPlot axis options that draw `panelTicks`: its splits, its texts, no label dropped.
 * @param {boolean} horizontal an x axis (its length the plot's width)
 * @returns {Partial<uPlot.Axis>}
 */
export function roundAxis(horizontal) {
  /** @type {Map<number, string>} */
  let texts = new Map();
  return {
    splits: (u, axisIdx, min, max) => {
      const px = devicePixelRatio || 1;
      const len = (horizontal ? u.bbox.width : u.bbox.height) / px;
      const scale = u.axes[axisIdx].scale ?? (horizontal ? 'x' : 'y');
      const log = u.scales[scale]?.distr === 3;
      const spacing = log ? (horizontal ? X_LOG_LABEL_PX : Y_LOG_LABEL_PX) : horizontal ? X_SPACING_PX : Y_SPACING_PX;
      const ticks = panelTicks(min, max, log, len, spacing);
      texts = new Map(ticks.map((t) => [t.value, t.text]));
      return ticks.map((t) => t.value);
    },
    // The splits are already thinned for room; uPlot's log filter would drop 2 and 5 again.
    filter: (u, splits) => splits,
    values: (u, splits) => splits.map((v) => (v == null ? null : texts.get(v) ?? null)),
  };
}
