// @ts-check
// The log-axis range: whole decades around the data, and safe for data uPlot's own range
// cannot take (none, zero, constant, denormal, hundreds of decades).

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { logAxisRange, MAX_LOG_DECADES } from '../js/model-panels.js';

test('spans whole decades around ordinary data', () => {
  assert.deepEqual(logAxisRange(3e-6, 0.02), [1e-6, 0.1]);
  assert.deepEqual(logAxisRange(1e-3, 1), [1e-3, 1]);
});

test('no data, zeros and negatives give a fixed finite range', () => {
  for (const [a, b] of [[null, null], [0, 0], [-1, -2], [NaN, Infinity], [undefined, undefined]]) {
    const r = logAxisRange(a, b);
    assert.ok(r[0] > 0 && r[1] > r[0] && Number.isFinite(r[1]), `${a}, ${b}: ${r}`);
  }
  assert.deepEqual(logAxisRange(0, 5), [1, 10]);
});

test('constant data gets a decade either side', () => {
  const [lo, hi] = logAxisRange(1e-18, 1e-18);
  assert.ok(lo < 1e-18 && hi > 1e-18 && Math.log10(hi / lo) <= 3, `${lo}, ${hi}`);
  const [a, b] = logAxisRange(100, 100);
  assert.ok(a < 100 && b > 100, `${a}, ${b}`);
});

test('denormal and huge spans stay finite, positive and at most MAX_LOG_DECADES wide', () => {
  for (const [a, b] of [[5e-324, 5e-324], [5e-324, 1], [1e-300, 1e300], [Number.MIN_VALUE, Number.MAX_VALUE]]) {
    const [lo, hi] = logAxisRange(a, b);
    assert.ok(lo > 0 && Number.isFinite(hi) && hi > lo, `${a}, ${b}: ${lo}, ${hi}`);
    assert.ok(Math.round(Math.log10(hi / lo)) <= MAX_LOG_DECADES, `${a}, ${b}: ${lo}, ${hi}`);
  }
});
