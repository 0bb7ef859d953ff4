//! The dashboard's panels: which signals each plot groups, with its title. Defined here once
//! and sent to the page in `hello.panels`; the spectra and transmissibility panels are the
//! lists the results are computed for ([`SPECTRUM_SIGNALS`], [`TRANSMISSIBILITY_OUTPUTS`]), so
//! the page cannot ask for a curve the server does not send.

use hddas_core::Signal;
use serde::Serialize;

use crate::spectra::SPECTRUM_SIGNALS;
use crate::transmissibility::TRANSMISSIBILITY_OUTPUTS;

/// One plot: an id for the page's elements, a title, and the signals drawn in it.
#[derive(Debug, Clone, Serialize)]
pub struct Panel {
    pub id: &'static str,
    pub title: &'static str,
    pub signals: Vec<&'static str>,
}

/// The time-history panels, in page order.
const TIME_PANELS: &[(&str, &str, &[Signal])] = &[
    ("sprung_accel", "Body (sprung mass) acceleration", &[Signal::SprungAccel]),
    ("suspension_deflection", "Suspension deflection z_s − z_st", &[Signal::SuspensionDeflection]),
    ("tire_dynamic_load", "Tyre dynamic load F_t0 − F_z", &[Signal::TireDynamicLoad]),
    ("eccentricity", "Air-gap eccentricity e = e₀ + z_st − z_r", &[Signal::Eccentricity]),
    ("ump", "Vertical unbalanced magnetic pull on the stator", &[Signal::UmpFy]),
    ("driving_force", "Longitudinal tyre (driving) force F_x", &[Signal::DrivingForce]),
    ("load_torque", "Motor load torque T_L", &[Signal::LoadTorque]),
    ("currents", "Phase currents", &[Signal::CurrentA, Signal::CurrentB, Signal::CurrentC]),
    ("rotor_speed", "Rotor (wheel) speed", &[Signal::RotorSpeed]),
];

/// An input of the transmissibility panels: a key of `result.transmissibility`.
#[derive(Debug, Clone, Serialize)]
pub struct TransmissibilityInput {
    pub id: &'static str,
    pub title: &'static str,
    /// Unit of the input the curves are per (dB re 1 output unit per this unit).
    pub per_unit: &'static str,
}

/// An output curve of the transmissibility panels.
#[derive(Debug, Clone, Serialize)]
pub struct TransmissibilityOutput {
    /// The signal the output is, and its key in `result.transmissibility.road` / `.ump`.
    pub signal: &'static str,
    /// Short legend label.
    pub label: &'static str,
}

#[derive(Debug, Clone, Serialize)]
pub struct TransmissibilityPanels {
    pub inputs: Vec<TransmissibilityInput>,
    pub outputs: Vec<TransmissibilityOutput>,
}

/// `hello.panels`.
#[derive(Debug, Clone, Serialize)]
pub struct Panels {
    pub time: Vec<Panel>,
    pub spectra: Vec<Panel>,
    pub transmissibility: TransmissibilityPanels,
}

impl Panels {
    pub fn dashboard() -> Self {
        let names = |signals: &[Signal]| signals.iter().map(|s| s.name()).collect();
        Self {
            time: TIME_PANELS
                .iter()
                .map(|&(id, title, signals)| Panel { id, title, signals: names(signals) })
                .collect(),
            spectra: SPECTRUM_SIGNALS
                .iter()
                .map(|&s| Panel { id: s.name(), title: s.label(), signals: vec![s.name()] })
                .collect(),
            transmissibility: TransmissibilityPanels {
                inputs: vec![
                    TransmissibilityInput { id: "road", title: "Road → outputs", per_unit: "m" },
                    TransmissibilityInput { id: "ump", title: "UMP pair → outputs", per_unit: "N" },
                ],
                outputs: TRANSMISSIBILITY_OUTPUTS
                    .iter()
                    .map(|&(_, signal, label)| TransmissibilityOutput { signal: signal.name(), label })
                    .collect(),
            },
        }
    }
}
