// @ts-check
// What every study figure shares: the plan, the cells by grid index as they stream in, the
// `done` summary; the fixed-y option; a redraw at most once per display frame; the numbers as
// JSON (deterministic: the cells in grid order without their arrival counters, no wall time)
// and the colours of a line family.

import { YAxisFix } from './y-axis-fix.js';
import { plotColors } from '../palette.js';
import { viridis, rgbHex } from './color-scale.js';
import { displayOfUnit } from '../units.js';
import { textWidth } from './figure-svg.js';

/**
 * @typedef {object} Table
 * @property {string[]} columns
 * @property {unknown[][]} rows
 */

export class FigureBase {
  /**
   * @param {HTMLElement} root emptied and filled by the figure
   * @param {any} plan the study's `plan` line
   * @param {{indices?: {name: string, label: string, unit: string}[], yFix?: YAxisFix}} context what the page knows
   *   (hello.indices) and the view's fixed-y option, shared by its figures (a locked range stays
   *   locked for the next study's plot of the same id)
   */
  constructor(root, plan, context) {
    this.root = root;
    this.plan = plan;
    this.context = context;
    /** @type {Map<number, any>} by grid index */
    this.cells = new Map();
    /** @type {any} */
    this.summary = null;
    this.yFix = context.yFix ?? new YAxisFix();
    this.dirty = false;
    /** @type {number | null} */
    this.frame = null;
    /** @type {{destroy: () => void}[]} */
    this.parts = [];
    root.replaceChildren();
  }

  /** @param {any} cell */
  addCell(cell) {
    this.cells.set(Number(cell.index), cell);
    this.schedule();
  }

  /** @param {any} done */
  setDone(done) {
    this.summary = done.summary ?? null;
    this.schedule();
  }

  /**
   * Redraws on the next display frame (several cells in one frame cost one redraw). The
   * figures' constructors schedule their first draw too: a figure built with its first cell
   * (the Studies view's way) is then drawn once, with that cell.
   */
  schedule() {
    this.dirty = true;
    if (this.frame !== null) return;
    this.frame = requestAnimationFrame(() => {
      this.frame = null;
      this.flush();
    });
  }

  /** Draws now if anything changed. */
  flush() {
    if (this.frame !== null) cancelAnimationFrame(this.frame);
    this.frame = null;
    if (!this.dirty) return;
    this.dirty = false;
    this.draw();
  }

  /** Draws the figure from the plan and the cells so far. */
  draw() {}

  /**
   * @param {import('./y-axis-fix.js').YMode} mode
   * @param {[number, number] | null} [typed]
   */
  setYMode(mode, typed = null) {
    this.yFix.set(mode, typed);
    this.draw();
  }

  /** The cells so far in grid order. */
  ordered() {
    return [...this.cells.entries()].sort((a, b) => a[0] - b[0]).map(([, c]) => c);
  }

  /** The indices' names, labels and units: the plan's, else the hello's. */
  indices() {
    return /** @type {{name: string, label: string, unit: string}[]} */ (this.plan.indices ?? this.context.indices ?? []);
  }

  /** The seeds of the plan (at least one entry: a study without seeds runs the spec's). */
  seeds() {
    const s = this.plan.grid?.seeds ?? this.plan.params?.seeds;
    return Array.isArray(s) && s.length ? s : [this.plan.spec?.seed ?? 1];
  }

  /** @returns {Table} */
  table() {
    return { columns: [], rows: [] };
  }

  /** The numbers as JSON: plan, cells in grid order, summary. */
  json() {
    const { type: _t, ...plan } = this.plan;
    const cells = this.ordered().map(({ type: _c, done: _d, cells: _n, ...rest }) => rest);
    return { plan, cells, summary: this.summary };
  }

  /**
   * The plots and maps of the figure in the order the file shows them, and how many to a row.
   * @returns {{parts: {svgPart: (width: number) => import('./figure-svg.js').Part}[], columns: number}}
   */
  exportLayout() {
    const parts = /** @type {any[]} */ (this.parts).filter((p) => typeof p.svgPart === 'function');
    return { parts, columns: parts.length > 1 ? 2 : 1 };
  }

  /** What the figure shows, for tests. @returns {any} */
  describe() {
    return {};
  }

  destroy() {
    if (this.frame !== null) cancelAnimationFrame(this.frame);
    for (const p of this.parts) p.destroy();
    this.parts = [];
    this.root.replaceChildren();
  }
}

/**
 * Colours of a family of n lines (one per damping): the palette's (≥ 3:1 apart) for up to
 * three, else viridis from dark to green (its light yellow end is left out: too faint on white).
 * @param {number} n
 * @returns {string[]}
 */
export function familyColors(n) {
  if (n <= 3) return plotColors(n).current;
  return Array.from({ length: n }, (_, i) => rgbHex(viridis((0.82 * i) / (n - 1))));
}

/**
 * The unit a study figure shows a quantity in, and the factor from the server's SI unit: the
 * Run view's display units (metres as millimetres), also under a spectral density's "/√Hz".
 * The one place the study figures ask for a display unit; the unit comes from the signal table
 * through the hello (units.js), the page defines none of its own.
 * @param {string} unit the server's unit ("m", "m/√Hz", "N")
 * @returns {{factor: number, unit: string}}
 */
export function studyDisplayUnit(unit) {
  const density = /\/√Hz$/.exec(unit ?? '');
  const base = density ? unit.slice(0, density.index) : unit;
  const d = displayOfUnit(base);
  const shown = d.unit === '–' ? '1' : d.unit;
  return { factor: d.factor, unit: density ? `${shown}/√Hz` : shown };
}

/**
 * Values times a display factor (null stays null).
 * @param {(number | null)[]} values
 * @param {number} factor
 */
export function scaled(values, factor) {
  return factor === 1 ? values : values.map((v) => (v === null ? null : v * factor));
}

/**
 * The unit as written after a label: "Suspension deflection RMS (m)".
 * @param {string} label
 * @param {string} unit
 */
export function withUnit(label, unit) {
  return unit ? `${label} (${unit})` : label;
}

/**
 * An axis title that fits along `lengthPx`: the label with its unit, or, when that is longer,
 * its statistic with the unit ("RMS (m/s²)", "std. dev. (N)"; the plot's title has it whole).
 * @param {string} label
 * @param {string} unit
 * @param {number} lengthPx
 */
export function fittingLabel(label, unit, lengthPx) {
  const whole = withUnit(label, unit);
  if (textWidth(whole, 12, true) <= lengthPx) return whole;
  const statistic = /(RMS|std\. dev\.|peak|mean)$/.exec(label)?.[1] ?? 'value';
  return withUnit(statistic, unit);
}

/**
 * A cell's contact time, when its run stopped on rotor–stator contact.
 * @param {any} cell
 * @returns {number | null}
 */
export function contactTime(cell) {
  const e = cell?.error;
  return e && e.kind === 'rotor-stator-contact' && typeof e.time_s === 'number' ? e.time_s : null;
}

/**
 * The short text of a cell that stopped: "contact 0.41 s" or the error's kind.
 * @param {any} cell
 */
export function stoppedText(cell) {
  const t = contactTime(cell);
  return t !== null ? `contact ${t.toFixed(2)} s` : String(cell?.error?.kind ?? 'stopped');
}
