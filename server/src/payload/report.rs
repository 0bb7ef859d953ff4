//! The JSON report of a finished run (HTTP `/api/run` and `hddas simulate --json`).

use hddas_core::analysis::indices::Indices;
use hddas_core::analysis::linear_model::{LinearModel, Mode};
use hddas_core::{RunOutcome, RunResult, RunSpec};
use serde::Serialize;

use crate::payload::share_query::share_query;
use crate::payload::stiffnesses::Stiffnesses;

/// What `/api/run` answers: the spec it ran, its share query, the six indices, the modes
/// of the linearised model, the diagnostics and the wall time of the integration.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    pub spec: RunSpec,
    /// Share-link query string (fields differing from the defaults).
    pub query: String,
    pub indices: Indices,
    pub modes: Vec<Mode>,
    /// The linearised model's springs (N/m), k_ump beside k_b.
    pub stiffnesses: Stiffnesses,
    pub outcome: RunOutcome,
    /// Wall time of the integration (s).
    pub wall_time_s: f64,
}

impl RunReport {
    pub fn new(result: &RunResult) -> Self {
        let linear = LinearModel::for_spec(&result.spec);
        Self {
            query: share_query(&result.spec),
            spec: result.spec.clone(),
            indices: Indices::of_run(result),
            modes: linear.modes(),
            stiffnesses: Stiffnesses::of(&result.spec, &linear),
            outcome: result.outcome.clone(),
            wall_time_s: result.wall_time_s,
        }
    }
}
