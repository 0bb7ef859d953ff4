// Download names carry the run's settings; CSVs open with the spec and link.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { downloadName, csvText, csvHeader, escapeXml } from '../js/plot-export.js';

test('a download name carries the version and every setting that differs, in file-safe characters', () => {
  assert.equal(downloadName('spectrum-sprung_accel_mps2', 'v=2&damping_ns_per_m=3600&seed=7', 'png'), 'hddas-spectrum-sprung_accel_mps2-v2_damping_ns_per_m-3600_seed-7.png');
  assert.equal(downloadName('schematic', 'v=2', 'svg'), 'hddas-schematic-v2_defaults.svg');
  assert.equal(downloadName('time-ump', 'v=2&model=traditional-3dof&motor.air_gap_m=0.0025', 'csv'), 'hddas-time-ump-v2_model-traditional-3dof_motor.air_gap_m-0.0025.csv');
  assert.match(downloadName('x', 'v=2&preset=a b/c', 'csv'), /^hddas-x-v2_preset-a_b_c\.csv$/);
  assert.ok(downloadName('x', `v=2&${'seed=1&'.repeat(60)}`, 'csv').length <= 184);
});

test('a CSV opens with the title, link and spec lines, then the header and the rows', () => {
  const text = csvText({ title: 'Tyre load, "dB"', link: 'http://h/?v=2', spec: { seed: 1 } }, ['f (Hz)', 'a, b'], [[1, 2], [0.5, null]]);
  assert.equal(text, '# HDD-AS Lab: Tyre load, "dB"\n# link: http://h/?v=2\n# spec: {"seed":1}\nf (Hz),"a, b"\n1,0.5\n2,\n');
  assert.equal(escapeXml('<a & "b">'), '&lt;a &amp; &quot;b&quot;&gt;');
});

test('a table becomes an SVG with every cell as text in columns, and a CSV headed by the run', async () => {
  const { tableSvg, tableCsv } = await import('../js/plot-export.js');
  const rows = [['index', 'value'], ['f_d RMS', '3.6 mm'], ['a < b & "c"', '1,5']];
  const svg = tableSvg(rows, 'Evaluation indices');
  assert.match(svg, /^<svg xmlns="http:\/\/www.w3.org\/2000\/svg" width="\d+" height="\d+"/);
  for (const cell of ['index', 'value', 'f_d RMS', '3.6 mm', 'a &lt; b &amp; &quot;c&quot;', '1,5']) assert.ok(svg.includes(`>${cell}</text>`), cell);
  // The second column starts right of the first column's longest cell.
  const xs = [...svg.matchAll(/<text x="([\d.]+)" y="(\d+)"[^>]*>([^<]*)<\/text>/g)].filter((m) => m[3] === 'value' || m[3] === 'index');
  assert.ok(Number(xs[1][1]) > Number(xs[0][1]) + 7 * 'a < b & "c"'.length, xs.map((m) => m[1]).join(' '));
  const csv = tableCsv(rows, { title: 'Evaluation indices', link: 'http://h/?v=3', spec: { seed: 1 } });
  assert.equal(csv, '# HDD-AS Lab: Evaluation indices\n# link: http://h/?v=3\n# spec: {"seed":1}\nindex,value\nf_d RMS,3.6 mm\n"a < b & ""c""","1,5"\n');
});

test('a CSV column is headed by its series and, when that names no unit of its axis, the axis label', () => {
  /** @param {object[]} series @param {object[]} axes */
  const plot = (series, axes) => /** @type {any} */ ({ series, axes });
  const time = plot([{ label: 't (s)' }, { label: 'Eccentricity (mm)' }], [{ label: 'time (s)' }, { label: 'mm' }]);
  assert.deepEqual([0, 1].map((i) => csvHeader(time, i)), ['t (s)', 'Eccentricity (mm)']);
  const overlay = plot([{ label: 't (s)' }, { label: 'defaults' }], [{ label: 'time (s)' }, { label: 'Eccentricity (mm)' }]);
  assert.equal(csvHeader(overlay, 1), 'defaults: Eccentricity (mm)');
  // A label ending in parentheses that are not the axis's unit still gets the axis label.
  const frf = plot([{ label: 'f (Hz)' }, { label: 'linearised model: FRF H(f)' }], [{ label: 'frequency (Hz)' }, { label: 'dB re 1 m/m' }]);
  assert.deepEqual([0, 1].map((i) => csvHeader(frf, i)), ['f (Hz)', 'linearised model: FRF H(f): dB re 1 m/m']);
  // No axis label: the series' own.
  assert.equal(csvHeader(plot([{}, { label: 'Body acceleration RMS (m/s²)' }], [{}, {}]), 1), 'Body acceleration RMS (m/s²)');
});
