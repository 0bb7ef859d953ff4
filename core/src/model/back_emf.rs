//! Trapezoidal back-EMF of the PMBLDC motor (Pillay & Krishnan 1989, IEEE Trans. Ind. Appl. 25(2)).
//!
//! Phase x has EMF e_x = k_e f(θ_e − φ_x) ω with φ_a = 0, φ_b = 2π/3, φ_c = −2π/3 (rad el.), ω the
//! mechanical speed (rad/s) and f the 2π-periodic trapezoid: +1 on [π/6, 5π/6), a linear ramp of
//! 60° el. down to −1, −1 on [7π/6, 11π/6), and a ramp back up. The centre of phase a's positive
//! flat top is at θ_e = π/2.

use std::f64::consts::{FRAC_PI_3, FRAC_PI_6, PI, TAU};

/// Phase displacement of phases a, b, c (rad el.).
pub const PHASE_SHIFT_RAD: [f64; 3] = [0.0, 2.0 * PI / 3.0, -2.0 * PI / 3.0];

/// The trapezoid f(θ) ∈ [−1, 1] for an electrical angle θ (rad).
#[inline]
pub fn trapezoid(theta_e_rad: f64) -> f64 {
    // Shift into [π/6, 13π/6) so the four pieces are consecutive.
    let t = (theta_e_rad - FRAC_PI_6).rem_euclid(TAU);
    const FLAT: f64 = 4.0 * FRAC_PI_6; // 120° el.
    const RAMP: f64 = FRAC_PI_3; // 60° el.
    if t < FLAT {
        1.0
    } else if t < FLAT + RAMP {
        1.0 - 2.0 * (t - FLAT) / RAMP
    } else if t < 2.0 * FLAT + RAMP {
        -1.0
    } else {
        -1.0 + 2.0 * (t - 2.0 * FLAT - RAMP) / RAMP
    }
}

/// Per-phase EMF constants k_ex(θ_e) = k_e f(θ_e − φ_x) (V·s/rad): e_x = k_ex ω and the
/// torque T_e = Σ k_ex i_x.
///
/// The trapezoid is piecewise linear on 60° sectors that start at π/6, and the phases are two
/// sectors apart, so all three come from one sector count (this sits in the solver's inner
/// loop, where three modulo reductions per evaluation were measurable).
#[inline]
pub fn phase_emf_constants(emf_constant_v_s_per_rad: f64, theta_e_rad: f64) -> [f64; 3] {
    let u = (theta_e_rad - FRAC_PI_6) / FRAC_PI_3;
    let count = crate::numeric::floor_fast(u);
    let frac = u - count;
    let k = (count as i64).rem_euclid(6) as usize;
    // f on the six sectors from π/6: flat +1, flat +1, ramp down, flat −1, flat −1, ramp up.
    let piece = |sector: usize| match sector {
        0 | 1 => 1.0,
        2 => 1.0 - 2.0 * frac,
        3 | 4 => -1.0,
        _ => -1.0 + 2.0 * frac,
    };
    // Phase b lags a by 120° el. (two sectors), phase c leads it by two.
    [piece(k), piece((k + 4) % 6), piece((k + 2) % 6)].map(|f| emf_constant_v_s_per_rad * f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trapezoid_shape() {
        assert_eq!(trapezoid(PI / 2.0), 1.0);
        assert_eq!(trapezoid(3.0 * PI / 2.0), -1.0);
        assert!(trapezoid(PI).abs() < 1e-12, "zero crossing mid-ramp");
        assert!(trapezoid(0.0).abs() < 1e-12);
        // Continuity at the corners.
        for corner in [FRAC_PI_6, 5.0 * FRAC_PI_6, 7.0 * FRAC_PI_6, 11.0 * FRAC_PI_6] {
            assert!((trapezoid(corner - 1e-9) - trapezoid(corner + 1e-9)).abs() < 1e-7);
        }
    }

    #[test]
    fn fast_phase_constants_match_the_trapezoid() {
        for k in -2000..2000 {
            let th = k as f64 * 0.01237;
            let fast = phase_emf_constants(0.313, th);
            for (x, phi) in PHASE_SHIFT_RAD.iter().enumerate() {
                assert!((fast[x] - 0.313 * trapezoid(th - phi)).abs() < 1e-12, "θ={th} phase {x}");
            }
        }
    }

    #[test]
    fn at_most_one_phase_is_on_a_ramp() {
        // The trapezoids are not balanced: while one phase ramps the others sit at +1 and −1,
        // so Σe ≠ 0 and the star point takes up Σe/3 (see the circuit in the solver).
        for k in 0..3600 {
            let th = k as f64 * PI / 1800.0 + 1e-6;
            let f = phase_emf_constants(1.0, th);
            let flat = f.iter().filter(|v| v.abs() == 1.0).count();
            assert!(flat >= 2, "θ = {th}: {f:?}");
        }
    }
}
