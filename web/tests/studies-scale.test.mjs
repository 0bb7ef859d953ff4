// @ts-check
// The heatmaps' colour scale, the spread over seeds and the fixed y-axis option.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { viridis, colorScale, domainOf, niceTicks, rgbHex } from '../js/studies/color-scale.js';
import { relativeLuminance } from '../js/palette.js';
import { spread, powerDb } from '../js/studies/spread.js';
import { YAxisFix, parseRange } from '../js/studies/y-axis-fix.js';
import { fractionalIndex } from '../js/studies/heatmap.js';

test('viridis: its ends, clamped outside [0, 1], luminance rising all the way', () => {
  assert.deepEqual(viridis(0), [68, 1, 84]);
  assert.deepEqual(viridis(1), [253, 231, 37]);
  assert.deepEqual(viridis(-3), viridis(0));
  assert.deepEqual(viridis(7), viridis(1));
  let last = -1;
  for (let i = 0; i <= 200; i++) {
    const l = relativeLuminance(rgbHex(viridis(i / 200)));
    assert.ok(l > last, `luminance rises at ${i / 200}`);
    last = l;
  }
});

test('a scale maps its domain onto the colours and has none for non-finite values', () => {
  const s = colorScale([10, 20]);
  assert.deepEqual(s(10), viridis(0));
  assert.deepEqual(s(20), viridis(1));
  assert.deepEqual(s(15), viridis(0.5));
  assert.deepEqual(s(99), viridis(1));
  assert.equal(s(NaN), null);
  assert.equal(s(null), null);
  assert.equal(s(Infinity), null);
});

test('the domain skips non-finite values, widens a constant field and keeps a top span', () => {
  assert.deepEqual(domainOf([3, null, NaN, -1, 7, undefined]), [-1, 7]);
  assert.equal(domainOf([null, NaN]), null);
  assert.deepEqual(domainOf([2, 2]), [1.5, 2.5]);
  assert.deepEqual(domainOf([-120, -80, -10], 60), [-70, -10]);
  assert.deepEqual(domainOf([-40, -10], 60), [-40, -10]);
});

test('legend ticks are round steps inside the domain', () => {
  assert.deepEqual(niceTicks(0, 1, 5), [0, 0.2, 0.4, 0.6, 0.8, 1]);
  assert.deepEqual(niceTicks(-70, -10, 4), [-60, -40, -20]);
  assert.deepEqual(niceTicks(0.1, 0.35, 3), [0.1, 0.2, 0.3]);
  assert.deepEqual(niceTicks(5, 5), [5]);
});

test('the spread over seeds: mean and min–max band of the finite values, counted', () => {
  const s = spread([
    [1, 2, NaN, null],
    [3, 6, 5, null],
    [2, 4, 7, null],
  ]);
  assert.deepEqual(s.mean, [2, 4, 6, null]);
  assert.deepEqual(s.lo, [1, 2, 5, null]);
  assert.deepEqual(s.hi, [3, 6, 7, null]);
  assert.deepEqual(s.count, [3, 3, 2, 0]);
  // A seed that has not arrived (empty) counts nowhere.
  assert.deepEqual(spread([[4], []]).mean, [4]);
  assert.deepEqual(spread([], 2).mean, [null, null]);
  assert.equal(powerDb(100), 20);
  assert.equal(powerDb(0), null);
});

test('fixed y-axis: auto follows, lock keeps the range it had, typed uses the typed one', () => {
  const fix = new YAxisFix();
  assert.deepEqual(fix.range('a', [0, 1]), [0, 1]);
  assert.deepEqual(fix.range('a', [0, 2]), [0, 2]);
  fix.set('lock');
  assert.deepEqual(fix.range('a', [0, 5]), [0, 2], 'locked at the range shown when the option was set');
  assert.deepEqual(fix.range('b', [3, 4]), [3, 4], 'a plot not drawn yet locks at its first range');
  assert.deepEqual(fix.range('b', [3, 9]), [3, 4]);
  fix.set('typed', [-1, 1]);
  assert.deepEqual(fix.range('a', [0, 5]), [-1, 1]);
  assert.deepEqual(fix.range('log', [0.1, 10], { log: true }), [0.1, 10], 'a log axis ignores a range that is not positive');
  fix.set('auto');
  assert.deepEqual(fix.range('a', [0, 5]), [0, 5]);
  assert.deepEqual(parseRange('0, 2'), { range: [0, 2] });
  assert.deepEqual(parseRange('-3 1e-3'), { range: [-3, 0.001] });
  assert.ok('error' in parseRange('2, 1'));
  assert.ok('error' in parseRange('x'));
});

test('a value between columns has a fractional column position', () => {
  assert.equal(fractionalIndex([100, 200, 400], 100), 0);
  assert.equal(fractionalIndex([100, 200, 400], 300), 1.5);
  assert.equal(fractionalIndex([100, 200, 400], 50), 0);
  assert.equal(fractionalIndex([100, 200, 400], 900), 2);
  assert.equal(fractionalIndex([], 900), 0);
});
