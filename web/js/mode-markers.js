// @ts-check
// uPlot plugin: natural frequencies of the linearised model as labelled vertical lines.

import { modeColor, PINNED_COLOR } from './palette.js';
import { formatLogTick } from './format.js';
import { PanelPresence } from './model-panels.js';
/** @typedef {import('../vendor/uPlot.esm.js')} uPlot */

/** Height of the label strip above the plotting area (CSS px); plots add it as top padding. */
export const LABEL_STRIP_PX = 26;

/** @typedef {import('./protocol.js').Mode} Mode */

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
          /** @type {{x: number, color: string, row: number, text: string}[]} */
          const labels = [];
          const xMin = u.scales.x.min ?? -Infinity;
          const xMax = u.scales.x.max ?? Infinity;
          /**
           * @param {Mode} mode
           * @param {string} color
           * @param {number[]} dash
           * @param {number | null} labelRow
           */
          const draw = (mode, color, dash, labelRow) => {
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
            if (labelRow !== null) labels.push({ x, color, row: labelRow, text: `${mode.name} ${f.toFixed(f < 10 ? 2 : 1)} Hz` });
          };
          (pinnedModes ?? []).forEach((m) => draw(m, PINNED_COLOR, [2, 3], null));
          (modes ?? []).forEach((m, i) => draw(m, modeColor(m.name), [6, 3], i % 2));
          ctx.restore();
          // Labels sit in the strip above the plotting area (the plot's top padding), in two
          // staggered rows so that neighbouring modes do not collide; they never cover data.
          ctx.save();
          ctx.setLineDash([]);
          ctx.font = `${11 * px}px system-ui, sans-serif`;
          ctx.textBaseline = 'top';
          for (const l of labels) {
            const w = ctx.measureText(l.text).width;
            const tx = Math.min(Math.max(left, l.x - w / 2), left + width - w);
            ctx.fillStyle = l.color;
            ctx.fillText(l.text, tx, top - LABEL_STRIP_PX * px + (1 + 12 * l.row) * px);
          }
          ctx.restore();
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

/**
 * x range of a log frequency axis: the data's own span. uPlot would round a log range out to whole
 * decades, which stretches a spectrum ending at 500 Hz (or a response ending at 200 Hz) to 1 kHz.
 * @param {uPlot} u
 * @param {number} min
 * @param {number} max
 * @returns {uPlot.Range.MinMax}
 */
export function dataRange(u, min, max) {
  return min > 0 && max > min ? [min, max] : [0.1, 1000];
}

/**
 * Base of the panel groups on a frequency axis (spectra, transmissibility): holds the current
 * and pinned runs' modes, redraws the markers only when they change, and marks the group stale.
 */
export class ModeMarkedPanels {
  /** @param {HTMLElement} grid */
  constructor(grid) {
    this.grid = grid;
    /** @type {{el: HTMLElement, plot: uPlot}[]} */
    this.items = [];
    /** @type {Mode[]} */
    this.modes = [];
    /** @type {Mode[]} */
    this.pinnedModes = [];
    /** @type {string | null} */
    this.markersKey = null;
    this.withPinned = false;
    /** What the shown run's model has. */
    this.presence = new PanelPresence();
  }

  /** Empties every plot: what they showed belongs to another model than the run now shown. */
  clear() {
    for (const { plot } of this.items) plot.setData(emptyData(plot));
  }

  /** The uPlot plugin that draws this group's markers. */
  markersPlugin() {
    return modeMarkersPlugin(() => ({ modes: this.modes, pinnedModes: this.withPinned ? this.pinnedModes : [] }));
  }

  /**
   * uPlot options of a panel on a log frequency axis with the mode markers; each group brings
   * its own title, height, series and y scale and axis.
   * @param {HTMLElement} el
   * @param {{title: string, height: number, series: uPlot.Series[], yScale: uPlot.Scale, yAxis: uPlot.Axis}} parts
   * @returns {uPlot.Options}
   */
  frequencyPlotOptions(el, { title, height, series, yScale, yAxis }) {
    return {
      title,
      width: Math.max(200, el.clientWidth || 300),
      height,
      pxAlign: false,
      padding: [LABEL_STRIP_PX + 4, 20, 0, 0],
      cursor: { drag: { x: true, y: false, setScale: true } },
      scales: { x: { time: false, distr: 3, log: 10, range: dataRange }, y: yScale },
      axes: [
        { label: 'frequency (Hz)', labelSize: 16, size: 34, values: (u, splits) => splits.map((v) => (v == null ? null : formatLogTick(v))) },
        yAxis,
      ],
      legend: { live: true },
      series,
      plugins: [this.markersPlugin()],
    };
  }

  /**
   * @param {Mode[] | null | undefined} modes
   * @param {Mode[] | null | undefined} pinnedModes
   */
  setModes(modes, pinnedModes) {
    const key = JSON.stringify([markerKey(modes), markerKey(pinnedModes)]);
    this.modes = modes ?? [];
    this.pinnedModes = pinnedModes ?? [];
    // Runs sent while dragging usually keep the natural frequencies: skip redrawing then.
    if (key === this.markersKey) return;
    this.markersKey = key;
    for (const { plot } of this.items) plot.redraw(false, false);
  }

  /**
   * Marks the shown curves as belonging to an earlier run while a new one computes.
   * @param {boolean} stale
   */
  setStale(stale) {
    this.grid.classList.toggle('stale', stale);
  }
}

/**
 * Data of no points for every series of `plot`.
 * @param {uPlot} plot
 * @returns {uPlot.AlignedData}
 */
export function emptyData(plot) {
  return /** @type {uPlot.AlignedData} */ (/** @type {unknown} */ (plot.series.map(() => [])));
}

/** @param {Mode[] | null | undefined} modes */
function markerKey(modes) {
  return (modes ?? []).map((m) => [m.name, modeFrequency(m)]);
}
