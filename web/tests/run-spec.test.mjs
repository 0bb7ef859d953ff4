// @ts-check
// Reading and writing the pairs of a share link against a schema of the server's form.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { SpecSchema } from '../js/run-spec.js';

const schema = new SpecSchema({
  defaults: { speed_rpm: 500, damping_ns_per_m: 2300, seed: 1, road_class: 'B', vehicle: { sprung_mass_kg: 320 } },
  fields: [
    { name: 'speed_rpm', type: 'number', min: 50, max: 1000, unit: 'rpm', default: 500 },
    { name: 'damping_ns_per_m', type: 'number', min: 200, max: 10000, unit: 'N·s/m', default: 2300 },
    { name: 'vehicle.sprung_mass_kg', type: 'number', min: 50, max: 2000, unit: 'kg', default: 320 },
    { name: 'seed', type: 'integer', min: 0, max: 2 ** 53 - 1, unit: '', default: 1 },
    { name: 'road_class', type: 'choice', options: ['A', 'B', 'C'], default: 'B' },
  ],
});

test('a link with a non-number names the field and keeps the other values', () => {
  const { values, errors } = schema.readPairs(new URLSearchParams('damping_ns_per_m=abc&speed_rpm=700'));
  assert.equal(errors.length, 1);
  assert.equal(errors[0].field, 'damping_ns_per_m');
  assert.equal(errors[0].value, 'abc');
  assert.equal(errors[0].allowed, '200 to 10000 N·s/m');
  assert.deepEqual([...values], [['speed_rpm', 700]]);
});

test('values outside the range, loose number texts, fractional seeds and unknown fields are refused', () => {
  for (const [q, field] of [
    ['damping_ns_per_m=199.99', 'damping_ns_per_m'],
    ['damping_ns_per_m=', 'damping_ns_per_m'],
    ['damping_ns_per_m=0x10', 'damping_ns_per_m'],
    ['damping_ns_per_m=Infinity', 'damping_ns_per_m'],
    ['seed=1.5', 'seed'],
    ['seed=-1', 'seed'],
    ['road_class=Z', 'road_class'],
    ['wheel_count=4', 'wheel_count'],
  ]) {
    const { errors } = schema.readPairs(new URLSearchParams(q));
    assert.equal(errors.length, 1, q);
    assert.equal(errors[0].field, field, q);
  }
  assert.deepEqual(schema.check('damping_ns_per_m', '3.6e3'), { value: 3600 });
  assert.deepEqual(schema.check('damping_ns_per_m', '3600.0'), { value: 3600 });
});

test('the share query holds only the fields that differ from the defaults, in schema order', () => {
  const { values } = schema.readPairs(new URLSearchParams('seed=7&speed_rpm=500&vehicle.sprung_mass_kg=258.6&damping_ns_per_m=3600.0'));
  assert.equal(schema.query(values), 'damping_ns_per_m=3600&vehicle.sprung_mass_kg=258.6&seed=7');
  assert.deepEqual(schema.toSpecJson(values), { damping_ns_per_m: 3600, vehicle: { sprung_mass_kg: 258.6 }, seed: 7 });
  // Reading the query back gives the same run.
  assert.equal(schema.query(schema.readPairs(new URLSearchParams(schema.query(values))).values), schema.query(values));
  assert.equal(schema.query(new Map()), '');
});

test('a full spec echoed by the server gives back the values that differ from the defaults', () => {
  const spec = schema.fullSpec(new Map([['seed', 7], ['vehicle.sprung_mass_kg', 258.6]]));
  assert.deepEqual(spec, { speed_rpm: 500, damping_ns_per_m: 2300, seed: 7, road_class: 'B', vehicle: { sprung_mass_kg: 258.6 } });
  assert.equal(schema.query(schema.valuesOfSpec(spec)), 'vehicle.sprung_mass_kg=258.6&seed=7');
  assert.equal(schema.defaults.vehicle && typeof schema.defaults.vehicle === 'object' && schema.defaults.vehicle.sprung_mass_kg, 320, 'the defaults are not changed');
});
