// @ts-check
// A heatmap on a canvas: a grid of x values (columns) × y values (rows), each cell coloured by
// its value on the viridis scale (color-scale.js), with a colour legend (gradient and ticks in
// the value's unit), lines drawn over it in data coordinates (rotor orders, natural
// frequencies) and marked cells (rotor–stator contact). Cells without a value stay blank
// (hatched grey) until they arrive. Its canvas is an image with a text alternative.

import { colorScale, domainOf, niceTicks, viridis, rgbHex } from './color-scale.js';

/** @typedef {{label: string, color: string, points: [number, number][]}} OverlayLine */
/** @typedef {{xi: number, yi: number, text: string}} CellMark */

/**
 * @typedef {object} HeatmapSpec
 * @property {string} id
 * @property {string} title
 * @property {string} xLabel
 * @property {string} yLabel
 * @property {string} valueLabel the colour's quantity and unit
 * @property {number[]} xs column values, increasing
 * @property {number[]} ys row values, increasing
 * @property {number} [height] CSS px
 * @property {number} [topSpan] colour only the top span of the values (e.g. 60 dB)
 */

const MARGIN = { left: 62, right: 10, top: 8, bottom: 40 };

/**
 * Position of v among increasing values, as a fractional index (clamped to the ends).
 * @param {number[]} values
 * @param {number} v
 */
export function fractionalIndex(values, v) {
  const n = values.length;
  if (n === 0) return 0;
  if (n === 1 || v <= values[0]) return 0;
  if (v >= values[n - 1]) return n - 1;
  let i = 0;
  while (values[i + 1] < v) i++;
  return i + (v - values[i]) / (values[i + 1] - values[i]);
}

export class Heatmap {
  /**
   * @param {HTMLElement} parent
   * @param {HeatmapSpec} spec
   */
  constructor(parent, spec) {
    this.spec = spec;
    /** @type {(number | null)[][]} values[xi][yi] */
    this.values = spec.xs.map(() => spec.ys.map(() => null));
    /** @type {[number, number] | null} */
    this.domain = null;
    /** @type {[number, number] | null} a fixed colour domain (the figure's fixed-axis option) */
    this.fixedDomain = null;
    /** @type {OverlayLine[]} */
    this.lines = [];
    /** @type {CellMark[]} */
    this.marks = [];
    this.el = document.createElement('figure');
    this.el.className = 'panel heatmap';
    this.el.dataset.testid = `study-heatmap-${spec.id}`;
    const title = document.createElement('figcaption');
    title.className = 'heatmap-title';
    title.textContent = spec.title;
    this.canvas = document.createElement('canvas');
    this.canvas.setAttribute('role', 'img');
    this.canvas.setAttribute('aria-label', `${spec.title}: no cells yet.`);
    this.legend = document.createElement('div');
    this.legend.className = 'heatmap-legend';
    this.legendBar = document.createElement('canvas');
    this.legendBar.className = 'heatmap-legend-bar';
    this.legendBar.setAttribute('aria-hidden', 'true');
    this.legendTicks = document.createElement('div');
    this.legendTicks.className = 'heatmap-legend-ticks';
    this.legendLabel = document.createElement('span');
    this.legendLabel.className = 'hint';
    this.legendLabel.textContent = `colour: ${spec.valueLabel}`;
    this.legend.append(this.legendLabel, this.legendBar, this.legendTicks);
    this.key = document.createElement('p');
    this.key.className = 'hint heatmap-key';
    this.el.append(title, this.canvas, this.legend, this.key);
    parent.appendChild(this.el);
    /** the CSS width of the last draw (px) */
    this.drawnWidth = 0;
    // Only a new width needs a redraw (the observer's first call, at the figure's first frame,
    // comes after the figure drew itself at that width).
    this.resizer = new ResizeObserver(() => {
      if (this.cssWidth() !== this.drawnWidth) this.draw();
    });
    this.resizer.observe(this.el);
  }

  /**
   * @param {number} xi
   * @param {number} yi
   * @param {number | null} v
   */
  set(xi, yi, v) {
    if (this.values[xi] && yi < this.values[xi].length) this.values[xi][yi] = v;
  }

  /** @param {number} xi @param {(number | null)[]} column */
  setColumn(xi, column) {
    if (this.values[xi]) this.values[xi] = this.spec.ys.map((_, yi) => column[yi] ?? null);
  }

  /**
   * What the colour shows now (the figure changed its statistic).
   * @param {string} valueLabel
   */
  setValueLabel(valueLabel) {
    this.spec = { ...this.spec, valueLabel };
    this.legendLabel.textContent = `colour: ${valueLabel}`;
  }

  /** @param {[number, number] | null} domain */
  setFixedDomain(domain) {
    this.fixedDomain = domain;
  }

  /**
   * @param {OverlayLine[]} lines
   * @param {CellMark[]} marks
   */
  setOverlay(lines, marks) {
    this.lines = lines;
    this.marks = marks;
  }

  /** Cells that have a value. */
  filled() {
    let n = 0;
    for (const col of this.values) for (const v of col) if (v !== null && Number.isFinite(v)) n++;
    return n;
  }

  /** The width the map is drawn at: its box's (CSS px), at least 240. */
  cssWidth() {
    return Math.max(240, Math.floor(this.el.clientWidth || 400));
  }

  draw() {
    const { xs, ys } = this.spec;
    const dpr = devicePixelRatio || 1;
    const cssW = this.cssWidth();
    this.drawnWidth = cssW;
    const cssH = this.spec.height ?? 220;
    this.canvas.style.width = `${cssW}px`;
    this.canvas.style.height = `${cssH}px`;
    this.canvas.width = Math.round(cssW * dpr);
    this.canvas.height = Math.round(cssH * dpr);
    const ctx = this.canvas.getContext('2d');
    if (!ctx) return;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.clearRect(0, 0, cssW, cssH);
    const pw = cssW - MARGIN.left - MARGIN.right;
    const ph = cssH - MARGIN.top - MARGIN.bottom;
    const cw = pw / Math.max(1, xs.length);
    const ch = ph / Math.max(1, ys.length);
    this.domain = this.fixedDomain ?? domainOf(this.values.flat(), this.spec.topSpan);
    const color = this.domain ? colorScale(this.domain) : () => null;
    for (let xi = 0; xi < xs.length; xi++) {
      for (let yi = 0; yi < ys.length; yi++) {
        const v = this.values[xi][yi];
        const c = color(v);
        // Row 0 at the bottom, as on a y axis.
        const x0 = MARGIN.left + xi * cw;
        const y0 = MARGIN.top + ph - (yi + 1) * ch;
        ctx.fillStyle = c ? `rgb(${c[0]},${c[1]},${c[2]})` : '#e6e8ec';
        // Overlap by a fraction of a pixel so that no hairline gaps show between cells.
        ctx.fillRect(x0, y0, cw + 0.5, ch + 0.5);
      }
    }
    // Axes: ticks at up to ~8 columns and rows, labelled with their values.
    ctx.fillStyle = '#1d2330';
    ctx.strokeStyle = '#5d6573';
    ctx.font = '11px system-ui, sans-serif';
    ctx.textAlign = 'center';
    ctx.textBaseline = 'top';
    const xStep = Math.max(1, Math.ceil(xs.length / Math.max(1, Math.floor(pw / 48))));
    for (let xi = 0; xi < xs.length; xi += xStep) ctx.fillText(short(xs[xi]), MARGIN.left + (xi + 0.5) * cw, MARGIN.top + ph + 3);
    ctx.fillText(this.spec.xLabel, MARGIN.left + pw / 2, MARGIN.top + ph + 20);
    ctx.textAlign = 'right';
    ctx.textBaseline = 'middle';
    if (ys.length > 12) {
      // Many rows (frequency bins): round values, placed where they fall between the rows.
      for (const v of niceTicks(ys[0], ys[ys.length - 1], Math.max(2, Math.floor(ph / 30)))) {
        ctx.fillText(short(v), MARGIN.left - 4, MARGIN.top + ph - (fractionalIndex(ys, v) + 0.5) * ch);
      }
    } else {
      for (let yi = 0; yi < ys.length; yi++) ctx.fillText(short(ys[yi]), MARGIN.left - 4, MARGIN.top + ph - (yi + 0.5) * ch);
    }
    ctx.save();
    ctx.translate(12, MARGIN.top + ph / 2);
    ctx.rotate(-Math.PI / 2);
    ctx.textAlign = 'center';
    ctx.fillText(this.spec.yLabel, 0, 0);
    ctx.restore();
    ctx.strokeRect(MARGIN.left, MARGIN.top, pw, ph);
    // Lines over the map, in data coordinates (column and row centres).
    ctx.save();
    ctx.beginPath();
    ctx.rect(MARGIN.left, MARGIN.top, pw, ph);
    ctx.clip();
    const px = (/** @type {number} */ x) => MARGIN.left + (fractionalIndex(xs, x) + 0.5) * cw;
    const yMax = ys[ys.length - 1] ?? 1;
    const py = (/** @type {number} */ y) => MARGIN.top + ph - (fractionalIndex(ys, y) + 0.5) * ch;
    ctx.lineWidth = 1.5;
    ctx.textAlign = 'left';
    ctx.textBaseline = 'bottom';
    for (const line of this.lines) {
      const pts = line.points.filter(([, y]) => y <= yMax * 1.02);
      if (pts.length === 0) continue;
      ctx.strokeStyle = '#ffffff';
      ctx.lineWidth = 3;
      strokePath(ctx, pts, px, py);
      ctx.strokeStyle = line.color;
      ctx.lineWidth = 1.5;
      ctx.setLineDash(line.label.endsWith('×') ? [] : [5, 3]);
      strokePath(ctx, pts, px, py);
      ctx.setLineDash([]);
      const [lx, ly] = pts[pts.length - 1];
      ctx.fillStyle = '#ffffff';
      const w = ctx.measureText(line.label).width;
      const tx = Math.min(px(lx) - w - 4, MARGIN.left + pw - w - 4);
      ctx.fillRect(tx - 1, py(ly) - 13, w + 2, 12);
      ctx.fillStyle = line.color;
      ctx.fillText(line.label, tx, py(ly) - 1);
    }
    ctx.restore();
    // Marked cells: a cross and the mark's text.
    ctx.textAlign = 'center';
    ctx.textBaseline = 'middle';
    for (const m of this.marks) {
      const cx = MARGIN.left + (m.xi + 0.5) * cw;
      const cy = MARGIN.top + ph - (m.yi + 0.5) * ch;
      ctx.fillStyle = 'rgba(255,255,255,0.85)';
      const w = ctx.measureText(m.text).width;
      ctx.fillRect(cx - w / 2 - 2, cy - 7, w + 4, 14);
      ctx.fillStyle = '#b3261e';
      ctx.fillText(m.text, cx, cy);
    }
    this.drawLegend();
    const filled = this.filled();
    const total = xs.length * ys.length;
    this.canvas.setAttribute(
      'aria-label',
      `${this.spec.title}: ${filled} of ${total} cells` +
        (this.domain ? `, ${this.spec.valueLabel} from ${short(this.domain[0])} to ${short(this.domain[1])}` : '') +
        (this.marks.length ? `; ${this.marks.length} marked: ${this.marks.map((m) => m.text).join(', ')}` : '') +
        '.',
    );
    this.key.textContent = this.lines.length ? `Lines: ${[...new Set(this.lines.map((l) => l.label))].join(', ')}.` : '';
  }

  drawLegend() {
    const w = 160;
    const bar = this.legendBar;
    bar.width = w;
    bar.height = 10;
    const ctx = bar.getContext('2d');
    if (ctx) {
      for (let i = 0; i < w; i++) {
        ctx.fillStyle = rgbHex(viridis(i / (w - 1)));
        ctx.fillRect(i, 0, 1, 10);
      }
    }
    const d = this.domain;
    this.legendTicks.textContent = d ? niceTicks(d[0], d[1], 4).map(short).join('  ·  ') + `  (${short(d[0])} … ${short(d[1])})` : 'no values yet';
  }

  describe() {
    return {
      id: this.spec.id,
      title: this.spec.title,
      columns: this.spec.xs.length,
      rows: this.spec.ys.length,
      filled: this.filled(),
      domain: this.domain,
      lines: this.lines.map((l) => l.label),
      marks: this.marks.map((m) => m.text),
      aria: this.canvas.getAttribute('aria-label') ?? '',
    };
  }

  destroy() {
    this.resizer.disconnect();
    this.el.remove();
  }
}

/**
 * @param {CanvasRenderingContext2D} ctx
 * @param {[number, number][]} pts
 * @param {(x: number) => number} px
 * @param {(y: number) => number} py
 */
function strokePath(ctx, pts, px, py) {
  ctx.beginPath();
  pts.forEach(([x, y], i) => (i === 0 ? ctx.moveTo(px(x), py(y)) : ctx.lineTo(px(x), py(y))));
  ctx.stroke();
}

/** @param {number} v */
export function short(v) {
  if (!Number.isFinite(v)) return '—';
  const a = Math.abs(v);
  if (a !== 0 && (a < 1e-3 || a >= 1e5)) return v.toExponential(2);
  return String(Number(v.toPrecision(3)));
}
