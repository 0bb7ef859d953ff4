// @ts-check
import { test } from 'node:test';
import assert from 'node:assert/strict';

import { recordingQuery } from '../js/rerun-buttons.js';

test('a single run uses its own share query, version first', () => {
  assert.equal(recordingQuery(1, 'damping_ns_per_m=3600&seed=7', null), 'v=1&damping_ns_per_m=3600&seed=7');
  assert.equal(recordingQuery(1, '', null), 'v=1');
});

test('a pinned pair puts A first and B whole in vs, each with the version', () => {
  const q = recordingQuery(2, 'damping_ns_per_m=3600&seed=7', 'seed=2');
  assert.equal(q, 'v=2&seed=2&vs=v%3D2%26damping_ns_per_m%3D3600%26seed%3D7');
  const params = new URLSearchParams(q);
  assert.equal(params.get('v'), '2');
  assert.equal(params.get('seed'), '2');
  assert.equal(params.get('vs'), 'v=2&damping_ns_per_m=3600&seed=7');
  assert.equal(params.get('pinned'), null);
});

test('defaults pinned as A leave only the version and vs', () => {
  assert.equal(recordingQuery(1, 'seed=7', ''), 'v=1&vs=v%3D1%26seed%3D7');
  assert.equal(recordingQuery(1, '', ''), 'v=1&vs=v%3D1');
});
