//! The shared types of the air-gap field model: a concentric field on a circle as a finite
//! Fourier series in the stator angle θ, and the force and torque a field exerts on the stator.
//!
//! The magnet field (`pm_field`) and the armature field (`armature_field`) are built as
//! [`GapField`]s; the Maxwell-stress reference (`maxwell_stress`) and the fast UMP model
//! (`ump_model`) turn them into [`MagneticForces`]. Keeping the types here lets those files
//! depend on this one instead of on each other.
//!
//! A field of harmonics k (mechanical orders) reads
//!
//! ```text
//! B_r(θ) = Σ_k (a_r,k cos kθ + b_r,k sin kθ),   B_θ(θ) = Σ_k (a_θ,k cos kθ + b_θ,k sin kθ)
//! ```
//!
//! and, by orthogonality, the circle mean of a product of two fields takes only equal orders:
//! ⟨B_r B_r'⟩ = ½ Σ_k (a_r,k a_r,k' + b_r,k b_r,k').

use std::f64::consts::PI;

/// Force (N) and torque (N·m) the air-gap field exerts on the stator; the rotor feels the opposite.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MagneticForces {
    /// Horizontal (forward) force on the stator F_x (N).
    pub fx_n: f64,
    /// Vertical (+y, up) force on the stator F_y (N).
    pub fy_n: f64,
    /// Torque on the stator about the axle (N·m), counter-clockwise positive; equals −T_e.
    pub torque_on_stator_nm: f64,
}

/// One spatial harmonic of a concentric air-gap field on a circle (flux densities in T):
/// B_r = br_cos·cos kθ + br_sin·sin kθ,  B_θ = bt_cos·cos kθ + bt_sin·sin kθ.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FieldHarmonic {
    /// Mechanical order k ≥ 1 (-).
    pub order: u32,
    /// Radial cosine coefficient (T).
    pub br_cos_t: f64,
    /// Radial sine coefficient (T).
    pub br_sin_t: f64,
    /// Tangential cosine coefficient (T).
    pub bt_cos_t: f64,
    /// Tangential sine coefficient (T).
    pub bt_sin_t: f64,
}

/// A concentric air-gap field on one circle as a finite Fourier series in the stator angle θ,
/// B(θ) = Σ_k [harmonic k]. Orders are unique and sorted. For a field per ampere (armature),
/// the coefficients are in T/A.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GapField {
    /// The harmonics, sorted by order, one per order.
    pub harmonics: Vec<FieldHarmonic>,
}

impl GapField {
    /// Builds a field from harmonics in any order; equal orders are added.
    pub fn from_harmonics(mut harmonics: Vec<FieldHarmonic>) -> Self {
        harmonics.sort_by_key(|h| h.order);
        let mut merged: Vec<FieldHarmonic> = Vec::with_capacity(harmonics.len());
        for h in harmonics {
            match merged.last_mut() {
                Some(last) if last.order == h.order => {
                    last.br_cos_t += h.br_cos_t;
                    last.br_sin_t += h.br_sin_t;
                    last.bt_cos_t += h.bt_cos_t;
                    last.bt_sin_t += h.bt_sin_t;
                }
                _ => merged.push(h),
            }
        }
        Self { harmonics: merged }
    }

    /// Highest order present (0 if empty).
    pub fn max_order(&self) -> u32 {
        self.harmonics.last().map_or(0, |h| h.order)
    }

    /// Radial flux density B_r(θ) (T).
    pub fn radial_t(&self, theta_rad: f64) -> f64 {
        self.harmonics
            .iter()
            .map(|h| {
                let (s, c) = (f64::from(h.order) * theta_rad).sin_cos();
                h.br_cos_t * c + h.br_sin_t * s
            })
            .sum()
    }

    /// Tangential flux density B_θ(θ) (T).
    pub fn tangential_t(&self, theta_rad: f64) -> f64 {
        self.harmonics
            .iter()
            .map(|h| {
                let (s, c) = (f64::from(h.order) * theta_rad).sin_cos();
                h.bt_cos_t * c + h.bt_sin_t * s
            })
            .sum()
    }

    /// The same field turned by `angle_rad` counter-clockwise: B'(θ) = B(θ − angle).
    pub fn rotated(&self, angle_rad: f64) -> Self {
        let harmonics = self
            .harmonics
            .iter()
            .map(|h| {
                let (s, c) = (f64::from(h.order) * angle_rad).sin_cos();
                FieldHarmonic {
                    order: h.order,
                    br_cos_t: h.br_cos_t * c - h.br_sin_t * s,
                    br_sin_t: h.br_cos_t * s + h.br_sin_t * c,
                    bt_cos_t: h.bt_cos_t * c - h.bt_sin_t * s,
                    bt_sin_t: h.bt_cos_t * s + h.bt_sin_t * c,
                }
            })
            .collect();
        Self { harmonics }
    }

    /// Superposition self + a·other.
    pub fn plus_scaled(&self, other: &Self, a: f64) -> Self {
        let scaled = other.harmonics.iter().map(|h| FieldHarmonic {
            order: h.order,
            br_cos_t: a * h.br_cos_t,
            br_sin_t: a * h.br_sin_t,
            bt_cos_t: a * h.bt_cos_t,
            bt_sin_t: a * h.bt_sin_t,
        });
        Self::from_harmonics(self.harmonics.iter().copied().chain(scaled).collect())
    }

    /// Circle means of the two symmetric bilinear forms behind the Maxwell stress,
    /// (⟨B_r B_r' − B_θ B_θ'⟩, ⟨B_r B_θ' + B_θ B_r'⟩) (T²). For other = self they are the means of
    /// S = B_r² − B_θ² and P = 2 B_r B_θ. Only equal orders contribute (orthogonality).
    pub fn bilinear_means(&self, other: &Self) -> (f64, f64) {
        let (mut s, mut p) = (0.0, 0.0);
        let (mut i, mut j) = (0, 0);
        while i < self.harmonics.len() && j < other.harmonics.len() {
            let (a, b) = (&self.harmonics[i], &other.harmonics[j]);
            match a.order.cmp(&b.order) {
                std::cmp::Ordering::Less => i += 1,
                std::cmp::Ordering::Greater => j += 1,
                std::cmp::Ordering::Equal => {
                    s += 0.5
                        * (a.br_cos_t * b.br_cos_t + a.br_sin_t * b.br_sin_t
                            - a.bt_cos_t * b.bt_cos_t
                            - a.bt_sin_t * b.bt_sin_t);
                    p += 0.5
                        * (a.br_cos_t * b.bt_cos_t
                            + a.br_sin_t * b.bt_sin_t
                            + a.bt_cos_t * b.br_cos_t
                            + a.bt_sin_t * b.br_sin_t);
                    i += 1;
                    j += 1;
                }
            }
        }
        (s, p)
    }

    /// Samples (B_r, B_θ) (T) at θ_i = 2π i/n, i = 0 … n−1, using one shared cosine table.
    pub fn sample(&self, n: usize) -> (Vec<f64>, Vec<f64>) {
        let table: Vec<(f64, f64)> = (0..n).map(|i| (2.0 * PI * i as f64 / n as f64).sin_cos()).collect();
        let mut br = vec![0.0; n];
        let mut bt = vec![0.0; n];
        for h in &self.harmonics {
            let k = h.order as usize % n;
            let mut idx = 0usize;
            for i in 0..n {
                let (s, c) = table[idx];
                br[i] += h.br_cos_t * c + h.br_sin_t * s;
                bt[i] += h.bt_cos_t * c + h.bt_sin_t * s;
                idx += k;
                if idx >= n {
                    idx -= n;
                }
            }
        }
        (br, bt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_means_match_sampled_means() {
        let f = GapField::from_harmonics(vec![
            FieldHarmonic { order: 4, br_cos_t: 0.8, br_sin_t: 0.1, bt_cos_t: -0.05, bt_sin_t: 0.2 },
            FieldHarmonic { order: 12, br_cos_t: 0.1, br_sin_t: -0.02, bt_cos_t: 0.03, bt_sin_t: 0.04 },
        ]);
        let (br, bt) = f.sample(256);
        let ms: f64 = br.iter().zip(&bt).map(|(r, t)| r * r - t * t).sum::<f64>() / 256.0;
        let mp: f64 = br.iter().zip(&bt).map(|(r, t)| 2.0 * r * t).sum::<f64>() / 256.0;
        let (s, p) = f.bilinear_means(&f);
        assert!((s - ms).abs() < 1e-14 && (p - mp).abs() < 1e-14);
        let g = f.rotated(0.3);
        assert!((g.radial_t(1.0) - f.radial_t(0.7)).abs() < 1e-14);
        assert!((g.tangential_t(1.0) - f.tangential_t(0.7)).abs() < 1e-14);
    }
}
