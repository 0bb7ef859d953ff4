//! The test rig's validation (the paper's bench, Figs. 9–10; `bench` in links, presets and on the
//! command line, while `bench` in code means the speed benchmarks of `core/benches`): the
//! unsprung (rotor) acceleration spectrum of a run over 1–70 Hz with its peaks, and the phase
//! current.
//!
//! The rotor acceleration is the central second difference of the recorded rotor displacement,
//! z̈_r[k] = (z_r[k+1] − 2 z_r[k] + z_r[k−1]) / Δt², what an accelerometer on the hub reads (its
//! gain is 4 sin²(πfΔt)/Δt² against (2πf)², −0.8 % at 70 Hz for the default 1 kHz output rate).
//! Its spectrum is the Welch amplitude spectral density √PSD (m/s²/√Hz) over the index window,
//! and the peaks are those with at least [`PEAK_MIN_PROMINENCE_DB`] of prominence in dB.

use serde::Serialize;

use super::peaks::{Peak, find_peaks};
use super::spectrum::welch_psd;
use crate::solver::{RunResult, Signal};

/// Band the paper's bench spectrum shows (Hz).
pub const RIG_BAND_HZ: (f64, f64) = (1.0, 70.0);
/// Minimum prominence of a labelled peak (dB of the ASD): 3 dB is a factor √2 in amplitude,
/// about twice the spread of a Welch estimate averaged over the ~27 half-overlapping 2 s segments
/// of the bench's 28 s index window, so smaller bumps would be estimation noise.
pub const PEAK_MIN_PROMINENCE_DB: f64 = 3.0;

/// Duration of a bench run (s) unless one is given: a 30 s record (28 s after the 2 s transient)
/// averages enough Welch segments that only the resonances stand 3 dB above their neighbours; a
/// 10 s record (7 averages) also shows noise bumps of 3–5 dB.
pub const RIG_DEFAULT_DURATION_S: f64 = 30.0;

/// The bench study of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RigReport {
    /// Frequencies of the spectrum inside the band (Hz).
    pub frequency_hz: Vec<f64>,
    /// Rotor acceleration amplitude spectral density at each frequency (m/s²/√Hz).
    pub accel_asd_mps2_per_sqrt_hz: Vec<f64>,
    /// Its peaks (values and prominences in dB re 1 m/s²/√Hz).
    pub peaks: Vec<Peak>,
    /// Time of each phase-current sample in the index window (s).
    pub time_s: Vec<f64>,
    /// Phase-a current (A).
    pub current_a_a: Vec<f64>,
}

/// Central second difference of `x` sampled every `dt_s`, one sample shorter at each end.
pub fn second_difference(x: &[f64], dt_s: f64) -> Vec<f64> {
    x.windows(3).map(|w| (w[2] - 2.0 * w[1] + w[0]) / (dt_s * dt_s)).collect()
}

/// The bench study of `run`, with Welch segments of `segment_s` seconds.
pub fn rig_report(run: &RunResult, segment_s: f64) -> RigReport {
    let h = &run.histories;
    let fs = h.sample_rate_hz;
    let t0 = run.spec.transient_s;
    let z = h.after(Signal::RotorDisplacement, t0);
    let accel = second_difference(z, 1.0 / fs);
    let segment = ((segment_s * fs).round() as usize).max(2);
    let psd = welch_psd(&accel, fs, segment);
    let (lo, hi) = RIG_BAND_HZ;
    let keep: Vec<usize> =
        (0..psd.frequency_hz.len()).filter(|&k| psd.frequency_hz[k] >= lo && psd.frequency_hz[k] <= hi).collect();
    let frequency_hz: Vec<f64> = keep.iter().map(|&k| psd.frequency_hz[k]).collect();
    let asd: Vec<f64> = keep.iter().map(|&k| psd.values[k].sqrt()).collect();
    let db: Vec<f64> = asd.iter().map(|a| 20.0 * a.max(1e-300).log10()).collect();
    let peaks = find_peaks(&frequency_hz, &db, lo, hi, PEAK_MIN_PROMINENCE_DB);
    let time = h.after(Signal::Time, t0).to_vec();
    let current = h.after(Signal::CurrentA, t0).to_vec();
    RigReport { frequency_hz, accel_asd_mps2_per_sqrt_hz: asd, peaks, time_s: time, current_a_a: current }
}

/// Whether a mode of the linear model should show on the rotor acceleration: its undamped shape
/// moves the rotor (the "rotor" entry, largest entry 1) by at least this much. The body mode
/// (rotor entry ≈ 0.1) barely moves the wheel, and is seen on the body, not on the hub.
pub const ROTOR_PARTICIPATION_MIN: f64 = 0.5;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::linear_model::LinearModel;
    use crate::analysis::spectrum::amplitude_spectrum;
    use crate::presets::Preset;
    use crate::run_spec::RunSpec;

    /// Tolerance: the peak of a resonance of damping ratio ζ lies within its half-power
    /// half-width ζ f_n of f_n (the road's spectrum and the f² of acceleration shift it inside
    /// that band), plus one 0.5 Hz bin of the 2 s Welch segments.
    #[test]
    fn the_bench_peaks_include_the_linear_models_modes_that_move_the_rotor() {
        let spec = RunSpec { duration_s: 30.0, ..Preset::Rig.spec() };
        let run = crate::solver::simulate(&spec, &mut ()).unwrap();
        let report = rig_report(&run, 2.0);
        let modes = LinearModel::for_spec(&spec).modes();
        let rotor = modes[0].dofs.iter().position(|d| d == "rotor").unwrap();
        let visible: Vec<_> = modes
            .iter()
            .filter(|m| m.shape[rotor].abs() >= ROTOR_PARTICIPATION_MIN)
            .filter(|m| (RIG_BAND_HZ.0..=RIG_BAND_HZ.1).contains(&m.natural_frequency_hz))
            .collect();
        assert_eq!(visible.len(), 2, "wheel hop and rotor–stator: {modes:?}");
        for m in visible {
            let tolerance = m.damping_ratio * m.natural_frequency_hz + 0.5;
            let nearest =
                report.peaks.iter().map(|p| (p.x - m.natural_frequency_hz).abs()).fold(f64::INFINITY, f64::min);
            assert!(
                nearest <= tolerance,
                "{} at {:.2} Hz: nearest peak {nearest:.2} Hz away (tolerance {tolerance:.2}): {:?}",
                m.name,
                m.natural_frequency_hz,
                report.peaks
            );
        }
        // The lightly damped rotor–stator mode (ζ ≈ 0.1) is found within 3 %.
        let rs = modes.iter().find(|m| m.name == "rotor–stator").unwrap();
        assert!(report.peaks.iter().any(|p| (p.x / rs.natural_frequency_hz - 1.0).abs() < 0.03), "{:?}", report.peaks);
    }

    #[test]
    fn the_phase_current_oscillates_at_the_electrical_frequency() {
        let spec = RunSpec { duration_s: 6.0, ..Preset::Rig.spec() };
        let run = crate::solver::simulate(&spec, &mut ()).unwrap();
        let report = rig_report(&run, 2.0);
        assert_eq!(report.time_s.len(), report.current_a_a.len());
        let fs = run.histories.sample_rate_hz;
        let s = amplitude_spectrum(&report.current_a_a, fs);
        let k = (1..s.values.len()).max_by(|&a, &b| s.values[a].total_cmp(&s.values[b])).unwrap();
        let electrical_hz = spec.motor.pole_pairs as f64 * spec.speed_rpm / 60.0;
        let bin_hz = fs / report.current_a_a.len() as f64;
        assert!(
            (s.frequency_hz[k] - electrical_hz).abs() <= bin_hz,
            "{} Hz vs p n / 60 = {electrical_hz} Hz",
            s.frequency_hz[k]
        );
    }

    #[test]
    fn the_second_difference_of_a_parabola_is_its_second_derivative() {
        let dt = 0.01;
        let x: Vec<f64> = (0..10).map(|k| 3.0 * (k as f64 * dt).powi(2)).collect();
        for a in second_difference(&x, dt) {
            assert!((a - 6.0).abs() < 1e-9, "{a}");
        }
    }
}
