// @ts-check
// The natural-frequency labels above a spectrum never overlap: stacked in rows, shortened, or
// left out (then listed in the plot's tooltip).

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { layoutLabels, LABEL_GAP_PX } from '../js/mode-markers.js';

const measure = (/** @type {string} */ t) => 6 * t.length;
/** @param {number} x @param {string} name */
const label = (x, name) => ({ x, text: `${name} 12.3 Hz`, short: '12.3 Hz', color: '#000000' });

/**
 * @param {import('../js/mode-markers.js').PlacedLabel[]} placed
 * @param {number} left
 * @param {number} right
 */
function assertNoOverlap(placed, left, right) {
  for (const p of placed) assert.ok(p.x0 >= left - 1e-9 && p.x1 <= right + 1e-9, `${p.text} inside the strip`);
  for (let i = 0; i < placed.length; i++) {
    for (let j = i + 1; j < placed.length; j++) {
      const [a, b] = [placed[i], placed[j]];
      if (a.row !== b.row) continue;
      assert.ok(a.x1 + LABEL_GAP_PX <= b.x0 || b.x1 + LABEL_GAP_PX <= a.x0, `${a.text} [${a.x0}, ${a.x1}] and ${b.text} [${b.x0}, ${b.x1}] overlap`);
    }
  }
}

test('labels far apart share the top row; close ones stack', () => {
  const far = layoutLabels([label(50, 'body'), label(400, 'wheel hop')], measure, 0, 600);
  assert.deepEqual(far.placed.map((p) => p.row), [0, 0]);
  assert.equal(far.leftOut.length, 0);
  const close = layoutLabels([label(100, 'body'), label(120, 'wheel hop')], measure, 0, 600);
  assert.deepEqual(close.placed.map((p) => p.row), [0, 1]);
  assertNoOverlap(close.placed, 0, 600);
});

test('when two rows are full a label is shortened, then left out; none ever overlaps', () => {
  const crowded = layoutLabels([label(100, 'body'), label(110, 'wheel hop'), label(120, 'rotor–stator'), label(125, 'x')], measure, 0, 600);
  assertNoOverlap(crowded.placed, 0, 600);
  assert.equal(crowded.placed.length + crowded.leftOut.length, 4);
  // At random positions on narrow and wide strips the layout never overlaps.
  let seed = 3;
  const rnd = () => (seed = (seed * 16807) % 2147483647) / 2147483647;
  for (let trial = 0; trial < 500; trial++) {
    const width = 150 + 700 * rnd();
    const labels = Array.from({ length: 1 + Math.floor(5 * rnd()) }, (_, i) => label(width * rnd(), ['body', 'wheel hop', 'rotor–stator'][i % 3]));
    const { placed, leftOut } = layoutLabels(labels, measure, 10, width);
    assertNoOverlap(placed, 10, width);
    assert.equal(placed.length + leftOut.length, labels.length);
  }
});

test('a label near an edge stays inside the strip', () => {
  const { placed } = layoutLabels([label(2, 'body'), label(598, 'rotor–stator')], measure, 0, 600);
  assertNoOverlap(placed, 0, 600);
  assert.equal(placed[0].x0, 0);
  assert.equal(placed[1].x1, 600);
});
