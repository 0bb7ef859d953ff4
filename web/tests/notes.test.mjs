// The notes that hold numbers take them from the run shown: k_ump beside k_b, the rotor–stator
// mode with and without the pull, the static UMP limit of the transmissibility.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { umpNote, transmissibilityNote, dampingNote, controlsNote, CONTROL_NOTES } from '../js/notes.js';

/** A run as the page holds it, with the default springs (docs/model/linear-model.md). */
function run(model = 'hdd-as', bearing = 1.45e6) {
  return /** @type {any} */ ({
    spec: { model, eccentricity_mm: 0.1, damping_ns_per_m: 2300 },
    modes: [{ name: 'rotor–stator', natural_frequency_hz: model === 'hdd-as' ? 39.93 : 50.75 }],
    accepted: {
      stiffnesses: {
        air_spring_n_per_m: 18000,
        bearing_n_per_m: bearing,
        ump_n_per_m: 5.65e5,
        net_bearing_n_per_m: model === 'hdd-as' ? bearing - 5.65e5 : bearing,
        tire_n_per_m: 1.5e5,
        rotor_stator_without_ump_hz: 50.75,
      },
    },
    result: { indices: { suspension_deflection_rms_m: 3.615e-3, sprung_accel_rms_mps2: 0.5634, tire_dynamic_load_rms_n: 264.9 } },
  });
}

test('the UMP note gives k_ump beside k_b, the softening and the mode it lowers, from the run', () => {
  const text = umpNote(run()).join(' ');
  assert.match(text, /k_ump = 5\.65×10⁵ N\/m beside k_b = 1\.45×10⁶ N\/m/);
  assert.match(text, /k_b − k_ump = 8\.85×10⁵ N\/m, 39 % softer/);
  assert.match(text, /from 50\.8 Hz \(k_b alone\) to 39\.9 Hz/);
  // e_eq = e₀ k_b/(k_b − k_ump) = 0.1 × 1.45/0.885 = 0.164 mm (docs/model.md: ≈ 1.64 e₀).
  assert.match(text, /e_eq = e₀ k_b\/\(k_b − k_ump\) = 0\.164 mm for e₀ = 0\.1 mm/);
  // Another bearing, other numbers: nothing is a constant of the page.
  assert.match(umpNote(run('hdd-as', 2e6)).join(' '), /k_b − k_ump = 1\.44×10⁶ N\/m, 28\.2 % softer/);
  assert.match(umpNote(run('traditional-3dof')).join(' '), /leaves the negative stiffness out: its rotor–stator mode is 50\.8 Hz/);
  assert.equal(umpNote(null).length, 1, 'before the first run: the explanation alone');
});

test('the transmissibility note names its reading and the static limit 1/(k_b − k_ump) in dB', () => {
  const text = transmissibilityNote(run()).join(' ');
  assert.match(text, /magnitude 20·log₁₀\|H\| in dB/);
  assert.match(text, /not the phase/);
  assert.match(text, /H1 = S_uy\/S_uu with its coherence/);
  // 20 log10(1/8.85e5) = −118.94 dB
  assert.match(text, /1\/\(k_b − k_ump\) = 1\.13×10⁻⁶ m\/N \(−118\.9 dB\)/);
});

test('the damping note states the trade-off and this run’s indices; every control has a line', () => {
  const text = dampingNote(run()).join(' ');
  assert.match(text, /more damping lowers the suspension deflection/);
  assert.match(text, /more damping raises the body acceleration/);
  assert.match(text, /c = 2300 N·s\/m: deflection 3\.615 mm, body acceleration 0\.5634 m\/s²/);
  const fields = [
    { name: 'damping_ns_per_m', type: 'number', label: 'Damping c', unit: 'N·s/m' },
    { name: 'future_field', type: 'number', label: 'Something new', description: 'from the schema' },
  ];
  const lines = controlsNote(/** @type {any} */ (fields))(null);
  assert.equal(lines[0], `Damping c (N·s/m): ${CONTROL_NOTES.damping_ns_per_m}`);
  assert.equal(lines[1], 'Something new: from the schema', 'a field without a note of its own uses its description');
});
