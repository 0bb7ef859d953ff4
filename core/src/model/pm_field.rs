//! Open-circuit air-gap field of the radially magnetised surface magnets of an outer rotor.
//!
//! Scalar-potential solution in the style of Zhu, Howe & Chan (IEEE Trans. Magn. 38(1), 2002),
//! solved here for the outer-rotor geometry: stator iron (μ → ∞) inside r = R_s, air gap
//! R_s < r < R_m, magnets R_m < r < R_r with recoil permeability μ_r, rotor iron beyond R_r.
//! The magnetisation is M_r(θ) = Σ_{n odd} M_n cos(n p (θ − θ_r)) with
//!
//! ```text
//! M_n = 2 (B_rem/μ0) α_p · sin(nπα_p/2)/(nπα_p/2)
//! ```
//!
//! In the gap (R_s ≤ r ≤ R_m), for each odd n with k = n p ≥ 2:
//!
//! ```text
//! B_r = K_B(n) f_Br(r) cos(k(θ − θ_r)),   B_θ = K_B(n) f_Bθ(r) sin(k(θ − θ_r))
//! K_B(n) = μ0 M_n k/(k² − 1) · [(k + 1) − 2(R_m/R_r)^(k−1) − (k − 1)(R_m/R_r)^(2k)]
//!          / [(μ_r + 1)(1 − (R_s/R_r)^(2k)) − (μ_r − 1)((R_s/R_m)^(2k) − (R_m/R_r)^(2k))]
//! f_Br(r) = (r/R_m)^(k−1) + (R_s/R_m)^(k−1)(R_s/r)^(k+1)
//! f_Bθ(r) = (R_s/R_m)^(k−1)(R_s/r)^(k+1) − (r/R_m)^(k−1)
//! ```
//!
//! The four interface conditions (φ = 0 on both irons, continuity of H_θ and B_r at R_m) are
//! re-solved numerically in the unit tests. f_Bθ(R_s) = 0: the field meets the stator iron normally.

use std::f64::consts::PI;

use crate::model::gap_field::{FieldHarmonic, GapField};
use crate::params::{MU0_H_PER_M, MotorParams};

/// Magnetisation harmonic M_n (A/m) of the radially magnetised pole pattern, odd n only.
pub fn magnetisation_harmonic_a_per_m(motor: &MotorParams, n: u32) -> f64 {
    if n.is_multiple_of(2) {
        return 0.0;
    }
    let a = motor.pole_arc_ratio;
    let x = f64::from(n) * PI * a / 2.0;
    2.0 * motor.remanence_t / MU0_H_PER_M * a * x.sin() / x
}

/// Field coefficient K_B(n) (T) of harmonic n (odd; needs n·p ≥ 2).
pub fn field_coefficient_t(motor: &MotorParams, n: u32) -> f64 {
    let k = f64::from(n * motor.pole_pairs);
    assert!(k >= 2.0, "the magnet-field closed form needs n·p ≥ 2");
    let (rs, rm, rr) = (motor.stator_outer_radius_m, motor.magnet_inner_radius_m(), motor.rotor_yoke_radius_m());
    let mu_r = motor.recoil_permeability;
    let num = (k + 1.0) - 2.0 * (rm / rr).powf(k - 1.0) - (k - 1.0) * (rm / rr).powf(2.0 * k);
    let den = (mu_r + 1.0) * (1.0 - (rs / rr).powf(2.0 * k))
        - (mu_r - 1.0) * ((rs / rm).powf(2.0 * k) - (rm / rr).powf(2.0 * k));
    MU0_H_PER_M * magnetisation_harmonic_a_per_m(motor, n) * k / (k * k - 1.0) * num / den
}

/// Radial profile f_Br(r) (-) of harmonic n at radius `r_m` in the gap.
pub fn radial_profile(motor: &MotorParams, n: u32, r_m: f64) -> f64 {
    let k = f64::from(n * motor.pole_pairs);
    let (rs, rm) = (motor.stator_outer_radius_m, motor.magnet_inner_radius_m());
    (r_m / rm).powf(k - 1.0) + (rs / rm).powf(k - 1.0) * (rs / r_m).powf(k + 1.0)
}

/// Tangential profile f_Bθ(r) (-) of harmonic n at radius `r_m` in the gap; zero at r = R_s.
pub fn tangential_profile(motor: &MotorParams, n: u32, r_m: f64) -> f64 {
    let k = f64::from(n * motor.pole_pairs);
    let (rs, rm) = (motor.stator_outer_radius_m, motor.magnet_inner_radius_m());
    (rs / rm).powf(k - 1.0) * (rs / r_m).powf(k + 1.0) - (r_m / rm).powf(k - 1.0)
}

/// Magnet field on the circle of radius `r_m` with the rotor d-axis at θ = 0, odd harmonics
/// n = 1, 3, … ≤ `motor.field_harmonics` (mechanical orders n·p). Rotate it by θ_r for other
/// rotor positions.
pub fn pm_gap_field(motor: &MotorParams, r_m: f64) -> GapField {
    let harmonics = (1..=motor.field_harmonics.max(1))
        .step_by(2)
        .map(|n| {
            let kb = field_coefficient_t(motor, n);
            FieldHarmonic {
                order: n * motor.pole_pairs,
                br_cos_t: kb * radial_profile(motor, n, r_m),
                bt_sin_t: kb * tangential_profile(motor, n, r_m),
                ..FieldHarmonic::default()
            }
        })
        .collect();
    GapField::from_harmonics(harmonics)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix4, Vector4};

    /// Solves the boundary-value problem of harmonic n directly. Potential φ = f(r) cos kθ,
    /// f = a r^k + b r^-k in the gap, f = c r^k + d r^-k + A r in the magnet with
    /// A = M_n/(μ_r(1 − k²)) (particular solution of μ_r ∇²φ = M_r/r). Conditions:
    /// f(R_s) = 0, f(R_r) = 0, f continuous at R_m, −f_gap' = −μ_r f_mag' + M_n at R_m.
    /// Returns (B_r, B_θ) amplitudes at `r` in the gap: B_r = −μ0 f', B_θ = μ0 k f/r.
    fn direct_solution(motor: &MotorParams, n: u32, r: f64) -> (f64, f64) {
        let k = f64::from(n * motor.pole_pairs);
        let (rs, rm, rr) = (motor.stator_outer_radius_m, motor.magnet_inner_radius_m(), motor.rotor_yoke_radius_m());
        let mu_r = motor.recoil_permeability;
        let mn = magnetisation_harmonic_a_per_m(motor, n);
        let amp = mn / (mu_r * (1.0 - k * k));
        let m = Matrix4::new(
            rs.powf(k),
            rs.powf(-k),
            0.0,
            0.0,
            0.0,
            0.0,
            rr.powf(k),
            rr.powf(-k),
            rm.powf(k),
            rm.powf(-k),
            -rm.powf(k),
            -rm.powf(-k),
            -k * rm.powf(k - 1.0),
            k * rm.powf(-k - 1.0),
            mu_r * k * rm.powf(k - 1.0),
            -mu_r * k * rm.powf(-k - 1.0),
        );
        let rhs = Vector4::new(0.0, -amp * rr, amp * rm, mn - mu_r * amp);
        let x = m.lu().solve(&rhs).expect("regular interface system");
        let f = x[0] * r.powf(k) + x[1] * r.powf(-k);
        let df = k * (x[0] * r.powf(k - 1.0) - x[1] * r.powf(-k - 1.0));
        (-MU0_H_PER_M * df, MU0_H_PER_M * k * f / r)
    }

    #[test]
    fn closed_form_matches_the_direct_interface_solution() {
        let motor = MotorParams::default();
        for n in [1, 3, 5, 11, 41] {
            for r in [motor.stator_outer_radius_m, motor.mid_gap_radius_m(), motor.magnet_inner_radius_m()] {
                let (br, bt) = direct_solution(&motor, n, r);
                let kb = field_coefficient_t(&motor, n);
                let scale = kb.abs();
                assert!((kb * radial_profile(&motor, n, r) - br).abs() < 1e-9 * scale, "B_r n={n} r={r}");
                assert!((kb * tangential_profile(&motor, n, r) - bt).abs() < 1e-9 * scale, "B_θ n={n} r={r}");
            }
        }
    }

    #[test]
    fn thin_gap_flat_top_tends_to_the_one_dimensional_estimate() {
        // B ≈ B_rem (h_m/μ_r)/(g + h_m/μ_r) at the pole centre for a thin gap and many poles.
        let motor = MotorParams { pole_pairs: 20, field_harmonics: 201, ..MotorParams::default() };
        let field = pm_gap_field(&motor, motor.mid_gap_radius_m());
        let one_d =
            motor.remanence_t * (motor.magnet_thickness_m / motor.recoil_permeability) / motor.effective_gap_m();
        assert!((field.radial_t(0.0) / one_d - 1.0).abs() < 0.03, "{} vs {one_d}", field.radial_t(0.0));
    }
}
