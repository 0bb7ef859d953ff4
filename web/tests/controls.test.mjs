// @ts-check
// Keyboard steps of the sliders: about 1 % of the range per arrow key, 10 % per Page Up/Down,
// the ends on Home/End, landing on the step grid.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { keyTarget, niceStepNear, niceStep, KEY_STEP_FRACTION, PAGE_STEP_FRACTION } from '../js/controls.js';

/** @param {number} min @param {number} max */
const steps = (min, max) => ({ min, max, keyStep: niceStepNear((max - min) * KEY_STEP_FRACTION), pageStep: niceStepNear((max - min) * PAGE_STEP_FRACTION) });

test('the key step is the 1-2-5 number nearest to 1 % of the range, the page step to 10 %', () => {
  for (const [min, max] of [[200, 10000], [50, 1000], [0, 0.5], [0.001, 0.1], [1e4, 1e10]]) {
    const { keyStep, pageStep } = steps(min, max);
    const k = keyStep / (max - min);
    const p = pageStep / (max - min);
    assert.ok(k >= 0.005 && k <= 0.02, `${min}..${max}: key step ${keyStep} is ${(100 * k).toFixed(2)} %`);
    assert.ok(p >= 0.05 && p <= 0.2, `${min}..${max}: page step ${pageStep} is ${(100 * p).toFixed(2)} %`);
  }
  assert.equal(niceStepNear(98), 100);
  assert.equal(niceStepNear(9.5), 10);
  assert.equal(niceStepNear(0.005), 0.005);
  assert.equal(niceStepNear(3.4), 5);
  assert.equal(niceStepNear(2.9), 2);
  assert.equal(niceStepNear(3.3e6), 5e6);
  assert.equal(niceStep(9.5), 5);
});

test('arrows move one key step on the grid; a value between steps lands on the grid first', () => {
  const r = steps(200, 10000);
  assert.equal(keyTarget('ArrowRight', 2300, r), 2400);
  assert.equal(keyTarget('ArrowUp', 2300, r), 2400);
  assert.equal(keyTarget('ArrowLeft', 2300, r), 2200);
  assert.equal(keyTarget('ArrowDown', 2300, r), 2200);
  assert.equal(keyTarget('ArrowRight', 2345, r), 2400);
  assert.equal(keyTarget('ArrowLeft', 2345, r), 2300);
  const e = steps(0, 0.5);
  assert.ok(Math.abs(/** @type {number} */ (keyTarget('ArrowRight', 0.1, e)) - 0.105) < 1e-12);
  assert.ok(Math.abs(/** @type {number} */ (keyTarget('ArrowLeft', 0.1, e)) - 0.095) < 1e-12);
});

test('Page Up/Down move a page, Home/End go to the ends, nothing leaves the range', () => {
  const r = steps(200, 10000);
  assert.equal(keyTarget('PageUp', 2300, r), 3300);
  assert.equal(keyTarget('PageDown', 2300, r), 1300);
  assert.equal(keyTarget('PageDown', 500, r), 200);
  assert.equal(keyTarget('PageUp', 9800, r), 10000);
  assert.equal(keyTarget('ArrowRight', 10000, r), 10000);
  assert.equal(keyTarget('Home', 2300, r), 200);
  assert.equal(keyTarget('End', 2300, r), 10000);
  assert.equal(keyTarget('a', 2300, r), null);
  assert.equal(keyTarget('Tab', 2300, r), null);
});
