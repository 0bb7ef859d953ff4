// The six evaluation indices: this run, its change against the previous run, the pinned run A.
// Each value cell carries the exact JSON number text in data-value (and on hover).

import { formatValue, formatPercent, relativeChangePercent } from './format.js';

/** Rows in report order; `factor` scales SI values to the displayed unit. */
export const INDEX_ROWS = [
  { key: 'suspension_deflection_rms_m', label: 'Suspension deflection RMS', unit: 'mm', factor: 1e3, siUnit: 'm' },
  { key: 'tire_dynamic_load_rms_n', label: 'Tyre dynamic load RMS', unit: 'N', factor: 1, siUnit: 'N' },
  { key: 'sprung_accel_rms_mps2', label: 'Body acceleration RMS', unit: 'm/s²', factor: 1, siUnit: 'm/s²' },
  { key: 'eccentricity_rms_m', label: 'Eccentricity RMS', unit: 'mm', factor: 1e3, siUnit: 'm' },
  { key: 'driving_force_std_n', label: 'Driving force std. dev.', unit: 'N', factor: 1, siUnit: 'N' },
  { key: 'load_torque_std_nm', label: 'Load torque std. dev.', unit: 'N·m', factor: 1, siUnit: 'N·m' },
];

export class IndexTable {
  constructor(table) {
    this.table = table;
    this.body = table.querySelector('tbody');
    this.render(null, null, null);
  }

  /**
   * @param {{values:Object, raw:Object}|null} current
   * @param {{values:Object, raw:Object}|null} previous the run before the current one
   * @param {{values:Object, raw:Object}|null} pinned run A
   */
  render(current, previous, pinned) {
    this.table.classList.toggle('has-pinned', !!pinned);
    const keys = [...INDEX_ROWS];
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

function cell(text, cls, title) {
  const td = document.createElement('td');
  td.textContent = text;
  if (cls) td.className = cls;
  if (title) td.title = title;
  return td;
}

function valueCell(v, raw, row, testid, extraClass) {
  const td = cell(typeof v === 'number' ? formatValue(v * row.factor) : '—', `value mono${extraClass ? ' ' + extraClass : ''}`);
  td.dataset.testid = testid;
  td.id = testid;
  if (raw !== undefined) {
    td.dataset.value = raw;
    td.title = `${raw} ${row.siUnit}`.trim();
  }
  return td;
}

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
