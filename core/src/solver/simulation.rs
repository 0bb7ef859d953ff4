use std::ops::ControlFlow;

use serde::Serialize;

use super::{SignalChunk, TimeHistories};
use crate::analysis::indices::Indices;
use crate::analysis::linear_model::Mode;
use crate::spec::{RunSpec, SpecError};

/// Receives the run as it is computed.
pub trait RunObserver {
    /// Called with each block of recorded samples, in order, and the fraction of the run done.
    /// Returning `Break` cancels the run.
    fn on_chunk(&mut self, _chunk: &SignalChunk, _fraction_done: f64) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

/// An observer that only collects the result.
impl RunObserver for () {}

/// Options that change how a run is delivered, never what it computes.
#[derive(Debug, Clone, Copy)]
pub struct SimOptions {
    /// Recorded samples per chunk handed to the observer.
    pub chunk_samples: usize,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self { chunk_samples: 250 }
    }
}

/// Why a run stopped without a result.
#[derive(Debug, Clone, PartialEq, Serialize, thiserror::Error)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum SimError {
    #[error("invalid run spec: {0}")]
    Spec(SpecError),
    #[error(
        "rotor touches the stator at t = {time_s:.4} s: |e| = {eccentricity_mm:.3} mm reached the air gap of {air_gap_mm:.3} mm \
         (lower the speed, the road class or the static eccentricity, or stiffen the bearing)"
    )]
    RotorStatorContact { time_s: f64, eccentricity_mm: f64, air_gap_mm: f64 },
    #[error("the state stopped being finite at t = {time_s:.4} s ({what})")]
    NonFinite { time_s: f64, what: String },
    #[error("run cancelled at t = {time_s:.4} s")]
    Cancelled { time_s: f64 },
}

/// How a finished run ended, with its diagnostics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunOutcome {
    /// Mean eccentricity over the index window (m).
    pub eccentricity_mean_m: f64,
    /// Mean rotor speed over the index window (rpm).
    pub rotor_speed_mean_rpm: f64,
    /// Largest |e| seen (m).
    pub eccentricity_max_abs_m: f64,
    /// Whether the tyre left the road at any step.
    pub tire_lift_off: bool,
    /// Energy drawn from the DC link over the whole run (J).
    pub dc_link_energy_j: f64,
    /// Copper losses over the whole run (J).
    pub copper_loss_j: f64,
    /// Change of the magnetic energy ½ L₁ Σ i² between start and end (J).
    pub magnetic_energy_change_j: f64,
    /// Work of the electromagnetic torque ∫ T_e ω dt (J).
    pub electromagnetic_work_j: f64,
    /// Solver steps taken.
    pub steps: usize,
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct RunResult {
    pub spec: RunSpec,
    pub histories: TimeHistories,
    /// Indices at the solver rate over [transient_s, duration_s].
    pub indices: Indices,
    /// Modes of the linearised model of the same spec.
    pub modes: Vec<Mode>,
    pub outcome: RunOutcome,
    /// Wall time of the integration (s).
    pub wall_time_s: f64,
}

/// Runs `spec` to the end, handing chunks to `observer`.
pub fn simulate(spec: &RunSpec, observer: &mut dyn RunObserver) -> Result<RunResult, SimError> {
    simulate_with(spec, SimOptions::default(), observer)
}

/// [`simulate`] with delivery options.
pub fn simulate_with(spec: &RunSpec, options: SimOptions, observer: &mut dyn RunObserver) -> Result<RunResult, SimError> {
    spec.validate().map_err(SimError::Spec)?;
    let _ = (options, observer);
    todo!("coupled solver")
}
