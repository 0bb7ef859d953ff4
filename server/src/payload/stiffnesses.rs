//! The stiffnesses of a run's linearised model, sent with the websocket's `accepted` message
//! and in the run report: the page's notes and schematic show the UMP's negative stiffness
//! k_ump beside the bearing's k_b, and the rotor–stator mode as it would be without it
//! (`docs/model/linear-model.md`).

use hddas_core::RunSpec;
use hddas_core::analysis::linear_model::LinearModel;
use hddas_core::model::ump_model::shared_ump_model;
use serde::Serialize;

/// Name of the mode the stator and rotor make against each other on the bearing.
const ROTOR_STATOR: &str = "rotor–stator";

/// The springs of the linearised quarter car of one spec (all N/m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stiffnesses {
    /// Air spring's linear stiffness k = k₁ + k₂ at design height (N/m).
    pub air_spring_n_per_m: f64,
    /// Bearing stiffness k_b between stator and rotor (N/m).
    pub bearing_n_per_m: f64,
    /// UMP gradient k_ump = ∂F_y/∂e of the spec's motor at e = 0 and zero current (N/m); a
    /// negative stiffness in parallel with the bearing in the HDD-AS model, left out of the
    /// traditional models' stiffness matrices.
    pub ump_n_per_m: f64,
    /// Net stiffness between stator and rotor in the spec's model: k_b − k_ump (HDD-AS), k_b
    /// (traditional 3-DOF), 0 (traditional 2-DOF: no bearing) (N/m).
    pub net_bearing_n_per_m: f64,
    /// Tyre's vertical stiffness k_t (N/m).
    pub tire_n_per_m: f64,
    /// Undamped frequency of the rotor–stator mode on the bearing alone, k_ump = 0 (Hz): what
    /// the UMP's negative stiffness lowers (HDD-AS). `None` for the 2-DOF model (no bearing).
    pub rotor_stator_without_ump_hz: Option<f64>,
}

impl Stiffnesses {
    /// The stiffnesses of `linear`, the linearised model of `spec`.
    pub fn of(spec: &RunSpec, linear: &LinearModel) -> Self {
        Self {
            air_spring_n_per_m: linear.air_spring_stiffness_n_per_m,
            bearing_n_per_m: spec.vehicle.bearing_stiffness_n_per_m,
            ump_n_per_m: shared_ump_model(&spec.motor).stiffness_n_per_m(),
            net_bearing_n_per_m: linear.net_bearing_stiffness_n_per_m,
            tire_n_per_m: linear.tire_stiffness_n_per_m,
            rotor_stator_without_ump_hz: LinearModel::new(spec, 0.0)
                .modes()
                .into_iter()
                .find(|m| m.name == ROTOR_STATOR)
                .map(|m| m.natural_frequency_hz),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hddas_core::ModelVariant;

    #[test]
    fn net_bearing_stiffness_is_the_bearing_less_the_ump_only_in_the_hddas_model() {
        let spec = RunSpec::default();
        let s = Stiffnesses::of(&spec, &LinearModel::for_spec(&spec));
        // docs/model/electromagnetics.md: k_ump = 5.650·10⁵ N/m for the default motor.
        assert!((s.ump_n_per_m - 5.650e5).abs() < 1e3, "k_ump {}", s.ump_n_per_m);
        assert_eq!(s.bearing_n_per_m, 1.45e6);
        assert_eq!(s.net_bearing_n_per_m, s.bearing_n_per_m - s.ump_n_per_m);
        assert_eq!(s.tire_n_per_m, spec.vehicle.tire_stiffness_n_per_m);
        assert!((s.air_spring_n_per_m - 18_000.0).abs() < 10.0, "k {}", s.air_spring_n_per_m);

        let three = RunSpec { model: ModelVariant::Traditional3Dof, ..RunSpec::default() };
        let t = Stiffnesses::of(&three, &LinearModel::for_spec(&three));
        assert_eq!((t.net_bearing_n_per_m, t.ump_n_per_m), (t.bearing_n_per_m, s.ump_n_per_m));
        let two = RunSpec { model: ModelVariant::Traditional2Dof, ..RunSpec::default() };
        let t2 = Stiffnesses::of(&two, &LinearModel::for_spec(&two));
        assert_eq!((t2.net_bearing_n_per_m, t2.rotor_stator_without_ump_hz), (0.0, None));
    }

    #[test]
    fn without_the_ump_the_rotor_stator_mode_is_the_traditional_models_50_7_hz() {
        // docs/model/linear-model.md, "Default numbers": HDD-AS 39.9 Hz, traditional 3-DOF 50.7 Hz.
        let spec = RunSpec::default();
        let linear = LinearModel::for_spec(&spec);
        let with = linear.modes().into_iter().find(|m| m.name == ROTOR_STATOR).unwrap().natural_frequency_hz;
        let without = Stiffnesses::of(&spec, &linear).rotor_stator_without_ump_hz.unwrap();
        assert!((with - 39.93).abs() < 0.01, "with the UMP {with} Hz");
        assert!((without - 50.75).abs() < 0.01, "without {without} Hz");
        let three = RunSpec { model: ModelVariant::Traditional3Dof, ..RunSpec::default() };
        let own = LinearModel::for_spec(&three).modes().into_iter().find(|m| m.name == ROTOR_STATOR).unwrap();
        assert_eq!(
            Some(own.natural_frequency_hz),
            Stiffnesses::of(&three, &LinearModel::for_spec(&three)).rotor_stator_without_ump_hz
        );
    }
}
