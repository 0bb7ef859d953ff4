// A mode of the linearised model, moving: the displacements follow the shape, e and the pull
// follow the stator's motion relative to the rotor (HDD-AS), the traditional models' pull stays.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import {
  MODE_AMPLITUDE_M,
  MODE_DISPLAY_HZ,
  equilibriumEccentricityM,
  modeExtremes,
  modeInstant,
  modeSlowdown,
  shapeByDof,
} from '../js/mode-animation.js';
import { markerAt, LINE_PICK_PX, modeSetupOf } from '../js/mode-picker.js';
import { LABEL_STRIP_PX } from '../js/mode-markers.js';

/** The default HDD-AS rotor–stator mode and springs (docs/protocol.md, docs/model/linear-model.md). */
const rotorStator = {
  name: 'rotor–stator',
  natural_frequency_hz: 39.93,
  shape: [-0.001, 1.0, -0.758],
  dofs: ['sprung', 'stator', 'rotor'],
};
const k = { air_spring_n_per_m: 18000, bearing_n_per_m: 1.45e6, ump_n_per_m: 5.65e5, net_bearing_n_per_m: 8.85e5, tire_n_per_m: 1.5e5 };
const setup = { mode: rotorStator, stiffnesses: k, e0M: 1e-4, umpFollowsE: true, gapM: 2e-3 };

test('e_eq = e₀ k_b/(k_b − k_ump): 1.64 e₀ for the default springs; e₀ without the feedback; NaN past k_b', () => {
  assert.ok(Math.abs(equilibriumEccentricityM(setup) / 1e-4 - 1.45e6 / 8.85e5) < 1e-12);
  assert.ok(Math.abs(equilibriumEccentricityM(setup) / 1e-4 - 1.64) < 0.01);
  assert.equal(equilibriumEccentricityM({ ...setup, umpFollowsE: false }), 1e-4);
  assert.ok(Number.isNaN(equilibriumEccentricityM({ ...setup, stiffnesses: { ...k, ump_n_per_m: 2e6 } })));
});

test('a mode instant follows the shape; e swings about e_eq by the relative motion, and the pull with it', () => {
  const top = modeInstant(setup, Math.PI / 2);
  assert.ok(Math.abs(top.zst - MODE_AMPLITUDE_M) < 1e-15);
  assert.ok(Math.abs(top.zr + 0.758 * MODE_AMPLITUDE_M) < 1e-15);
  const eq = equilibriumEccentricityM(setup);
  assert.ok(Math.abs(top.e - (eq + 1.758 * MODE_AMPLITUDE_M)) < 1e-15);
  assert.ok(Math.abs(top.fUmp - 5.65e5 * top.e) < 1e-9);
  const still = modeInstant(setup, 0);
  assert.ok(Math.abs(still.zs) === 0);
  assert.ok(Math.abs(still.e - eq) < 1e-18);
  // The traditional models compute the pull at the fixed e₀: the stator moves, the pull does not.
  const trad = { ...setup, umpFollowsE: false };
  assert.equal(modeInstant(trad, Math.PI / 2).fUmp, modeInstant(trad, -Math.PI / 2).fUmp);
  assert.ok(Math.abs(modeInstant(trad, 1).fUmp - 5.65e5 * 1e-4) < 1e-9);
});

test('extremes over a cycle: largest motion is the amplitude, relative motion 1.758 of it', () => {
  const ex = modeExtremes(setup);
  assert.ok(Math.abs(ex.zM - MODE_AMPLITUDE_M) < 1e-15);
  assert.ok(Math.abs(ex.relM - 1.758 * MODE_AMPLITUDE_M) < 1e-15);
  assert.ok(Math.abs(ex.fUmpN - 5.65e5 * ex.eM) < 1e-9);
  assert.ok(ex.eM / setup.gapM < 0.5, 'the mode stays well inside the gap');
});

test('the 2-DOF model’s unsprung mass stands for stator and rotor', () => {
  const m = { name: 'wheel hop', shape: [-0.02, 1], dofs: ['sprung', 'unsprung'] };
  assert.deepEqual(shapeByDof(m), { sprung: -0.02, stator: 1, rotor: 1 });
  assert.deepEqual(shapeByDof({ name: 'x' }), { sprung: 0, stator: 0, rotor: 0 });
});

test('slow motion: every mode shown at MODE_DISPLAY_HZ × factor, never faster than real time', () => {
  assert.ok(Math.abs(modeSlowdown(39.93, 1) - 39.93 / MODE_DISPLAY_HZ) < 1e-12);
  assert.ok(Math.abs(modeSlowdown(39.93, 0.25) - (4 * 39.93) / MODE_DISPLAY_HZ) < 1e-12);
  assert.equal(modeSlowdown(1.1, 1), 1);
  assert.equal(modeSlowdown(0, 1), 1);
});

test('a click picks a marker by its label in the strip or near its dashed line', () => {
  const area = { left: 50, top: 40, width: 400, height: 200 };
  const stripTop = area.top - LABEL_STRIP_PX;
  const drawn = {
    placed: [
      { text: 'body 1.12 Hz', x0: 60, x1: 130, row: 0, color: '#000', mode: 'body' },
      { text: 'wheel hop 8.35 Hz', x0: 100, x1: 200, row: 1, color: '#000', mode: 'wheel hop' },
    ],
    lines: [
      { mode: 'body', x: 95 },
      { mode: 'wheel hop', x: 150 },
    ],
  };
  assert.equal(markerAt(drawn, 70, stripTop + 6, area), 'body');
  assert.equal(markerAt(drawn, 180, stripTop + 18, area), 'wheel hop');
  assert.equal(markerAt(drawn, 300, stripTop + 6, area), null, 'no label there');
  assert.equal(markerAt(drawn, 95 + LINE_PICK_PX - 1, 120, area), 'body');
  assert.equal(markerAt(drawn, 148, 120, area), 'wheel hop', 'the nearest line');
  assert.equal(markerAt(drawn, 120, 120, area), null, 'between the lines');
  assert.equal(markerAt(drawn, 95, area.top + area.height + 5, area), null, 'below the plot');
});

test('a run’s mode setup: spec air gap and e₀, the model decides whether the pull follows e', () => {
  const run = /** @type {any} */ ({
    modes: [rotorStator],
    spec: { model: 'traditional-3dof', eccentricity_mm: 0.2, motor: { air_gap_m: 0.0025 } },
    accepted: { stiffnesses: k },
  });
  const s = modeSetupOf(run, 'rotor–stator', 0.002);
  assert.deepEqual(s && { e0M: s.e0M, gapM: s.gapM, follows: s.umpFollowsE }, { e0M: 0.2e-3, gapM: 0.0025, follows: false });
  assert.equal(modeSetupOf(run, 'body', 0.002), null);
});
