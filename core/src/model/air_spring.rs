//! Nonlinear polytropic air spring (spec §4).
//!
//! With compression x = z_st − z_s (m), the gas follows a polytrope and the effective area
//! changes linearly with stroke:
//!
//! ```text
//! V(x)   = V₀ − β x                      P(x) = (P₀ + P_a) (V₀ / V(x))^κ      (absolute)
//! A_e(x) = A₀ + α x                      F(x) = (P(x) − P_a) A_e(x)
//! ```
//!
//! P₀ = m_s g / A₀ is the design gauge pressure, so F(0) carries the body. Linearised about
//! x = 0 this is the two-term stiffness k = k₁ + k₂ with k₁ = κ (P₀ + P_a) A₀ β / V₀ (gas
//! compression) and k₂ = P₀ α (area change).

use crate::params::VehicleParams;

/// Air-spring constants resolved from [`VehicleParams`].
#[derive(Debug, Clone, Copy)]
pub struct AirSpring {
    /// Design gauge pressure P₀ (Pa).
    pub gauge_pressure_pa: f64,
    /// Atmospheric pressure P_a (Pa).
    pub atmospheric_pa: f64,
    /// A₀ (m²).
    pub area_m2: f64,
    /// α = dA_e/dx (m).
    pub area_rate_m: f64,
    /// V₀ (m³).
    pub volume_m3: f64,
    /// β = −dV/dx (m²).
    pub volume_rate_m2: f64,
    /// κ (-).
    pub polytropic_exponent: f64,
    /// Binomial-series coefficients of (1 − u)^(−κ), see [`volume_ratio_power`].
    series: [f64; SERIES_TERMS],
}

impl AirSpring {
    pub fn new(v: &VehicleParams) -> Self {
        Self {
            gauge_pressure_pa: v.air_spring_gauge_pressure_pa(),
            atmospheric_pa: v.atmospheric_pressure_pa,
            area_m2: v.air_spring_area_m2,
            area_rate_m: v.air_spring_area_rate_m,
            volume_m3: v.air_spring_volume_m3,
            volume_rate_m2: v.air_spring_volume_rate_m2,
            polytropic_exponent: v.polytropic_exponent,
            series: series_coefficients(v.polytropic_exponent),
        }
    }

    /// Total spring force F(x) (N, pushing body and axle apart) at compression `x_m` (m).
    pub fn force_n(&self, x_m: f64) -> f64 {
        self.gauge_pressure_at(x_m) * (self.area_m2 + self.area_rate_m * x_m)
    }

    /// F(x) − F(0) (N): the part that is not balanced by gravity at static equilibrium.
    pub fn dynamic_force_n(&self, x_m: f64) -> f64 {
        self.force_n(x_m) - self.gauge_pressure_pa * self.area_m2
    }

    /// Gauge pressure P(x) − P_a (Pa).
    pub fn gauge_pressure_at(&self, x_m: f64) -> f64 {
        let u = self.volume_rate_m2 * x_m / self.volume_m3;
        let absolute = (self.gauge_pressure_pa + self.atmospheric_pa)
            * volume_ratio_power(u, self.polytropic_exponent, &self.series);
        absolute - self.atmospheric_pa
    }

    /// Gas-compression stiffness k₁ = κ (P₀ + P_a) A₀ β / V₀ (N/m).
    pub fn k1_n_per_m(&self) -> f64 {
        self.polytropic_exponent * (self.gauge_pressure_pa + self.atmospheric_pa) * self.area_m2 * self.volume_rate_m2
            / self.volume_m3
    }

    /// Area-change stiffness k₂ = P₀ α (N/m).
    pub fn k2_n_per_m(&self) -> f64 {
        self.gauge_pressure_pa * self.area_rate_m
    }

    /// Linear stiffness at design height k = k₁ + k₂ (N/m).
    pub fn stiffness_n_per_m(&self) -> f64 {
        self.k1_n_per_m() + self.k2_n_per_m()
    }

    /// The area rate α (m) that gives linear stiffness `k_n_per_m` with P₀, V₀ and β kept:
    /// α = (k − k₁) / P₀ (the bench adjustment, spec §4 (a)).
    pub fn area_rate_for_stiffness(&self, k_n_per_m: f64) -> f64 {
        (k_n_per_m - self.k1_n_per_m()) / self.gauge_pressure_pa
    }

    /// Largest compression (m) at which the volume stays positive, for guards.
    pub fn max_compression_m(&self) -> f64 {
        if self.volume_rate_m2 > 0.0 { self.volume_m3 / self.volume_rate_m2 } else { f64::INFINITY }
    }
}

/// Largest |u| = |βx/V₀| for which [`volume_ratio_power`] uses its series (≈ 12 mm of stroke
/// for the defaults).
const SERIES_LIMIT: f64 = 0.03;
/// Terms of the series (degree 10); the first neglected one is below 10⁻¹⁶ relative for
/// |u| ≤ 0.03, κ ≤ 1.67.
const SERIES_TERMS: usize = 11;

/// cₙ of (1 − u)^(−κ) = Σ cₙ uⁿ: c₀ = 1, cₙ = cₙ₋₁ (κ + n − 1)/n.
fn series_coefficients(kappa: f64) -> [f64; SERIES_TERMS] {
    let mut coeffs = [0.0; SERIES_TERMS];
    let mut c = 1.0;
    for (n, slot) in coeffs.iter_mut().enumerate() {
        *slot = c;
        c *= (kappa + n as f64) / (n as f64 + 1.0);
    }
    coeffs
}

/// (V₀/V)^κ = (1 − u)^(−κ) with u = βx/V₀ (-), `series` from [`series_coefficients`].
///
/// Ride motions keep |u| below a few per cent, where the binomial series converges to rounding
/// level in a few terms and costs a handful of multiply-adds; `powf` was a fifth of the
/// solver's time. Larger strokes take `powf`.
#[inline]
fn volume_ratio_power(u: f64, kappa: f64, series: &[f64; SERIES_TERMS]) -> f64 {
    if u.abs() > SERIES_LIMIT {
        return (1.0 - u).powf(-kappa);
    }
    // Estrin's scheme: the pairs are independent, so the evaluation is a few multiply-add
    // latencies deep instead of the ten of Horner's rule.
    let c = series;
    let (u2, u4) = (u * u, u * u * u * u);
    let q0 = (c[0] + c[1] * u) + (c[2] + c[3] * u) * u2;
    let q1 = (c[4] + c[5] * u) + (c[6] + c[7] * u) * u2;
    let q2 = (c[8] + c[9] * u) + c[10] * u2;
    (q0 + q1 * u4) + q2 * (u4 * u4)
}

#[cfg(test)]
mod tests {
    #[test]
    fn series_matches_powf() {
        for kappa in [1.0, 1.3, 1.4, 1.67] {
            for k in -1000..=1000 {
                let u = k as f64 * 1e-4; // −0.1 … 0.1, both branches
                let exact = (1.0 - u).powf(-kappa);
                let fast = super::volume_ratio_power(u, kappa, &super::series_coefficients(kappa));
                assert!((fast - exact).abs() <= 2e-15 * exact, "κ={kappa} u={u}: {fast} vs {exact}");
            }
        }
    }

    use super::*;

    #[test]
    fn linear_stiffness_matches_finite_difference() {
        let s = AirSpring::new(&VehicleParams::default());
        let h = 1e-6;
        let fd = (s.force_n(h) - s.force_n(-h)) / (2.0 * h);
        assert!((fd - s.stiffness_n_per_m()).abs() < 1e-6 * fd, "fd {fd} vs {}", s.stiffness_n_per_m());
        // Spec Table 3: k₁ ≈ 14 522, k₂ ≈ 3 478 N/m, sum ≈ 18 000 N/m.
        assert!((s.k1_n_per_m() - 14_522.0).abs() < 5.0);
        assert!((s.stiffness_n_per_m() - 18_000.0).abs() < 10.0);
    }

    #[test]
    fn static_force_carries_the_body() {
        let v = VehicleParams::default();
        let s = AirSpring::new(&v);
        assert!((s.force_n(0.0) - v.sprung_mass_kg * v.gravity_mps2).abs() < 1e-9);
        assert_eq!(s.dynamic_force_n(0.0), 0.0);
    }

    #[test]
    fn spring_hardens_in_compression() {
        let s = AirSpring::new(&VehicleParams::default());
        let k = s.stiffness_n_per_m();
        let compress = s.force_n(0.05) - s.force_n(0.0);
        let extend = s.force_n(0.0) - s.force_n(-0.05);
        assert!(compress > k * 0.05 && extend < k * 0.05, "{compress} {extend}");
    }
}
