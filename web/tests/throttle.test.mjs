// @ts-check
// The drag throttle: at most one call per interval, never losing the last value. Time is
// driven by hand so that the test does not depend on the machine's speed.

import { test, mock } from 'node:test';
import assert from 'node:assert/strict';
import { Throttle } from '../js/throttle.js';

test('a burst of changes gives one call at once, one per interval after, and the last value', () => {
  mock.timers.enable({ apis: ['setTimeout'] });
  let now = 0;
  const realNow = performance.now;
  performance.now = () => now;
  try {
    /** @type {number[]} */
    const calls = [];
    const t = new Throttle(100, () => calls.push(now));
    t.push(1); // leading call
    for (let ms = 10; ms <= 250; ms += 10) {
      now = ms;
      mock.timers.tick(10);
      t.push(ms);
    }
    assert.deepEqual(calls, [0, 100, 200]);
    t.flush(); // release: the value pushed at 250 ms is sent now
    assert.deepEqual(calls, [0, 100, 200, 250]);
    now = 400;
    mock.timers.tick(150);
    assert.equal(calls.length, 4, 'nothing pending after the flush');
  } finally {
    performance.now = realNow;
    mock.timers.reset();
  }
});
