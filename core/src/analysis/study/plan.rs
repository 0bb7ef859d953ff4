//! A study's plan: the normalised parameters, the base spec and the cells' run specs, checked;
//! running a cell and reducing it, the summary, and what the plan costs in solver steps and bytes.

use std::any::Any;
use std::sync::Arc;

use serde_json::{Map, Value};

use super::def::{CELL_OVERHEAD_BYTES, SUMMARY_BYTES_PER_VALUE, StudyDef};
use super::info::Study;
use super::params::ParamValue;
use super::values::ParamValues;
use crate::run_spec::{BudgetError, BudgetLimit, RunCost, RunSpec, SpecError};
use crate::solver::{RunObserver, RunResult, SimError, simulate};

/// Most cells (runs) one study may have: the default Campbell diagram has 305; 2000 runs of
/// 10 s are about a minute of a 2-core machine.
pub const MAX_CELLS: usize = 2000;

/// A cell that finished: its JSON object written out (as [`StudyPlan::run_cell`] gives it) and
/// what the summary needs of it.
pub struct FinishedCell {
    /// The cell's JSON object, as text.
    pub json: String,
    /// The simulated time (s) at which the run was cancelled, if it was.
    pub cancelled_at_s: Option<f64>,
    /// What the summary reads of it.
    pub kept: KeptCell,
}

/// The part of a finished cell its study's summary reads, typed (see [`StudyDef::keep`]).
pub struct KeptCell(Box<dyn Any + Send>);

/// A checked, normalised study ready to run.
pub struct StudyPlan {
    pub study: Study,
    /// Every parameter explicit.
    pub params: ParamValues,
    pub base: RunSpec,
    /// The cells' run specs, in grid order.
    pub cells: Vec<RunSpec>,
    ops: Arc<dyn PlanOps>,
}

impl std::fmt::Debug for StudyPlan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StudyPlan").field("study", &self.study).field("cells", &self.cells.len()).finish()
    }
}

impl StudyPlan {
    /// The study's static data (merged into the plan line).
    pub fn static_data(&self) -> Map<String, Value> {
        self.ops.static_data()
    }

    /// Runs cell `index` with `observer` (which may cancel it) and reduces it to its numbers.
    pub fn run_cell(&self, index: usize, observer: &mut dyn RunObserver) -> Value {
        let spec = &self.cells[index];
        self.ops.reduce(spec, simulate(spec, observer))
    }

    /// The cell's numbers from a run made elsewhere.
    pub fn reduce(&self, index: usize, run: Result<RunResult, SimError>) -> Value {
        self.ops.reduce(&self.cells[index], run)
    }

    /// The study's tables from every cell's numbers, in grid order.
    pub fn summary(&self, cells: &[Value]) -> Result<Value, String> {
        self.ops.summary(cells)
    }

    /// Runs cell `index` as [`run_cell`](Self::run_cell) does, giving its JSON as text and its
    /// kept part typed (no `Value` tree is built: a spectral cell's tree is ≈ 80 bytes a number).
    pub fn run_cell_kept(&self, index: usize, observer: &mut dyn RunObserver) -> FinishedCell {
        let spec = &self.cells[index];
        let run = simulate(spec, observer);
        let cancelled_at_s = match &run {
            Err(SimError::Cancelled { time_s }) => Some(*time_s),
            _ => None,
        };
        let (json, kept) = self.ops.reduce_kept(spec, run);
        FinishedCell { json, cancelled_at_s, kept }
    }

    /// The study's tables from every kept cell, in grid order; the same as [`summary`](Self::summary)
    /// of the cells' JSON.
    pub fn summary_of_kept(&self, cells: Vec<KeptCell>) -> Result<Value, String> {
        self.ops.summary_kept(cells)
    }

    /// Bytes one kept cell holds at most: its numbers and [`CELL_OVERHEAD_BYTES`].
    pub fn retained_bytes_per_cell(&self) -> u64 {
        self.ops.kept_values_per_cell().saturating_mul(8).saturating_add(CELL_OVERHEAD_BYTES)
    }

    /// Bytes the summary and its `done` line hold at most while they are made.
    pub fn summary_bytes(&self) -> u64 {
        self.ops.summary_values().saturating_mul(SUMMARY_BYTES_PER_VALUE)
    }

    /// Bytes the study keeps at most: every cell's kept part, then the summary beside them.
    pub fn retained_bytes(&self) -> u64 {
        (self.cells.len() as u64).saturating_mul(self.retained_bytes_per_cell()).saturating_add(self.summary_bytes())
    }

    /// Compute of every cell together, in solver steps ([`RunCost::compute_steps`]).
    pub fn compute_steps(&self) -> u64 {
        self.cells.iter().fold(0u64, |sum, c| sum.saturating_add(RunCost::of(c).compute_steps()))
    }

    /// The parameters that multiply the cells, in the study's order: each list of two values or
    /// more (`None`) and each point count over one (`Some(count)`), with how many cells it makes.
    fn grid_params(&self) -> Vec<(&'static str, usize, Option<f64>)> {
        let info = self.params.info.params.iter();
        info.zip(&self.params.values)
            .filter_map(|(p, v)| match v {
                ParamValue::List(list) if list.len() > 1 => Some((p.name, list.len(), None)),
                ParamValue::Number(n) if self.ops.count_params().contains(&p.name) && *n as usize > 1 => {
                    Some((p.name, *n as usize, Some(*n)))
                }
                _ => None,
            })
            .collect()
    }

    /// The parameters that multiply the cells (lists of two values or more and point counts),
    /// the longest first.
    pub fn grid_fields(&self) -> Vec<String> {
        let mut counts = self.grid_params();
        counts.sort_by_key(|c| std::cmp::Reverse(c.1));
        counts.into_iter().map(|(name, _, _)| name.to_string()).collect()
    }

    /// Refuses the study if its cells together cost more than `max_steps` solver steps,
    /// naming the grid's parameters and the fields of a cell's cost; else gives the cost.
    pub fn check_cost(&self, max_steps: u64) -> Result<u64, BudgetError> {
        let cost = self.compute_steps();
        if cost <= max_steps {
            return Ok(cost);
        }
        let mut fields = self.grid_fields();
        fields.extend(["duration_s", "time_step_s"].map(String::from));
        let each = RunCost::of(&self.cells[0]).compute_steps();
        Err(BudgetError {
            limit: BudgetLimit::StudyCost,
            message: format!(
                "the {} study costs {cost} solver steps ({} cells, {}; the first cell {each} steps: duration_s = {} s, \
                 time_step_s = {} s), over this server's budget of {max_steps} steps for one study \
                 (hddas serve --max-study-cost); shorten its lists or the runs (the CLI runs it)",
                self.params.info.name,
                self.cells.len(),
                self.grid_text(),
                self.base.duration_s,
                self.base.time_step_s,
            ),
            fields,
            cost: cost as f64,
            budget: max_steps as f64,
            unit: "solver steps",
        })
    }

    /// The refusal of a study that needs `needed` bytes (its retained results and, beside them,
    /// `running` bytes for its cells in flight) where a client may hold `allowed`.
    pub fn memory_refusal(&self, needed: u64, running: u64, allowed: u64) -> BudgetError {
        let mut fields = self.grid_fields();
        fields.extend(self.ops.size_fields().iter().map(|f| f.to_string()));
        let mb = |b: u64| b.div_ceil(1 << 20);
        BudgetError {
            limit: BudgetLimit::StudyMemory,
            message: format!(
                "the {} study would hold about {} MB while it runs ({} cells × {} KB of results kept for the summary, \
                 {} MB for the summary, {} MB for its runs in flight; {}), more than one client may hold on this \
                 server ({} MB, hddas serve --max-memory-mb); shorten its lists{} (the CLI runs it)",
                self.params.info.name,
                mb(needed),
                self.cells.len(),
                self.retained_bytes_per_cell().div_ceil(1024),
                mb(self.summary_bytes()),
                mb(running),
                self.grid_text(),
                mb(allowed),
                if self.ops.size_fields().is_empty() {
                    String::new()
                } else {
                    format!(" or lower {}", self.ops.size_fields().join(", "))
                },
            ),
            fields,
            cost: mb(needed) as f64,
            budget: mb(allowed) as f64,
            unit: "MB",
        }
    }

    /// The grid's counts in words: "seeds: 50 values, dampings_ns_per_m: 20 values".
    fn grid_text(&self) -> String {
        let counts: Vec<String> = self
            .grid_params()
            .into_iter()
            .map(|(name, count, point_count)| match point_count {
                None => format!("{name}: {count} values"),
                Some(n) => format!("{name} = {n}"),
            })
            .collect();
        if counts.is_empty() { "one grid point".into() } else { counts.join(", ") }
    }

    /// `study=NAME` and the parameters, as query pairs (the base spec's share pairs follow them
    /// in a canonical query).
    pub fn param_pairs(&self) -> Vec<(String, String)> {
        std::iter::once(("study".to_string(), self.params.info.name.to_string()))
            .chain(self.params.to_pairs())
            .collect()
    }

    /// Runs every cell on the available cores (results in grid order), or only `cells`.
    pub fn run_cells(&self, cells: &[usize]) -> Vec<Value> {
        let specs: Vec<usize> = cells.to_vec();
        crate::analysis::parallel::run_each_index(&specs, |&k| self.run_cell(k, &mut ()))
    }
}

trait PlanOps: Send + Sync {
    fn static_data(&self) -> Map<String, Value>;
    fn reduce(&self, spec: &RunSpec, run: Result<RunResult, SimError>) -> Value;
    fn summary(&self, cells: &[Value]) -> Result<Value, String>;
    fn reduce_kept(&self, spec: &RunSpec, run: Result<RunResult, SimError>) -> (String, KeptCell);
    fn summary_kept(&self, cells: Vec<KeptCell>) -> Result<Value, String>;
    fn kept_values_per_cell(&self) -> u64;
    fn summary_values(&self) -> u64;
    fn size_fields(&self) -> &'static [&'static str];
    fn count_params(&self) -> &'static [&'static str];
}

struct Typed<S: StudyDef> {
    params: S::Params,
    base: RunSpec,
}

impl<S: StudyDef> PlanOps for Typed<S> {
    fn static_data(&self) -> Map<String, Value> {
        S::static_data(&self.params, &self.base)
    }
    fn reduce(&self, spec: &RunSpec, run: Result<RunResult, SimError>) -> Value {
        serde_json::to_value(S::reduce(&self.params, spec, run)).expect("a cell serialises")
    }
    fn summary(&self, cells: &[Value]) -> Result<Value, String> {
        let cells = cells
            .iter()
            .map(|c| serde_json::from_value::<S::Cell>(c.clone()).map_err(|e| format!("a cell cannot be read: {e}")))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(S::summary(&self.params, &self.base, &cells))
    }
    fn reduce_kept(&self, spec: &RunSpec, run: Result<RunResult, SimError>) -> (String, KeptCell) {
        let cell = S::reduce(&self.params, spec, run);
        let json = serde_json::to_string(&cell).expect("a cell serialises");
        (json, KeptCell(Box::new(S::keep(cell))))
    }
    fn summary_kept(&self, cells: Vec<KeptCell>) -> Result<Value, String> {
        let cells = cells
            .into_iter()
            .map(|KeptCell(c)| {
                c.downcast::<S::Cell>().map(|c| *c).map_err(|_| "a kept cell of another study".to_string())
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(S::summary(&self.params, &self.base, &cells))
    }
    fn kept_values_per_cell(&self) -> u64 {
        S::kept_values_per_cell(&self.params, &self.base)
    }
    fn summary_values(&self) -> u64 {
        S::summary_values(&self.params, &self.base)
    }
    fn size_fields(&self) -> &'static [&'static str] {
        S::SIZE_FIELDS
    }
    fn count_params(&self) -> &'static [&'static str] {
        S::COUNT_PARAMS
    }
}

pub(super) fn plan_of<S: StudyDef>(mut values: ParamValues, spec: &RunSpec) -> Result<StudyPlan, SpecError> {
    let base = S::base(&mut values, spec);
    base.validate()?;
    values.fill_own(&base);
    let params = S::params(&values, &base)?;
    let cells = S::cells(&params, &base);
    if cells.len() > MAX_CELLS {
        return Err(SpecError::invalid(
            "cells",
            cells.len().to_string(),
            format!("at most {MAX_CELLS} cells"),
            format!(
                "the study has {} cells (its grid × {} seeds); at most {MAX_CELLS} are allowed: shorten its lists",
                cells.len(),
                values.list("seeds").len()
            ),
        ));
    }
    for cell in &cells {
        cell.validate()?;
    }
    let study = values.info.study;
    Ok(StudyPlan { study, params: values, base: base.clone(), cells, ops: Arc::new(Typed::<S> { params, base }) })
}
