//! Transmissibility of the linearised model, as sent with every run result (the paper's
//! Figs. 15–16, read as the frequency response of the model linearised about static
//! equilibrium; Bendat & Piersol, *Random Data*, 4th ed. 2010, §6.1).

use std::collections::BTreeMap;

use hddas_core::Signal;
use hddas_core::analysis::linear_model::{FrfInput, FrfOutput, LinearModel, log_frequencies_hz};
use hddas_core::analysis::spectrum::to_db;
use serde::Serialize;

/// Lowest frequency of the transmissibility axis (Hz): well below the ≈ 1 Hz body mode, so
/// the quasi-static asymptotes show.
pub const TRANSMISSIBILITY_MIN_HZ: f64 = 0.1;
/// Highest frequency of the transmissibility axis (Hz): above the wheel-hop and rotor–stator modes.
pub const TRANSMISSIBILITY_MAX_HZ: f64 = 200.0;
/// Log-spaced frequencies per curve.
pub const TRANSMISSIBILITY_POINTS: usize = 200;

/// Outputs of every curve, each named by the recorded signal it corresponds to, with the short
/// label the page's legend shows.
pub const TRANSMISSIBILITY_OUTPUTS: [(FrfOutput, Signal, &str); 4] = [
    (FrfOutput::SuspensionDeflection, Signal::SuspensionDeflection, "deflection"),
    (FrfOutput::TyreDynamicLoad, Signal::TyreDynamicLoad, "tyre load"),
    (FrfOutput::SprungAccel, Signal::SprungAccel, "body accel."),
    (FrfOutput::Eccentricity, Signal::Eccentricity, "eccentricity"),
];

/// Frequency-response magnitudes 20·log10|H(f)| (dB) of the linearised model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Transmissibility {
    /// Common frequency axis (Hz), log-spaced.
    pub frequency_hz: Vec<f64>,
    /// Per signal name: dB re 1 (signal unit) per m of road height.
    pub road: BTreeMap<String, Vec<f64>>,
    /// Per signal name: dB re 1 (signal unit) per N of the UMP pair (+1 N on the stator, −1 N
    /// on the rotor). A response that is identically zero (the 2-DOF model's eccentricity) is
    /// −∞ dB, which JSON carries as `null`.
    pub ump: BTreeMap<String, Vec<f64>>,
}

/// The frequency responses of `model`, the run's linearised model ([`LinearModel::for_spec`]:
/// its own variant, with the UMP as the negative stiffness k_ump = ∂F_y/∂e at the static
/// eccentricity), so that the curves peak at the same natural frequencies the result's `modes`
/// list; the caller builds the model once for both.
pub fn linear_transmissibility(model: &LinearModel) -> Transmissibility {
    let frequency_hz = log_frequencies_hz(TRANSMISSIBILITY_MIN_HZ, TRANSMISSIBILITY_MAX_HZ, TRANSMISSIBILITY_POINTS);
    let curves = |input| {
        TRANSMISSIBILITY_OUTPUTS
            .iter()
            .map(|&(output, signal, _)| {
                let db =
                    model.frequency_response(input, output, &frequency_hz).iter().map(|h| to_db(h.norm())).collect();
                (signal.name().to_string(), db)
            })
            .collect()
    };
    Transmissibility { road: curves(FrfInput::Road), ump: curves(FrfInput::Ump), frequency_hz }
}
