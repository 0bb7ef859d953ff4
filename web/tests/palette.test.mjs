// @ts-check
// The plot palette against WCAG 2 contrast: every two curves a plot draws together, and run A
// against run B, differ by at least 3:1 in relative luminance (the colours the panels take from
// plotColors and drawnCurves, for every number of signals a panel can have).

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { plotColors, drawnCurves, contrastRatio, relativeLuminance, MAX_DRAWN_TOGETHER, MODE_COLORS, PINNED_COLOR } from '../js/palette.js';

const MIN_BETWEEN_CURVES = 3;

test('relative luminance and contrast follow WCAG 2', () => {
  assert.equal(relativeLuminance('#000000'), 0);
  assert.equal(relativeLuminance('#ffffff'), 1);
  assert.equal(contrastRatio('#000000', '#ffffff'), 21);
  assert.equal(contrastRatio('#ffffff', '#000000'), 21);
  assert.equal(contrastRatio('#777777', '#777777'), 1);
  // A known pair: #767676 on white is the WCAG AA text threshold, 4.54:1.
  assert.ok(Math.abs(contrastRatio('#767676', '#ffffff') - 4.54) < 0.01);
  assert.throws(() => relativeLuminance('red'));
});

/**
 * The colours a panel of `signals` signals draws at once, with and without a pinned run A.
 * @param {number} signals
 * @param {boolean} withPinned
 */
function drawnTogether(signals, withPinned) {
  const colors = plotColors(signals);
  const drawn = drawnCurves(signals, withPinned);
  const out = colors.current.filter((_, i) => drawn.current[i]).map((c, i) => ({ who: `signal ${i}`, color: c }));
  drawn.pinned.forEach((on, i) => on && out.push({ who: `A signal ${i}`, color: colors.pinned }));
  return out;
}

test('every two curves drawn in one plot are ≥ 3:1 apart, with and without run A', () => {
  // The panels of the hello have 1 to 3 signals; more are drawn only up to MAX_DRAWN_TOGETHER.
  for (let signals = 1; signals <= 6; signals++) {
    for (const withPinned of [false, true]) {
      const curves = drawnTogether(signals, withPinned);
      assert.ok(curves.length >= 1 && curves.length <= MAX_DRAWN_TOGETHER, `${signals} signals, A ${withPinned}: ${curves.length} drawn`);
      for (let i = 0; i < curves.length; i++) {
        for (let j = i + 1; j < curves.length; j++) {
          const c = contrastRatio(curves[i].color, curves[j].color);
          assert.ok(
            c >= MIN_BETWEEN_CURVES,
            `${signals} signals, A ${withPinned}: ${curves[i].who} ${curves[i].color} vs ${curves[j].who} ${curves[j].color} is ${c.toFixed(2)}:1`,
          );
        }
      }
    }
  }
});

test('run A against run B is ≥ 3:1 in every plot', () => {
  for (let signals = 1; signals <= 3; signals++) {
    const { current, pinned } = plotColors(signals);
    const drawn = drawnCurves(signals, true);
    current.forEach((c, i) => {
      if (drawn.current[i]) assert.ok(contrastRatio(c, pinned) >= MIN_BETWEEN_CURVES, `${c} vs A ${pinned}: ${contrastRatio(c, pinned).toFixed(2)}`);
    });
  }
  // The dashed grey of A stays visible on the white plot background.
  assert.ok(contrastRatio(PINNED_COLOR, '#ffffff') >= 3);
});

test('a plot of one signal draws its run at ≥ 3:1 on white; the mode labels read at ≥ 4.5:1', () => {
  assert.ok(contrastRatio(plotColors(1).current[0], '#ffffff') >= 3);
  for (const [name, color] of Object.entries(MODE_COLORS)) {
    assert.ok(contrastRatio(color, '#ffffff') >= 4.5, `${name} ${color}: ${contrastRatio(color, '#ffffff').toFixed(2)}`);
  }
});

test('with run A a plot of several signals draws the first of each run only; the others stay in its legend', () => {
  assert.deepEqual(drawnCurves(3, true), { current: [true, false, false], pinned: [true, false, false] });
  assert.deepEqual(drawnCurves(3, false), { current: [true, true, true], pinned: [] });
  assert.deepEqual(drawnCurves(4, false).current, [true, true, true, false]);
});
