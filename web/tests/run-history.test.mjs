// The run history: newest first, named by what differs from the defaults, one entry per settings.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { RunHistory, runName, overlayStyle, HISTORY_SIZE } from '../js/run-history.js';
import { contrastRatio } from '../js/palette.js';

test('a run is named by its settings that differ from the defaults, without the version', () => {
  assert.equal(runName('v=2'), 'defaults');
  assert.equal(runName('v=2&damping_ns_per_m=3600&seed=7'), 'damping_ns_per_m = 3600, seed = 7');
});

test('newest first, the same settings move up instead of repeating, at most HISTORY_SIZE', () => {
  const h = new RunHistory();
  h.add('v=2', 'a');
  h.add('v=2&seed=2', 'b');
  h.add('v=2', 'c');
  assert.deepEqual(h.entries.map((e) => [e.key, e.run]), [['v=2', 'c'], ['v=2&seed=2', 'b']]);
  for (let i = 0; i < 20; i++) h.add(`v=2&seed=${i + 10}`, String(i));
  assert.equal(h.entries.length, HISTORY_SIZE);
  assert.equal(h.entries[0].name, 'seed = 29');
  assert.equal(h.get('v=2'), null, 'the oldest fell out');
});

test('the first three overlaid runs differ by ≥ 3:1 in luminance; later ones by their dashes', () => {
  const s = [0, 1, 2].map(overlayStyle);
  for (let i = 0; i < 3; i++) for (let j = i + 1; j < 3; j++) assert.ok(contrastRatio(s[i].stroke, s[j].stroke) >= 3, `${i} vs ${j}`);
  const styles = Array.from({ length: 9 }, (_, i) => JSON.stringify(overlayStyle(i)));
  assert.equal(new Set(styles).size, 9, 'nine runs, nine different strokes');
});
