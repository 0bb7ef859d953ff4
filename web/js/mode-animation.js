// @ts-check
// A natural mode of the linearised model, moving: the displacements of body, stator and rotor
// at a phase of the mode's free vibration, the eccentricity they make and the UMP it pulls
// with (docs/model/linear-model.md). Pure: the schematic draws what this computes.
//
//   x(φ) = A · shape · sin φ          (shape scaled so that its largest entry is +1)
//   e(φ) = e_eq + x_st − x_r          e_eq = e₀ k_b / (k_b − k_ump)   (HDD-AS; e₀ otherwise)
//   F_ump(φ) = k_ump · e(φ)           (HDD-AS: the pull follows e, the negative stiffness)
//   F_ump = k_ump · e₀                (traditional models: the pull at the fixed e₀)

/** @typedef {import('./protocol.js').Mode} Mode */
/** @typedef {import('./protocol.js').Stiffnesses} Stiffnesses */

/**
 * Real amplitude of the mode's largest motion (m): small enough that the rotor–stator mode of
 * the default motor (relative motion 1.76 × A) stays well inside the 2 mm air gap, so the
 * linearisation holds; the drawing exaggerates it and says by how much.
 */
export const MODE_AMPLITUDE_M = 0.2e-3;

/**
 * Displayed frequency of a mode at slow motion 1 (Hz): every mode is shown at the same visible
 * rate, its own frequency slowed down by f_n / (this × slow-motion factor).
 */
export const MODE_DISPLAY_HZ = 3.2;

/**
 * @typedef {object} ModeSetup what the animation of one mode needs
 * @property {Mode} mode
 * @property {Stiffnesses | null} stiffnesses the run's linearised springs (N/m)
 * @property {number} e0M static assembly eccentricity e₀ (m)
 * @property {boolean} umpFollowsE the HDD-AS model: k_b' = k_b − k_ump, the pull follows e
 * @property {number} gapM the air gap g (m)
 */

/**
 * @typedef {object} ModeInstant one instant of a mode's free vibration (m, N; upwards positive)
 * @property {number} zs body
 * @property {number} zst stator
 * @property {number} zr rotor (with rim and tyre; the unsprung mass in the 2-DOF model)
 * @property {number} e eccentricity
 * @property {number} fUmp vertical UMP on the stator (N)
 */

/**
 * The mode's displacement per degree of freedom (the shape, by dof name), with the 2-DOF
 * model's unsprung mass standing for both stator and rotor.
 * @param {Mode} mode
 * @returns {{sprung: number, stator: number, rotor: number}}
 */
export function shapeByDof(mode) {
  const shape = mode.shape ?? [];
  const dofs = mode.dofs ?? [];
  /** @param {string} name */
  const at = (name) => {
    const i = dofs.indexOf(name);
    const v = i >= 0 ? shape[i] : undefined;
    return typeof v === 'number' && Number.isFinite(v) ? v : undefined;
  };
  const unsprung = at('unsprung');
  return {
    sprung: at('sprung') ?? 0,
    stator: at('stator') ?? unsprung ?? 0,
    rotor: at('rotor') ?? unsprung ?? 0,
  };
}

/**
 * Static equilibrium eccentricity (m): e₀ k_b/(k_b − k_ump) when the pull follows e
 * (docs/model.md, ≈ 1.64 e₀ for the defaults), e₀ when it does not, NaN when the bearing
 * cannot hold the stator (k_ump ≥ k_b).
 * @param {ModeSetup} s
 */
export function equilibriumEccentricityM(s) {
  const k = s.stiffnesses;
  if (!s.umpFollowsE || !k) return s.e0M;
  const net = k.bearing_n_per_m - k.ump_n_per_m;
  return net > 0 ? (s.e0M * k.bearing_n_per_m) / net : NaN;
}

/**
 * The mode at phase `phase` (rad) of its free vibration.
 * @param {ModeSetup} s
 * @param {number} phase
 * @returns {ModeInstant}
 */
export function modeInstant(s, phase) {
  const sh = shapeByDof(s.mode);
  const a = MODE_AMPLITUDE_M * Math.sin(phase);
  const zs = a * sh.sprung;
  const zst = a * sh.stator;
  const zr = a * sh.rotor;
  const eEq = equilibriumEccentricityM(s);
  const kUmp = s.stiffnesses?.ump_n_per_m ?? NaN;
  const e = s.umpFollowsE ? eEq + zst - zr : s.e0M;
  const fUmp = kUmp * (s.umpFollowsE ? e : s.e0M);
  return { zs, zst, zr, e, fUmp };
}

/**
 * The largest |value| over a cycle of the mode of each drawn quantity (for the exaggeration
 * and the arrow's scale): the motions, |e|, |F_ump| and the stator's motion relative to the rotor.
 * @param {ModeSetup} s
 */
export function modeExtremes(s) {
  let z = 0;
  let e = 0;
  let f = 0;
  let rel = 0;
  // sin φ = ±1 holds every extreme of a linear function of sin φ.
  for (const phase of [Math.PI / 2, -Math.PI / 2]) {
    const m = modeInstant(s, phase);
    z = Math.max(z, Math.abs(m.zs), Math.abs(m.zst), Math.abs(m.zr));
    e = Math.max(e, Math.abs(m.e));
    f = Math.max(f, Math.abs(m.fUmp));
    rel = Math.max(rel, Math.abs(m.zst - m.zr));
  }
  return { zM: z, eM: e, fUmpN: f, relM: rel };
}

/**
 * How much slower than real time a mode is shown at a slow-motion factor (the schematic's
 * speed select: 1×, 0.25×, …): f_n / (MODE_DISPLAY_HZ × factor), at least 1.
 * @param {number} frequencyHz
 * @param {number} factor
 */
export function modeSlowdown(frequencyHz, factor) {
  if (!(frequencyHz > 0) || !(factor > 0)) return 1;
  return Math.max(1, frequencyHz / (MODE_DISPLAY_HZ * factor));
}
