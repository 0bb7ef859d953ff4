// @ts-check
// Colours shared by the plots, the schematic and the legend (kept in step with style.css).
//
// The plot colours are chosen for colour-blind readers by luminance, not by hue alone: every two
// curves drawn in one plot, and run A against run B, differ by at least 3:1 in WCAG contrast
// (relative luminance), so they stay apart in greyscale and under every colour-vision deficiency.
// The hues are from Paul Tol's and Okabe & Ito's colour-blind-safe sets (Tol's dark blue for
// the run, Okabe–Ito blue and orange for the other phases). No palette can keep four colours
// 3:1 apart from each other (it would need a luminance range of 27:1, white to black is 21:1),
// so a plot draws at most MAX_DRAWN_TOGETHER curves of one run, and with a pinned run A only
// its first signal, for A and B (the others stay in the legend, hidden; a click shows them).
// web/tests/palette.test.mjs computes the contrast of every pair that `plotColors` hands out.

/** Most curves of one run a plot draws at once (see above). */
export const MAX_DRAWN_TOGETHER = 3;

/** The run shown (B) in a plot of one curve: Tol's dark blue. */
const RUN_COLOR = '#004488';
/**
 * The curves of a plot of several signals: black, a darkened Okabe–Ito blue, Okabe–Ito orange
 * (relative luminance 0, 0.104, 0.416: each pair ≥ 3:1).
 */
const MULTI_COLORS = ['#000000', '#005f95', '#e69f00'];
/** The pinned run A: mid grey, dashed (3.2:1 against the run's dark blue and 3.0:1 against white). */
export const PINNED_COLOR = '#949494';
export const PINNED_DASH = [5, 3];

/**
 * The colours of a plot's curves: `current[i]` for signal i of the run shown, `pinned` for run
 * A's curve. With A, a plot of several signals draws only the first signal of each run.
 * @param {number} signals how many signals the plot has
 * @returns {{current: string[], pinned: string}}
 */
export function plotColors(signals) {
  const n = Math.max(1, signals);
  if (n === 1) return { current: [RUN_COLOR], pinned: PINNED_COLOR };
  return { current: Array.from({ length: n }, (_, i) => MULTI_COLORS[i % MULTI_COLORS.length]), pinned: PINNED_COLOR };
}

/**
 * Which curves of a plot are drawn (the others stay hidden in its legend): at most
 * MAX_DRAWN_TOGETHER signals of the run shown; with a pinned run A, signal 0 of each run only.
 * @param {number} signals
 * @param {boolean} withPinned
 * @returns {{current: boolean[], pinned: boolean[]}}
 */
export function drawnCurves(signals, withPinned) {
  const current = Array.from({ length: signals }, (_, i) => (withPinned ? i === 0 : i < MAX_DRAWN_TOGETHER));
  const pinned = Array.from({ length: withPinned ? signals : 0 }, (_, i) => i === 0);
  return { current, pinned };
}

/**
 * Natural-frequency markers: Okabe–Ito vermillion, bluish green and reddish purple, darkened so
 * that their labels read at ≥ 4.5:1 on white (WCAG AA for text). They are labelled lines, told
 * apart by their labels, not curves of a run.
 * @type {Record<string, string>}
 */
export const MODE_COLORS = {
  body: '#c25200',
  'wheel hop': '#00855f',
  'rotor–stator': '#a8437f',
};

/** @param {string} name a mode's name */
export function modeColor(name) {
  return MODE_COLORS[name] ?? MODE_COLORS[String(name).replace('-', '–')] ?? '#555555';
}

/**
 * CSS class of a mode's swatch: "wheel hop" → "mode-wheel-hop".
 * @param {string} name
 */
export function modeClass(name) {
  return 'mode-' + String(name).toLowerCase().replace(/[^a-z]+/g, '-');
}

/**
 * WCAG 2 relative luminance of an sRGB colour "#rrggbb".
 * @param {string} hex
 */
export function relativeLuminance(hex) {
  const m = /^#([0-9a-f]{6})$/i.exec(hex);
  if (!m) throw new Error(`not a #rrggbb colour: ${hex}`);
  const n = parseInt(m[1], 16);
  const lin = (/** @type {number} */ c) => {
    const s = c / 255;
    return s <= 0.04045 ? s / 12.92 : ((s + 0.055) / 1.055) ** 2.4;
  };
  return 0.2126 * lin(n >> 16) + 0.7152 * lin((n >> 8) & 255) + 0.0722 * lin(n & 255);
}

/**
 * WCAG 2 contrast ratio of two colours, 1 to 21.
 * @param {string} a
 * @param {string} b
 */
export function contrastRatio(a, b) {
  const la = relativeLuminance(a) + 0.05;
  const lb = relativeLuminance(b) + 0.05;
  return Math.max(la, lb) / Math.min(la, lb);
}
