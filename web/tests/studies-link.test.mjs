// @ts-check
// The Studies view's links: `view=studies` opens the Studies view with the rest of the query
// as written (so it compares equal to the plan's query it came from); a link without `view`, or
// with another view, is a Run-view link; a study query puts the study and its parameters first
// and the base spec's pairs after; splitting it gives back the parameters and the spec pairs.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readViewLink, studiesLink, studyQuery, splitStudyQuery, queryPairs } from '../js/studies/study-link.js';

test('a Run-view link has no view and is left to the Run view', () => {
  assert.deepEqual(readViewLink('?v=2&damping_ns_per_m=3600'), { view: 'run', study: null, query: '' });
  assert.deepEqual(readViewLink(''), { view: 'run', study: null, query: '' });
  assert.deepEqual(readViewLink('?view=run&v=2'), { view: 'run', study: null, query: '' });
  assert.deepEqual(readViewLink('?view'), { view: 'run', study: null, query: '' });
});

test('a Studies link keeps its query as written, so that it equals the plan query it came from', () => {
  const plan = 'study=sweep&speeds_rpm=100%2C400&dampings_ns_per_m=1200,3600&seeds=7&v=2&seed=7';
  const link = studiesLink(plan);
  assert.equal(link, `?view=studies&${plan}`);
  assert.deepEqual(readViewLink(link), { view: 'studies', study: 'sweep', query: plan });
  // `view` anywhere in the query, percent-encoded or not.
  assert.deepEqual(readViewLink(`?study=bench&v%69ew=studies&v=2`), { view: 'studies', study: 'bench', query: 'study=bench&v=2' });
  assert.deepEqual(readViewLink('?view=studies'), { view: 'studies', study: null, query: '' });
  assert.equal(studiesLink(''), '?view=studies');
});

test('a study query: study, parameters as typed (lists with commas), then the spec pairs', () => {
  const q = studyQuery('sweep', [['speeds_rpm', ' 100, 400 '], ['dampings_ns_per_m', '1200,3600'], ['seeds', '']], 'v=2&road_class=C');
  assert.equal(q, 'study=sweep&speeds_rpm=100,%20400&dampings_ns_per_m=1200,3600&v=2&road_class=C');
  assert.deepEqual(queryPairs(q), [
    ['study', 'sweep'],
    ['speeds_rpm', '100, 400'],
    ['dampings_ns_per_m', '1200,3600'],
    ['v', '2'],
    ['road_class', 'C'],
  ]);
  assert.equal(studyQuery('compare', [], ''), 'study=compare');
  assert.equal(studyQuery('a&b', [['x=y', '1&2']], '?v=2'), 'study=a%26b&x%3Dy=1%262&v=2');
});

test('splitting a study query gives back its parameters and the base spec pairs', () => {
  const q = 'study=transmissibility&input=ump&dampings_ns_per_m=1200,3600&v=2&vehicle.sprung_mass_kg=300&view=studies';
  const split = splitStudyQuery(q, ['input', 'estimator', 'dampings_ns_per_m', 'segment_s', 'seeds']);
  assert.equal(split.study, 'transmissibility');
  assert.deepEqual([...split.params], [
    ['input', 'ump'],
    ['dampings_ns_per_m', '1200,3600'],
  ]);
  assert.equal(split.specQuery, 'v=2&vehicle.sprung_mass_kg=300');
  // Round trip through studyQuery.
  assert.equal(studyQuery(String(split.study), [...split.params], split.specQuery), q.replace('&view=studies', ''));
});

test("a parameter's allowed values and what an empty list stands for, in words", async () => {
  const { allowedText, emptyMeans, paramInputText } = await import('../js/studies/study-catalog.js');
  /** @type {import('../js/studies/study-catalog.js').StudyParam} */
  const speeds = { name: 'speeds_rpm', label: 'Motor speeds', unit: 'rpm', kind: 'list', default: [100, 700], min: 50, max: 1000, integer: false, max_items: 100, own: null };
  assert.equal(allowedText(speeds), '50 to 1000 rpm, up to 100 values, comma-separated');
  assert.equal(paramInputText(speeds.default), '100,700');
  assert.equal(emptyMeans(speeds), '');
  const seeds = { ...speeds, name: 'seeds', unit: '', default: [], min: 0, max: 9007199254740991, integer: true, max_items: 50, own: 'seed' };
  assert.equal(allowedText(seeds), 'at least 0, up to 50 values, comma-separated, whole numbers');
  assert.equal(emptyMeans(seeds), "empty: the run spec's seed");
  assert.equal(allowedText({ ...speeds, kind: 'choice', choices: ['road', 'ump'] }), 'one of road, ump');
});
