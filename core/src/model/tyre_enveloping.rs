//! Tyre enveloping: the road as the tyre's contact patch sees it.
//!
//! A tyre does not follow a road feature shorter than its contact patch: it bridges it. The
//! simplest model from the tyre and road-profiling literature is the moving average of the
//! profile over the contact length L (the "tire bridging filter" of the International
//! Roughness Index, a 250 mm moving average standing for a car tyre's contact patch: Sayers
//! 1995, Transp. Res. Rec. 1501:1–12, and ASTM E1926; the contact patch as a spatial filter:
//! Zegelaar 1998, PhD thesis TU Delft ch. 4, and Schmeitz 2004, PhD thesis TU Delft ch. 2, who
//! refine it into the tandem-cam "effective road"):
//!
//! ```text
//! q_e(x)  = (1/L) ∫_{x−L/2}^{x+L/2} q(u) du = [Q(x + L/2) − Q(x − L/2)] / L
//! q_e'(x) = [q(x + L/2) − q(x − L/2)] / L
//! |H(n)|  = |sin(π n L) / (π n L)|
//! ```
//!
//! with Q the exact antiderivative of the road's C¹ interpolant, so the enveloped height is C²
//! and its slope is exactly its derivative. Here L = 2a, the contact length of the brush tyre
//! (`vehicle.contact_half_length_m`). The filter removes the wavelength L itself and every
//! shorter one (by −13 dB and more beyond 1.43/L), and keeps wavelengths ≫ L (−0.4 dB at
//! n = 0.1/L). See `docs/model/road-and-spectra.md` §9.

use super::road::RoadProfile;

/// The moving average of a road over the contact length.
#[derive(Debug, Clone)]
pub struct ContactPatchAverage {
    /// L (m).
    length_m: f64,
    /// ∫₀^{kΔx} q (m²) at the road's grid nodes.
    nodes_m2: Vec<f64>,
}

impl ContactPatchAverage {
    /// The average over a contact length `length_m` (m, > 0) for `road`.
    pub fn new(road: &RoadProfile, length_m: f64) -> Self {
        assert!(length_m.is_finite() && length_m > 0.0, "contact length must be > 0 m, got {length_m}");
        Self { length_m, nodes_m2: road.node_integrals_m2() }
    }

    /// Contact length L (m).
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// Enveloped height q_e(x) (m) of `road` (the road this average was made for).
    #[inline]
    pub fn height_m(&self, road: &RoadProfile, x_m: f64) -> f64 {
        let h = 0.5 * self.length_m;
        (road.integral_m2(&self.nodes_m2, x_m + h) - road.integral_m2(&self.nodes_m2, x_m - h)) / self.length_m
    }

    /// Enveloped slope q_e'(x) (−), the exact derivative of [`Self::height_m`].
    #[inline]
    pub fn slope(&self, road: &RoadProfile, x_m: f64) -> f64 {
        let h = 0.5 * self.length_m;
        (road.height_m(x_m + h) - road.height_m(x_m - h)) / self.length_m
    }

    /// |H(n)| = |sin(π n L)/(π n L)| at spatial frequency n (cycles/m).
    pub fn gain(&self, n_cycles_per_m: f64) -> f64 {
        let a = std::f64::consts::PI * n_cycles_per_m * self.length_m;
        if a == 0.0 { 1.0 } else { (a.sin() / a).abs() }
    }
}
