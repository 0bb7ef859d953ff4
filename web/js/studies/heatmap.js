// @ts-check
// A heatmap on a canvas: a grid of x values (columns) × y values (rows), each cell coloured by
// its value on the viridis scale (color-scale.js), with a colour legend (gradient and ticks in
// the value's unit), lines drawn over it in data coordinates (rotor orders, natural
// frequencies) and marked cells (rotor–stator contact). Cells without a value stay blank
// (hatched grey) until they arrive. Its canvas is an image with a text alternative.

import { colorScale, domainOf, viridis, rgbHex } from './color-scale.js';
import { FONT, axisTicks, svgText, textWidth, wrap } from './figure-svg.js';

/** @typedef {{label: string, color: string, points: [number, number][], dashed?: boolean}} OverlayLine */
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
 * @property {string} [valueUnit] the colour's unit, written over the colour bar ("dB", "mm")
 * @property {boolean} [roundTicks] round ticks on both axes even when the cells are few (a
 *   Campbell diagram's speeds are a range, not values typed one by one)
 */

/** Room above the map (the colour bar's unit) and under it (ticks and the x label), CSS px. */
const TOP = 24;
const BOTTOM = 38;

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
    this.legendLabel = document.createElement('span');
    this.legendLabel.className = 'hint';
    this.legendLabel.textContent = `colour: ${spec.valueLabel}`;
    this.legend.append(this.legendLabel);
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

  /**
   * The map's geometry in CSS px, shared by the canvas and the SVG: the axes' box, the ticks
   * (round values from ticks.js, or the cells' own values when they are few and round), the
   * colour bar's ticks, the lines over the map and the places of their names (each name at the
   * first place along its line, from its end, where it is inside the axes and meets no other;
   * lines that coincide share one name).
   * @param {number} cssW
   */
  layout(cssW) {
    const { xs, ys } = this.spec;
    const cssH = this.spec.height ?? 220;
    this.domain = this.fixedDomain ?? domainOf(this.values.flat(), this.spec.topSpan);
    const ph = cssH - TOP - BOTTOM;
    const barTicks = this.domain ? axisTicks({ min: this.domain[0], max: this.domain[1] }, ph, 28, 3) : [];
    const yTicks = cellTicks(ys, ph, 24, !this.spec.roundTicks);
    const left = 18 + Math.max(16, ...yTicks.map((t) => textWidth(t.text))) + 6;
    const barW = 12;
    const right = 12 + barW + 4 + Math.max(20, ...barTicks.map((t) => textWidth(t.text))) + 6;
    const pw = cssW - left - right;
    const cw = pw / Math.max(1, xs.length);
    const ch = ph / Math.max(1, ys.length);
    const xTicks = cellTicks(xs, pw, 56, !this.spec.roundTicks);
    /** @param {number} x */
    const px = (x) => left + (fractionalIndex(xs, x) + 0.5) * cw;
    /** @param {number} y */
    const py = (y) => TOP + ph - (fractionalIndex(ys, y) + 0.5) * ch;
    const yMax = ys[ys.length - 1] ?? 1;
    // Lines with the same points are drawn once and named together.
    /** @type {{label: string, color: string, dashed: boolean, pts: [number, number][]}[]} */
    const lines = [];
    for (const line of this.lines) {
      const pts = /** @type {[number, number][]} */ (line.points.filter(([, y]) => y <= yMax * 1.02).map(([x, y]) => [px(x), py(y)]));
      if (pts.length === 0) continue;
      const same = lines.find((l) => l.pts.length === pts.length && l.pts.every(([x, y], i) => Math.abs(x - pts[i][0]) < 0.5 && Math.abs(y - pts[i][1]) < 0.5));
      if (same) same.label = `${same.label} = ${line.label}`;
      else lines.push({ label: line.label, color: line.color, dashed: !!line.dashed, pts });
    }
    /** @type {{x0: number, y0: number, x1: number, y1: number}[]} */
    const taken = [];
    const names = lines.map((l) => {
      const w = textWidth(l.label);
      const h = 12;
      // Along the line from its end back to its start, above it, then below it.
      const along = pointsAlong(l.pts, 12);
      for (const below of [false, true]) {
        for (const [x, y] of along) {
          const bx = Math.max(left + 2, Math.min(x - w - 3, left + pw - w - 2));
          const by = below ? y + 3 : y - h - 3;
          const box = { x0: bx - 1, y0: by, x1: bx + w + 1, y1: by + h };
          if (box.y0 < TOP + 1 || box.y1 > TOP + ph - 1 || box.x0 < left || box.x1 > left + pw) continue;
          if (taken.some((b) => b.x0 < box.x1 + 2 && box.x0 < b.x1 + 2 && b.y0 < box.y1 + 2 && box.y0 < b.y1 + 2)) continue;
          taken.push(box);
          return { text: l.label, color: l.color, x: bx, y: by + h - 2, box };
        }
      }
      return null;
    });
    return { cssW, cssH, left, top: TOP, pw, ph, cw, ch, barW, xTicks, yTicks, barTicks, lines, names };
  }

  draw() {
    const { xs, ys } = this.spec;
    const dpr = devicePixelRatio || 1;
    const cssW = this.cssWidth();
    this.drawnWidth = cssW;
    const L = this.layout(cssW);
    this.unnamed = L.names.filter((n) => !n).length;
    this.canvas.style.width = `${cssW}px`;
    this.canvas.style.height = `${L.cssH}px`;
    this.canvas.width = Math.round(cssW * dpr);
    this.canvas.height = Math.round(L.cssH * dpr);
    const ctx = this.canvas.getContext('2d');
    if (!ctx) return;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.clearRect(0, 0, cssW, L.cssH);
    this.paintCells(ctx, L.left, L.top, L.pw, L.ph);
    ctx.fillStyle = '#1d2330';
    ctx.strokeStyle = '#5d6573';
    ctx.lineWidth = 1;
    ctx.font = `11px ${FONT}`;
    ctx.textAlign = 'center';
    ctx.textBaseline = 'alphabetic';
    for (const t of L.xTicks) ctx.fillText(t.text, L.left + t.pos * L.cw, L.top + L.ph + 14);
    ctx.fillText(this.spec.xLabel, L.left + L.pw / 2, L.top + L.ph + 30);
    ctx.textAlign = 'right';
    for (const t of L.yTicks) ctx.fillText(t.text, L.left - 4, L.top + L.ph - t.pos * L.ch + 4);
    ctx.save();
    ctx.translate(13, L.top + L.ph / 2);
    ctx.rotate(-Math.PI / 2);
    ctx.textAlign = 'center';
    ctx.fillText(this.spec.yLabel, 0, 0);
    ctx.restore();
    ctx.strokeRect(L.left, L.top, L.pw, L.ph);
    // The colour bar, with its ticks and the unit over it.
    const bx = L.left + L.pw + 12;
    if (this.domain) {
      const [lo, hi] = this.domain;
      for (let i = 0; i < L.ph; i++) {
        ctx.fillStyle = rgbHex(viridis(1 - i / Math.max(1, L.ph - 1)));
        ctx.fillRect(bx, L.top + i, L.barW, 1.5);
      }
      ctx.strokeRect(bx, L.top, L.barW, L.ph);
      ctx.fillStyle = '#1d2330';
      ctx.textAlign = 'left';
      for (const t of L.barTicks) {
        const y = L.top + L.ph - ((t.value - lo) / (hi - lo || 1)) * L.ph;
        ctx.fillRect(bx + L.barW, y - 0.5, 3, 1);
        ctx.fillText(t.text, bx + L.barW + 4, y + 4);
      }
    }
    if (this.spec.valueUnit) {
      ctx.textAlign = 'left';
      ctx.fillStyle = '#1d2330';
      ctx.fillText(this.spec.valueUnit, bx, L.top - 10);
    }
    // Lines over the map (with a white halo), clipped to it; their names on white.
    ctx.save();
    ctx.beginPath();
    ctx.rect(L.left, L.top, L.pw, L.ph);
    ctx.clip();
    for (const line of L.lines) {
      ctx.strokeStyle = '#ffffff';
      ctx.lineWidth = 3;
      ctx.setLineDash([]);
      strokePath(ctx, line.pts);
      ctx.strokeStyle = line.color;
      ctx.lineWidth = 1.5;
      ctx.setLineDash(line.dashed ? [5, 3] : []);
      strokePath(ctx, line.pts);
    }
    ctx.setLineDash([]);
    ctx.textAlign = 'left';
    for (const n of L.names) {
      if (!n) continue;
      ctx.fillStyle = 'rgba(255,255,255,0.9)';
      ctx.fillRect(n.box.x0, n.box.y0, n.box.x1 - n.box.x0, n.box.y1 - n.box.y0);
      ctx.fillStyle = darker(n.color);
      ctx.fillText(n.text, n.x, n.y);
    }
    ctx.restore();
    // Marked cells: a cross and the mark's text.
    ctx.textAlign = 'center';
    ctx.textBaseline = 'middle';
    for (const m of this.marks) {
      const cx = L.left + (m.xi + 0.5) * L.cw;
      const cy = L.top + L.ph - (m.yi + 0.5) * L.ch;
      ctx.fillStyle = 'rgba(255,255,255,0.85)';
      const w = ctx.measureText(m.text).width;
      ctx.fillRect(cx - w / 2 - 2, cy - 7, w + 4, 14);
      ctx.fillStyle = '#b3261e';
      ctx.fillText(m.text, cx, cy);
    }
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

  /**
   * The cells, row 0 at the bottom, into a box of a context (CSS px).
   * @param {CanvasRenderingContext2D} ctx
   * @param {number} x0 @param {number} y0 @param {number} w @param {number} h
   */
  paintCells(ctx, x0, y0, w, h) {
    const { xs, ys } = this.spec;
    const cw = w / Math.max(1, xs.length);
    const ch = h / Math.max(1, ys.length);
    const color = this.domain ? colorScale(this.domain) : () => null;
    for (let xi = 0; xi < xs.length; xi++) {
      for (let yi = 0; yi < ys.length; yi++) {
        const c = color(this.values[xi][yi]);
        ctx.fillStyle = c ? `rgb(${c[0]},${c[1]},${c[2]})` : '#e6e8ec';
        // Overlap by a fraction of a pixel so that no hairline gaps show between cells.
        ctx.fillRect(x0 + xi * cw, y0 + h - (yi + 1) * ch, cw + 0.5, ch + 0.5);
      }
    }
  }

  /**
   * The map as a part of the figure's SVG: the cells as one PNG image inside it (a Campbell
   * map is thousands of cells; as rectangles its SVG was megabytes, with seams when scaled),
   * axes, lines, names and the colour bar as vector text and lines, the colour's quantity under it.
   * @param {number} width px
   * @returns {import('./figure-svg.js').Part}
   */
  svgPart(width) {
    const L = this.layout(width);
    const out = [];
    let y = 0;
    for (const t of wrap(this.spec.title, width - 8, 12, true)) {
      y += 16;
      out.push(svgText(4, y, t, { size: 12, bold: true, role: 'title' }));
    }
    y += 4;
    const g = [];
    const img = document.createElement('canvas');
    img.width = Math.max(1, Math.round(L.pw * 2));
    img.height = Math.max(1, Math.round(L.ph * 2));
    const ictx = img.getContext('2d');
    if (ictx) {
      ictx.scale(2, 2);
      this.paintCells(ictx, 0, 0, L.pw, L.ph);
    }
    g.push(`<image x="${L.left}" y="${L.top}" width="${L.pw}" height="${L.ph}" preserveAspectRatio="none" href="${img.toDataURL('image/png')}"/>`);
    g.push(`<rect x="${L.left}" y="${L.top}" width="${L.pw}" height="${L.ph}" fill="none" stroke="#5d6573"/>`);
    for (const t of L.xTicks) g.push(svgText(L.left + t.pos * L.cw, L.top + L.ph + 14, t.text, { anchor: 'middle', tick: t.cell ? undefined : { axis: 'x', value: t.value }, role: t.cell ? 'cell' : undefined }));
    g.push(svgText(L.left + L.pw / 2, L.top + L.ph + 30, this.spec.xLabel, { anchor: 'middle', role: 'axis-label' }));
    for (const t of L.yTicks) g.push(svgText(L.left - 4, L.top + L.ph - t.pos * L.ch + 4, t.text, { anchor: 'end', tick: t.cell ? undefined : { axis: 'y', value: t.value }, role: t.cell ? 'cell' : undefined }));
    g.push(svgText(13, L.top + L.ph / 2, this.spec.yLabel, { anchor: 'middle', rotate: true, role: 'axis-label' }));
    const bx = L.left + L.pw + 12;
    if (this.domain) {
      const [lo, hi] = this.domain;
      const gid = `cbar-${Math.random().toString(36).slice(2, 9)}`;
      const stops = Array.from({ length: 9 }, (_, k) => `<stop offset="${k / 8}" stop-color="${rgbHex(viridis(1 - k / 8))}"/>`).join('');
      g.push(`<defs><linearGradient id="${gid}" x1="0" y1="0" x2="0" y2="1">${stops}</linearGradient></defs>`);
      g.push(`<rect x="${bx}" y="${L.top}" width="${L.barW}" height="${L.ph}" fill="url(#${gid})" stroke="#5d6573"/>`);
      for (const t of L.barTicks) {
        const ty = L.top + L.ph - ((t.value - lo) / (hi - lo || 1)) * L.ph;
        g.push(`<line x1="${bx + L.barW}" x2="${bx + L.barW + 3}" y1="${ty.toFixed(1)}" y2="${ty.toFixed(1)}" stroke="#1d2330"/>`);
        g.push(svgText(bx + L.barW + 4, ty + 4, t.text, { tick: { axis: 'c', value: t.value } }));
      }
    }
    if (this.spec.valueUnit) g.push(svgText(bx, L.top - 10, this.spec.valueUnit, { role: 'unit' }));
    const clip = `hm-${Math.random().toString(36).slice(2, 9)}`;
    g.push(`<defs><clipPath id="${clip}"><rect x="${L.left}" y="${L.top}" width="${L.pw}" height="${L.ph}"/></clipPath></defs><g clip-path="url(#${clip})" fill="none">`);
    for (const line of L.lines) {
      const pts = line.pts.map(([x, yy]) => `${x.toFixed(1)},${yy.toFixed(1)}`).join(' ');
      g.push(`<polyline points="${pts}" stroke="#fff" stroke-width="3"/>`);
      g.push(`<polyline points="${pts}" stroke="${line.color}" stroke-width="1.5"${line.dashed ? ' stroke-dasharray="5 3"' : ''}/>`);
    }
    g.push('</g>');
    for (const n of L.names) {
      if (!n) continue;
      g.push(`<rect x="${n.box.x0.toFixed(1)}" y="${n.box.y0.toFixed(1)}" width="${(n.box.x1 - n.box.x0).toFixed(1)}" height="${(n.box.y1 - n.box.y0).toFixed(1)}" fill="#fff" fill-opacity="0.9"/>`);
      g.push(svgText(n.x, n.y, n.text, { fill: darker(n.color), role: 'line-name' }));
    }
    for (const m of this.marks) g.push(svgText(L.left + (m.xi + 0.5) * L.cw, L.top + L.ph - (m.yi + 0.5) * L.ch + 4, m.text, { anchor: 'middle', fill: '#b3261e', role: 'mark' }));
    out.push(`<g transform="translate(0 ${y})">${g.join('\n')}</g>`);
    y += L.cssH;
    for (const line of wrap(`Colour: ${this.spec.valueLabel}.`, width - 8)) {
      y += 14;
      out.push(svgText(4, y, line, { fill: '#5d6573', role: 'note' }));
    }
    const unnamed = L.names.filter((n) => !n).length;
    if (unnamed) {
      y += 14;
      out.push(svgText(4, y, `${unnamed} line names found no free place.`, { fill: '#b3261e', role: 'note' }));
    }
    return { width, height: Math.ceil(y + 6), body: out.join('\n') };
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
      unnamedLines: this.unnamed ?? 0,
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
 * @param {[number, number][]} pts CSS px
 */
function strokePath(ctx, pts) {
  ctx.beginPath();
  pts.forEach(([x, y], i) => (i === 0 ? ctx.moveTo(x, y) : ctx.lineTo(x, y)));
  ctx.stroke();
}

/**
 * Points along a polyline, from its end back to its start, about `step` px apart.
 * @param {[number, number][]} pts
 * @param {number} step
 * @returns {[number, number][]}
 */
function pointsAlong(pts, step) {
  if (pts.length === 1) return [pts[0]];
  /** @type {[number, number][]} */
  const out = [];
  for (let i = pts.length - 1; i > 0; i--) {
    const [x1, y1] = pts[i];
    const [x0, y0] = pts[i - 1];
    const n = Math.max(1, Math.ceil(Math.hypot(x1 - x0, y1 - y0) / step));
    for (let k = 0; k < n; k++) out.push([x1 + ((x0 - x1) * k) / n, y1 + ((y0 - y1) * k) / n]);
  }
  out.push(pts[0]);
  return out;
}

/**
 * The ticks of a map's axis, as positions in cells (0.5 = the first cell's centre): the cells'
 * own values when they are at most 10 and each has at most three significant digits (a grid
 * the user typed: 100, 400, 700 rpm), else round values placed where they fall between the
 * cells (ticks.js).
 * @param {number[]} values increasing
 * @param {number} lengthPx
 * @param {number} spacingPx
 * @param {boolean} cells whether few round cells may be labelled with their own values
 * @returns {{value: number, text: string, pos: number, cell: boolean}[]}
 */
function cellTicks(values, lengthPx, spacingPx, cells) {
  const n = values.length;
  if (n === 0) return [];
  if (cells && n <= 10 && values.every((v) => Number(v.toPrecision(3)) === v) && lengthPx / n >= spacingPx * 0.6) {
    return values.map((v, i) => ({ value: v, text: short(v), pos: i + 0.5, cell: true }));
  }
  const lo = values[0];
  const hi = values[n - 1];
  return axisTicks({ min: lo, max: hi }, lengthPx * ((n - 1) / n), spacingPx).map((t) => ({ ...t, pos: fractionalIndex(values, t.value) + 0.5, cell: false }));
}

/**
 * A line's colour made dark enough to be read on white (the order lines are light on the map).
 * @param {string} hex
 */
function darker(hex) {
  if (!/^#[0-9a-f]{6}$/i.test(hex)) return hex;
  const n = parseInt(hex.slice(1), 16);
  const rgb = [n >> 16, (n >> 8) & 255, n & 255];
  const lum = (0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]) / 255;
  if (lum < 0.55) return hex;
  const f = 0.55 / lum;
  return rgbHex(/** @type {[number, number, number]} */ (rgb.map((c) => Math.round(c * f))));
}

/** @param {number} v */
export function short(v) {
  if (!Number.isFinite(v)) return '—';
  const a = Math.abs(v);
  if (a !== 0 && (a < 1e-3 || a >= 1e5)) return v.toExponential(2);
  return String(Number(v.toPrecision(3)));
}
