//! Peaks of a spectrum by topographic prominence: a local maximum counts when it rises at least
//! `min_prominence` above the higher of its two bases, each base being the lowest value between
//! the peak and the nearest higher value on that side (or the end of the searched range). This is
//! the definition of `scipy.signal.peak_prominences`; it ignores ripples on a slope and keeps a
//! small resonance beside a large one.

use serde::Serialize;

/// A peak found in `values` at index `index`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Peak {
    pub index: usize,
    /// Its abscissa (e.g. frequency, Hz).
    pub x: f64,
    /// Its height, in the unit of the values searched.
    pub value: f64,
    /// Height above the higher of its two bases, same unit.
    pub prominence: f64,
}

/// The peaks of `values` (abscissae `x`, same length) with `lo ≤ x ≤ hi` and prominence at least
/// `min_prominence`, in order of x. Plateaus count once, at their first sample; the range ends
/// are not peaks (a peak needs a lower neighbour on both sides).
pub fn find_peaks(x: &[f64], values: &[f64], lo: f64, hi: f64, min_prominence: f64) -> Vec<Peak> {
    let idx: Vec<usize> = (0..x.len().min(values.len())).filter(|&k| x[k] >= lo && x[k] <= hi).collect();
    let v: Vec<f64> = idx.iter().map(|&k| values[k]).collect();
    let mut peaks = Vec::new();
    for j in 1..v.len().saturating_sub(1) {
        if v[j] <= v[j - 1] {
            continue;
        }
        // The end of a plateau starting at j.
        let mut end = j;
        while end + 1 < v.len() && v[end + 1] == v[j] {
            end += 1;
        }
        if end + 1 >= v.len() || v[end + 1] > v[j] {
            continue;
        }
        let base = |range: &mut dyn Iterator<Item = usize>| {
            let mut lowest = v[j];
            for i in range {
                if v[i] > v[j] {
                    break;
                }
                lowest = lowest.min(v[i]);
            }
            lowest
        };
        let left = base(&mut (0..j).rev());
        let right = base(&mut (end + 1..v.len()));
        let prominence = v[j] - left.max(right);
        if prominence >= min_prominence {
            let k = idx[j];
            peaks.push(Peak { index: k, x: x[k], value: v[j], prominence });
        }
    }
    peaks
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_lorentzian_peaks_are_found_with_their_prominence_and_ripples_are_not() {
        // 1/(1 + ((f − f₀)/w)²) at 10 and 40 Hz, the second a tenth as high, plus a small ripple.
        let x: Vec<f64> = (0..=1000).map(|k| k as f64 * 0.1).collect();
        let v: Vec<f64> = x
            .iter()
            .map(|f| {
                1.0 / (1.0 + ((f - 10.0) / 1.0).powi(2))
                    + 0.1 / (1.0 + ((f - 40.0) / 2.0).powi(2))
                    + 1e-4 * (f * 20.0).sin()
            })
            .collect();
        let peaks = find_peaks(&x, &v, 1.0, 70.0, 0.01);
        assert_eq!(peaks.len(), 2, "{peaks:?}");
        assert!((peaks[0].x - 10.0).abs() <= 0.1 && (peaks[1].x - 40.0).abs() <= 0.1, "{peaks:?}");
        // The 40 Hz peak stands about 0.1 above the valley floor between and beyond it.
        assert!((peaks[1].prominence - 0.1).abs() < 0.02, "{peaks:?}");
    }

    #[test]
    fn a_monotone_slope_and_the_range_ends_have_no_peak() {
        let x: Vec<f64> = (0..100).map(f64::from).collect();
        assert!(find_peaks(&x, &x, 0.0, 99.0, 0.0).is_empty());
    }
}
