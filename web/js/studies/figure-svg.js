// @ts-check
// A study figure as a file for a slide or a paper: every plot and map of the figure redrawn as
// SVG from its own data (plots) or its own layout (maps, whose cells go in as one PNG image),
// two to a row, under the figure's title and over a caption of its settings (study, grid,
// road class and seeds, model, run-spec version, link). The PNG is that SVG rendered at twice
// its size (plot-export.js's svgToPng, as the Run view's panels do).
//
// Layout rules, checked by tests/e2e/figure-check.test.mjs on every figure the page makes:
// every text box inside the SVG and none over another; the legend under the axes (it covers
// no data); the names of the guide lines (natural frequencies, orders) in a strip above the
// axes, one row per clash; the labels of points inside the axes but clear of each other;
// ticks from ticks.js (round values; tick texts carry their value in `data-tick`).

import { escapeXml } from '../plot-export.js';
import { linearTicks, logTicks, tickTexts } from './ticks.js';

const SVG_NS = 'http://www.w3.org/2000/svg';
export const FONT = 'DejaVu Sans, Arial, sans-serif';
const FONT_PX = 11;
const ROW_PX = 14;
/** The x ticks' baseline under the axes (px): clear of the lowest y tick's text. */
const X_TICK_PX = 17;
/** Room kept between two text boxes (px). */
const PAD = 2;

/** @type {CanvasRenderingContext2D | null} */
let measurer = null;
/**
 * A text's width in the SVG's font (px).
 * @param {string} text
 * @param {number} [size]
 * @param {boolean} [bold]
 */
export function textWidth(text, size = FONT_PX, bold = false) {
  if (!measurer) measurer = document.createElement('canvas').getContext('2d');
  if (!measurer) return text.length * size * 0.62;
  measurer.font = `${bold ? '600 ' : ''}${size}px ${FONT}`;
  // A little more than measured: the SVG renderer's hinting differs by a fraction of a pixel.
  return Math.ceil(measurer.measureText(text).width * 1.04 + 1);
}

/**
 * Words broken into lines no wider than `width` px.
 * @param {string} text
 * @param {number} width
 * @param {number} [size]
 * @param {boolean} [bold]
 */
export function wrap(text, width, size = FONT_PX, bold = false) {
  /** @type {string[]} */
  const lines = [];
  let cur = '';
  for (const w of text.split(/\s+/).filter(Boolean)) {
    const next = cur ? `${cur} ${w}` : w;
    if (cur && textWidth(next, size, bold) > width) {
      lines.push(cur);
      cur = w;
    } else cur = next;
  }
  if (cur) lines.push(cur);
  return lines.length ? lines : [''];
}

/** @typedef {{x0: number, y0: number, x1: number, y1: number}} Box */
/** @param {Box} a @param {Box} b */
function meet(a, b) {
  return a.x0 < b.x1 + PAD && b.x0 < a.x1 + PAD && a.y0 < b.y1 + PAD && b.y0 < a.y1 + PAD;
}

/**
 * A text element (baseline at y).
 * @param {number} x
 * @param {number} y
 * @param {string} text
 * @param {{anchor?: string, size?: number, bold?: boolean, fill?: string, tick?: {axis: string, value: number, log?: boolean}, rotate?: boolean, role?: string}} [o]
 */
export function svgText(x, y, text, o = {}) {
  const attrs = [
    o.rotate ? `transform="translate(${x.toFixed(1)} ${y.toFixed(1)}) rotate(-90)" x="0" y="0"` : `x="${x.toFixed(1)}" y="${y.toFixed(1)}"`,
    o.anchor && o.anchor !== 'start' ? `text-anchor="${o.anchor}"` : '',
    o.size && o.size !== FONT_PX ? `font-size="${o.size}"` : '',
    o.bold ? 'font-weight="600"' : '',
    `fill="${escapeXml(o.fill ?? '#1d2330')}"`,
    o.tick ? `data-axis="${o.tick.axis}" data-tick="${o.tick.value}"${o.tick.log ? ' data-log="1"' : ''}` : '',
    o.role ? `data-role="${o.role}"` : '',
  ].filter(Boolean);
  return `<text ${attrs.join(' ')}>${escapeXml(text)}</text>`;
}

/**
 * A part of a figure: its SVG body drawn from (0, 0), its size.
 * @typedef {{width: number, height: number, body: string}} Part
 */

/**
 * @typedef {object} AxisSpec
 * @property {number} min
 * @property {number} max
 * @property {boolean} [log]
 * @property {string[]} [categories] a categorical x axis: category i at x = i + 1
 */

/**
 * The ticks of an axis in data units, with their texts.
 * @param {AxisSpec} a
 * @param {number} lengthPx the axis's length, for the count
 * @param {number} spacingPx the least space per tick
 * @param {number} [minCount] ask for at least this many (a short colour bar still gets two or three)
 * @returns {{value: number, text: string}[]}
 */
export function axisTicks(a, lengthPx, spacingPx, minCount = 2) {
  if (a.categories) return a.categories.map((c, i) => ({ value: i + 1, text: c }));
  let count = Math.max(minCount, Math.floor(lengthPx / spacingPx));
  let values = a.log ? logTicks(a.min, a.max) : linearTicks(a.min, a.max, count);
  // A 1-2-5 step can leave one tick in a short range (1.6 to 8 at a step of 5): ask for more.
  while (!a.log && values.length < 2 && count < 12 && a.max > a.min) values = linearTicks(a.min, a.max, ++count);
  const texts = a.log ? values.map((v) => tickTexts([v])[0]) : tickTexts(values);
  return values.map((v, i) => ({ value: v, text: texts[i] }));
}

/**
 * @typedef {object} SvgCurve
 * @property {string} label
 * @property {string} color
 * @property {number[]} [dash]
 * @property {number} [width]
 * @property {boolean} [points]
 * @property {boolean} [line]
 * @property {boolean} [legend]
 * @property {boolean} [bars] drawn as one of a group of bars at each x
 * @property {(number | null)[]} y
 */

/**
 * @typedef {object} SvgPlot
 * @property {string} title
 * @property {string} xLabel
 * @property {string} yLabel
 * @property {number[]} x
 * @property {SvgCurve[]} curves
 * @property {AxisSpec} xAxis
 * @property {AxisSpec} yAxis
 * @property {[number, number][]} [bands] [upper, lower] curve indices, filled between
 * @property {{lo: number, hi: number, bar: number}[]} [whiskers]
 * @property {{value: number, label: string, color: string}[]} [xGuides] vertical lines, named above the axes
 * @property {{value: number, label: string, color: string}[]} [yGuides] horizontal lines, named in the legend
 * @property {{x: number, y: number, text: string, color: string}[]} [labels] labelled points (y NaN: a mark on the x axis, named under the legend)
 * @property {string} [note] a line under the legend
 */

/** The bars' width: this fraction of the space between two categories, shared by the group. */
const GROUP_FRACTION = 0.7;

/**
 * One plot as SVG.
 * @param {SvgPlot} p
 * @param {number} W the part's width (px)
 * @param {number} plotH the axes' height (px)
 * @returns {Part}
 */
export function plotPart(p, W, plotH) {
  const out = [];
  const titleLines = wrap(p.title, W - 8, 12, true);
  let y = 0;
  for (const t of titleLines) {
    y += 16;
    out.push(svgText(4, y, t, { size: 12, bold: true, role: 'title' }));
  }
  // y ticks first: their widths set the left margin.
  const yTicks = axisTicks(p.yAxis, plotH, 34);
  const yTickW = Math.max(0, ...yTicks.map((t) => textWidth(t.text)));
  const yLabelLines = wrap(p.yLabel, plotH - 12, FONT_PX, true);
  const left = 6 + ROW_PX * yLabelLines.length + yTickW + 9;
  const right = 10;
  const pw = W - left - right;
  const xTicksRaw = axisTicks(p.xAxis, pw, 64);
  const xpos = scaleOf(p.xAxis, 0, pw);
  // Category names wrapped into the space of one category.
  const slot = p.xAxis.categories ? pw / Math.max(1, p.xAxis.categories.length) - 4 : Infinity;
  const xTicks = xTicksRaw.map((t) => ({ ...t, lines: p.xAxis.categories ? wrap(t.text, slot) : [t.text] }));
  // The guides' names above the axes: each in the first row where it meets no other.
  /** @type {{text: string, color: string, x: number, row: number, w: number}[]} */
  const names = [];
  /** @type {Box[]} */
  const taken = [];
  for (const g of p.xGuides ?? []) {
    const gx = xpos(g.value);
    if (!(gx >= -0.5 && gx <= pw + 0.5)) continue;
    const w = textWidth(g.label);
    const x = Math.max(-left + 4, Math.min(gx - w / 2, pw + right - 4 - w));
    let row = 0;
    while (taken.some((b) => meet(b, { x0: x, x1: x + w, y0: row * ROW_PX, y1: row * ROW_PX + ROW_PX - 3 }))) row++;
    taken.push({ x0: x, x1: x + w, y0: row * ROW_PX, y1: row * ROW_PX + ROW_PX - 3 });
    names.push({ text: g.label, color: g.color, x, row, w });
  }
  const nameRows = names.length ? Math.max(...names.map((n) => n.row)) + 1 : 0;
  const top = y + 10 + nameRows * ROW_PX + (nameRows ? 2 : 0);
  const ox = left;
  const oy = top;
  for (const n of names) out.push(svgText(ox + n.x, top - 4 - (nameRows - 1 - n.row) * ROW_PX, n.text, { fill: n.color, role: 'guide' }));
  const ypos = scaleOf(p.yAxis, plotH, 0);
  const X = (/** @type {number} */ v) => ox + xpos(v);
  const Y = (/** @type {number} */ v) => oy + ypos(v);
  // Frame, grid and ticks.
  out.push(`<rect x="${ox}" y="${oy}" width="${pw}" height="${plotH}" fill="none" stroke="#9aa3ad"/>`);
  for (const t of yTicks) {
    const ty = Y(t.value);
    if (!(ty >= oy - 0.5 && ty <= oy + plotH + 0.5)) continue;
    out.push(`<line x1="${ox}" x2="${ox + pw}" y1="${ty.toFixed(1)}" y2="${ty.toFixed(1)}" stroke="#0000001a"/>`);
    out.push(svgText(ox - 5, ty + 4, t.text, { anchor: 'end', tick: { axis: 'y', value: t.value, log: p.yAxis.log } }));
  }
  let xTickRows = 1;
  for (const t of xTicks) {
    const tx = X(t.value);
    if (!(tx >= ox - 0.5 && tx <= ox + pw + 0.5)) continue;
    if (!p.xAxis.categories) out.push(`<line x1="${tx.toFixed(1)}" x2="${tx.toFixed(1)}" y1="${oy}" y2="${oy + plotH}" stroke="#0000001a"/>`);
    xTickRows = Math.max(xTickRows, t.lines.length);
    t.lines.forEach((line, k) => out.push(svgText(tx, oy + plotH + X_TICK_PX + k * ROW_PX, line, { anchor: 'middle', tick: k === 0 && !p.xAxis.categories ? { axis: 'x', value: t.value, log: p.xAxis.log } : undefined, role: p.xAxis.categories ? 'category' : undefined })));
  }
  const xLabelY = oy + plotH + X_TICK_PX + xTickRows * ROW_PX + 4;
  out.push(svgText(ox + pw / 2, xLabelY, p.xLabel, { anchor: 'middle', bold: true, role: 'axis-label' }));
  yLabelLines.forEach((line, k) => out.push(svgText(6 + ROW_PX * (k + 1) - 3, oy + plotH / 2, line, { anchor: 'middle', bold: true, rotate: true, role: 'axis-label' })));
  // The data, clipped to the axes.
  const clip = `clip-${Math.random().toString(36).slice(2, 9)}`;
  out.push(`<defs><clipPath id="${clip}"><rect x="${ox}" y="${oy}" width="${pw}" height="${plotH}"/></clipPath></defs>`);
  out.push(`<g clip-path="url(#${clip})">`);
  for (const [hi, lo] of p.bands ?? []) {
    const a = p.curves[hi];
    const b = p.curves[lo];
    /** @type {string[]} */
    const upper = [];
    /** @type {string[]} */
    const lower = [];
    p.x.forEach((xv, i) => {
      const u = a.y[i];
      const l = b.y[i];
      if (u == null || l == null || !Number.isFinite(u) || !Number.isFinite(l)) return;
      upper.push(`${X(xv).toFixed(2)},${Y(u).toFixed(2)}`);
      lower.unshift(`${X(xv).toFixed(2)},${Y(l).toFixed(2)}`);
    });
    if (upper.length > 1) out.push(`<polygon points="${[...upper, ...lower].join(' ')}" fill="${escapeXml(a.color)}" fill-opacity="0.18" stroke="none"/>`);
  }
  const barCurves = p.curves.map((c, i) => (c.bars ? i : -1)).filter((i) => i >= 0);
  const groupW = p.x.length > 1 ? Math.abs(xpos(p.x[1]) - xpos(p.x[0])) * GROUP_FRACTION : pw * 0.5;
  const barW = barCurves.length ? groupW / barCurves.length : 0;
  /** @param {number} ci @param {number} xv */
  const barCentre = (ci, xv) => X(xv) - groupW / 2 + barW * (barCurves.indexOf(ci) + 0.5);
  const y0 = Y(p.yAxis.log ? p.yAxis.min : Math.max(p.yAxis.min, Math.min(0, p.yAxis.max)));
  p.curves.forEach((c, ci) => {
    if (c.bars) {
      p.x.forEach((xv, i) => {
        const v = c.y[i];
        if (v == null || !Number.isFinite(v)) return;
        const yv = Y(v);
        out.push(`<rect x="${(barCentre(ci, xv) - barW / 2 + 0.5).toFixed(2)}" y="${Math.min(yv, y0).toFixed(2)}" width="${Math.max(1, barW - 1).toFixed(2)}" height="${Math.abs(y0 - yv).toFixed(2)}" fill="${escapeXml(c.color)}"/>`);
      });
      return;
    }
    if (c.line !== false) {
      for (const run of runsOf(p.x, c.y, X, Y)) out.push(`<polyline points="${run}" fill="none" stroke="${escapeXml(c.color)}" stroke-width="${c.width ?? 1.5}"${c.dash ? ` stroke-dasharray="${c.dash.join(' ')}"` : ''} stroke-linejoin="round"/>`);
    }
    if (c.points) {
      p.x.forEach((xv, i) => {
        const v = c.y[i];
        if (v != null && Number.isFinite(v)) out.push(`<circle cx="${X(xv).toFixed(2)}" cy="${Y(v).toFixed(2)}" r="3" fill="${escapeXml(c.color)}"/>`);
      });
    }
  });
  for (const w of p.whiskers ?? []) {
    p.x.forEach((xv, i) => {
      const a = p.curves[w.lo].y[i];
      const b = p.curves[w.hi].y[i];
      if (a == null || b == null || !Number.isFinite(a) || !Number.isFinite(b)) return;
      const cx = barCentre(w.bar, xv);
      const cap = Math.max(3, barW * 0.3);
      out.push(`<path d="M${cx.toFixed(2)} ${Y(a).toFixed(2)}V${Y(b).toFixed(2)}M${(cx - cap).toFixed(2)} ${Y(a).toFixed(2)}h${(2 * cap).toFixed(2)}M${(cx - cap).toFixed(2)} ${Y(b).toFixed(2)}h${(2 * cap).toFixed(2)}" stroke="#1d2330" stroke-width="1.5" fill="none"/>`);
    });
  }
  for (const g of p.xGuides ?? []) {
    const gx = X(g.value);
    if (gx >= ox - 0.5 && gx <= ox + pw + 0.5) out.push(`<line x1="${gx.toFixed(1)}" x2="${gx.toFixed(1)}" y1="${oy}" y2="${oy + plotH}" stroke="${escapeXml(g.color)}" stroke-dasharray="4 3"/>`);
  }
  for (const g of p.yGuides ?? []) {
    const gy = Y(g.value);
    if (gy >= oy - 0.5 && gy <= oy + plotH + 0.5) out.push(`<line x1="${ox}" x2="${ox + pw}" y1="${gy.toFixed(1)}" y2="${gy.toFixed(1)}" stroke="${escapeXml(g.color)}" stroke-dasharray="4 3"/>`);
  }
  out.push('</g>');
  // Labelled points: inside the axes, above or below their point, clear of one another.
  /** @type {Box[]} */
  const placed = [];
  /** @type {string[]} */
  const bottomNotes = [];
  for (const l of p.labels ?? []) {
    const lx = X(l.x);
    if (!(lx >= ox - 1 && lx <= ox + pw + 1)) continue;
    if (!Number.isFinite(l.y)) {
      out.push(svgText(lx, oy + plotH - 3, '✕', { anchor: 'middle', fill: l.color, role: 'mark' }));
      placed.push({ x0: lx - 4, x1: lx + 4, y0: oy + plotH - 13, y1: oy + plotH - 1 });
      bottomNotes.push(l.text);
      continue;
    }
    const ly = Y(l.y);
    out.push(`<circle cx="${lx.toFixed(2)}" cy="${ly.toFixed(2)}" r="3.5" fill="${escapeXml(l.color)}"/>`);
    const w = textWidth(l.text);
    const tx = Math.max(ox + 1, Math.min(lx - w / 2, ox + pw - w - 1));
    for (let k = 0; k < 40; k++) {
      const base = k % 2 === 0 ? ly - 6 - ROW_PX * (k / 2) : ly + 14 + ROW_PX * ((k - 1) / 2);
      const box = { x0: tx, x1: tx + w, y0: base - 10, y1: base + 2 };
      if (box.y0 < oy || box.y1 > oy + plotH) continue;
      if (placed.some((b) => meet(b, box))) continue;
      placed.push(box);
      out.push(svgText(tx, base, l.text, { fill: l.color, role: 'point-label' }));
      break;
    }
  }
  // The legend under the axes: swatch and label, as many to a row as fit.
  let ly = xLabelY + 8;
  /** @type {{text: string, color: string, dash?: number[], bar?: boolean}[]} */
  const entries = [
    ...p.curves.filter((c) => c.legend !== false).map((c) => ({ text: c.label, color: c.color, dash: c.dash, bar: c.bars })),
    ...(p.yGuides ?? []).map((g) => ({ text: g.label, color: g.color, dash: [4, 3] })),
  ];
  let lx = 4;
  ly += ROW_PX;
  for (const e of entries) {
    const lines = wrap(e.text, W - 34);
    const w = 24 + Math.max(...lines.map((l) => textWidth(l)));
    if (lx > 4 && lx + w > W - 4) {
      lx = 4;
      ly += ROW_PX;
    }
    if (e.bar) out.push(`<rect x="${lx}" y="${ly - 9}" width="16" height="9" fill="${escapeXml(e.color)}"/>`);
    else out.push(`<line x1="${lx}" x2="${lx + 16}" y1="${ly - 4}" y2="${ly - 4}" stroke="${escapeXml(e.color)}" stroke-width="2"${e.dash ? ` stroke-dasharray="${e.dash.join(' ')}"` : ''}/>`);
    lines.forEach((l, k) => out.push(svgText(lx + 22, ly + k * ROW_PX, l, { role: 'legend' })));
    ly += (lines.length - 1) * ROW_PX;
    lx += w + 14;
  }
  for (const note of [...(p.note ? [p.note] : []), ...(bottomNotes.length ? [`✕ stopped: ${bottomNotes.join('; ')}`] : [])]) {
    for (const line of wrap(note, W - 8)) {
      ly += ROW_PX;
      out.push(svgText(4, ly, line, { fill: '#5d6573', role: 'note' }));
    }
  }
  return { width: W, height: Math.ceil(ly + 8), body: out.join('\n') };
}

/**
 * Data → px along an axis of `length` px (from `a` px at min to `b` px at max).
 * @param {AxisSpec} axis
 * @param {number} a
 * @param {number} b
 */
function scaleOf(axis, a, b) {
  const { min, max } = axis;
  if (axis.log) {
    const l0 = Math.log10(min);
    const l1 = Math.log10(max);
    return (/** @type {number} */ v) => a + ((Math.log10(v) - l0) / (l1 - l0 || 1)) * (b - a);
  }
  return (/** @type {number} */ v) => a + ((v - min) / (max - min || 1)) * (b - a);
}

/**
 * A curve's unbroken stretches as polyline point lists.
 * @param {number[]} x
 * @param {(number | null)[]} y
 * @param {(v: number) => number} X
 * @param {(v: number) => number} Y
 */
function runsOf(x, y, X, Y) {
  /** @type {string[]} */
  const runs = [];
  /** @type {string[]} */
  let cur = [];
  for (let i = 0; i < x.length; i++) {
    const v = y[i];
    if (v == null || !Number.isFinite(v) || !Number.isFinite(x[i])) {
      if (cur.length > 1) runs.push(cur.join(' '));
      cur = [];
      continue;
    }
    cur.push(`${X(x[i]).toFixed(2)},${Y(v).toFixed(2)}`);
  }
  if (cur.length > 1) runs.push(cur.join(' '));
  return runs;
}

/**
 * A figure: its title, its parts `columns` to a row, its caption; one SVG document.
 * @param {string} title
 * @param {Part[]} parts
 * @param {string[]} caption lines of the settings
 * @param {number} columns
 */
export function figureSvg(title, parts, caption, columns) {
  const colW = Math.max(...parts.map((p) => p.width), 300);
  const W = columns * colW + (columns + 1) * 12;
  const out = [];
  let y = 8;
  for (const line of wrap(title, W - 24, 14, true)) {
    y += 18;
    out.push(svgText(12, y, line, { size: 14, bold: true, role: 'title' }));
  }
  y += 8;
  for (let i = 0; i < parts.length; i += columns) {
    const row = parts.slice(i, i + columns);
    row.forEach((p, k) => out.push(`<g data-part="${i + k}" transform="translate(${12 + k * (colW + 12)} ${y})">\n${p.body}\n</g>`));
    y += Math.max(...row.map((p) => p.height)) + 10;
  }
  out.push(`<line x1="12" x2="${W - 12}" y1="${y}" y2="${y}" stroke="#c7ccd3"/>`);
  y += 4;
  for (const c of caption) {
    for (const line of wrapHard(c, W - 24)) {
      y += ROW_PX;
      out.push(svgText(12, y, line, { fill: '#5d6573', role: 'caption' }));
    }
  }
  const H = Math.ceil(y + 10);
  return `<svg xmlns="${SVG_NS}" width="${W}" height="${H}" viewBox="0 0 ${W} ${H}" font-family="${FONT}" font-size="${FONT_PX}">\n<rect width="${W}" height="${H}" fill="#fff"/>\n${out.join('\n')}\n</svg>\n`;
}

/**
 * Like `wrap`, but a word longer than the line (a link) is cut where it must.
 * @param {string} text
 * @param {number} width
 */
function wrapHard(text, width) {
  return wrap(text, width).flatMap((line) => {
    if (textWidth(line) <= width) return [line];
    /** @type {string[]} */
    const pieces = [];
    let cur = '';
    for (const ch of line) {
      if (cur && textWidth(cur + ch) > width) {
        pieces.push(cur);
        cur = '';
      }
      cur += ch;
    }
    if (cur) pieces.push(cur);
    return pieces;
  });
}
