// @ts-check
// One uPlot plot of a study's figure: a title, axis labels with units, a legend naming every
// curve, optional min–max bands (the spread over seeds), guide lines (natural frequencies,
// rotor orders, the ratio 1) and point labels (peaks, "contact t s") drawn over it, its y range
// from the figure's fixed-y option, and a text alternative on its canvas.

import uPlot from '../../vendor/uPlot.esm.js';

/** @typedef {import('./y-axis-fix.js').YAxisFix} YAxisFix */

/**
 * @typedef {object} CurveSpec
 * @property {string} label the legend's words, unit included
 * @property {string} color
 * @property {number[]} [dash]
 * @property {boolean} [points] draw the points (and no line when `line` is false)
 * @property {boolean} [line] default true
 * @property {number} [width]
 * @property {'bars-left' | 'bars-right'} [bars]
 * @property {boolean} [legend] false: left out of the legend (a band's edges; the band is named
 *   in the plot's `bandNote`)
 */

/** @typedef {{value: number, label: string, color: string}} Guide */
/** @typedef {{x: number, y: number, text: string, color: string}} PointLabel */

/**
 * @typedef {object} PlotSpec
 * @property {string} id
 * @property {string} title
 * @property {string} xLabel
 * @property {string} yLabel
 * @property {CurveSpec[]} curves
 * @property {boolean} [logX]
 * @property {boolean} [logY]
 * @property {[number, number][]} [bands] [upper curve, lower curve] indices (from 0, curves), filled between
 * @property {(v: number) => string} [xTick] the x axis's tick texts
 * @property {number} [height]
 * @property {string} [bandNote] what the shaded bands are, shown under the legend
 */

const FONT = '11px system-ui, sans-serif';

/**
 * @param {number | null | undefined} v
 */
function fmt(v) {
  if (v == null || !Number.isFinite(v)) return '—';
  const a = Math.abs(v);
  return a !== 0 && (a < 1e-3 || a >= 1e5) ? v.toExponential(3) : String(Number(v.toPrecision(4)));
}

/**
 * An axis tick: three significant digits, no exponent down to 1e-6 ("0.0006", not "6.000e-4").
 * @param {number} v
 */
function tick(v) {
  return String(Number(v.toPrecision(3)));
}

export class StudyPlot {
  /**
   * @param {HTMLElement} parent
   * @param {PlotSpec} spec
   * @param {YAxisFix} yFix
   */
  constructor(parent, spec, yFix) {
    this.spec = spec;
    this.yFix = yFix;
    /** @type {{x: Guide[], y: Guide[]}} */
    this.guides = { x: [], y: [] };
    /** @type {PointLabel[]} */
    this.labels = [];
    this.el = document.createElement('div');
    this.el.className = 'panel study-plot';
    this.el.dataset.testid = `study-plot-${spec.id}`;
    this.el.setAttribute('role', 'group');
    this.el.setAttribute('aria-label', spec.title);
    parent.appendChild(this.el);
    const width = Math.max(260, Math.floor(parent.clientWidth || this.el.clientWidth || 400));
    /** @type {uPlot.Series[]} */
    const series = [
      { label: spec.xLabel, value: (u, v) => fmt(v) },
      ...spec.curves.map((c) => {
        /** @type {uPlot.Series} */
        const s = { label: c.label, stroke: c.color, width: c.width ?? 1.5, spanGaps: true, value: (u, v) => fmt(v) };
        if (c.dash) s.dash = c.dash;
        if (c.bars) {
          s.fill = c.color;
          s.paths = uPlot.paths.bars?.({ size: [0.3, 40], align: c.bars === 'bars-left' ? -1 : 1 });
          s.points = { show: false };
        } else {
          s.points = { show: c.points ?? false, size: 6, fill: c.color };
          if (c.line === false) s.paths = () => null;
        }
        return s;
      }),
    ];
    /** @type {uPlot.Band[]} */
    const bands = (spec.bands ?? []).map(([hi, lo]) => ({ series: [hi + 1, lo + 1], fill: hexAlpha(spec.curves[hi].color, 0.18) }));
    /** @type {uPlot.Options} */
    const opts = {
      width,
      height: spec.height ?? 220,
      title: spec.title,
      series,
      bands,
      scales: {
        x: spec.logX ? { distr: 3, log: 10, time: false } : { time: false },
        y: {
          distr: spec.logY ? 3 : 1,
          log: 10,
          range: (u, min, max) => this.yRange(min, max),
        },
      },
      axes: [
        { label: spec.xLabel, labelSize: 16, values: spec.xTick ? (u, splits) => splits.map((v) => (v == null ? '' : /** @type {(v: number) => string} */ (spec.xTick)(v))) : undefined },
        { label: spec.yLabel, labelSize: 16, size: 60, values: (u, splits) => splits.map((v) => (v == null ? '' : tick(v))) },
      ],
      legend: { live: true },
      cursor: { drag: { x: false, y: false } },
      hooks: { draw: [(u) => this.drawOverlay(u)] },
    };
    this.plot = new uPlot(opts, /** @type {uPlot.AlignedData} */ ([[], ...spec.curves.map(() => [])]), this.el);
    this.plot.ctx.canvas.setAttribute('role', 'img');
    this.plot.ctx.canvas.setAttribute('aria-label', `${spec.title}: no cells yet.`);
    // The edges of a band stay out of the legend; a line under it says what the band is.
    const rows = this.plot.root.querySelectorAll('.u-legend .u-series');
    spec.curves.forEach((c, i) => {
      const row = rows[i + 1];
      if (c.legend === false && row instanceof HTMLElement) row.style.display = 'none';
    });
    if (spec.bandNote) {
      const note = document.createElement('p');
      note.className = 'hint band-note';
      note.textContent = spec.bandNote;
      this.el.appendChild(note);
    }
    this.resizer = new ResizeObserver(() => {
      const w = Math.max(260, Math.floor(this.el.clientWidth));
      if (w !== this.plot.width) this.plot.setSize({ width: w, height: this.plot.height });
    });
    this.resizer.observe(this.el);
  }

  /**
   * @param {number | null} min
   * @param {number | null} max
   * @returns {uPlot.Range.MinMax}
   */
  yRange(min, max) {
    const log = !!this.spec.logY;
    /** @type {[number, number]} */
    let auto;
    if (min == null || max == null || !Number.isFinite(min) || !Number.isFinite(max)) auto = log ? [0.1, 10] : [0, 1];
    else if (log) auto = /** @type {[number, number]} */ (uPlot.rangeLog(Math.max(min, 1e-300), Math.max(max, 1e-300), 10, true));
    else auto = /** @type {[number, number]} */ (uPlot.rangeNum(min, max, 0.1, true));
    return this.yFix.range(this.spec.id, auto, { log });
  }

  /**
   * New data: x, then one array per curve.
   * @param {number[]} x
   * @param {(number | null)[][]} ys
   * @param {string} summary the canvas's text alternative
   */
  setData(x, ys, summary) {
    this.plot.setData(/** @type {uPlot.AlignedData} */ ([x, ...ys]));
    this.plot.ctx.canvas.setAttribute('aria-label', `${this.spec.title}: ${summary}`);
  }

  /** Redraws with the y range asked again (the fixed-y option changed). */
  rescale() {
    this.plot.setData(this.plot.data, true);
  }

  /**
   * @param {{x?: Guide[], y?: Guide[]}} guides
   * @param {PointLabel[]} [labels]
   */
  setOverlay(guides, labels = []) {
    this.guides = { x: guides.x ?? [], y: guides.y ?? [] };
    this.labels = labels;
    this.plot.redraw(false, false);
  }

  /** @param {uPlot} u */
  drawOverlay(u) {
    const ctx = u.ctx;
    const dpr = devicePixelRatio || 1;
    const { left, top, width, height } = u.bbox;
    ctx.save();
    ctx.font = FONT.replace('11px', `${Math.round(11 * dpr)}px`);
    ctx.lineWidth = dpr;
    ctx.setLineDash([4 * dpr, 3 * dpr]);
    let row = 0;
    for (const g of this.guides.x) {
      const px = u.valToPos(g.value, 'x', true);
      if (!(px >= left && px <= left + width)) continue;
      ctx.strokeStyle = g.color;
      ctx.beginPath();
      ctx.moveTo(px, top);
      ctx.lineTo(px, top + height);
      ctx.stroke();
      ctx.fillStyle = g.color;
      ctx.fillText(g.label, Math.min(px + 3 * dpr, left + width - ctx.measureText(g.label).width), top + (12 + 12 * (row++ % 3)) * dpr);
    }
    for (const g of this.guides.y) {
      const py = u.valToPos(g.value, 'y', true);
      if (!(py >= top && py <= top + height)) continue;
      ctx.strokeStyle = g.color;
      ctx.beginPath();
      ctx.moveTo(left, py);
      ctx.lineTo(left + width, py);
      ctx.stroke();
      ctx.fillStyle = g.color;
      ctx.fillText(g.label, left + 4 * dpr, py - 3 * dpr);
    }
    ctx.setLineDash([]);
    let bottom = 0;
    for (const l of this.labels) {
      const px = u.valToPos(l.x, 'x', true);
      // A label without a y (a cell with no value, e.g. contact) sits along the bottom.
      const py = Number.isFinite(l.y) ? u.valToPos(l.y, 'y', true) : top + height - (8 + 13 * (bottom++ % 4)) * dpr;
      if (!(px >= left - 1 && px <= left + width + 1 && py >= top - 1 && py <= top + height + 1)) continue;
      ctx.fillStyle = l.color;
      ctx.beginPath();
      ctx.arc(px, py, 3.5 * dpr, 0, 2 * Math.PI);
      ctx.fill();
      const w = ctx.measureText(l.text).width;
      ctx.fillText(l.text, Math.max(left, Math.min(px - w / 2, left + width - w)), Math.max(top + 10 * dpr, py - 6 * dpr));
    }
    ctx.restore();
  }

  /** What the plot shows, for tests. */
  describe() {
    const u = this.plot;
    return {
      id: this.spec.id,
      title: this.spec.title,
      series: u.series.map((s) => String(s.label ?? '')),
      lengths: u.data.map((d) => d.length),
      finite: u.data.slice(1).map((d) => Array.from(d).filter((v) => typeof v === 'number' && Number.isFinite(v)).length),
      yRange: [u.scales.y.min ?? NaN, u.scales.y.max ?? NaN],
      guides: [...this.guides.x, ...this.guides.y].map((g) => g.label),
      labels: this.labels.map((l) => l.text),
      aria: u.ctx.canvas.getAttribute('aria-label') ?? '',
    };
  }

  destroy() {
    this.resizer.disconnect();
    this.plot.destroy();
    this.el.remove();
  }
}

/**
 * "#rrggbb" with an alpha, as rgba().
 * @param {string} hex
 * @param {number} alpha
 */
export function hexAlpha(hex, alpha) {
  const n = parseInt(hex.slice(1), 16);
  return `rgba(${n >> 16}, ${(n >> 8) & 255}, ${n & 255}, ${alpha})`;
}
