//! Relative permeance of the slotted stator surface (option `motor.slotting = slot-openings`).
//!
//! Each of the Q slot openings (width b₀, slot k centred at θ = k·2π/Q, as in
//! `params::winding`) lowers the gap field over an arc about its centre. Following Zhu & Howe
//! ("Instantaneous magnetic field distribution in brushless permanent magnet dc motors, Part III:
//! effect of stator slotting", IEEE Trans. Magn. 29(1), 1993), the dip is a raised cosine of
//! angular half-width w = 0.8 b₀/R_s and depth 2β; elsewhere (under the teeth) λ_s = 1:
//!
//! ```text
//! λ_s(θ') = 1 − β (1 + cos(π θ'/w))   for |θ'| ≤ w,   θ' the angle from the nearest slot centre
//! ```
//!
//! Zhu & Howe take β from a conformal map of one slot at a given radius; here β is set so that
//! the dip removes exactly the flux Carter's coefficient says a slot removes, so the circle mean
//! of λ_s is 1/k_c at every opening:
//!
//! ```text
//! k_c = t/(t − σ b₀),   σ = (2/π)[arctan u − ln(1 + u²)/(2u)],   u = b₀/(2δ_eff),   t = 2πR_s/Q
//! β = σ/1.6   (the dip's area 1.6 β b₀ equals Carter's σ b₀)
//! ```
//!
//! with δ_eff = g + h_m/μ_r the magnetic gap (Carter, 1901; the σ form as in Zhu & Howe and
//! Hanselman, *Brushless Permanent Magnet Motor Design*, 2006). Its Fourier series in the slot
//! angle is closed-form (x_μ = 2μQw/(2π) = 1.6 μ b₀/t, D = 1 − 1/k_c = 2βwQ/(2π)):
//!
//! ```text
//! λ_s(θ) = Λ_0 + Σ_{μ≥1} Λ_μ cos(μ Q θ),   Λ_0 = 1 − D,   Λ_μ = −(2D/π) sin(π x_μ)/(x_μ (1 − x_μ²))
//! ```
//!
//! (Λ_μ → −D at x_μ = 1). The slotted field is the eccentric field times λ_s: multiplying a field
//! of order k by cos(μQθ) moves it to the orders k ± μQ, which [`SlotPermeance::modulate`] does
//! harmonic by harmonic. The series is cut at [`SLOT_HARMONICS`] terms.

use std::f64::consts::PI;

use crate::model::gap_field::{FieldHarmonic, GapField};
use crate::params::MotorParams;

/// Slot harmonics μ = 1 … M kept in λ_s (-). With the default opening (x_1 = 0.16) the terms
/// fall off as 1/μ³ past μ ≈ 1/x_1 ≈ 6; at M = 16 the cut-off term is below 10⁻³ of Λ_1.
pub const SLOT_HARMONICS: u32 = 16;

/// Carter's σ(u) (-) for u = b₀/(2δ_eff): the fraction of the opening whose flux is lost.
pub fn carter_sigma(opening_m: f64, effective_gap_m: f64) -> f64 {
    let u = opening_m / (2.0 * effective_gap_m);
    if u <= 0.0 {
        return 0.0;
    }
    2.0 / PI * (u.atan() - (u * u).ln_1p() / (2.0 * u))
}

/// Carter's coefficient k_c = t/(t − σ b₀) (-) of the motor's slot openings on the magnetic gap.
pub fn carter_coefficient(motor: &MotorParams) -> f64 {
    let pitch_m = 2.0 * PI * motor.stator_outer_radius_m / f64::from(motor.slots.max(1));
    let b0 = motor.slot_opening_m;
    pitch_m / (pitch_m - carter_sigma(b0, motor.effective_gap_m()) * b0)
}

/// The relative permeance of the slotted stator, prepared once from the motor.
#[derive(Debug, Clone, PartialEq)]
pub struct SlotPermeance {
    /// Slots Q (-).
    slots: u32,
    /// Λ_0 … Λ_M (-).
    coefficients: Vec<f64>,
    /// Dip depth parameter β (-): λ_s = 1 − 2β at a slot centre.
    beta: f64,
    /// Dip half-width w = 0.8 b₀/R_s (rad).
    half_width_rad: f64,
}

impl SlotPermeance {
    /// The slot permeance of `motor`'s openings (b₀ = `slot_opening_m`, Q = `slots`).
    pub fn new(motor: &MotorParams) -> Self {
        let slots = motor.slots.max(1);
        let pitch_rad = 2.0 * PI / f64::from(slots);
        let beta = carter_sigma(motor.slot_opening_m, motor.effective_gap_m()) / 1.6;
        let half_width_rad = 0.8 * motor.slot_opening_m / motor.stator_outer_radius_m;
        let depth = 2.0 * beta * half_width_rad / pitch_rad;
        let coefficients = (0..=SLOT_HARMONICS)
            .map(|mu| {
                if mu == 0 {
                    return 1.0 - depth;
                }
                let x = 2.0 * f64::from(mu) * half_width_rad / pitch_rad;
                let shape = if (1.0 - x).abs() < 1e-9 { 0.5 * PI } else { (PI * x).sin() / (x * (1.0 - x * x)) };
                // x → 0 (no opening): shape → π, and depth → 0 takes Λ_μ with it.
                if x == 0.0 { -2.0 * depth } else { -2.0 * depth / PI * shape }
            })
            .collect();
        Self { slots, coefficients, beta, half_width_rad }
    }

    /// Fourier coefficient Λ_μ (-) of cos(μQθ); zero past [`SLOT_HARMONICS`].
    pub fn coefficient(&self, mu: u32) -> f64 {
        self.coefficients.get(mu as usize).copied().unwrap_or(0.0)
    }

    /// Circle mean Λ_0 = 1/k_c (-).
    pub fn mean(&self) -> f64 {
        self.coefficients[0]
    }

    /// The truncated series λ_s(θ) (-) at stator angle `theta_rad`.
    pub fn value(&self, theta_rad: f64) -> f64 {
        let q = f64::from(self.slots);
        self.coefficients.iter().enumerate().map(|(mu, c)| c * (mu as f64 * q * theta_rad).cos()).sum()
    }

    /// The dip shape itself, λ_s(θ) (-) before the Fourier series (for tests and plots).
    pub fn shape(&self, theta_rad: f64) -> f64 {
        let pitch = 2.0 * PI / f64::from(self.slots);
        let from_centre = theta_rad - pitch * (theta_rad / pitch).round();
        if from_centre.abs() <= self.half_width_rad {
            1.0 - self.beta * (1.0 + (PI * from_centre / self.half_width_rad).cos())
        } else {
            1.0
        }
    }

    /// Highest order M·Q of the truncated series (-).
    pub fn highest_order(&self) -> u32 {
        SLOT_HARMONICS * self.slots
    }

    /// Smallest value of the dip shape, 1 − 2β (-), at a slot centre.
    pub fn minimum(&self) -> f64 {
        1.0 - 2.0 * self.beta
    }

    /// Whether the dip fits in a slot pitch (1.6 b₀ ≤ t), as the shape assumes.
    pub fn dip_fits(&self) -> bool {
        2.0 * self.half_width_rad <= 2.0 * PI / f64::from(self.slots)
    }

    /// The field times λ_s: B·cos(μQθ) = ½[B at order k + μQ] + ½[B at order |k − μQ|]
    /// (a sine coefficient changes sign when the order does). Order 0 (a uniform radial field)
    /// cannot occur for the pole-symmetric fields this is used on (odd multiples of p against
    /// multiples of Q = 2p·3q) and is dropped.
    pub fn modulate(&self, field: &GapField) -> GapField {
        let q = self.slots;
        let mut out = Vec::with_capacity(field.harmonics.len() * (2 * self.coefficients.len() - 1));
        for h in &field.harmonics {
            out.push(FieldHarmonic {
                order: h.order,
                br_cos_t: self.coefficients[0] * h.br_cos_t,
                br_sin_t: self.coefficients[0] * h.br_sin_t,
                bt_cos_t: self.coefficients[0] * h.bt_cos_t,
                bt_sin_t: self.coefficients[0] * h.bt_sin_t,
            });
            for (mu, &c) in self.coefficients.iter().enumerate().skip(1) {
                let a = 0.5 * c;
                let shift = mu as u32 * q;
                out.push(FieldHarmonic {
                    order: h.order + shift,
                    br_cos_t: a * h.br_cos_t,
                    br_sin_t: a * h.br_sin_t,
                    bt_cos_t: a * h.bt_cos_t,
                    bt_sin_t: a * h.bt_sin_t,
                });
                if h.order == shift {
                    continue;
                }
                let sign = if h.order > shift { 1.0 } else { -1.0 };
                out.push(FieldHarmonic {
                    order: h.order.abs_diff(shift),
                    br_cos_t: a * h.br_cos_t,
                    br_sin_t: sign * a * h.br_sin_t,
                    bt_cos_t: a * h.bt_cos_t,
                    bt_sin_t: sign * a * h.bt_sin_t,
                });
            }
        }
        GapField::from_harmonics(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn motor_with_opening(b0_m: f64) -> MotorParams {
        MotorParams { slot_opening_m: b0_m, ..MotorParams::default() }
    }

    /// Carter's coefficient in its γ form, k_c = t/(t − γδ), γ = (4/π)[u arctan u − ln√(1 + u²)]
    /// (e.g. Hanselman 2006, eq. 2.11), written out independently of `carter_sigma`.
    fn carter_gamma_form(motor: &MotorParams) -> f64 {
        let t = 2.0 * PI * motor.stator_outer_radius_m / f64::from(motor.slots);
        let d = motor.effective_gap_m();
        let u = motor.slot_opening_m / (2.0 * d);
        let gamma = 4.0 / PI * (u * u.atan() - (1.0 + u * u).sqrt().ln());
        t / (t - gamma * d)
    }

    #[test]
    fn mean_of_the_slotted_permeance_is_one_over_carters_coefficient() {
        for b0 in [0.5e-3, 3e-3, 8e-3, 15e-3] {
            let motor = motor_with_opening(b0);
            let lam = SlotPermeance::new(&motor);
            let kc = carter_gamma_form(&motor);
            assert!((lam.mean() - 1.0 / kc).abs() < 1e-14, "b0 = {b0}: {} vs {}", lam.mean(), 1.0 / kc);
            assert!((carter_coefficient(&motor) - kc).abs() < 1e-14);
            // The mean of the dip shape itself, by a fine quadrature, is the same.
            let n = 1 << 16;
            let mean: f64 = (0..n).map(|i| lam.shape(2.0 * PI * i as f64 / n as f64)).sum::<f64>() / n as f64;
            assert!((mean - 1.0 / kc).abs() < 1e-9, "b0 = {b0}: quadrature mean {mean}");
        }
        // The default opening: k_c = 1.0082 on the 5.81 mm magnetic gap.
        let kc = carter_coefficient(&MotorParams::default());
        assert!(kc > 1.0 && kc < 1.01, "default k_c = {kc}");
    }

    #[test]
    fn closed_form_coefficients_match_the_fourier_series_of_the_dip() {
        for b0 in [1e-3, 3e-3, 0.0119] {
            // 0.0119 m puts x_1 near 1, where the closed form takes its limit.
            let lam = SlotPermeance::new(&motor_with_opening(b0));
            let q = 24.0;
            let n = 1 << 16;
            for mu in 1..=SLOT_HARMONICS {
                let c: f64 = (0..n)
                    .map(|i| {
                        let th = 2.0 * PI * i as f64 / n as f64;
                        lam.shape(th) * (f64::from(mu) * q * th).cos()
                    })
                    .sum::<f64>()
                    * 2.0
                    / n as f64;
                assert!((c - lam.coefficient(mu)).abs() < 1e-7, "b0 = {b0}, Λ_{mu}: {c} vs {}", lam.coefficient(mu));
            }
        }
    }

    #[test]
    fn permeance_tends_to_one_as_the_opening_closes() {
        let closed = SlotPermeance::new(&motor_with_opening(0.0));
        assert_eq!(closed.mean(), 1.0);
        assert!((1..=SLOT_HARMONICS).all(|mu| closed.coefficient(mu) == 0.0));
        let mut last = f64::INFINITY;
        for b0 in [4e-3, 2e-3, 1e-3, 0.5e-3, 0.1e-3, 0.01e-3] {
            let lam = SlotPermeance::new(&motor_with_opening(b0));
            let worst = (0..4096).map(|i| (lam.shape(2.0 * PI * i as f64 / 4096.0) - 1.0).abs()).fold(0.0, f64::max);
            assert!(worst < last, "b0 = {b0}: max |λ − 1| = {worst} did not shrink");
            last = worst;
        }
        // σ ≈ u/π for u = b₀/(2δ_eff) ≪ 1, so the dip's depth 2β ≈ 2u/(1.6π) closes linearly
        // (3.4·10⁻⁴ at b₀ = 10 µm) and its area, 1 − 1/k_c, quadratically.
        let u = 0.01e-3 / (2.0 * MotorParams::default().effective_gap_m());
        assert!((last - 2.0 * u / (1.6 * PI)).abs() < 1e-3 * last, "max |λ − 1| at b0 = 10 µm: {last}");
        let small = SlotPermeance::new(&motor_with_opening(0.01e-3));
        assert!(1.0 - small.mean() < 1e-7, "1 − 1/k_c at b0 = 10 µm: {}", 1.0 - small.mean());
    }

    #[test]
    fn modulated_field_is_the_field_times_the_series() {
        let f = GapField::from_harmonics(vec![
            FieldHarmonic { order: 4, br_cos_t: 0.8, br_sin_t: 0.1, bt_cos_t: -0.05, bt_sin_t: 0.2 },
            FieldHarmonic { order: 28, br_cos_t: 0.1, br_sin_t: -0.02, bt_cos_t: 0.03, bt_sin_t: 0.04 },
        ]);
        let lam = SlotPermeance::new(&MotorParams::default());
        let g = lam.modulate(&f);
        for i in 0..50 {
            let th = 0.1257 * f64::from(i);
            assert!((g.radial_t(th) - lam.value(th) * f.radial_t(th)).abs() < 1e-14);
            assert!((g.tangential_t(th) - lam.value(th) * f.tangential_t(th)).abs() < 1e-14);
        }
    }
}
