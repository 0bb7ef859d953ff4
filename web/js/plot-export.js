// @ts-check
// A plot (or the schematic) as a file for slides: SVG redrawn from the plot's own data, scales,
// axis ticks and mode markers, PNG rendered from that SVG, CSV of the plotted data; every CSV
// starts with the run's spec and link, and every file name carries the run's settings.

import { modeLabelsOf } from './mode-markers.js';
/** @typedef {import('../vendor/uPlot.esm.js')} uPlot */

const SVG_NS = 'http://www.w3.org/2000/svg';
/** Room above the plot for its title and below it for the legend (px). */
const TITLE_PX = 22;
const LEGEND_ROW_PX = 16;

/** @param {string} s */
export function escapeXml(s) {
  return s.replace(/[<>&"']/g, (c) => ({ '<': '&lt;', '>': '&gt;', '&': '&amp;', '"': '&quot;', "'": '&apos;' })[c] ?? c);
}

/**
 * A download name from the panel and the run's share query: `hddas-<panel>-<settings>.<ext>`,
 * the settings as `name-value` joined by `_` (`v2_damping_ns_per_m-3600`), `defaults` when
 * none differs; only letters, digits, `.`, `_` and `-`.
 * @param {string} panel
 * @param {string} query the run's share query (`v=2&damping_ns_per_m=3600`)
 * @param {string} ext
 */
export function downloadName(panel, query, ext) {
  const pairs = new URLSearchParams(query);
  /** @type {string[]} */
  const parts = [];
  let version = '';
  for (const [k, v] of pairs) {
    if (k === 'v') version = `v${v}`;
    else parts.push(`${k}-${v}`);
  }
  const clean = (/** @type {string} */ s) => s.replace(/[^A-Za-z0-9._-]+/g, '_');
  const settings = [version, ...(parts.length ? parts : ['defaults'])].filter(Boolean).join('_');
  const name = `hddas-${clean(panel)}-${clean(settings)}`;
  return `${name.slice(0, 180)}.${ext}`;
}

/**
 * One CSV field, quoted when it holds a comma, quote or line break.
 * @param {string} s
 */
function csvField(s) {
  return /[",\n\r]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s;
}

/**
 * A CSV of columns that opens with the run's spec and link as `#` lines.
 * @param {{title: string, link: string, spec: unknown}} head
 * @param {string[]} names column headers
 * @param {ArrayLike<number | null | undefined>[]} columns
 */
export function csvText(head, names, columns) {
  const lines = [`# HDD-AS Lab: ${head.title}`, `# link: ${head.link}`, `# spec: ${JSON.stringify(head.spec)}`, names.map(csvField).join(',')];
  const n = Math.max(0, ...columns.map((c) => c.length));
  for (let i = 0; i < n; i++) {
    lines.push(columns.map((c) => {
      const v = c[i];
      return typeof v === 'number' && Number.isFinite(v) ? String(v) : '';
    }).join(','));
  }
  return lines.join('\n') + '\n';
}

/**
 * The colour a uPlot series is stroked with.
 * @param {uPlot} u
 * @param {number} i
 */
function strokeOf(u, i) {
  const s = /** @type {any} */ (u.series[i]);
  if (typeof s._stroke === 'string') return s._stroke;
  if (typeof s.stroke === 'string') return s.stroke;
  try {
    const v = typeof s.stroke === 'function' ? s.stroke(u, i) : null;
    return typeof v === 'string' ? v : '#333';
  } catch {
    return '#333';
  }
}

/**
 * The plot redrawn as SVG: title, frame, axes with the plot's own ticks, every shown series as
 * polylines (broken at gaps), the mode markers with their labels, and the legend.
 * @param {uPlot} u
 * @param {string} title
 * @returns {string}
 */
export function plotSvg(u, title) {
  const px = devicePixelRatio || 1;
  const b = { left: u.bbox.left / px, top: u.bbox.top / px, width: u.bbox.width / px, height: u.bbox.height / px };
  const shown = u.series.map((s, i) => i).filter((i) => i > 0 && u.series[i].show !== false);
  const legendRows = shown.length;
  const W = Math.round(u.width);
  const H = Math.round(u.height) + TITLE_PX + legendRows * LEGEND_ROW_PX + 6;
  const oy = TITLE_PX;
  /** @type {string[]} */
  const out = [];
  out.push(`<svg xmlns="${SVG_NS}" width="${W}" height="${H}" viewBox="0 0 ${W} ${H}" font-family="DejaVu Sans, Arial, sans-serif" font-size="11">`);
  out.push(`<rect width="${W}" height="${H}" fill="#fff"/>`);
  out.push(`<text x="8" y="15" font-size="13" font-weight="600">${escapeXml(title)}</text>`);
  out.push(`<defs><clipPath id="plot-area"><rect x="${b.left}" y="${b.top + oy}" width="${b.width}" height="${b.height}"/></clipPath></defs>`);
  // Axes: the ticks and labels uPlot drew last.
  u.axes.forEach((ax, i) => {
    const a = /** @type {any} */ (ax);
    if (a.show === false) return;
    const splits = /** @type {number[]} */ (a._splits ?? []);
    const values = /** @type {(string | number | null)[]} */ (a._values ?? []);
    const scale = a.scale ?? (i === 0 ? 'x' : 'y');
    const horizontal = a.side === 0 || a.side === 2 || (a.side === undefined && i === 0);
    // Each tick label in a group that names its axis, value and scale kind (as the study
    // figures' ticks do), so the figure check can read the ticks back (ticks.js's rule).
    const name = horizontal ? 'x' : i === 1 ? 'y' : `y${i}`;
    const log = u.scales[scale]?.distr === 3 ? ' data-log="1"' : '';
    const tickGroup = (/** @type {number} */ v, /** @type {string} */ text) => `<g data-axis="${name}" data-tick="${+v.toPrecision(12)}"${log}>${text}</g>`;
    splits.forEach((v, j) => {
      const label = values[j];
      if (v == null || label == null || label === '') return;
      const p = u.valToPos(v, scale);
      if (horizontal) {
        const x = b.left + p;
        out.push(`<line x1="${x.toFixed(1)}" x2="${x.toFixed(1)}" y1="${b.top + oy}" y2="${b.top + oy + b.height}" stroke="#0001"/>`);
        out.push(tickGroup(v, `<text x="${x.toFixed(1)}" y="${(b.top + oy + b.height + 14).toFixed(1)}" text-anchor="middle">${escapeXml(String(label))}</text>`));
      } else {
        const y = b.top + oy + p;
        out.push(`<line x1="${b.left}" x2="${b.left + b.width}" y1="${y.toFixed(1)}" y2="${y.toFixed(1)}" stroke="#0001"/>`);
        out.push(tickGroup(v, `<text x="${(b.left - 5).toFixed(1)}" y="${(y + 4).toFixed(1)}" text-anchor="end">${escapeXml(String(label))}</text>`));
      }
    });
    if (a.label) {
      if (horizontal) out.push(`<text x="${(b.left + b.width / 2).toFixed(1)}" y="${(b.top + oy + b.height + 30).toFixed(1)}" text-anchor="middle">${escapeXml(String(a.label))}</text>`);
      else {
        const cy = b.top + oy + b.height / 2;
        out.push(`<text transform="translate(12 ${cy.toFixed(1)}) rotate(-90)" text-anchor="middle">${escapeXml(String(a.label))}</text>`);
      }
    }
  });
  out.push(`<rect x="${b.left}" y="${b.top + oy}" width="${b.width}" height="${b.height}" fill="none" stroke="#999"/>`);
  // Series, clipped to the plotting area.
  out.push('<g clip-path="url(#plot-area)" fill="none" stroke-width="1.25" stroke-linejoin="round">');
  const xs = u.data[0];
  for (const i of shown) {
    const s = u.series[i];
    const ys = /** @type {(number | null | undefined)[]} */ (u.data[i]);
    const scale = s.scale ?? 'y';
    /** @type {string[]} */
    const runs = [];
    let cur = [];
    for (let k = 0; k < xs.length; k++) {
      const y = ys[k];
      const x = xs[k];
      if (y == null || !Number.isFinite(y) || x == null) {
        if (cur.length > 1) runs.push(cur.join(' '));
        cur = [];
        continue;
      }
      cur.push(`${(b.left + u.valToPos(x, 'x')).toFixed(2)},${(b.top + oy + u.valToPos(y, scale)).toFixed(2)}`);
    }
    if (cur.length > 1) runs.push(cur.join(' '));
    const dash = Array.isArray(s.dash) ? ` stroke-dasharray="${s.dash.join(' ')}"` : '';
    for (const r of runs) out.push(`<polyline points="${r}" stroke="${escapeXml(strokeOf(u, i))}"${dash}/>`);
  }
  // Mode markers and their labels, as the plot drew them.
  const marks = modeLabelsOf(u);
  for (const l of marks.lines ?? []) {
    const color = marks.placed.find((p) => p.mode === l.mode)?.color ?? '#555';
    out.push(`<line x1="${l.x.toFixed(1)}" x2="${l.x.toFixed(1)}" y1="${b.top + oy}" y2="${b.top + oy + b.height}" stroke="${escapeXml(color)}" stroke-dasharray="6 3"/>`);
  }
  out.push('</g>');
  for (const p of marks.placed) {
    // 10 px: the rows are 12 px apart, and an 11 px line of text is 13 px high (its boxes met).
    out.push(`<text x="${p.x0.toFixed(1)}" y="${(oy + b.top - 26 + 11 + 12 * p.row).toFixed(1)}" font-size="10" fill="${escapeXml(p.color)}">${escapeXml(p.text)}</text>`);
  }
  // Legend: the series' labels (with units) in their colours.
  shown.forEach((i, k) => {
    const x = 8;
    const y = Math.round(u.height) + TITLE_PX + 14 + k * LEGEND_ROW_PX;
    const s = u.series[i];
    const dash = Array.isArray(s.dash) ? ` stroke-dasharray="${s.dash.join(' ')}"` : '';
    out.push(`<line x1="${x}" x2="${x + 18}" y1="${y - 4}" y2="${y - 4}" stroke="${escapeXml(strokeOf(u, i))}" stroke-width="2"${dash}/>`);
    out.push(`<text x="${x + 24}" y="${y}">${escapeXml(String(s.label ?? ''))}</text>`);
  });
  out.push('</svg>');
  return out.join('\n');
}

/**
 * The plotted data as CSV: x, then every series (shown or not), headed by their labels. The
 * numbers are the plot's own data, in the unit its axes name (the panels draw in display units,
 * units.js); a label that names no unit of its own ("run 3", "H1 estimate") is followed by its
 * axis's label ("run 3: Eccentricity (mm)").
 * @param {uPlot} u
 * @param {{title: string, link: string, spec: unknown}} head
 */
export function plotCsv(u, head) {
  const names = u.series.map((s, i) => csvHeader(u, i));
  return csvText(head, names, /** @type {ArrayLike<number | null>[]} */ (u.data));
}

/**
 * A CSV column's header: the series' label when it ends with its axis's unit in parentheses
 * ("Eccentricity (mm)" on an axis "mm", "f (Hz)" on "frequency (Hz)"), else the label and the
 * axis's label ("linearised model: FRF H(f): dB re 1 m/m", "defaults: Eccentricity (mm)").
 * @param {uPlot} u
 * @param {number} i series index (0 is x)
 */
export function csvHeader(u, i) {
  const label = String(u.series[i].label ?? (i === 0 ? 'x' : `series ${i}`));
  const scale = i === 0 ? 'x' : (u.series[i].scale ?? 'y');
  const axis = u.axes.find((a, k) => (a.scale ?? (k === 0 ? 'x' : 'y')) === scale && a.show !== false);
  const axisLabel = axis && typeof axis.label === 'string' ? axis.label : '';
  if (!axisLabel) return label;
  const unit = /\(([^()]*)\)\s*$/.exec(axisLabel)?.[1] ?? axisLabel;
  return label.endsWith(`(${unit})`) ? label : `${label}: ${axisLabel}`;
}

/** Properties copied inline when an SVG of the page leaves it (its classes' styles stay behind). */
const INLINE_PROPS = ['fill', 'stroke', 'stroke-width', 'stroke-dasharray', 'stroke-linecap', 'stroke-linejoin', 'opacity', 'font-size', 'font-family', 'font-weight', 'display'];

/**
 * An SVG element of the page as a standalone SVG document: its computed styles written as
 * presentation attributes (not `style`, which the page's Content-Security-Policy refuses).
 * @param {SVGSVGElement} svg
 * @returns {string}
 */
export function standaloneSvg(svg) {
  const clone = /** @type {SVGSVGElement} */ (svg.cloneNode(true));
  const src = [svg, ...svg.querySelectorAll('*')];
  const dst = [clone, ...clone.querySelectorAll('*')];
  src.forEach((el, i) => {
    const cs = getComputedStyle(el);
    for (const p of INLINE_PROPS) {
      const v = cs.getPropertyValue(p);
      if (v) dst[i].setAttribute(p, v);
    }
  });
  clone.setAttribute('xmlns', SVG_NS);
  const vb = svg.viewBox.baseVal;
  clone.setAttribute('width', String(vb.width * 2));
  clone.setAttribute('height', String(vb.height * 2));
  return new XMLSerializer().serializeToString(clone);
}

/**
 * A PNG of an SVG document (rendered at its own size × scale).
 * @param {string} svgText
 * @param {number} [scale]
 * @returns {Promise<Blob>}
 */
export async function svgToPng(svgText, scale = 2) {
  const img = new Image();
  img.src = `data:image/svg+xml;charset=utf-8,${encodeURIComponent(svgText)}`;
  await img.decode();
  const canvas = document.createElement('canvas');
  canvas.width = Math.max(1, Math.round(img.naturalWidth * scale));
  canvas.height = Math.max(1, Math.round(img.naturalHeight * scale));
  const ctx = canvas.getContext('2d');
  if (!ctx) throw new Error('no 2D canvas');
  ctx.fillStyle = '#fff';
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  ctx.drawImage(img, 0, 0, canvas.width, canvas.height);
  return new Promise((resolve, reject) => canvas.toBlob((b) => (b ? resolve(b) : reject(new Error('PNG encoding failed'))), 'image/png'));
}

/**
 * Saves a blob under a name (a download).
 * @param {Blob} blob
 * @param {string} name
 */
export function saveBlob(blob, name) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
}

/**
 * The text of a table's cells, row by row (header rows included), each cell's text with its
 * white space collapsed.
 * @param {HTMLTableElement} table
 * @returns {string[][]}
 */
export function tableCells(table) {
  return [...table.rows].map((r) => [...r.cells].map((c) => (c.textContent ?? '').replace(/\s+/g, ' ').trim()));
}

/** Width of one character of the table SVG's text (px, 13 px sans-serif, a generous mean). */
const TABLE_CHAR_PX = 7.4;
const TABLE_ROW_PX = 22;

/**
 * A table (the indices, the modes) as an SVG for slides: its title, then its rows as text in
 * columns as wide as their longest cell, the header row bold and ruled off.
 * @param {string[][]} rows cells, the first row the header
 * @param {string} title
 */
export function tableSvg(rows, title) {
  const cols = Math.max(0, ...rows.map((r) => r.length));
  const widths = Array.from({ length: cols }, (_, j) => 16 + TABLE_CHAR_PX * Math.max(1, ...rows.map((r) => (r[j] ?? '').length)));
  const width = Math.ceil(Math.max(widths.reduce((a, b) => a + b, 0), TABLE_CHAR_PX * title.length) + 16);
  const height = TITLE_PX + 8 + TABLE_ROW_PX * rows.length + 8;
  const parts = [
    `<svg xmlns="${SVG_NS}" width="${width}" height="${height}" viewBox="0 0 ${width} ${height}" font-family="sans-serif" font-size="13">`,
    `<rect width="${width}" height="${height}" fill="#fff"/>`,
    `<text x="8" y="18" font-weight="600" font-size="14" fill="#1b1f24">${escapeXml(title)}</text>`,
  ];
  rows.forEach((r, i) => {
    const y = TITLE_PX + 8 + TABLE_ROW_PX * (i + 1) - 7;
    let x = 8;
    r.forEach((cell, j) => {
      parts.push(`<text x="${x.toFixed(1)}" y="${y}" fill="#1b1f24"${i === 0 ? ' font-weight="600"' : ''}>${escapeXml(cell)}</text>`);
      x += widths[j];
    });
    if (i === 0) parts.push(`<line x1="8" x2="${width - 8}" y1="${y + 7}" y2="${y + 7}" stroke="#9aa3ad"/>`);
  });
  parts.push('</svg>');
  return parts.join('\n');
}

/**
 * The cells of a table for its CSV: a cell's `data-csv` (the full-precision number in the
 * unit of its row or column, which the index table sets) where it has one, else its text.
 * @param {HTMLTableElement} table
 * @returns {string[][]}
 */
export function tableCsvCells(table) {
  return [...table.rows].map((r) =>
    [...r.cells].map((c) => (c instanceof HTMLElement && c.dataset.csv !== undefined ? c.dataset.csv : (c.textContent ?? '').replace(/\s+/g, ' ').trim())),
  );
}

/**
 * A table as CSV, headed by the run's spec and link like every CSV of the page.
 * @param {string[][]} rows cells, the first row the header (tableCsvCells)
 * @param {{title: string, link: string, spec: unknown}} head
 */
export function tableCsv(rows, head) {
  const lines = [`# HDD-AS Lab: ${head.title}`, `# link: ${head.link}`, `# spec: ${JSON.stringify(head.spec)}`];
  for (const r of rows) lines.push(r.map(csvField).join(','));
  return `${lines.join('\n')}\n`;
}
