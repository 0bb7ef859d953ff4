//! The spread of a study's numbers over road seeds: the mean with a band of one sample standard
//! deviation either side, and the extremes, over the seeds whose runs finished.
//!
//! For n finished values x₁ … xₙ: mean x̄ = Σ xᵢ / n; sample standard deviation
//! s = √(Σ (xᵢ − x̄)² / (n − 1)) (two-pass, `None` for n < 2: one road says nothing about the
//! spread of roads); min and max. With n = 0 everything is `None`. A spectrum's spread is this
//! per frequency bin.

use serde::{Deserialize, Serialize};

/// Spread of one number over the finished seeds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// Finished seeds counted.
    pub n: usize,
    pub mean: Option<f64>,
    /// Sample standard deviation (n − 1 in the denominator); `None` below two values.
    pub std: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

impl Spread {
    /// The spread of `values` (the finished seeds' values, in any order).
    pub fn of(values: &[f64]) -> Self {
        let n = values.len();
        if n == 0 {
            return Self { n, mean: None, std: None, min: None, max: None };
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let std = (n >= 2).then(|| (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt());
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Self { n, mean: Some(mean), std, min: Some(min), max: Some(max) }
    }

    /// Mean − std and mean + std (the band drawn), when both exist.
    pub fn band(&self) -> Option<(f64, f64)> {
        Some((self.mean? - self.std?, self.mean? + self.std?))
    }
}

/// Spread of a spectrum (or any curve on a common axis) over the finished seeds, bin by bin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurveSpread {
    /// Finished seeds counted.
    pub n: usize,
    /// Per bin; empty when no seed finished.
    pub mean: Vec<f64>,
    /// Per bin sample standard deviation; `None` below two seeds.
    pub std: Option<Vec<f64>>,
    pub min: Vec<f64>,
    pub max: Vec<f64>,
}

impl CurveSpread {
    /// The bin-by-bin spread of `curves` (each one seed's curve, all of one length; a shorter
    /// curve counts only in the bins it has).
    pub fn of(curves: &[&[f64]]) -> Self {
        let bins = curves.iter().map(|c| c.len()).min().unwrap_or(0);
        let per_bin: Vec<Spread> =
            (0..bins).map(|k| Spread::of(&curves.iter().map(|c| c[k]).collect::<Vec<_>>())).collect();
        let pick = |f: fn(&Spread) -> Option<f64>| per_bin.iter().map(|s| f(s).unwrap_or(f64::NAN)).collect::<Vec<_>>();
        Self {
            n: curves.len(),
            mean: pick(|s| s.mean),
            std: (curves.len() >= 2).then(|| pick(|s| s.std)),
            min: pick(|s| s.min),
            max: pick(|s| s.max),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_spread_of_one_to_four_is_its_closed_form() {
        // mean 2.5; Σ(x − x̄)² = 2.25 + 0.25 + 0.25 + 2.25 = 5, s² = 5 / 3.
        let s = Spread::of(&[4.0, 1.0, 3.0, 2.0]);
        assert_eq!(s.n, 4);
        assert_eq!(s.mean, Some(2.5));
        assert!((s.std.unwrap() - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert_eq!((s.min, s.max), (Some(1.0), Some(4.0)));
        let (lo, hi) = s.band().unwrap();
        assert!((hi - lo - 2.0 * (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
    }

    #[test]
    fn a_constant_has_no_spread_and_one_value_no_standard_deviation() {
        let c = Spread::of(&[0.5; 7]);
        assert_eq!(c.std, Some(0.0));
        assert_eq!(c.mean, Some(0.5));
        let one = Spread::of(&[3.0]);
        assert_eq!((one.n, one.mean, one.std, one.band()), (1, Some(3.0), None, None));
        let none = Spread::of(&[]);
        assert_eq!((none.n, none.mean, none.min, none.max), (0, None, None, None));
    }

    #[test]
    fn the_spread_of_two_values_is_half_their_difference_times_root_two() {
        // n = 2: s = |a − b| / √2.
        let s = Spread::of(&[1.0, 4.0]);
        assert!((s.std.unwrap() - 3.0 / 2f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn a_curve_spread_is_the_spread_of_each_bin() {
        let (a, b, c) = ([1.0, 10.0, 5.0], [3.0, 10.0, 7.0], [2.0, 10.0, 9.0]);
        let s = CurveSpread::of(&[&a, &b, &c]);
        assert_eq!(s.n, 3);
        assert_eq!(s.mean, vec![2.0, 10.0, 7.0]);
        assert_eq!(s.std, Some(vec![1.0, 0.0, 2.0]));
        assert_eq!((s.min, s.max), (vec![1.0, 10.0, 5.0], vec![3.0, 10.0, 9.0]));
        let one = CurveSpread::of(&[&a]);
        assert_eq!((one.std, one.mean), (None, a.to_vec()));
        assert!(CurveSpread::of(&[]).mean.is_empty());
    }
}
