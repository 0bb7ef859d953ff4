// @ts-check
// The Studies view's CSV: `#` lines as the command line writes them (study, query, then the
// page's link and one line per parameter with lists joined by `;`), cells quoted only when they
// must be, numbers in their shortest round-trip form (read back, the same f64), empty for NaN.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { csvDocument, csvCell, csvPreamble, paramText } from '../js/studies/study-csv.js';

test('the preamble has the command line form, with the link after the query', () => {
  const head = { study: 'sweep', query: 'v=2&seed=7', link: 'http://h/?view=studies&study=sweep', params: /** @type {[string, unknown][]} */ ([['speeds_rpm', [100, 400.5]], ['seeds', []], ['input', 'ump']]) };
  assert.equal(
    csvPreamble(head),
    '# study: sweep\n# query: v=2&seed=7\n# link: http://h/?view=studies&study=sweep\n# speeds_rpm: 100;400.5\n# seeds: \n# input: ump\n',
  );
  assert.equal(paramText([1, 2]), '1;2');
});

test('cells: numbers round-trip, NaN and null empty, text quoted only when needed', () => {
  const values = [0.1 + 0.2, 1e-7, 5e-324, -0, 123456789012345680000, 0.022032470760926175];
  for (const v of values) assert.ok(Object.is(Number(csvCell(v)), v), String(v));
  assert.equal(csvCell(NaN), '');
  assert.equal(csvCell(null), '');
  assert.equal(csvCell(undefined), '');
  assert.equal(csvCell('rotor-stator-contact'), 'rotor-stator-contact');
  assert.equal(csvCell('a,b'), '"a,b"');
  assert.equal(csvCell('say "hi"'), '"say ""hi"""');
  assert.equal(csvCell('two\nlines'), '"two\nlines"');
});

test('the document: preamble, header, one line per row', () => {
  const text = csvDocument({ study: 'compare', query: 'v=2', params: [['seeds', [1, 2]]] }, ['model', 'seed', 'x'], [
    ['hdd-as', 1, 0.5],
    ['traditional-2dof', 2, null],
  ]);
  assert.equal(text, '# study: compare\n# query: v=2\n# seeds: 1;2\nmodel,seed,x\nhdd-as,1,0.5\ntraditional-2dof,2,\n');
});
