//! Transmissibility estimated from a run's histories, from an excitation to a response (the paper's
//! Figs. 15–16), two ways.
//!
//! From a coupled run both excitations act at once, so "transmissibility" has two readings,
//! and the paper does not say which it plotted; both are offered and named:
//! - [`Estimator::H1`]: the H1 transfer estimate H = S_uy / S_uu from Welch cross-spectra
//!   (Bendat & Piersol, *Random Data*, 4th ed. 2010, §9.2), with its coherence. Where the other
//!   excitation also drives y, the coherence drops below 1 and says how far to trust H.
//! - [`Estimator::SpectrumRatio`]: the ratio of the response's amplitude spectrum to the
//!   excitation's, √(S_yy / S_uu), which is what a plot of "output spectrum over input spectrum"
//!   within one run shows; it is not a transfer function when both excitations act.
//!
//! The linear frequency response of the linearised model (`linear_model`) is the third,
//! excitation-free reference.

use serde::{Deserialize, Serialize};

use super::spectrum::{TransferEstimate, transfer_h1, welch_psd};
use crate::solver::{RunResult, Signal};

/// Which excitation a transmissibility is taken from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Excitation {
    /// Road height under the tyre, q (m).
    Road,
    /// Vertical UMP on the stator, F_ump (N).
    Ump,
}

impl Excitation {
    pub fn signal(self) -> Signal {
        match self {
            Self::Road => Signal::Road,
            Self::Ump => Signal::UmpFy,
        }
    }
}

/// How the transmissibility is estimated from a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Estimator {
    H1,
    SpectrumRatio,
}

/// Transmissibility of `response` to `excitation` in a finished run, over the samples after
/// the transient, with Welch segments of `segment_s` seconds.
pub fn run_transmissibility(
    run: &RunResult,
    excitation: Excitation,
    response: Signal,
    estimator: Estimator,
    segment_s: f64,
) -> TransferEstimate {
    let h = &run.histories;
    let t0 = run.spec.transient_s;
    let u = h.after(excitation.signal(), t0);
    let y = h.after(response, t0);
    let fs = h.sample_rate_hz;
    let segment = ((segment_s * fs) as usize).clamp(16, u.len().max(16));
    match estimator {
        Estimator::H1 => transfer_h1(u, y, fs, segment),
        Estimator::SpectrumRatio => {
            let (su, sy) = (welch_psd(u, fs, segment), welch_psd(y, fs, segment));
            let magnitude: Vec<f64> =
                su.values.iter().zip(&sy.values).map(|(a, b)| if *a > 0.0 { (b / a).sqrt() } else { 0.0 }).collect();
            let n = magnitude.len();
            TransferEstimate {
                frequency_hz: su.frequency_hz,
                magnitude,
                phase_rad: vec![0.0; n],
                coherence: vec![f64::NAN; n],
            }
        }
    }
}
