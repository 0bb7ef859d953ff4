//! Motor constants derived from the air-gap field model: phase EMF constants, the flat-top EMF
//! constant k_e, the air-gap self and mutual inductances and the commutation offset.
//!
//! The flux linkage of a coil is taken on the stator surface r = R_s, where the current sheets of
//! the armature model sit; this keeps the EMF reciprocal to the armature field, so that the
//! Maxwell-stress torque equals Σ e_x i_x/ω exactly. Coil j (axis θ_j, span w = yα) links
//!
//! ```text
//! ψ_j = (N_c/a) L R_s ∫_{θ_j − w/2}^{θ_j + w/2} B_r(R_s, θ) dθ     (conductors smeared over b₀: × K_so,k)
//! ```
//!
//! For the magnet harmonic B_n cos(k(θ − θ_m)), k = n p, this is
//! (N_c/a) L R_s B_n (2/k) sin(k w/2) K_so,k cos(k(θ_j − θ_m)), and the phase EMF constant is
//! k_e,x(θ_m) = dψ_x/dθ_m = Σ_{j∈x} s_j Σ_n (N_c/a) L R_s 2 B_n sin(k w/2) K_so,k sin(k(θ_j − θ_m)),
//! so that e_x = k_e,x ω. The inductances follow in the same way from the armature field on R_s
//! (winding-function method, e.g. Hendershot & Miller, Design of Brushless Permanent-Magnet
//! Machines, 2010).

use std::f64::consts::PI;

use crate::model::armature_field::{coil_harmonic_t_per_a, highest_order};
use crate::model::pm_field::{field_coefficient_t, radial_profile};
use crate::params::MotorParams;
use crate::params::winding::{PHASES, Winding};

/// Phase EMF constants of the field model, prepared once: k_e,x(θ_m) as a short Fourier series.
#[derive(Debug, Clone)]
pub struct FieldEmf {
    /// Per magnet harmonic: mechanical order k and, per phase, (a_x, b_x) with
    /// k_e,x(θ_m) = Σ_k a_x cos kθ_m + b_x sin kθ_m (V·s/rad).
    terms: Vec<(f64, [(f64, f64); 3])>,
}

impl FieldEmf {
    /// Builds the series for `motor` (magnet harmonics up to `field_harmonics`).
    pub fn new(motor: &MotorParams) -> Self {
        let w = Winding::new(motor);
        let rs = motor.stator_outer_radius_m;
        let front = w.turns_per_coil / w.parallel_branches * motor.stack_length_m * rs;
        let terms = (1..=motor.field_harmonics.max(1))
            .step_by(2)
            .map(|n| {
                let order = n * motor.pole_pairs;
                let b_n = field_coefficient_t(motor, n) * radial_profile(motor, n, rs);
                let amp = front * 2.0 * b_n * w.pitch_factor(order) * w.slot_opening_factor(order);
                // Σ_j s_j sin(k(θ_j − θ_m)) = D_k cos kθ_m − C_k sin kθ_m.
                let per_phase = PHASES.map(|x| {
                    let z = w.phase_sum(x, order);
                    (amp * z.im, -amp * z.re)
                });
                (f64::from(order), per_phase)
            })
            .collect();
        Self { terms }
    }

    /// [k_e,a, k_e,b, k_e,c] = dψ_x/dθ_m (V·s/rad) at mechanical rotor angle θ_m (rad).
    pub fn constants(&self, rotor_angle_rad: f64) -> [f64; 3] {
        let mut k = [0.0; 3];
        for (order, per_phase) in &self.terms {
            let (s, c) = (order * rotor_angle_rad).sin_cos();
            for x in 0..3 {
                k[x] += per_phase[x].0 * c + per_phase[x].1 * s;
            }
        }
        k
    }
}

/// Phase EMF constants [dψ_a/dθ_m, dψ_b/dθ_m, dψ_c/dθ_m] (V·s/rad) of the field model at the
/// mechanical rotor angle θ_m (rad): e_x = k_e,x(θ_m)·ω.
pub fn phase_emf_constants_v_s_per_rad(motor: &MotorParams, rotor_angle_rad: f64) -> [f64; 3] {
    FieldEmf::new(motor).constants(rotor_angle_rad)
}

/// Electrical rotor position φ = p θ_m (rad) at which phase a's EMF peaks: the centre of its flat
/// top, taken from the fundamental (for the default winding φ = 0).
pub fn phase_a_emf_peak_electrical_rad(motor: &MotorParams) -> f64 {
    // k_e,a ∝ |Z| sin(β − φ) for the fundamental with Z = C_p + iD_p = |Z| e^{iβ}.
    let beta = Winding::new(motor).phase_a_axis_electrical_rad();
    (beta - 0.5 * PI + PI).rem_euclid(2.0 * PI) - PI
}

/// Commutation offset θ_off (degrees electrical, in (−180°, 180°]) that puts the centre of phase
/// a's EMF flat top at θ_e = p θ_m + θ_off = 90°, as the six-step table assumes.
pub fn calibrated_commutation_offset_deg(motor: &MotorParams) -> f64 {
    let off = 0.5 * PI - phase_a_emf_peak_electrical_rad(motor);
    let deg = off.to_degrees().rem_euclid(360.0);
    if deg > 180.0 { deg - 360.0 } else { deg }
}

/// Flat-top EMF constant k_e (V·s/rad): phase a's EMF constant at the centre of its flat top.
pub fn flat_top_emf_constant_v_s_per_rad(motor: &MotorParams) -> f64 {
    let theta_m = phase_a_emf_peak_electrical_rad(motor) / f64::from(motor.pole_pairs);
    FieldEmf::new(motor).constants(theta_m)[0]
}

/// Width of phase a's EMF flat top (degrees electrical): the span around its centre over which
/// k_e,a stays within `tolerance` (relative) of the flat-top value.
pub fn flat_top_width_deg(motor: &MotorParams, tolerance: f64) -> f64 {
    let emf = FieldEmf::new(motor);
    let p = f64::from(motor.pole_pairs);
    let centre = phase_a_emf_peak_electrical_rad(motor);
    let top = emf.constants(centre / p)[0];
    let step = 0.05_f64.to_radians();
    let reach = |dir: f64| {
        let mut d = 0.0;
        while d < PI && (emf.constants((centre + dir * (d + step)) / p)[0] - top).abs() <= tolerance * top.abs() {
            d += step;
        }
        d
    };
    (reach(1.0) + reach(-1.0)).to_degrees()
}

/// Air-gap self inductance L_aa and mutual inductance M_ab (H) of the armature-field model,
/// from the flux the phase currents link on the mid-gap circle (see
/// [`air_gap_inductance_matrix_at_radius_h`] for why mid-gap rather than the sheet itself).
pub fn air_gap_inductances_h(motor: &MotorParams) -> (f64, f64) {
    let m = air_gap_inductance_matrix_at_radius_h(motor, motor.mid_gap_radius_m());
    (m[0][0], m[0][1])
}

/// Air-gap inductance matrix L_xy (H) from the flux linked on the circle of radius `r_m`:
/// L_xy = (N_c/a) L r Σ_k B̂_rk(r) (2/k) sin(k w/2) K_so,k Re(Z_x,k Z̄_y,k), Z_x,k = Σ_{j∈x} s_j e^{ikθ_j},
/// orders up to p·n_max like the armature field. On r = R_s (the sheet itself) the self term keeps
/// every harmonic down to the slot-opening scale, which in a slotted machine is tooth-tip and
/// slot leakage and belongs to the leakage part of L₁ = L − M; the factor (R_s/r)^k at mid-gap
/// filters it. The mutual term hardly depends on the radius.
pub fn air_gap_inductance_matrix_at_radius_h(motor: &MotorParams, r_m: f64) -> [[f64; 3]; 3] {
    let w = Winding::new(motor);
    let front = w.turns_per_coil / w.parallel_branches * motor.stack_length_m * r_m;
    let mut l = [[0.0; 3]; 3];
    for order in 1..=highest_order(motor) {
        let sums = PHASES.map(|x| w.phase_sum(x, order));
        if sums.iter().all(|z| z.norm() < 1e-9) {
            continue;
        }
        let (br, _) = coil_harmonic_t_per_a(motor, &w, order, r_m);
        let link = front * br * 2.0 / f64::from(order) * w.pitch_factor(order) * w.slot_opening_factor(order);
        for x in 0..3 {
            for y in 0..3 {
                l[x][y] += link * (sums[x] * sums[y].conj()).re;
            }
        }
    }
    l
}
