//! Relative air-gap permeance of a statically eccentric machine.
//!
//! With the stator displaced by e along +y, the magnetic gap at stator angle θ shrinks to
//! δ_eff(1 − ε sin θ), so the field of the concentric machine is scaled by
//!
//! ```text
//! λ(θ) = 1 / (1 − ε sin θ),       ε = e / δ_eff,   δ_eff = g + h_m/μ_r
//! ```
//!
//! (Kim & Lieu, IEEE Trans. Magn. 34(4), 1998).
//! The Maxwell stress needs λ², whose Fourier series in φ = θ − π/2 is closed-form (obtained by
//! differentiating the generating function of 1/(a − ε cos φ) with respect to a):
//!
//! ```text
//! λ²(θ) = c_0 + Σ_{m≥1} c_m cos(m(θ − π/2)),  c_0 = 1/s³,  c_m = 2ρ^m (1 + m s)/s³,
//! s = √(1 − ε²),  ρ = (1 − s)/ε = ε/(1 + s)
//! ```

use crate::params::MotorParams;

/// Effective eccentricity ε = e/δ_eff (-) for a signed stator offset `eccentricity_m` (m) along +y.
pub fn effective_eccentricity(motor: &MotorParams, eccentricity_m: f64) -> f64 {
    eccentricity_m / motor.effective_gap_m()
}

/// Exact relative permeance λ = 1/(1 − ε sin θ) (-) at stator angle `theta_rad`; needs |ε| < 1.
pub fn relative_permeance(eps: f64, theta_rad: f64) -> f64 {
    1.0 / (1.0 - eps * theta_rad.sin())
}

/// First-order relative permeance λ ≈ 1 + ε sin θ (-), the usual small-eccentricity truncation.
pub fn linear_relative_permeance(eps: f64, theta_rad: f64) -> f64 {
    1.0 + eps * theta_rad.sin()
}

/// Fourier coefficient Λ_m of λ in cos(m(θ − π/2)) (-): Λ_0 = 1/s, Λ_m = 2ρ^m/s.
pub fn permeance_coefficient(eps: f64, m: u32) -> f64 {
    let (s, rho) = s_and_rho(eps);
    if m == 0 { 1.0 / s } else { 2.0 * rho.powi(m as i32) / s }
}

/// Fourier coefficient c_m of λ² in cos(m(θ − π/2)) (-): c_0 = 1/s³, c_m = 2ρ^m(1 + m s)/s³.
/// In particular c_1 = 2ε/s³, so the UMP of a thin-gap machine grows as ε/(1 − ε²)^{3/2}.
pub fn permeance_squared_coefficient(eps: f64, m: u32) -> f64 {
    let (s, rho) = s_and_rho(eps);
    let s3 = s * s * s;
    if m == 0 { 1.0 / s3 } else { 2.0 * rho.powi(m as i32) * (1.0 + f64::from(m) * s) / s3 }
}

/// s = √(1 − ε²) and ρ = ε/(1 + s) (the cancellation-free form of (1 − s)/ε, signed like ε).
fn s_and_rho(eps: f64) -> (f64, f64) {
    let s = (1.0 - eps * eps).sqrt();
    (s, eps / (1.0 + s))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Mean of f(θ)·cos(m(θ − π/2)) over a uniform grid, ×2 for m ≥ 1 (trapezoid, spectrally exact).
    fn fourier_cos(f: impl Fn(f64) -> f64, m: u32, n: usize) -> f64 {
        let sum: f64 = (0..n)
            .map(|i| {
                let th = 2.0 * PI * i as f64 / n as f64;
                f(th) * (f64::from(m) * (th - 0.5 * PI)).cos()
            })
            .sum();
        sum / n as f64 * if m == 0 { 1.0 } else { 2.0 }
    }

    #[test]
    fn closed_form_coefficients_match_numerical_fourier_series() {
        for &eps in &[-0.3, 0.05, 0.2, 0.34, 0.6] {
            for m in 0..8 {
                let lam = fourier_cos(|t| relative_permeance(eps, t), m, 4096);
                let lam2 = fourier_cos(|t| relative_permeance(eps, t).powi(2), m, 4096);
                assert!((lam - permeance_coefficient(eps, m)).abs() < 1e-12, "Λ_{m} at ε={eps}");
                assert!((lam2 - permeance_squared_coefficient(eps, m)).abs() < 1e-12, "c_{m} at ε={eps}");
            }
            let c1 = 2.0 * eps / (1.0 - eps * eps).powf(1.5);
            assert!((permeance_squared_coefficient(eps, 1) - c1).abs() < 1e-14);
        }
    }

    #[test]
    fn zero_eccentricity_is_uniform() {
        assert_eq!(permeance_squared_coefficient(0.0, 0), 1.0);
        assert_eq!(permeance_squared_coefficient(0.0, 1), 0.0);
        assert_eq!(relative_permeance(0.0, 1.0), 1.0);
        let motor = MotorParams::default();
        let eps = effective_eccentricity(&motor, 1e-4);
        assert!((eps - 1e-4 / (0.002 + 0.004 / 1.05)).abs() < 1e-15);
    }
}
