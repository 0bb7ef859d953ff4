// @ts-check
// One uPlot plot of a study's figure: a title, axis labels with units, a legend naming every
// curve, optional min–max bands (the spread over seeds), guide lines (natural frequencies,
// rotor orders, the ratio 1) and point labels (peaks, "contact t s") drawn over it, its y range
// from the figure's fixed-y option, and a text alternative on its canvas.

import uPlot from '../../vendor/uPlot.esm.js';
import { axisTicks, plotPart } from './figure-svg.js';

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
 * @property {number} [height]
 * @property {string} [bandNote] what the shaded bands are, shown under the legend
 * @property {Whisker[]} [whiskers] error bars from one curve to another, at a bar curve's bars
 * @property {string[]} [categories] a categorical x axis: category i at x = i + 1, its full name
 *   as the tick (wrapped), the axis from 0.5 to n + 0.5 so that every bar is inside
 * @property {boolean} [yFromZero] the y axis starts at 0 (bars: their length is their value)
 */

/**
 * A whisker per x from curve `lo` to curve `hi` (indices from 0, curves; both usually kept out
 * of the legend and undrawn: `line: false`), centred on the bars of curve `bar`.
 * @typedef {{lo: number, hi: number, bar: number}} Whisker
 */

/** The bars' width: this fraction of the space between two x values, at most BAR_MAX_PX. */
const BAR_FRACTION = 0.3;
const BAR_MAX_PX = 40;
/** The whiskers' colour: dark on the bars' fill and on white. */
const WHISKER_COLOR = '#1d2330';

const SVG_NS = 'http://www.w3.org/2000/svg';
/** Rows of labels, baseline to baseline (CSS px): the 11 px font's line. */
const ROW_PX = 13;
/** Space kept between two label boxes (CSS px). */
const GAP_PX = 1;

/**
 * A label to place: its text, colour and the baselines it may sit on, best first, given its
 * box's width (CSS px in the plot area). `x` is where the text starts.
 * @typedef {{text: string, color: string, at: (w: number) => {x: number, y: number}[]}} LabelCandidate
 */

/** @typedef {{x0: number, y0: number, x1: number, y1: number}} Box */

/**
 * @param {Box} a
 * @param {Box} b
 */
export function boxesOverlap(a, b) {
  return a.x0 < b.x1 + GAP_PX && b.x0 < a.x1 + GAP_PX && a.y0 < b.y1 + GAP_PX && b.y0 < a.y1 + GAP_PX;
}

/**
 * @param {number | null | undefined} v
 */
function fmt(v) {
  if (v == null || !Number.isFinite(v)) return '—';
  const a = Math.abs(v);
  return a !== 0 && (a < 1e-3 || a >= 1e5) ? v.toExponential(3) : String(Number(v.toPrecision(4)));
}

/**
 * The axis options of a scale: ticks.js's round ticks, the same as the exported SVG's.
 * @param {'x' | 'y'} scale
 * @param {PlotSpec} spec
 * @param {(numbered: boolean) => void} [onNumbered] told whether the categories are shown as numbers
 * @returns {Partial<uPlot.Axis>}
 */
function roundAxis(scale, spec, onNumbered) {
  const log = scale === 'x' ? !!spec.logX : !!spec.logY;
  const categories = scale === 'x' ? spec.categories : undefined;
  /** @type {Map<number, string>} */
  let texts = new Map();
  return {
    splits: (u, _i, min, max) => {
      const len = scale === 'x' ? u.bbox.width / (devicePixelRatio || 1) : u.bbox.height / (devicePixelRatio || 1);
      // A category's name wrapped to the width of its slot (about 6.5 px a character); where
      // one of its words is wider than that (a phone), numbered, the names in a key under it.
      const chars = categories ? Math.floor((len / categories.length - 6) / 6.5) : 0;
      const numbered = !!categories && categories.some((c) => c.split(' ').some((w) => w.length > chars));
      if (categories) onNumbered?.(numbered);
      const shown = categories?.map((c, i) => (numbered ? String(i + 1) : wrapName(c, chars)));
      const t = axisTicks({ min, max, log, categories: shown }, len, scale === 'x' ? 64 : 34);
      texts = new Map(t.map((k) => [k.value, k.text]));
      return t.map((k) => k.value);
    },
    values: (u, splits) => splits.map((v) => (v == null ? '' : texts.get(v) ?? '')),
    ...(categories ? { size: (u, values) => 30 + 13 * Math.max(1, ...(values ?? []).map((v) => String(v ?? '').split('\n').length)), grid: { show: false } } : {}),
  };
}

/**
 * A category's name in lines of at most `chars` characters (the axis's multi-line tick).
 * @param {string} name
 * @param {number} chars
 */
function wrapName(name, chars) {
  /** @type {string[]} */
  const lines = [];
  let cur = '';
  for (const w of name.split(' ')) {
    if (cur && (cur + ' ' + w).length > chars) {
      lines.push(cur);
      cur = w;
    } else cur = cur ? `${cur} ${w}` : w;
  }
  if (cur) lines.push(cur);
  return lines.join('\n');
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
    /** labels the collision pass found no free place for */
    this.hiddenLabels = 0;
    /** @type {{x: number, lo: number, hi: number, bar: number | null}[]} the whiskers of the last draw */
    this.whiskersDrawn = [];
    /** @type {HTMLParagraphElement | null} the key of numbered categories */
    this.key = null;
    this.el = document.createElement('div');
    this.el.className = 'panel study-plot';
    this.el.dataset.testid = `study-plot-${spec.id}`;
    this.el.setAttribute('role', 'group');
    this.el.setAttribute('aria-label', spec.title);
    parent.appendChild(this.el);
    // Its own box (the grid's column), so that the resize observer has nothing to change: the
    // parent's width made every plot of a two-column figure resize and redraw in its first frame.
    const width = Math.max(260, Math.floor(this.el.clientWidth || parent.clientWidth || 400));
    /** @type {uPlot.Series[]} */
    const series = [
      { label: spec.xLabel, value: (u, v) => fmt(v) },
      ...spec.curves.map((c) => {
        /** @type {uPlot.Series} */
        const s = { label: c.label, stroke: c.color, width: c.width ?? 1.5, spanGaps: true, value: (u, v) => fmt(v) };
        if (c.dash) s.dash = c.dash;
        if (c.bars) {
          s.fill = c.color;
          s.paths = uPlot.paths.bars?.({ size: [BAR_FRACTION, BAR_MAX_PX], align: c.bars === 'bars-left' ? -1 : 1 });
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
        x: spec.logX ? { distr: 3, log: 10, time: false } : spec.categories ? { time: false, range: () => [0.5, /** @type {string[]} */ (spec.categories).length + 0.5] } : { time: false },
        y: {
          distr: spec.logY ? 3 : 1,
          log: 10,
          range: (u, min, max) => this.yRange(min, max),
        },
      },
      axes: [
        { label: spec.xLabel, labelSize: 16, ...roundAxis('x', spec, (numbered) => this.showKey(numbered)) },
        { label: spec.yLabel, labelSize: 16, size: 60, ...roundAxis('y', spec) },
      ],
      legend: { live: true },
      cursor: { drag: { x: false, y: false } },
      hooks: { draw: [(u) => this.drawOverlay(u)] },
    };
    this.plot = new uPlot(opts, /** @type {uPlot.AlignedData} */ ([[], ...spec.curves.map(() => [])]), this.el);
    // The texts over the plot (guide names, point labels) are SVG over the plotting area, placed
    // by a collision pass so that none covers another (`placeLabels`); lines and dots stay on
    // the canvas. The canvas's text alternative names them, so the layer is hidden from readers.
    this.labelLayer = document.createElementNS(SVG_NS, 'svg');
    this.labelLayer.setAttribute('class', 'plot-labels');
    this.labelLayer.setAttribute('aria-hidden', 'true');
    this.labelLayer.dataset.testid = `plot-labels-${spec.id}`;
    this.plot.over.appendChild(this.labelLayer);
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
   * The key of numbered categories (a narrow plot): "1 Suspension deflection RMS · 2 …".
   * @param {boolean} numbered
   */
  showKey(numbered) {
    if (!this.spec.categories) return;
    if (!this.key) {
      this.key = document.createElement('p');
      this.key.className = 'hint category-key';
      this.key.dataset.testid = `category-key-${this.spec.id}`;
      this.key.textContent = this.spec.categories.map((c, i) => `${i + 1} ${c}`).join(' · ');
      this.el.appendChild(this.key);
    }
    this.key.hidden = !numbered;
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
    else auto = /** @type {[number, number]} */ (uPlot.rangeNum(this.spec.yFromZero ? Math.min(0, min) : min, max, 0.1, true));
    if (this.spec.yFromZero && !log) auto = [Math.min(0, auto[0]), auto[1]];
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
    const W = width / dpr;
    const H = height / dpr;
    /** canvas px → CSS px in the plotting area */
    const cx = (/** @type {number} */ px) => (px - left) / dpr;
    const cy = (/** @type {number} */ py) => (py - top) / dpr;
    const clampX = (/** @type {number} */ x, /** @type {number} */ w) => Math.max(0, Math.min(x, W - w));
    /** @type {LabelCandidate[]} */
    const labels = [];
    ctx.save();
    ctx.lineWidth = dpr;
    // Point labels first: they belong next to their points; the guides' names move instead.
    let bottom = 0;
    for (const l of this.labels) {
      const px = u.valToPos(l.x, 'x', true);
      // A label without a y (a cell with no value, e.g. contact) sits along the bottom.
      const onBottom = !Number.isFinite(l.y);
      const py = onBottom ? top + height - (8 + ROW_PX * (bottom++ % 4)) * dpr : u.valToPos(l.y, 'y', true);
      if (!(px >= left - 1 && px <= left + width + 1 && py >= top - 1 && py <= top + height + 1)) continue;
      ctx.fillStyle = l.color;
      ctx.beginPath();
      ctx.arc(px, py, 3.5 * dpr, 0, 2 * Math.PI);
      ctx.fill();
      const x = cx(px);
      const y = cy(py);
      labels.push({
        text: l.text,
        color: l.color,
        at: (w) => {
          const out = [];
          for (let k = 0; k * ROW_PX < H; k++) {
            if (onBottom) out.push({ x: clampX(x - w / 2, w), y: H - 4 - ROW_PX * k });
            else out.push({ x: clampX(x - w / 2, w), y: y - 6 - ROW_PX * k }, { x: clampX(x - w / 2, w), y: y + 14 + ROW_PX * k });
          }
          return out;
        },
      });
    }
    ctx.setLineDash([4 * dpr, 3 * dpr]);
    for (const g of this.guides.x) {
      const px = u.valToPos(g.value, 'x', true);
      if (!(px >= left && px <= left + width)) continue;
      ctx.strokeStyle = g.color;
      ctx.beginPath();
      ctx.moveTo(px, top);
      ctx.lineTo(px, top + height);
      ctx.stroke();
      const x = cx(px) + 3;
      // Beside its line, in the first row from the top where it covers no other label.
      labels.push({ text: g.label, color: g.color, at: (w) => Array.from({ length: Math.max(1, Math.floor(H / ROW_PX)) }, (_, r) => ({ x: clampX(x, w), y: 12 + ROW_PX * r })) });
    }
    for (const g of this.guides.y) {
      const py = u.valToPos(g.value, 'y', true);
      if (!(py >= top && py <= top + height)) continue;
      ctx.strokeStyle = g.color;
      ctx.beginPath();
      ctx.moveTo(left, py);
      ctx.lineTo(left + width, py);
      ctx.stroke();
      const y = cy(py) - 3;
      // Above its line, from the left; further right while it covers another label.
      labels.push({ text: g.label, color: g.color, at: (w) => Array.from({ length: Math.max(1, Math.floor(W / 24)) }, (_, k) => ({ x: clampX(4 + 24 * k, w), y })) });
    }
    this.drawWhiskers(u);
    ctx.restore();
    this.placeLabels(labels, W, H);
  }

  /**
   * The whiskers: a vertical line from the `lo` curve's value to the `hi` curve's at the centre
   * of each bar of the `bar` curve, with caps (uPlot's bar geometry: `bars-left` ends at x,
   * `bars-right` starts there).
   * @param {uPlot} u
   */
  drawWhiskers(u) {
    /** @type {{x: number, lo: number, hi: number, bar: number | null}[]} */
    const drawn = [];
    const specs = this.spec.whiskers ?? [];
    const xs = /** @type {number[]} */ (u.data[0] ?? []);
    if (specs.length && xs.length) {
      const ctx = u.ctx;
      const dpr = devicePixelRatio || 1;
      const col = xs.length > 1 ? Math.abs(u.valToPos(xs[1], 'x', true) - u.valToPos(xs[0], 'x', true)) : u.bbox.width;
      const barPx = Math.max(1, Math.min(col * BAR_FRACTION, BAR_MAX_PX * dpr));
      ctx.setLineDash([]);
      ctx.lineWidth = 1.5 * dpr;
      ctx.strokeStyle = WHISKER_COLOR;
      for (const w of specs) {
        const side = this.spec.curves[w.bar]?.bars === 'bars-left' ? -1 : 1;
        const lo = u.data[w.lo + 1] ?? [];
        const hi = u.data[w.hi + 1] ?? [];
        const bar = u.data[w.bar + 1] ?? [];
        xs.forEach((x, i) => {
          const a = lo[i];
          const b = hi[i];
          if (typeof a !== 'number' || typeof b !== 'number' || !Number.isFinite(a) || !Number.isFinite(b)) return;
          const px = u.valToPos(x, 'x', true) + (side * barPx) / 2;
          const y0 = u.valToPos(a, 'y', true);
          const y1 = u.valToPos(b, 'y', true);
          const cap = Math.max(3 * dpr, barPx * 0.35);
          ctx.beginPath();
          ctx.moveTo(px, y0);
          ctx.lineTo(px, y1);
          ctx.moveTo(px - cap, y0);
          ctx.lineTo(px + cap, y0);
          ctx.moveTo(px - cap, y1);
          ctx.lineTo(px + cap, y1);
          ctx.stroke();
          const m = bar[i];
          drawn.push({ x, lo: a, hi: b, bar: typeof m === 'number' ? m : null });
        });
      }
    }
    this.whiskersDrawn = drawn;
  }

  /**
   * The collision pass: each label, in order, takes the first of its places where its box
   * (measured once with getBBox) is inside the plotting area and meets no label placed before;
   * a label with no such place is not shown (the canvas's text alternative still names it).
   * @param {LabelCandidate[]} labels
   * @param {number} W the plotting area's width (CSS px)
   * @param {number} H its height (CSS px)
   */
  placeLabels(labels, W, H) {
    const layer = this.labelLayer;
    if (!layer) return;
    while (layer.childNodes.length > labels.length) layer.lastChild?.remove();
    while (layer.childNodes.length < labels.length) layer.appendChild(document.createElementNS(SVG_NS, 'text'));
    const texts = /** @type {SVGTextElement[]} */ ([...layer.childNodes]);
    labels.forEach((l, i) => {
      const t = texts[i];
      t.textContent = l.text;
      t.setAttribute('fill', l.color);
      t.setAttribute('x', '0');
      t.setAttribute('y', '0');
      t.removeAttribute('display');
    });
    // All measured after all are written: one layout for the lot.
    const sizes = texts.map((t) => t.getBBox());
    /** @type {Box[]} */
    const placed = [];
    this.hiddenLabels = 0;
    labels.forEach((l, i) => {
      const b = sizes[i];
      const spot = l.at(b.width).find(({ x, y }) => {
        const box = { x0: x + b.x, y0: y + b.y, x1: x + b.x + b.width, y1: y + b.y + b.height };
        const inside = box.x0 >= -0.5 && box.x1 <= W + 0.5 && box.y0 >= -0.5 && box.y1 <= H + 0.5;
        return inside && !placed.some((p) => boxesOverlap(p, box));
      });
      if (!spot) {
        texts[i].setAttribute('display', 'none');
        this.hiddenLabels += 1;
        return;
      }
      texts[i].setAttribute('x', String(spot.x));
      texts[i].setAttribute('y', String(spot.y));
      placed.push({ x0: spot.x + b.x, y0: spot.y + b.y, x1: spot.x + b.x + b.width, y1: spot.y + b.y + b.height });
    });
  }

  /**
   * The plot as a part of the figure's SVG: its data, its scales' ranges, its guides and
   * labels, redrawn by figure-svg.js (legend under the axes, guide names above them).
   * @param {number} width px
   * @returns {import('./figure-svg.js').Part}
   */
  svgPart(width) {
    const u = this.plot;
    const sx = u.scales.x;
    const sy = u.scales.y;
    return plotPart(
      {
        title: this.spec.title,
        xLabel: this.spec.xLabel,
        yLabel: this.spec.yLabel,
        x: Array.from(/** @type {number[]} */ (u.data[0] ?? [])),
        curves: this.spec.curves.map((c, i) => ({ ...c, bars: !!c.bars, y: Array.from(/** @type {(number | null)[]} */ (u.data[i + 1] ?? [])) })),
        xAxis: { min: sx.min ?? 0, max: sx.max ?? 1, log: !!this.spec.logX, categories: this.spec.categories },
        yAxis: { min: sy.min ?? 0, max: sy.max ?? 1, log: !!this.spec.logY },
        bands: this.spec.bands,
        whiskers: this.spec.whiskers,
        xGuides: this.guides.x,
        yGuides: this.guides.y,
        labels: this.labels,
        note: this.spec.bandNote,
      },
      width,
      Math.max(150, (this.spec.height ?? 220) - 60),
    );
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
      hiddenLabels: this.hiddenLabels ?? 0,
      whiskers: this.whiskersDrawn ?? [],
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
