// @ts-check
// Time-history panels: one uPlot per quantity, a shared cursor, zoom applied to all of them,
// the current run (B) in colour and the pinned run (A) in grey dashes.
//
// A panel never shows a blank or half-drawn run while a new one streams in: the last complete
// run stays drawn, and the new run's samples replace it from the start as they arrive (a
// composite of the two on the same time grid). The y-axes can be locked, so that a smaller
// amplitude looks smaller. A panel whose signal is a fast periodic waveform (the phase currents)
// opens on its last few periods, where the waveform can be read; the full run is a solid band.
// A plot's data are in the display unit its axis names (units.js: mm for metres), so that its
// tooltips, ticks and exports (CSV, SVG) all read the same numbers.

import uPlot from '../vendor/uPlot.esm.js';
import { formatValue, seriesLabel, rmsFrom, describeRms } from './format.js';
import { displayUnit, scaleColumn } from './units.js';
import { plotColors, drawnCurves, PINNED_DASH } from './palette.js';
import { PanelGroupBase } from './panel-group-base.js';
import { periodicPeriod } from './waveform.js';
import { roundAxis } from './plot-ticks.js';

/** @typedef {import('./protocol.js').PanelGroup} PanelGroup */
/** @typedef {import('./protocol.js').SignalInfo} SignalInfo */
/** @typedef {import('./run-buffer.js').RunBuffer} RunBuffer */
/**
 * A panel; `note` says when it opens on a few periods, `described` is what its text
 * alternative describes.
 * @typedef {{panel: PanelGroup, el: HTMLElement, plot: uPlot, note: HTMLElement, described: string | null}} Item
 */
/** @typedef {(u: uPlot, v: number | null) => string} ValueFormat */
/** @typedef {[number, number]} Range */

const TIME_SIGNAL = 'time_s';
/** Colour of a marked instant (a run's failure), apart from every series colour. */
const EVENT_COLOR = '#b00020';
const PLOT_HEIGHT = 170;
const SYNC_KEY = 'hddas-time';
/** Periods a fast periodic panel opens on. */
export const WINDOW_PERIODS = 4;

/**
 * The time histories; a panel the shown run's model has not (`hello.panels.models[model].time`)
 * is hidden with a note.
 * @extends {PanelGroupBase<Item>}
 */
export class TimePanels extends PanelGroupBase {
  /**
   * @param {HTMLElement} grid container
   * @param {SignalInfo[]} signals `hello.signals`
   * @param {PanelGroup[]} groups `hello.panels.time`: the panels in page order
   */
  constructor(grid, signals, groups) {
    super(grid, 'time', PLOT_HEIGHT);
    this.meta = new Map(signals.map((s) => [s.name, s]));
    this.panels = groups
      .map((p) => ({ ...p, signals: p.signals.filter((s) => this.meta.has(s)) }))
      .filter((p) => p.signals.length > 0);
    /** @type {number | null} the x range while a run streams in */
    this.streamingDurationS = null;
    this.zoomSyncing = false;
    /** @type {{timeS: number, label: string} | null} an instant marked on every panel (a run's failure) */
    this.event = null;
    /** @type {Map<string, {range: Range, periodS: number}>} the default x window of a fast periodic panel */
    this.windows = new Map();
    /** @type {number | null} the run whose periods set the windows */
    this.windowRunId = null;
    /** @type {Map<string, Float64Array>} reused buffers of the composite frames */
    this.scratch = new Map();
    /**
     * The columns in display units, per curve: `of` the run column they scale (its buffer) and
     * how many of its samples are done, so that a run's samples are each scaled once, as they
     * arrive; `out` the reused buffer.
     * @type {Map<string, {of: ArrayBufferLike | null, done: number, out: Float64Array | (number | null)[]}>}
     */
    this.shown = new Map();
    this.build(false);
  }

  /** @override */
  buildItems() {
    return this.panels.map((p) => this.buildPanel(p));
  }

  /**
   * The display unit of a signal (units.js).
   * @param {string} name
   */
  unitOf(name) {
    return displayUnit(name);
  }

  /**
   * A column in its signal's display unit. A run's own column (a prefix of its buffer, which
   * only grows) is scaled once per sample, as the samples arrive, into a buffer of the run's
   * length; anything else (a composite frame, an interpolated run A) is scaled whole into a
   * reused buffer. Measured (scaleColumn in Chromium, 50 repeats on a loaded 2-core machine):
   * the six length signals of a default run, 10⁴ samples each, take 0.1–0.2 ms to scale whole.
   * @param {string} key which curve (`b:<name>` this run, `a:<name>` run A)
   * @param {string} name the signal
   * @param {Float64Array | (number | null)[]} col SI values
   * @param {boolean} runColumn `col` is a run's column (`RunBuffer.column`, a prefix of its buffer)
   * @returns {Float64Array | (number | null)[]}
   */
  inDisplay(key, name, col, runColumn) {
    const factor = this.unitOf(name).factor;
    if (factor === 1) return col;
    const last = this.shown.get(key);
    if (runColumn && col instanceof Float64Array) {
      const full = col.buffer.byteLength / Float64Array.BYTES_PER_ELEMENT;
      const reuse = last && last.of === col.buffer && last.out instanceof Float64Array && last.done <= col.length;
      const out = reuse && last.out instanceof Float64Array ? last.out : new Float64Array(full);
      for (let i = reuse && last ? last.done : 0; i < col.length; i++) out[i] = col[i] * factor;
      this.shown.set(key, { of: col.buffer, done: col.length, out });
      return out.subarray(0, col.length);
    }
    const out = /** @type {Float64Array | (number | null)[]} */ (scaleColumn(col, factor, last?.of === null ? last.out : undefined));
    this.shown.set(key, { of: null, done: 0, out });
    return out;
  }

  /**
   * @param {PanelGroup} panel
   * @returns {Item}
   */
  buildPanel(panel) {
    const el = document.createElement('div');
    el.className = 'panel';
    el.dataset.testid = `time-${panel.id}`;
    el.id = `time-${panel.id}`;
    el.setAttribute('role', 'group');
    el.setAttribute('aria-label', panel.title);
    this.grid.appendChild(el);
    const disp = this.unitOf(panel.signals[0]);
    /** @type {ValueFormat} */
    const valueFmt = (u, v) => (v == null ? '—' : formatValue(v));
    /** @type {uPlot.Series[]} */
    const series = [{ label: 't (s)', value: (u, v) => (v == null ? '—' : v.toFixed(3)) }];
    const colors = plotColors(panel.signals.length);
    const drawn = drawnCurves(panel.signals.length, this.withPinned);
    const label = (/** @type {string} */ name, /** @type {string} */ run) => seriesLabel(this.meta.get(name), name, run);
    panel.signals.forEach((name, i) => {
      series.push({
        label: label(name, this.withPinned ? 'this run' : ''),
        stroke: colors.current[i],
        // 1 px: at a device pixel ratio of 1 the browser strokes it as a hairline, far cheaper
        // to rasterise than a wider line through thousands of points.
        width: 1,
        value: valueFmt,
        points: { show: false },
        show: drawn.current[i],
        // Whole-pixel x positions let uPlot merge the samples that fall in one pixel column
        // into their min and max (it decimates only then): a 10 s run is ~20 samples a pixel.
        pxAlign: 1,
      });
    });
    if (this.withPinned) {
      panel.signals.forEach((name, i) => {
        series.push({
          label: label(name, 'run A'),
          stroke: colors.pinned,
          dash: PINNED_DASH,
          width: 1,
          value: valueFmt,
          points: { show: false },
          show: drawn.pinned[i],
          pxAlign: 1,
        });
      });
    }
    /** @type {uPlot.Options} */
    const opts = {
      title: panel.title,
      width: Math.max(200, el.clientWidth || 400),
      height: PLOT_HEIGHT,
      pxAlign: false,
      cursor: { sync: { key: SYNC_KEY }, drag: { x: true, y: false, setScale: true } },
      scales: {
        x: {
          time: false,
          range: (u, min, max) => this.xRange(panel.id, u, min, max),
        },
      },
      axes: [
        // Round 1-2-5 ticks (plot-ticks.js), as the study figures have.
        { label: 'time (s)', labelSize: 16, size: 34, ...roundAxis(true) },
        { label: disp.unit, labelSize: 16, size: 58, ...roundAxis(false) },
      ],
      legend: { live: true },
      series,
      hooks: {
        setSelect: [(u) => this.propagateZoom(u)],
        draw: [(u) => this.drawEvent(u)],
      },
    };
    /** @type {uPlot.AlignedData} */
    const empty = [[], ...series.slice(1).map(() => [])];
    const plot = new uPlot(opts, empty, el);
    this.lockable(panel.id, plot);
    plot.ctx.canvas.setAttribute('role', 'img');
    plot.ctx.canvas.setAttribute('aria-label', `${panel.title}: no run yet.`);
    const note = document.createElement('p');
    note.className = 'hint window-note';
    note.dataset.testid = `window-note-${panel.id}`;
    note.hidden = true;
    el.appendChild(note);
    return { panel, el, plot, note, described: null };
  }

  /**
   * x range of a panel: the whole run while one streams in; when uPlot ranges on the data (a
   * new run, a double-click), a periodic panel's default window, else the data's; a zoom's
   * range as asked (uPlot passes a zoom through here too).
   * @param {string} id
   * @param {uPlot} u
   * @param {number} min
   * @param {number} max
   * @returns {Range}
   */
  xRange(id, u, min, max) {
    if (this.streamingDurationS) return [0, this.streamingDurationS];
    const x = u.data[0];
    const wholeData = x.length > 0 && min === x[0] && max === x[x.length - 1];
    return (wholeData && this.windows.get(id)?.range) || [min, max];
  }

  /**
   * Marks an instant on every panel, e.g. the time of rotor–stator contact; null removes it.
   * @param {{timeS: number, label: string} | null} event
   */
  setEvent(event) {
    const same = JSON.stringify(event) === JSON.stringify(this.event);
    this.event = event;
    if (!same) for (const { plot } of this.items) plot.redraw(false, false);
  }

  /** @param {uPlot} u */
  drawEvent(u) {
    const e = this.event;
    if (!e || !Number.isFinite(e.timeS)) return;
    const x = u.valToPos(e.timeS, 'x', true);
    if (!(x >= u.bbox.left && x <= u.bbox.left + u.bbox.width)) return;
    const ctx = u.ctx;
    ctx.save();
    ctx.strokeStyle = EVENT_COLOR;
    ctx.fillStyle = EVENT_COLOR;
    ctx.lineWidth = 2 * uPlot.pxRatio;
    ctx.setLineDash([6 * uPlot.pxRatio, 3 * uPlot.pxRatio]);
    ctx.beginPath();
    ctx.moveTo(x, u.bbox.top);
    ctx.lineTo(x, u.bbox.top + u.bbox.height);
    ctx.stroke();
    ctx.font = `${12 * uPlot.pxRatio}px sans-serif`;
    const text = e.label;
    const w = ctx.measureText(text).width;
    const tx = x + 4 * uPlot.pxRatio + w > u.bbox.left + u.bbox.width ? x - 4 * uPlot.pxRatio - w : x + 4 * uPlot.pxRatio;
    ctx.fillText(text, tx, u.bbox.top + 14 * uPlot.pxRatio);
    ctx.restore();
  }

  /**
   * Drag-zoom on one panel zooms all of them to the same time window.
   * @param {uPlot} source
   */
  propagateZoom(source) {
    if (this.zoomSyncing || source.select.width <= 0) return;
    const min = source.posToVal(source.select.left, 'x');
    const max = source.posToVal(source.select.left + source.select.width, 'x');
    this.zoomSyncing = true;
    try {
      for (const { plot } of this.items) if (plot !== source) plot.setScale('x', { min, max });
    } finally {
      this.zoomSyncing = false;
    }
  }

  /**
   * Redraws every panel. A run still streaming in is drawn over `underlay` (the last complete
   * run) when both are on the same time grid: the new samples from the start, the complete
   * run's after them, so that no frame is blank or half-drawn. Without an underlay the filled
   * part is drawn (the first run, or a failed run's curves up to its failure).
   * @param {RunBuffer | null} current
   * @param {RunBuffer | null} pinned
   * @param {RunBuffer | null} [underlay] a complete run to draw under a streaming `current`
   * @param {boolean} [onlyInView] redraw only the panels on screen (during a gesture); the
   *   others are `behind` until an update that draws them
   */
  update(current, pinned, underlay = null, onlyInView = false) {
    if (!current) return;
    const streaming = current.result === null;
    const base = streaming && underlay && underlay !== current && sameGrid(underlay, current) ? underlay : null;
    this.streamingDurationS = streaming && !base ? current.durationS : null;
    const shown = base ?? current;
    const x = shown.column(TIME_SIGNAL) ?? syntheticTime(shown);
    const n = x.length;
    if (!streaming && this.windowRunId !== current.id) this.chooseWindows(current);
    // The labels follow what is drawn: a complete run, or a run drawn as far as it came (the
    // first one, a failed one); a run streaming over the one before keeps that one's.
    const drawnKey = streaming ? (base ? null : `${current.id}:${current.received}`) : String(current.id);
    for (const item of this.items) {
      const { panel, plot } = item;
      if (!this.drawsNow(item.el, onlyInView)) continue;
      /** @type {[Float64Array, ...(Float64Array | (number | null)[])[]]} */
      const data = [x];
      for (const name of panel.signals) {
        const own = !base ? current.column(name) : null;
        data.push(this.inDisplay(`b:${name}`, name, base ? this.composite(name, current, base) : own ?? new Float64Array(n), own !== null));
      }
      if (this.withPinned) {
        for (const name of panel.signals) {
          const a = pinned ? alignPinned(pinned, name, n, shown.sampleRateHz) : nulls(n);
          // A view of A's own column when the rates agree (alignPinned), else a new array.
          data.push(this.inDisplay(`a:${name}`, name, a, !!pinned && a instanceof Float64Array && a.buffer === pinned.column(name)?.buffer));
        }
      }
      plot.setData(data);
      if (drawnKey !== null && item.described !== drawnKey) {
        item.described = drawnKey;
        this.describePlot(item, current, pinned, streaming);
      }
    }
  }

  /**
   * The samples of `name`: `current`'s as far as they came, `base`'s after them.
   * @param {string} name
   * @param {RunBuffer} current
   * @param {RunBuffer} base
   */
  composite(name, current, base) {
    const full = base.column(name);
    const fresh = current.column(name);
    if (!full) return fresh ?? new Float64Array(0);
    let out = this.scratch.get(name);
    if (!out || out.length !== full.length) this.scratch.set(name, (out = new Float64Array(full.length)));
    out.set(full);
    if (fresh) out.set(fresh.subarray(0, Math.min(fresh.length, out.length)));
    return out;
  }

  /**
   * Opens each panel whose signal is a fast periodic waveform on its last WINDOW_PERIODS periods.
   * @param {RunBuffer} run a complete run
   */
  chooseWindows(run) {
    this.windowRunId = run.id;
    this.windows.clear();
    const t = run.column(TIME_SIGNAL) ?? syntheticTime(run);
    for (const { panel, plot, note } of this.items) {
      const col = run.column(panel.signals[0]);
      const period = col ? periodicPeriod(col, run.sampleRateHz) : null;
      const widthPx = Math.max(200, plot.bbox.width / (uPlot.pxRatio || 1) || plot.width);
      const runS = t.length > 1 ? t[t.length - 1] - t[0] : 0;
      // The waveform is unreadable when more than one period falls on each 4 px of the plot.
      const dense = period !== null && runS / period > widthPx / 4;
      note.hidden = !dense;
      if (!dense || period === null) continue;
      const end = t[t.length - 1];
      const start = Math.max(t[0], end - WINDOW_PERIODS * period);
      this.windows.set(panel.id, { range: [start, end], periodS: period });
      note.textContent =
        `Opens on the last ${WINDOW_PERIODS} periods (${formatValue(period * 1e3, 3)} ms each) of ${Math.round(runS / period)}: ` +
        'zoom on any time panel to see another part, double-click to come back here.';
    }
  }

  /**
   * A plot's text alternative: what it shows and the RMS of each drawn curve.
   * @param {Item} item
   * @param {RunBuffer} run
   * @param {RunBuffer | null} pinned
   * @param {boolean} partial the run is drawn as far as it came
   */
  describePlot({ panel, plot }, run, pinned, partial) {
    const fromS = transientOf(run);
    const drawn = drawnCurves(panel.signals.length, this.withPinned);
    /** @type {string[]} */
    const parts = [];
    panel.signals.forEach((name, i) => {
      if (!drawn.current[i]) return;
      const label = this.meta.get(name)?.label ?? name;
      parts.push(`${label}: ${describeRms(rmsFrom(run.column(name), Math.round(fromS * run.sampleRateHz)), this.unitOf(name))}`);
      if (pinned && drawn.pinned[i]) {
        const a = rmsFrom(pinned.column(name), Math.round(transientOf(pinned) * pinned.sampleRateHz));
        parts.push(`run A: ${describeRms(a, this.unitOf(name))}`);
      }
    });
    const window = this.windows.get(panel.id);
    const span = window ? `, showing ${window.range[0].toFixed(3)} to ${window.range[1].toFixed(3)} s` : '';
    const upTo = partial ? ` This run up to t = ${((run.received - 1) / run.sampleRateHz).toFixed(3)} s only.` : '';
    const text = `${panel.title} over time${span}.${upTo} ${parts.join('; ')} (RMS after the ${formatValue(fromS)} s start-up).`;
    plot.ctx.canvas.setAttribute('aria-label', text);
  }

  /**
   * With the marked instant and the x range.
   * @override
   * @param {Item} item
   * @returns {import('./state.js').PlotDescription}
   */
  describeItem(item) {
    const { plot } = item;
    return { ...super.describeItem(item), event: this.event, xRange: [plot.scales.x.min ?? NaN, plot.scales.x.max ?? NaN] };
  }
}

/**
 * Whether two runs sample the same time grid (then one's samples can stand in for the other's).
 * @param {RunBuffer} a
 * @param {RunBuffer} b
 */
function sameGrid(a, b) {
  return a.sampleRateHz === b.sampleRateHz && a.totalSamples === b.totalSamples && a.received === a.totalSamples;
}

/**
 * The start-up transient the indices leave out (s), from the run's spec; 0 when it has none.
 * @param {RunBuffer} run
 */
function transientOf(run) {
  const t = run.spec?.transient_s;
  return typeof t === 'number' && t > 0 && t < run.durationS ? t : 0;
}

/** @param {RunBuffer} run */
function syntheticTime(run) {
  const t = new Float64Array(run.received);
  for (let k = 0; k < t.length; k++) t[k] = k / run.sampleRateHz;
  return t;
}

/**
 * @param {number} n
 * @returns {null[]}
 */
function nulls(n) {
  return new Array(n).fill(null);
}

/**
 * The pinned run's samples on the current run's time grid (same rate: a view; else interpolated).
 * @param {RunBuffer} pinned
 * @param {string} name
 * @param {number} n
 * @param {number} rateHz
 * @returns {Float64Array | (number | null)[]}
 */
export function alignPinned(pinned, name, n, rateHz) {
  const col = pinned.column(name);
  if (!col) return nulls(n);
  if (pinned.sampleRateHz === rateHz) {
    if (col.length >= n) return col.subarray(0, n);
    /** @type {(number | null)[]} */
    const out = new Array(n).fill(null);
    for (let k = 0; k < col.length; k++) out[k] = col[k];
    return out;
  }
  /** @type {(number | null)[]} */
  const out = new Array(n).fill(null);
  const ratio = pinned.sampleRateHz / rateHz;
  for (let k = 0; k < n; k++) {
    const pos = k * ratio;
    const i = Math.floor(pos);
    if (i + 1 >= col.length) break;
    const f = pos - i;
    out[k] = col[i] * (1 - f) + col[i + 1] * f;
  }
  return out;
}
