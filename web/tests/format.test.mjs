// @ts-check
// Texts of the modes table: an overdamped or merged mode is named as such.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { modeMotionText } from '../js/format.js';

test('an underdamped mode shows its damped frequency in Hz', () => {
  assert.equal(modeMotionText({ name: 'body', kind: 'underdamped', damped_frequency_hz: 1.074627, time_constants_s: null, merged_with: [] }), '1.07');
});

test('an overdamped mode shows its two time constants, not a frequency of 0', () => {
  const text = modeMotionText({ name: 'wheel hop', kind: 'overdamped', damped_frequency_hz: null, time_constants_s: [0.0040123, 0.40321] });
  assert.equal(text, 'overdamped (τ₁ = 0.004 s, τ₂ = 0.4 s)');
  assert.doesNotMatch(text, /^0/, 'no damped frequency of 0');
});

test('a merged mode names the modes it merged with', () => {
  const m = { name: 'wheel hop', kind: /** @type {const} */ ('overdamped'), damped_frequency_hz: null, time_constants_s: /** @type {[number, number]} */ ([0.0040123, 0.40321]), merged_with: ['body', 'rotor–stator'] };
  assert.equal(modeMotionText(m), 'overdamped (τ₁ = 0.004 s, τ₂ = 0.4 s) · merged with body and rotor–stator');
  assert.equal(modeMotionText({ name: 'body', kind: 'underdamped', damped_frequency_hz: 2.7568, merged_with: ['wheel hop'] }), '2.76 · merged with wheel hop');
});

test('a mode without numbers (an ill-posed model) shows a dash', () => {
  assert.equal(modeMotionText({ name: 'body' }), '—');
});
