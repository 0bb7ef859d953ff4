// @ts-check
// Time-history panels: one uPlot per quantity, a shared cursor, zoom applied to all of them,
// the current run (B) in colour and the pinned run (A) in grey dashes.

import uPlot from '../vendor/uPlot.esm.js';
import { displayUnit, formatValue } from './format.js';
import { SERIES_COLORS, PINNED_COLOR, PINNED_DASH } from './palette.js';
import { PanelPresence } from './model-panels.js';
import { followGridWidth } from './panel-size.js';

/** @typedef {import('./protocol.js').PanelGroup} PanelGroup */
/** @typedef {import('./protocol.js').SignalInfo} SignalInfo */
/** @typedef {import('./run-buffer.js').RunBuffer} RunBuffer */
/** @typedef {{panel: PanelGroup, el: HTMLElement, plot: uPlot}} Item */
/** @typedef {(u: uPlot, v: number | null) => string} ValueFormat */

const TIME_SIGNAL = 'time_s';
/** Colour of a marked instant (a run's failure), apart from every series colour. */
const EVENT_COLOR = '#b00020';
const PLOT_HEIGHT = 170;
const SYNC_KEY = 'hddas-time';

export class TimePanels {
  /**
   * @param {HTMLElement} grid container
   * @param {SignalInfo[]} signals `hello.signals`
   * @param {PanelGroup[]} groups `hello.panels.time`: the panels in page order
   */
  constructor(grid, signals, groups) {
    this.grid = grid;
    this.meta = new Map(signals.map((s) => [s.name, s]));
    this.panels = groups
      .map((p) => ({ ...p, signals: p.signals.filter((s) => this.meta.has(s)) }))
      .filter((p) => p.signals.length > 0);
    /** @type {number | null} the x range while a run streams in */
    this.streamingDurationS = null;
    this.withPinned = false;
    this.zoomSyncing = false;
    /** @type {{timeS: number, label: string} | null} an instant marked on every panel (a run's failure) */
    this.event = null;
    /** Which panels the shown run's model has. */
    this.presence = new PanelPresence();
    /** @type {Item[]} */
    this.items = [];
    this.resize = followGridWidth(grid, () => this.items, PLOT_HEIGHT);
    this.build(false);
  }

  /** @param {boolean} withPinned whether the panels draw a pinned run A too */
  build(withPinned) {
    this.withPinned = withPinned;
    for (const it of this.items) it.plot.destroy();
    this.grid.replaceChildren();
    this.items = this.panels.map((p) => this.buildPanel(p));
    this.markAbsentPanels();
    this.resize();
  }

  /**
   * Which panels the shown run's model has; the others are hidden with a note.
   * @param {string[] | null} present panel ids (`hello.panels.models[model].time`), null: all
   * @param {string} because why the others are not in this model
   */
  setPresent(present, because) {
    this.presence.set(present, because);
    this.markAbsentPanels();
  }

  /** @param {string} id */
  isAbsent(id) {
    return !this.presence.has(id);
  }

  markAbsentPanels() {
    this.presence.mark(this.items);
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
    this.grid.appendChild(el);
    const disp = displayUnit(this.meta.get(panel.signals[0])?.unit);
    /** @type {ValueFormat} */
    const valueFmt = (u, v) => (v == null ? '—' : formatValue(v * disp.factor));
    /** @type {uPlot.Series[]} */
    const series = [{ label: 't (s)', value: (u, v) => (v == null ? '—' : v.toFixed(3)) }];
    const single = panel.signals.length === 1;
    const label = (/** @type {string} */ name) => (single ? name : this.meta.get(name)?.label ?? name);
    panel.signals.forEach((name, i) => {
      series.push({
        label: single && this.withPinned ? 'this run' : label(name),
        stroke: SERIES_COLORS[i % SERIES_COLORS.length],
        // 1 px: at a device pixel ratio of 1 the browser strokes it as a hairline, far cheaper
        // to rasterise than a wider line through thousands of points.
        width: 1,
        value: valueFmt,
        points: { show: false },
        // Whole-pixel x positions let uPlot merge the samples that fall in one pixel column
        // into their min and max (it decimates only then): a 10 s run is ~20 samples a pixel.
        pxAlign: 1,
      });
    });
    if (this.withPinned) {
      panel.signals.forEach((name) => {
        series.push({
          label: single ? 'A (pinned)' : `${label(name)} (A)`,
          stroke: PINNED_COLOR,
          dash: PINNED_DASH,
          width: 1,
          value: valueFmt,
          points: { show: false },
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
          range: (u, min, max) => (this.streamingDurationS ? [0, this.streamingDurationS] : [min, max]),
        },
      },
      axes: [
        { label: 'time (s)', labelSize: 16, size: 34 },
        {
          label: disp.unit,
          labelSize: 16,
          size: 58,
          values: (u, splits) => splits.map((v) => formatTick(v * disp.factor)),
        },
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
    return { panel, el, plot };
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
   * Redraws every panel from the filled part of the current run and the pinned run.
   * @param {RunBuffer | null} current
   * @param {RunBuffer | null} pinned
   */
  update(current, pinned) {
    if (!current) return;
    const streaming = current.result === null;
    this.streamingDurationS = streaming ? current.durationS : null;
    const x = current.column(TIME_SIGNAL) ?? syntheticTime(current);
    const n = x.length;
    for (const { panel, plot } of this.items) {
      /** @type {[Float64Array, ...(Float64Array | (number | null)[])[]]} */
      const data = [x];
      for (const name of panel.signals) data.push(current.column(name) ?? new Float64Array(n));
      if (this.withPinned) {
        for (const name of panel.signals) data.push(pinned ? alignPinned(pinned, name, n, current.sampleRateHz) : nulls(n));
      }
      plot.setData(data);
    }
  }

  /**
   * Data lengths per panel and series, for tests.
   * @returns {import('./state.js').PlotDescription[]}
   */
  describe() {
    return this.items.map(({ panel, plot }) => ({
      id: panel.id,
      absent: this.isAbsent(panel.id),
      shown: plot.series.slice(1).map((s) => s.show !== false),
      event: this.event,
      kind: 'time',
      title: panel.title,
      series: plot.series.map((s) => String(s.label ?? '')),
      lengths: plot.data.map((d) => d.length),
      finite: plot.data.slice(1).map((d) => countFinite(d)),
    }));
  }

  plots() {
    return this.items.map((it) => it.plot);
  }
}

/** @param {number} v */
function formatTick(v) {
  return String(+v.toPrecision(10)).replace('-', '−');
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
 * How many values of a plot series are finite numbers (gaps and NaN left out).
 * @param {ArrayLike<number | null | undefined>} d
 */
export function countFinite(d) {
  let c = 0;
  for (let i = 0; i < d.length; i++) if (d[i] != null && Number.isFinite(d[i])) c++;
  return c;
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
