// The page's one unit path (js/units.js): display units as the hello gives them, by name.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { setDisplayUnits, displayUnit, toDisplay, scaleColumn, unitSuffix } from '../js/units.js';

const hello = {
  signals: [
    { name: 'eccentricity_m', unit: 'm', display_unit: 'mm', display_factor: 1000 },
    { name: 'sprung_accel_mps2', unit: 'm/s²', display_unit: 'm/s²', display_factor: 1 },
    { name: 'slip_ratio', unit: '1', display_unit: '–', display_factor: 1 },
  ],
  indices: [{ name: 'eccentricity_rms_m', unit: 'm', display_unit: 'mm', display_factor: 1000 }],
  outcome: [{ name: 'steps', unit: '' }],
};

test('a signal, an index and an outcome member have the display unit the hello gives them', () => {
  setDisplayUnits(hello);
  assert.deepEqual(displayUnit('eccentricity_m'), { factor: 1000, unit: 'mm', si: 'm' });
  assert.deepEqual(displayUnit('eccentricity_rms_m'), { factor: 1000, unit: 'mm', si: 'm' });
  assert.deepEqual(displayUnit('sprung_accel_mps2'), { factor: 1, unit: 'm/s²', si: 'm/s²' });
  // An entry without display members (an older server) shows its SI unit.
  assert.deepEqual(displayUnit('steps'), { factor: 1, unit: '', si: '' });
  // A name the hello did not list: the numbers as they are, no unit claimed.
  assert.deepEqual(displayUnit('no_such_signal_m'), { factor: 1, unit: '', si: '' });
  assert.equal(toDisplay(0.0001, 'eccentricity_m'), 0.1);
  assert.equal(toDisplay(null, 'eccentricity_m'), null);
  assert.equal(unitSuffix(displayUnit('eccentricity_m')), ' (mm)');
  assert.equal(unitSuffix(displayUnit('steps')), '');
});

test('a column is scaled with its gaps kept, into the buffer given, or left as it is for factor 1', () => {
  const si = Float64Array.of(0.001, -0.002);
  const into = new Float64Array(2);
  const out = scaleColumn(si, 1000, into);
  assert.equal(out, into);
  assert.deepEqual([...out], [1, -2]);
  assert.equal(scaleColumn(si, 1), si);
  assert.deepEqual(scaleColumn([0.003, null], 1000), [3, null]);
  // A later hello replaces the earlier one.
  setDisplayUnits({ signals: [{ name: 'x_m', unit: 'm', display_unit: 'mm', display_factor: 1000 }] });
  assert.equal(displayUnit('eccentricity_m').factor, 1);
});
