// @ts-check
// The six evaluation indices: this run, its change against the previous run, the pinned run A.
// Each value cell carries the exact JSON number text in data-value (and on hover).

import { formatValue, formatPercent, relativeChangePercent } from './format.js';
import { displayUnit } from './units.js';

/**
 * A table row: `factor` scales the SI value to the displayed unit.
 * @typedef {{key: string, label: string, unit: string, factor: number, siUnit: string}} Row
 */
/**
 * The indices of one run: the values and their exact number texts.
 * @typedef {{values: Record<string, number>, raw: Record<string, string>}} IndexValues
 */

export class IndexTable {
  /**
   * @param {HTMLTableElement} table
   * @param {import('./protocol.js').IndexInfo[]} indices `hello.indices`: the rows in report order
   */
  constructor(table, indices) {
    this.table = table;
    const body = table.tBodies[0];
    if (!body) throw new Error('the indices table has no body');
    this.body = body;
    /** @type {Row[]} */
    this.rows = indices.map((ix) => {
      const disp = displayUnit(ix.name);
      return { key: ix.name, label: ix.label, unit: disp.unit, factor: disp.factor, siUnit: ix.unit };
    });
    this.render(null, null, null);
  }

  /**
   * @param {IndexValues | null} current
   * @param {IndexValues | null} previous the run before the current one
   * @param {IndexValues | null} pinned run A
   */
  render(current, previous, pinned) {
    this.table.classList.toggle('has-pinned', !!pinned);
    const keys = [...this.rows];
    for (const key of Object.keys(current?.values ?? {})) {
      if (!keys.some((r) => r.key === key)) keys.push({ key, label: key, unit: '', factor: 1, siUnit: '' });
    }
    const rows = keys.map((row) => {
      const tr = document.createElement('tr');
      tr.dataset.index = row.key;
      const v = current?.values?.[row.key];
      const raw = current?.raw?.[row.key];
      const prev = previous?.values?.[row.key];
      const a = pinned?.values?.[row.key];
      tr.append(
        cell(row.label, 'label', row.key),
        cell(row.unit, 'unit'),
        valueCell(v, raw, row, `index-${row.key}`),
        changeCell(v, prev, `change-${row.key}`),
        valueCell(a, pinned?.raw?.[row.key], row, `pinned-${row.key}`, 'col-a'),
        changeCell(v, a, `vs-pinned-${row.key}`, 'col-a'),
      );
      return tr;
    });
    this.body.replaceChildren(...rows);
  }
}

/**
 * @param {string} text
 * @param {string} [cls]
 * @param {string} [title]
 */
function cell(text, cls, title) {
  const td = document.createElement('td');
  td.textContent = text;
  if (cls) td.className = cls;
  if (title) td.title = title;
  return td;
}

/**
 * @param {number | undefined} v
 * @param {string | undefined} raw
 * @param {Row} row
 * @param {string} testid
 * @param {string} [extraClass]
 */
function valueCell(v, raw, row, testid, extraClass) {
  const td = cell(typeof v === 'number' ? formatValue(v * row.factor) : '—', `value mono${extraClass ? ' ' + extraClass : ''}`);
  td.dataset.testid = testid;
  td.id = testid;
  // The CSV export's number: full precision, in the row's display unit.
  if (typeof v === 'number') td.dataset.csv = String(v * row.factor);
  if (raw !== undefined) {
    td.dataset.value = raw;
    td.title = `${raw} ${row.siUnit}`.trim();
  }
  return td;
}

/**
 * @param {number | undefined} v
 * @param {number | undefined} ref
 * @param {string} testid
 * @param {string} [extraClass]
 */
function changeCell(v, ref, testid, extraClass) {
  const p = relativeChangePercent(v, ref);
  const td = cell(formatPercent(p), `change mono${extraClass ? ' ' + extraClass : ''}`);
  td.dataset.testid = testid;
  if (p !== null) {
    td.classList.add(p > 0 ? 'up' : p < 0 ? 'down' : 'same');
    td.title = `${v} vs ${ref}`;
  }
  return td;
}
