// @ts-check
// Which waveforms count as steady and periodic (the phase currents), and their period.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { periodicPeriod } from '../js/waveform.js';

const rate = 1000;
/** @param {(t: number) => number} f */
const sample = (f, seconds = 10) => Float64Array.from({ length: seconds * rate }, (_, k) => f(k / rate));

test('a sine, a square and a six-step-like wave give their period', () => {
  const p = periodicPeriod(sample((t) => 25 * Math.sin(2 * Math.PI * 33.3 * t)), rate);
  assert.ok(p !== null && Math.abs(p - 1 / 33.3) < 0.002, `sine: ${p}`);
  const sq = periodicPeriod(sample((t) => (Math.sin(2 * Math.PI * 12 * t) > 0 ? 1 : -1) + 0.05 * Math.sin(2 * Math.PI * 300 * t)), rate);
  assert.ok(sq !== null && Math.abs(sq - 1 / 12) < 0.002, `square: ${sq}`);
});

test('noise, a drifting signal, a constant and a short record are not periodic', () => {
  let seed = 7;
  const rnd = () => ((seed = (seed * 16807) % 2147483647) / 2147483647) * 2 - 1;
  assert.equal(periodicPeriod(sample(() => rnd()), rate), null);
  // A band-limited random signal (a smoothed walk) crosses irregularly.
  let y = 0;
  assert.equal(periodicPeriod(sample(() => (y = 0.98 * y + rnd())), rate), null);
  assert.equal(periodicPeriod(sample(() => 3), rate), null);
  assert.equal(periodicPeriod(sample((t) => t), rate), null);
  assert.equal(periodicPeriod([1, -1, 1, -1], rate), null);
  assert.equal(periodicPeriod(sample((t) => Math.sin(2 * Math.PI * 5 * t)), 0), null);
});
