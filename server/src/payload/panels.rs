//! The dashboard's panels: which signals each plot groups, with its title. Defined here once
//! and sent to the page in `hello.panels`; the spectra and transmissibility panels are the
//! lists the results are computed for ([`SPECTRUM_SIGNALS`], [`TRANSMISSIBILITY_OUTPUTS`]), so
//! the page cannot ask for a curve the server does not send.

use std::collections::BTreeMap;

use hddas_core::{ModelVariant, Signal};
use serde::Serialize;

use crate::payload::linear_frf::TRANSMISSIBILITY_OUTPUTS;
use crate::payload::spectra::SPECTRUM_SIGNALS;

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
    ("tire_dynamic_load", "Tyre dynamic load F_t0 − F_z", &[Signal::TyreDynamicLoad]),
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

/// What one model variant draws: the ids of its time and spectrum panels, the signals of its
/// transmissibility outputs and the names of its modes, each a subset of the full lists in
/// page order. A panel is left out when none of its signals moves in that model.
#[derive(Debug, Clone, Serialize)]
pub struct ModelPanels {
    pub time: Vec<&'static str>,
    pub spectra: Vec<&'static str>,
    pub transmissibility_outputs: Vec<&'static str>,
    pub modes: Vec<&'static str>,
    /// Why the panels left out are not in this model (empty when none is).
    pub absent_because: &'static str,
}

/// `hello.panels`.
#[derive(Debug, Clone, Serialize)]
pub struct Panels {
    pub time: Vec<Panel>,
    pub spectra: Vec<Panel>,
    pub transmissibility: TransmissibilityPanels,
    /// Per model variant (keyed by its name, as in the `model` field): the panels it has.
    pub models: BTreeMap<&'static str, ModelPanels>,
}

/// Whether `signal` moves in `variant`: the eccentricity and the UMP need stator and rotor to
/// move against each other.
pub fn signal_in_model(signal: Signal, variant: ModelVariant) -> bool {
    variant.has_rotor_stator_motion() || !matches!(signal, Signal::Eccentricity | Signal::UmpFy)
}

impl ModelPanels {
    pub fn of(variant: ModelVariant) -> Self {
        let has = |signals: &[Signal]| signals.iter().any(|&s| signal_in_model(s, variant));
        Self {
            time: TIME_PANELS.iter().filter(|(_, _, s)| has(s)).map(|&(id, _, _)| id).collect(),
            spectra: SPECTRUM_SIGNALS.iter().filter(|&&s| has(&[s])).map(|s| s.name()).collect(),
            transmissibility_outputs: TRANSMISSIBILITY_OUTPUTS
                .iter()
                .filter(|(_, s, _)| has(&[*s]))
                .map(|(_, s, _)| s.name())
                .collect(),
            modes: if variant.has_rotor_stator_motion() {
                vec!["body", "wheel hop", "rotor–stator"]
            } else {
                vec!["body", "wheel hop"]
            },
            absent_because: if variant.has_rotor_stator_motion() {
                ""
            } else {
                "stator and rotor are one unsprung mass: no rotor–stator motion, eccentricity or UMP variation"
            },
        }
    }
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
            models: ModelVariant::ALL.iter().map(|&v| (v.name(), ModelPanels::of(v))).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_2dof_model_has_no_eccentricity_or_ump_panel_and_no_rotor_stator_mode() {
        let p = Panels::dashboard();
        let two = &p.models["traditional-2dof"];
        assert!(!two.time.contains(&"eccentricity") && !two.time.contains(&"ump"), "{:?}", two.time);
        assert!(!two.spectra.contains(&"eccentricity_m") && !two.spectra.contains(&"ump_fy_n"), "{:?}", two.spectra);
        assert!(!two.transmissibility_outputs.contains(&"eccentricity_m"));
        assert_eq!(two.modes, ["body", "wheel hop"]);
        assert!(!two.absent_because.is_empty());
        assert_eq!(two.time.len(), p.time.len() - 2);
        // The three-mass models draw everything.
        for name in ["hdd-as", "traditional-3dof"] {
            let m = &p.models[name];
            assert_eq!(m.time, p.time.iter().map(|x| x.id).collect::<Vec<_>>());
            assert_eq!(m.spectra, p.spectra.iter().map(|x| x.id).collect::<Vec<_>>());
            assert_eq!(m.transmissibility_outputs.len(), p.transmissibility.outputs.len());
            assert_eq!(m.modes.len(), 3);
        }
        assert_eq!(p.models.len(), ModelVariant::ALL.len());
    }
}
