// The trade-off sweep's points, queries and cache keys.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { sweepValues, pointQuery, sweepKey, SWEEP_POINTS } from '../js/tradeoff-sweep.js';

test('sweep values cover the range evenly, ends included, 3 significant digits', () => {
  const d = sweepValues(200, 10000);
  assert.equal(d.length, SWEEP_POINTS);
  assert.deepEqual([d[0], d[1], d[d.length - 1]], [200, 1430, 10000]);
  assert.deepEqual(sweepValues(0, 0.5, 6), [0, 0.1, 0.2, 0.3, 0.4, 0.5]);
  assert.deepEqual(sweepValues(0, 3, 5, true), [0, 1, 2, 3], 'whole numbers, no repeats');
});

test('a point is the run’s query with the parameter set; the key leaves the parameter out', () => {
  assert.equal(pointQuery('v=2&damping_ns_per_m=3600&seed=7', 'damping_ns_per_m', 1430), 'v=2&damping_ns_per_m=1430&seed=7');
  assert.equal(pointQuery('v=2', 'speed_rpm', 50), 'v=2&speed_rpm=50');
  assert.equal(sweepKey('v=2&damping_ns_per_m=3600&seed=7', 'damping_ns_per_m'), sweepKey('v=2&seed=7', 'damping_ns_per_m'));
  assert.notEqual(sweepKey('v=2&seed=7', 'damping_ns_per_m'), sweepKey('v=2&seed=8', 'damping_ns_per_m'));
});
