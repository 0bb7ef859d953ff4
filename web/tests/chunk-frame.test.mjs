// @ts-check
// Decoding of binary chunk frames against frames built by hand from the protocol layout.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { decodeChunkFrame, CHUNK_HEADER_BYTES } from '../js/chunk-frame.js';

/**
 * A frame as the server lays it out: header, then column-major little-endian f64.
 * @param {number} id
 * @param {number} firstSample
 * @param {number[][]} columns
 */
function frame(id, firstSample, columns, magic = 'HDC1') {
  const n = columns[0].length;
  const buf = new ArrayBuffer(CHUNK_HEADER_BYTES + 8 * n * columns.length);
  const v = new DataView(buf);
  for (let i = 0; i < 4; i++) v.setUint8(i, magic.charCodeAt(i));
  v.setUint32(4, id, true);
  v.setUint32(8, firstSample, true);
  v.setUint32(12, n, true);
  v.setUint32(16, columns.length, true);
  columns.forEach((col, s) => col.forEach((x, k) => v.setFloat64(CHUNK_HEADER_BYTES + 8 * (n * s + k), x, true)));
  return buf;
}

test('a frame decodes to its header and column-major values, bit for bit', () => {
  const cols = [
    [0, 0.001, 0.002],
    [1.5e-300, -0.1, Math.PI],
  ];
  const c = decodeChunkFrame(frame(7, 250, cols));
  assert.equal(c.id, 7);
  assert.equal(c.firstSample, 250);
  assert.equal(c.nSamples, 3);
  assert.equal(c.nSignals, 2);
  assert.deepEqual(Array.from(c.columns[0]), cols[0]);
  assert.deepEqual(Array.from(c.columns[1]), cols[1]);
});

test('a frame with another magic or a length that disagrees with its header is refused', () => {
  assert.throws(() => decodeChunkFrame(frame(1, 0, [[1]], 'XXXX')), /magic/);
  const good = frame(1, 0, [[1, 2]]);
  assert.throws(() => decodeChunkFrame(good.slice(0, good.byteLength - 8)), /header says/);
  assert.throws(() => decodeChunkFrame(new ArrayBuffer(8)), /too short/);
});
