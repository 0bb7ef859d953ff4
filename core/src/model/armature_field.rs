//! Armature-reaction field of the stator winding, current-sheet model.
//!
//! After Zhu & Howe, "Instantaneous magnetic field distribution in brushless permanent magnet
//! dc motors, Part II: armature-reaction field" (IEEE Trans. Magn. 29(1), 1993), re-derived for
//! an inner stator: the coil sides are current sheets on the iron surface r = R_s, the rotor iron
//! sits at r = R_r, the magnets are taken as air (μ_r ≈ 1) and slotting is ignored. The field is
//! the gradient of a potential with H_θ = 0 on the rotor iron and H_θ(R_s⁺) equal to the sheet
//! current density. Coil j (axis θ_j, direction s_j, N_c turns, a parallel branches, span yα)
//! carrying the phase current i gives
//!
//! ```text
//! B_r = s_j i Σ_k B̂_rk(r) cos(k(θ − θ_j)),   B_θ = s_j i Σ_k B̂_θk(r) sin(k(θ − θ_j))
//! B̂_rk(r) = (2μ0 N_c/(π a r)) K_so,k sin(kyα/2) [(r/R_s)^k + (R_r/R_s)^(2k)(R_s/r)^k] / [(R_r/R_s)^(2k) − 1]
//! B̂_θk(r) = (2μ0 N_c/(π a r)) K_so,k sin(kyα/2) [(R_r/R_s)^(2k)(R_s/r)^k − (r/R_s)^k] / [(R_r/R_s)^(2k) − 1]
//! ```
//!
//! with the slot-opening factor K_so,k = sinc(k b₀/(2R_s)). For δ = R_r − R_s ≪ R_s,
//! B̂_rk → μ0·(coil MMF harmonic)/δ.

use crate::model::gap_field::{FieldHarmonic, GapField};
use crate::params::winding::{PHASES, Winding};
use crate::params::{MU0_H_PER_M, MotorParams};

/// Amplitudes (B̂_rk, B̂_θk) (T/A) of the mechanical order-k field of one coil at radius `r_m`.
pub fn coil_harmonic_t_per_a(motor: &MotorParams, winding: &Winding, order: u32, r_m: f64) -> (f64, f64) {
    let k = f64::from(order);
    let rs = motor.stator_outer_radius_m;
    let rr = motor.rotor_yoke_radius_m();
    let front = 2.0 * MU0_H_PER_M * winding.turns_per_coil / (std::f64::consts::PI * winding.parallel_branches * r_m)
        * winding.slot_opening_factor(order)
        * winding.pitch_factor(order);
    // Divide through by (R_r/R_s)^(2k) so that high orders do not overflow.
    let inv = (rs / rr).powf(2.0 * k);
    let up = (r_m / rs).powf(k) * inv;
    let down = (rs / r_m).powf(k);
    let den = 1.0 - inv;
    (front * (up + down) / den, front * (down - up) / den)
}

/// Highest mechanical order kept in the armature field: the same spatial resolution as the
/// magnet field, p·n_max (-).
pub fn highest_order(motor: &MotorParams) -> u32 {
    motor.pole_pairs * motor.field_harmonics.max(1)
}

/// Field of each phase per ampere (T/A) on the circle of radius `r_m`, orders 1 … p·n_max.
/// With C_k + iD_k = Σ_j s_j e^{ikθ_j} over the phase's coils:
/// B_r = B̂_rk (C_k cos kθ + D_k sin kθ), B_θ = B̂_θk (C_k sin kθ − D_k cos kθ).
pub fn phase_gap_fields(motor: &MotorParams, winding: &Winding, r_m: f64) -> [GapField; 3] {
    let coil_count = winding.coils.len().max(1) as f64;
    PHASES.map(|x| {
        let harmonics = (1..=highest_order(motor))
            .filter_map(|order| {
                let sum = winding.phase_sum(x, order);
                // Orders the phase's coils cancel (or the pitch removes) carry no field.
                if sum.norm() < 1e-9 * coil_count {
                    return None;
                }
                let (br, bt) = coil_harmonic_t_per_a(motor, winding, order, r_m);
                if br == 0.0 && bt == 0.0 {
                    return None;
                }
                Some(FieldHarmonic {
                    order,
                    br_cos_t: br * sum.re,
                    br_sin_t: br * sum.im,
                    bt_cos_t: -bt * sum.im,
                    bt_sin_t: bt * sum.re,
                })
            })
            .collect();
        GapField::from_harmonics(harmonics)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thin_gap_limit_is_mmf_over_gap() {
        let motor = MotorParams { air_gap_m: 1e-5, magnet_thickness_m: 1e-5, ..MotorParams::default() };
        let w = Winding::new(&motor);
        let delta = motor.rotor_yoke_radius_m() - motor.stator_outer_radius_m;
        for order in [4, 12, 20] {
            let (br, _) = coil_harmonic_t_per_a(&motor, &w, order, motor.stator_outer_radius_m);
            let mmf = 2.0 * w.turns_per_coil / (std::f64::consts::PI * f64::from(order))
                * w.pitch_factor(order)
                * w.slot_opening_factor(order);
            let expect = MU0_H_PER_M * mmf / delta;
            assert!((br / expect - 1.0).abs() < 1e-3, "order {order}: {br} vs {expect}");
        }
    }

    #[test]
    fn tangential_field_vanishes_on_the_rotor_iron_and_equals_the_sheet_on_the_stator() {
        let motor = MotorParams::default();
        let w = Winding::new(&motor);
        let rs = motor.stator_outer_radius_m;
        for order in [4, 12, 28] {
            let (_, bt_r) = coil_harmonic_t_per_a(&motor, &w, order, motor.rotor_yoke_radius_m());
            assert!(bt_r.abs() < 1e-15);
            // H_θ(R_s⁺) = sheet current density harmonic 2N_c/(π a R_s)·K_so·sin(kyα/2).
            let (_, bt_s) = coil_harmonic_t_per_a(&motor, &w, order, rs);
            let sheet = 2.0 * w.turns_per_coil / (std::f64::consts::PI * rs)
                * w.slot_opening_factor(order)
                * w.pitch_factor(order);
            assert!((bt_s / MU0_H_PER_M - sheet).abs() < 1e-9 * sheet.abs());
        }
    }
}
