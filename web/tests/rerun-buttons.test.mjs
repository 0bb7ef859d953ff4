import { test } from 'node:test';
import assert from 'node:assert/strict';

import { recordingQuery } from '../js/rerun-buttons.js';

test('a single run uses its own share query', () => {
  assert.equal(recordingQuery('damping_ns_per_m=3600&seed=7', null), 'damping_ns_per_m=3600&seed=7');
  assert.equal(recordingQuery('', null), '');
});

test('a pinned pair puts A first and B whole in vs', () => {
  const q = recordingQuery('damping_ns_per_m=3600&seed=7', 'seed=2');
  assert.equal(q, 'seed=2&vs=damping_ns_per_m%3D3600%26seed%3D7');
  const params = new URLSearchParams(q);
  assert.equal(params.get('seed'), '2');
  assert.equal(params.get('vs'), 'damping_ns_per_m=3600&seed=7');
});

test('defaults pinned as A leave only vs', () => {
  assert.equal(recordingQuery('seed=7', ''), 'vs=seed%3D7');
});
