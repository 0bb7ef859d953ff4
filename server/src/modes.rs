//! Natural frequencies of a spec from the linearised model, without running it.

use hddas_core::RunSpec;
use hddas_core::analysis::linear_model::{LinearModel, Mode};
use hddas_core::model::ump_model::UmpModel;

/// Modes of the model linearised about static equilibrium, with the UMP entering as the
/// negative stiffness k_ump = ∂F_y/∂e at the static eccentricity.
pub fn linear_modes(spec: &RunSpec) -> Vec<Mode> {
    let ump_stiffness_n_per_m = UmpModel::new(&spec.motor).stiffness_n_per_m();
    LinearModel::new(spec, ump_stiffness_n_per_m).modes()
}
