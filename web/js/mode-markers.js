// @ts-check
// uPlot plugin: natural frequencies of the linearised model as labelled vertical lines.

import { modeColor, PINNED_COLOR } from './palette.js';
import { roundAxis } from './plot-ticks.js';
import { PanelPresence } from './model-panels.js';
import { InView } from './in-view.js';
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
    /** @type {{panel: {id: string, title: string}, el: HTMLElement, plot: uPlot}[]} */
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
    /** @type {Map<string, [number, number]>} locked y ranges per panel id; empty when the axes are free */
    this.lockedY = new Map();
    this.yLocked = false;
    /** Which plots are on screen; `behind` holds those left out of the last update. */
    this.inView = new InView();
    /** @type {Set<Element>} */
    this.behind = new Set();
  }

  /**
   * Starts watching whether the plots are on screen (after a build).
   * @param {{el: HTMLElement}[]} old the plots replaced
   */
  watchPlots(old) {
    for (const it of old) this.inView.forget(it.el);
    this.behind.clear();
    for (const it of this.items) this.inView.watch(it.el);
  }

  /**
   * Whether an update should draw this plot now: always, or with `onlyInView` (a gesture) only
   * when it is on screen; a plot left out is `behind` until it is drawn.
   * @param {HTMLElement} el
   * @param {boolean} onlyInView
   */
  drawsNow(el, onlyInView) {
    if (onlyInView && !this.inView.has(el)) {
      this.behind.add(el);
      return false;
    }
    this.behind.delete(el);
    return true;
  }

  /** Whether a plot left out of the last update is on screen now. */
  behindInView() {
    for (const el of this.behind) if (this.inView.has(el)) return true;
    return false;
  }

  /** Whether any plot was left out of the last update. */
  anyBehind() {
    return this.behind.size > 0;
  }

  /**
   * Makes a plot's y-axis follow the lock: a locked axis keeps its range across runs.
   * @param {string} id the panel's id
   * @param {uPlot} plot
   */
  lockable(id, plot) {
    const auto = plot.scales.y.range;
    if (typeof auto === 'function') plot.scales.y.range = (u, min, max, key) => this.lockedY.get(id) ?? auto(u, min, max, key);
  }

  /**
   * Locks every plot's y-axis at its current range (true), or frees them (false).
   * @param {boolean} locked
   */
  setYLock(locked) {
    this.yLocked = locked;
    this.lockedY.clear();
    for (const it of this.items) {
      const { min, max } = it.plot.scales.y;
      if (locked && typeof min === 'number' && typeof max === 'number' && max > min) this.lockedY.set(it.panel.id, [min, max]);
      if (!locked && it.plot.data[0].length > 0) it.plot.setData(it.plot.data);
    }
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
        { label: 'frequency (Hz)', labelSize: 16, size: 34, ...roundAxis(true) },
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
