//! The contact map: which speed × road class combinations make the rotor touch the stator at
//! the other settings of a run. One ordinary run per cell, reduced to its contact time (or
//! none), over a fixed grid of speeds and all eight ISO classes; cells run in parallel as the
//! parameter studies do ([`super::parallel::run_each`]), and the result does not depend on how
//! many cores there are.
//!
//! The sweep is "quick" in that each cell runs at most [`MAX_SWEEP_DURATION_S`] of simulated
//! time (the run's own duration if shorter) and stops at the first contact; the map says what
//! it held fixed, so a contact after that time is not claimed absent without saying so.

use serde::Serialize;

use super::parallel::run_each;
use crate::run_spec::{RoadClass, RunSpec};
use crate::solver::{RunObserver, SimError, simulate};

/// Motor speeds of the map's rows (rpm), across the spec's allowed 50–1000 rpm.
pub const CONTACT_MAP_SPEEDS_RPM: [f64; 7] = [50.0, 100.0, 200.0, 300.0, 500.0, 700.0, 1000.0];

/// Longest simulated time of one cell (s).
pub const MAX_SWEEP_DURATION_S: f64 = 10.0;

/// One cell of the map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactCell {
    pub speed_rpm: f64,
    pub road_class: RoadClass,
    /// Time of the first rotor–stator contact (s), or `None` when the cell ran to its end.
    pub contact_time_s: Option<f64>,
    /// Why the cell stopped otherwise (non-finite state), as text; `None` normally.
    pub error: Option<String>,
}

/// The map of one spec.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactMap {
    /// Row speeds (rpm).
    pub speeds_rpm: Vec<f64>,
    /// Column classes, A to H.
    pub road_classes: Vec<RoadClass>,
    /// The cells, speeds outer, classes inner.
    pub cells: Vec<ContactCell>,
    /// Simulated time of each cell (s): the run's duration, at most [`MAX_SWEEP_DURATION_S`].
    pub duration_s: f64,
    /// The spec every cell ran with, apart from its speed and road class (and the duration).
    pub held_fixed: RunSpec,
}

/// The settings a map depends on: `spec` with the speed and road class set to fixed values,
/// and the duration the sweep uses (with the transient shortened to fit, at most 0.5 s less
/// than the duration; the start-up ramp ends with it at the latest). Two specs that differ only in speed and road
/// class have the same key.
pub fn contact_map_base(spec: &RunSpec) -> RunSpec {
    let duration_s = spec.duration_s.min(MAX_SWEEP_DURATION_S);
    let transient_s = spec.transient_s.min(duration_s - 0.5);
    RunSpec { speed_rpm: CONTACT_MAP_SPEEDS_RPM[0], road_class: RoadClass::A, duration_s, transient_s, ..spec.clone() }
}

/// The spec of every cell of the map of `base` ([`contact_map_base`]), in cell order.
pub fn contact_map_specs(base: &RunSpec) -> Vec<RunSpec> {
    CONTACT_MAP_SPEEDS_RPM
        .iter()
        .flat_map(|&n| RoadClass::ALL.iter().map(move |&c| (n, c)))
        .map(|(speed_rpm, road_class)| RunSpec { speed_rpm, road_class, ..base.clone() })
        .collect()
}

/// Refuses the map of `base` ([`contact_map_base`]) if its cells together cost more than
/// `max_steps` solver steps (each as [`RunCost::compute_steps`](crate::run_spec::RunCost) counts it),
/// naming the fields of a cell's cost; else gives the cost. Nothing is run.
pub fn check_contact_map_cost(base: &RunSpec, max_steps: u64) -> Result<u64, crate::run_spec::BudgetError> {
    use crate::run_spec::{BudgetError, BudgetLimit, RunCost};
    let specs = contact_map_specs(base);
    let cost = specs.iter().fold(0u64, |sum, s| sum.saturating_add(RunCost::of(s).compute_steps()));
    if cost <= max_steps {
        return Ok(cost);
    }
    Err(BudgetError {
        limit: BudgetLimit::StudyCost,
        fields: ["time_step_s", "duration_s"].map(String::from).to_vec(),
        cost: cost as f64,
        budget: max_steps as f64,
        unit: "solver steps",
        message: format!(
            "the contact map costs {cost} solver steps ({} runs of duration_s = {} s at time_step_s = {} s), over this \
             server's budget of {max_steps} steps for one study or map (hddas serve --max-study-cost); lengthen the \
             step or shorten the run (`hddas contact-map` runs it)",
            specs.len(),
            base.duration_s,
            base.time_step_s,
        ),
    })
}

/// Runs one cell with `observer` (which may cancel it); a cancelled or refused cell is an error.
pub fn run_cell(spec: &RunSpec, observer: &mut dyn RunObserver) -> Result<ContactCell, SimError> {
    let (contact_time_s, error) = match simulate(spec, observer) {
        Ok(_) => (None, None),
        Err(SimError::RotorStatorContact { time_s, .. }) => (Some(time_s), None),
        Err(e @ SimError::NonFinite { .. }) => (None, Some(e.to_string())),
        Err(e) => return Err(e),
    };
    Ok(ContactCell { speed_rpm: spec.speed_rpm, road_class: spec.road_class, contact_time_s, error })
}

/// Assembles the map of `base` from its cells (in [`contact_map_specs`] order).
pub fn assemble(base: &RunSpec, cells: Vec<ContactCell>) -> ContactMap {
    ContactMap {
        speeds_rpm: CONTACT_MAP_SPEEDS_RPM.to_vec(),
        road_classes: RoadClass::ALL.to_vec(),
        cells,
        duration_s: base.duration_s,
        held_fixed: base.clone(),
    }
}

/// The contact map of `spec`'s settings, computed on the available cores.
pub fn contact_map(spec: &RunSpec) -> Result<ContactMap, SimError> {
    let base = contact_map_base(spec);
    base.validate().map_err(SimError::Spec)?;
    let specs = contact_map_specs(&base);
    let cells = run_each(&specs, |s| run_cell(s, &mut ())).into_iter().collect::<Result<Vec<_>, _>>()?;
    Ok(assemble(&base, cells))
}
