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
    Signal::TireDynamicLoad,
    Signal::Eccentricity,
    Signal::UmpFy,
    Signal::DrivingForce,
    Signal::LoadTorque,
    Signal::CurrentA,
];

/// Most frequency bins sent per signal. Longer spectra are reduced by keeping the largest
/// amplitude of each group of adjacent bins (a peak-hold decimation), so a narrow line is
/// never lost between two kept bins.
pub const MAX_SPECTRUM_BINS: usize = 1024;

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
    for s in SPECTRUM_SIGNALS {
        let spectrum = amplitude_spectrum(histories.after(s, window_start_s), histories.sample_rate_hz);
        let group = spectrum.values.len().div_ceil(max_bins.max(1)).max(1);
        if frequency_hz.is_empty() {
            frequency_hz = spectrum.frequency_hz.chunks(group).map(|g| g.iter().sum::<f64>() / g.len() as f64).collect();
        }
        let values = spectrum.values.chunks(group).map(|g| g.iter().copied().fold(0.0, f64::max)).collect();
        signals.insert(s.name().to_string(), values);
    }
    Spectra { frequency_hz, signals }
}
