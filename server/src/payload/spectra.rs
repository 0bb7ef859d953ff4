//! Amplitude spectra of a finished run, as sent with its result.

use std::collections::BTreeMap;

use hddas_core::Signal;
use hddas_core::analysis::spectrum::amplitude_spectrum;
use hddas_core::solver::TimeHistories;
use serde::Serialize;

/// Signals whose spectra come with every result.
pub const SPECTRUM_SIGNALS: [Signal; 8] = [
    Signal::SprungAccel,
    Signal::SuspensionDeflection,
    Signal::TyreDynamicLoad,
    Signal::Eccentricity,
    Signal::UmpFy,
    Signal::DrivingForce,
    Signal::LoadTorque,
    Signal::CurrentA,
];

/// Most frequency bins sent per signal. Longer spectra are reduced onto log-spaced groups of
/// adjacent bins, keeping the largest amplitude of each group (peak hold), because the plots
/// are log–log: the low-frequency bins that resolve the ≈ 1 Hz body mode are all kept, and
/// only the dense high-frequency end is merged; a narrow line is never lost between groups.
pub const MAX_SPECTRUM_BINS: usize = 1024;

/// Group boundaries [start, end) over bins 1..n (the mean-free DC bin is dropped): bin k
/// joins a group at most ⌈k·r⌉ wide, with the relative width r the smallest that fits the
/// budget.
fn log_groups(n: usize, max_groups: usize) -> Vec<(usize, usize)> {
    let groups_for = |r: f64| {
        let mut out = Vec::new();
        let mut k = 1;
        while k < n {
            let w = ((k as f64 * r) as usize).max(1);
            out.push((k, (k + w).min(n)));
            k += w;
        }
        out
    };
    let all = groups_for(0.0);
    if all.len() <= max_groups.max(1) {
        return all;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if groups_for(mid).len() > max_groups { lo = mid } else { hi = mid }
    }
    groups_for(hi)
}

/// Single-sided amplitude spectra over a common frequency axis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spectra {
    /// Bin frequencies (Hz); for a decimated spectrum, the centre of each group.
    pub frequency_hz: Vec<f64>,
    /// Amplitude per signal name, in the signal's own unit, one value per frequency.
    pub signals: BTreeMap<String, Vec<f64>>,
}

/// Spectra of [`SPECTRUM_SIGNALS`] over the samples at or after `window_start_s`.
pub fn run_spectra(histories: &TimeHistories, window_start_s: f64) -> Spectra {
    run_spectra_with(histories, window_start_s, MAX_SPECTRUM_BINS)
}

/// [`run_spectra`] with an explicit bin limit.
pub fn run_spectra_with(histories: &TimeHistories, window_start_s: f64, max_bins: usize) -> Spectra {
    let mut frequency_hz = Vec::new();
    let mut signals = BTreeMap::new();
    // The groups depend only on the number of bins, the same for every signal: found once (the
    // search is ≈ 0.2 ms a signal, a twentieth of a default run's solver).
    let mut groups = Vec::new();
    for s in SPECTRUM_SIGNALS {
        let spectrum = amplitude_spectrum(histories.after(s, window_start_s), histories.sample_rate_hz);
        if groups.is_empty() {
            groups = log_groups(spectrum.values.len(), max_bins);
        }
        if frequency_hz.is_empty() {
            let f = &spectrum.frequency_hz;
            frequency_hz = groups.iter().map(|&(a, b)| f[a..b].iter().sum::<f64>() / (b - a) as f64).collect();
        }
        let values = groups.iter().map(|&(a, b)| spectrum.values[a..b].iter().copied().fold(0.0, f64::max)).collect();
        signals.insert(s.name().to_string(), values);
    }
    Spectra { frequency_hz, signals }
}

#[cfg(test)]
mod tests {
    use super::log_groups;

    #[test]
    fn log_groups_keep_low_bins_and_fit_the_budget() {
        let g = log_groups(4001, 1024);
        assert!(g.len() <= 1024 && g.len() > 900, "{}", g.len());
        // Contiguous cover of 1..n.
        assert_eq!(g[0].0, 1);
        assert!(g.windows(2).all(|w| w[0].1 == w[1].0));
        assert_eq!(g.last().unwrap().1, 4001);
        // The first bins (≈ 0.125 Hz apart for an 8 s window) stay single.
        assert!(g[..40].iter().all(|&(a, b)| b - a == 1));
        assert_eq!(log_groups(500, 1024).len(), 499);
    }
}
