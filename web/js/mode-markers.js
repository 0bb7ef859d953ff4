// @ts-check
// uPlot plugin: natural frequencies of the linearised model as labelled vertical lines.

import { modeColor, PINNED_COLOR } from './palette.js';
/** @typedef {import('../vendor/uPlot.esm.js')} uPlot */

/** Height of the label strip above the plotting area (CSS px); plots add it as top padding. */
export const LABEL_STRIP_PX = 26;

/** @typedef {import('./protocol.js').Mode} Mode */

/**
 * A natural-frequency label to place above a plot: its full and short texts, its line's x.
 * @typedef {{text: string, short: string, x: number, color: string, mode?: string}} MarkerLabel
 */
/**
 * A label as placed: its text, its box [x0, x1] (CSS px), its row (0 on top).
 * @typedef {{text: string, x0: number, x1: number, row: number, color: string, mode?: string}} PlacedLabel
 */

/** Rows of labels in the strip above the plotting area. */
export const LABEL_ROWS = 2;
/** Least room between two labels in one row (CSS px). */
export const LABEL_GAP_PX = 6;

/**
 * Places labels so that none overlaps another: each, from left to right, goes in the first row
 * where its text, centred on its line (kept inside the strip), clears the labels already there;
 * if the full text fits nowhere its short form is tried; a label that fits in neither form is
 * left out (the plot's tooltip lists every label then).
 * @param {MarkerLabel[]} labels
 * @param {(text: string) => number} measure text width (CSS px)
 * @param {number} left strip's left edge (CSS px)
 * @param {number} right strip's right edge (CSS px)
 * @param {number} [rows]
 * @param {number} [gap]
 * @returns {{placed: PlacedLabel[], leftOut: MarkerLabel[]}}
 */
export function layoutLabels(labels, measure, left, right, rows = LABEL_ROWS, gap = LABEL_GAP_PX) {
  /** @type {PlacedLabel[]} */
  const placed = [];
  /** @type {MarkerLabel[]} */
  const leftOut = [];
  for (const l of [...labels].sort((a, b) => a.x - b.x)) {
    let done = false;
    for (const text of l.short && l.short !== l.text ? [l.text, l.short] : [l.text]) {
      const w = measure(text);
      if (w > right - left) continue;
      const x0 = Math.min(Math.max(left, l.x - w / 2), right - w);
      const x1 = x0 + w;
      for (let row = 0; row < rows && !done; row++) {
        const clear = placed.every((p) => p.row !== row || x1 + gap <= p.x0 || x0 >= p.x1 + gap);
        if (clear) {
          placed.push({ text, x0, x1, row, color: l.color, ...(l.mode === undefined ? {} : { mode: l.mode }) });
          done = true;
        }
      }
      if (done) break;
    }
    if (!done) leftOut.push(l);
  }
  return { placed, leftOut };
}

/**
 * The labels each plot drew last, and its marker lines (mode name, x in CSS px from the canvas's left).
 * @type {WeakMap<uPlot, {placed: PlacedLabel[], leftOut: string, lines?: {mode: string, x: number}[]}>}
 */
const drawnLabels = new WeakMap();

/**
 * The natural-frequency labels a plot drew last (for tests and the text alternative).
 * @param {uPlot} plot
 */
export function modeLabelsOf(plot) {
  return drawnLabels.get(plot) ?? { placed: [], leftOut: '' };
}

/**
 * @param {() => {modes: Mode[], pinnedModes: Mode[]}} source the modes to draw, read on every redraw
 * @returns {uPlot.Plugin}
 */
export function modeMarkersPlugin(source) {
  return {
    hooks: {
      draw: [
        (u) => {
          const { modes, pinnedModes } = source();
          const ctx = u.ctx;
          const { left, top, width, height } = u.bbox;
          const px = devicePixelRatio || 1;
          ctx.save();
          ctx.beginPath();
          ctx.rect(left, top, width, height);
          ctx.clip();
          /** @type {MarkerLabel[]} */
          const labels = [];
          /** @type {{mode: string, x: number}[]} */
          const lines = [];
          const xMin = u.scales.x.min ?? -Infinity;
          const xMax = u.scales.x.max ?? Infinity;
          /**
           * @param {Mode} mode
           * @param {string} color
           * @param {number[]} dash
           * @param {boolean} labelled
           */
          const draw = (mode, color, dash, labelled) => {
            const f = modeFrequency(mode);
            if (f === undefined || !(f > 0) || f < xMin || f > xMax) return;
            const x = Math.round(u.valToPos(f, 'x', true)) + 0.5;
            ctx.strokeStyle = color;
            ctx.lineWidth = 1.25 * px;
            ctx.setLineDash(dash.map((d) => d * px));
            ctx.beginPath();
            ctx.moveTo(x, top);
            ctx.lineTo(x, top + height);
            ctx.stroke();
            const hz = `${f.toFixed(f < 10 ? 2 : 1)} Hz`;
            if (labelled) {
              labels.push({ x: x / px, color, text: `${mode.name} ${hz}`, short: hz, mode: mode.name });
              lines.push({ mode: mode.name, x: x / px });
            }
          };
          (pinnedModes ?? []).forEach((m) => draw(m, PINNED_COLOR, [2, 3], false));
          (modes ?? []).forEach((m) => draw(m, modeColor(m.name), [6, 3], true));
          ctx.restore();
          // Labels sit in the strip above the plotting area (the plot's top padding), laid out
          // so that they never overlap each other and never cover data.
          ctx.save();
          ctx.setLineDash([]);
          ctx.font = `${11 * px}px system-ui, sans-serif`;
          ctx.textBaseline = 'top';
          ctx.textAlign = 'left';
          const { placed, leftOut } = layoutLabels(labels, (t) => ctx.measureText(t).width / px, left / px, (left + width) / px);
          for (const l of placed) {
            ctx.fillStyle = l.color;
            ctx.fillText(l.text, l.x0 * px, top - LABEL_STRIP_PX * px + (1 + 12 * l.row) * px);
          }
          ctx.restore();
          const shortened = placed.some((p) => !labels.some((l) => l.text === p.text));
          const tip = leftOut.length || shortened ? `Natural frequencies: ${labels.map((l) => l.text).join(', ')}` : '';
          drawnLabels.set(u, { placed, leftOut: leftOut.map((l) => l.text).join(', '), lines });
          if ((u.root.getAttribute('title') ?? '') !== tip) {
            if (tip) u.root.setAttribute('title', tip);
            else u.root.removeAttribute('title');
          }
        },
      ],
    },
  };
}

/**
 * The frequency a marker stands at: the undamped natural frequency.
 * @param {Mode} mode
 */
export function modeFrequency(mode) {
  return mode.natural_frequency_hz;
}
