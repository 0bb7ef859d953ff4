//! What a run costs, and the budget a server holds runs to.
//!
//! A run costs compute and output. **Compute** is counted in solver steps: the integration takes
//! `duration_s / h` RK4 steps (h the step the run takes, `RunSpec::effective_time_step_s`) at a
//! cost that does not depend on the motor (the UMP is
//! read from a table, see `model::ump_model`), plus the one-off preparation of the motor model,
//! which grows with the number of armature-field orders `pole_pairs × field_harmonics` and
//! the winding's coils (`slots`); it is counted as [`SETUP_STEPS_PER_ORDER_SLOT`] steps per
//! order and slot. **Output** is the recorded samples: `duration_s × output_rate_hz` samples of
//! each of the [`SIGNAL_COUNT`] signals, which a run keeps in memory and a download or a socket
//! carries (8 bytes each in a chunk frame, about 20 in a CSV).
//!
//! The CLI runs any spec the field table accepts; the server refuses, before it starts, a spec
//! over its [`CostBudget`], with a [`BudgetError`] naming the fields that make it costly.

use serde::Serialize;

use super::RunSpec;
use super::SIGNAL_COUNT;

/// Compute of the motor model's preparation, in solver steps per armature-field order
/// (`pole_pairs × field_harmonics`) and stator slot; measured with the release build (the
/// 32-pole-pair, 192-slot, 201-harmonic motor takes about as long to prepare as 0.5 M steps).
pub const SETUP_STEPS_PER_ORDER_SLOT: f64 = 0.4;

/// What one run costs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RunCost {
    /// Solver steps, `duration_s / h` (h = `RunSpec::effective_time_step_s`).
    pub steps: u64,
    /// The motor model's preparation, in solver steps.
    pub setup_steps: u64,
    /// Recorded samples per signal, `duration_s × output_rate_hz` (rounded to whole steps).
    pub samples: u64,
    /// Recorded signals.
    pub signals: u64,
    /// Simulated time (s).
    pub duration_s: f64,
}

impl RunCost {
    /// The cost of running `spec` (a pure function of the spec; nothing is run).
    pub fn of(spec: &RunSpec) -> Self {
        let motor = &spec.motor;
        let orders = f64::from(motor.pole_pairs) * f64::from(motor.field_harmonics.max(1));
        let setup = SETUP_STEPS_PER_ORDER_SLOT * orders * f64::from(motor.slots);
        Self {
            steps: spec.total_steps() as u64,
            setup_steps: setup.round() as u64,
            samples: spec.total_samples() as u64,
            signals: SIGNAL_COUNT as u64,
            duration_s: spec.duration_s,
        }
    }

    /// Compute in solver steps: the integration and the preparation.
    pub fn compute_steps(&self) -> u64 {
        self.steps.saturating_add(self.setup_steps)
    }

    /// Recorded values, samples × signals.
    pub fn output_values(&self) -> u64 {
        self.samples.saturating_mul(self.signals)
    }

    /// Bytes of the recorded values as f64 (what a run holds in memory and a socket carries).
    pub fn output_bytes(&self) -> u64 {
        self.output_values().saturating_mul(8)
    }

    /// The cost of two runs made as one request (an A/B recording): compute and samples add
    /// up, the duration is the longer one's.
    pub fn plus(self, other: RunCost) -> RunCost {
        RunCost {
            steps: self.steps.saturating_add(other.steps),
            setup_steps: self.setup_steps.saturating_add(other.setup_steps),
            samples: self.samples.saturating_add(other.samples),
            signals: self.signals.max(other.signals),
            // The duration limit is per run: the longer of the two.
            duration_s: self.duration_s.max(other.duration_s),
        }
    }
}

/// The most a server lets one request cost. [`CostBudget::UNLIMITED`] (the CLI's) accepts
/// everything the field table does.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CostBudget {
    /// Largest [`RunCost::compute_steps`].
    pub max_compute_steps: u64,
    /// Largest number of recorded samples per signal.
    pub max_samples: u64,
    /// Longest simulated time (s).
    pub max_duration_s: f64,
}

/// Which limit of a [`CostBudget`] a spec is over.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BudgetLimit {
    /// [`CostBudget::max_compute_steps`].
    RunCost,
    /// [`CostBudget::max_samples`].
    OutputSamples,
    /// [`CostBudget::max_duration_s`].
    Duration,
    /// A study's or a contact map's compute, all its cells together (`hddas serve --max-study-cost`).
    StudyCost,
    /// The memory a study keeps while it runs, more than one client may hold (`hddas serve --max-memory-mb`).
    StudyMemory,
}

impl BudgetLimit {
    pub fn name(self) -> &'static str {
        match self {
            Self::RunCost => "run-cost",
            Self::OutputSamples => "output-samples",
            Self::Duration => "duration",
            Self::StudyCost => "study-cost",
            Self::StudyMemory => "study-memory",
        }
    }
}

/// A spec refused because it costs more than the server's budget: which limit, the spec's
/// cost and the budget in that limit's unit, and the fields that make it costly.
#[derive(Debug, Clone, PartialEq, Serialize, thiserror::Error)]
#[error("{message}")]
pub struct BudgetError {
    pub limit: BudgetLimit,
    /// The fields whose values make the cost (dotted names), most to blame first.
    pub fields: Vec<String>,
    /// The spec's cost in the limit's unit.
    pub cost: f64,
    /// The budget in the limit's unit.
    pub budget: f64,
    /// The unit of `cost` and `budget` ("solver steps", "samples per signal", "s").
    pub unit: &'static str,
    /// A sentence for a person.
    pub message: String,
}

impl CostBudget {
    /// No limit beyond the field table's ranges (the CLI).
    pub const UNLIMITED: CostBudget =
        CostBudget { max_compute_steps: u64::MAX, max_samples: u64::MAX, max_duration_s: f64::INFINITY };

    /// Checks one request's cost (the sum of its runs, see [`RunCost::plus`]); `spec` is the
    /// spec (or, for a pair, the costlier one) whose fields the error names.
    pub fn check_cost(&self, cost: &RunCost, spec: &RunSpec) -> Result<(), BudgetError> {
        if cost.duration_s > self.max_duration_s {
            return Err(self.refuse(
                BudgetLimit::Duration,
                vec!["duration_s".into()],
                cost.duration_s,
                self.max_duration_s,
                "s",
                format!(
                    "duration_s = {} s is longer than this server runs ({} s at most; the CLI runs any duration)",
                    cost.duration_s, self.max_duration_s
                ),
            ));
        }
        if cost.compute_steps() > self.max_compute_steps {
            let mut fields = vec!["duration_s".to_string(), "time_step_s".to_string()];
            // The preparation is to blame too once it is a tenth of the cost or more.
            if cost.setup_steps.saturating_mul(10) >= cost.compute_steps() {
                let setup = ["motor.pole_pairs", "motor.field_harmonics", "motor.slots"].map(String::from);
                let at = if cost.setup_steps > cost.steps { 0 } else { fields.len() };
                fields.splice(at..at, setup);
            }
            let m = &spec.motor;
            return Err(self.refuse(
                BudgetLimit::RunCost,
                fields,
                cost.compute_steps() as f64,
                self.max_compute_steps as f64,
                "solver steps",
                format!(
                    "the run costs {} solver steps ({} steps: duration_s = {} s / time_step_s = {} s; \
                     {} for the motor model: motor.pole_pairs = {}, motor.field_harmonics = {}, motor.slots = {}), \
                     over this server's budget of {} steps; shorten the run, lengthen the step or simplify \
                     the motor (the CLI runs it)",
                    cost.compute_steps(),
                    cost.steps,
                    spec.duration_s,
                    spec.time_step_s,
                    cost.setup_steps,
                    m.pole_pairs,
                    m.field_harmonics,
                    m.slots,
                    self.max_compute_steps
                ),
            ));
        }
        if cost.samples > self.max_samples {
            return Err(self.refuse(
                BudgetLimit::OutputSamples,
                vec!["duration_s".into(), "output_rate_hz".into()],
                cost.samples as f64,
                self.max_samples as f64,
                "samples per signal",
                format!(
                    "the run records {} samples of each of its {} signals (duration_s = {} s × output_rate_hz = {} Hz, \
                     {} MB), over this server's budget of {} samples; lower the output rate or shorten the run \
                     (the CLI runs it)",
                    cost.samples,
                    cost.signals,
                    spec.duration_s,
                    spec.output_rate_hz,
                    cost.output_bytes().div_ceil(1_000_000),
                    self.max_samples
                ),
            ));
        }
        Ok(())
    }

    /// Checks one spec.
    pub fn check(&self, spec: &RunSpec) -> Result<RunCost, BudgetError> {
        let cost = RunCost::of(spec);
        self.check_cost(&cost, spec)?;
        Ok(cost)
    }

    fn refuse(
        &self,
        limit: BudgetLimit,
        fields: Vec<String>,
        cost: f64,
        budget: f64,
        unit: &'static str,
        message: String,
    ) -> BudgetError {
        BudgetError { limit, fields, cost, budget, unit, message }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(f: impl FnOnce(&mut RunSpec)) -> RunSpec {
        let mut s = RunSpec::default();
        f(&mut s);
        s
    }

    const BUDGET: CostBudget =
        CostBudget { max_compute_steps: 10_000_000, max_samples: 250_000, max_duration_s: 120.0 };

    #[test]
    fn default_spec_costs_its_steps_and_samples() {
        // Version 2's defaults: 10 s at the 0.2 ms step, 1 kHz output.
        let c = RunCost::of(&crate::run_spec::versions::defaults_of(2).unwrap());
        assert_eq!(c.steps, 50_000);
        assert_eq!(c.samples, 10_000);
        assert_eq!(c.signals, SIGNAL_COUNT as u64);
        assert_eq!(c.output_values(), 10_000 * SIGNAL_COUNT as u64);
        // 4 pole pairs × 41 harmonics × 24 slots.
        assert_eq!(c.setup_steps, (SETUP_STEPS_PER_ORDER_SLOT * 4.0 * 41.0 * 24.0).round() as u64);
        assert!(BUDGET.check(&RunSpec::default()).is_ok());
    }

    #[test]
    fn cost_grows_with_duration_and_shrinking_step() {
        let base = RunCost::of(&RunSpec::default()).compute_steps();
        let longer = RunCost::of(&spec(|s| s.duration_s = 20.0)).compute_steps();
        let finer = RunCost::of(&spec(|s| s.time_step_s = 1.0e-4)).compute_steps();
        assert!(longer > base && finer > base);
    }

    #[test]
    fn the_costliest_spec_is_refused_naming_step_and_duration() {
        let worst = spec(|s| {
            s.duration_s = 120.0;
            s.time_step_s = 1.0e-6;
            s.output_rate_hz = 20_000.0;
            s.motor.pole_pairs = 32;
            s.motor.slots = 192;
            s.motor.field_harmonics = 201;
        });
        assert!(worst.validate().is_ok(), "{:?}", worst.validate());
        let err = BUDGET.check(&worst).unwrap_err();
        assert_eq!(err.limit, BudgetLimit::RunCost);
        assert_eq!(err.fields[..2], ["duration_s", "time_step_s"]);
        assert_eq!(err.budget, 10_000_000.0);
        assert!(err.cost >= 120.0e6, "{}", err.cost);
        assert!(err.message.contains("time_step_s = 0.000001 s"), "{}", err.message);
        assert!(err.message.contains("10000000"), "{}", err.message);
        assert!(CostBudget::UNLIMITED.check(&worst).is_ok());
    }

    #[test]
    fn many_samples_are_refused_naming_the_output_rate() {
        let dense = spec(|s| {
            s.duration_s = 60.0;
            s.time_step_s = 1.0e-4;
            s.output_rate_hz = 10_000.0;
        });
        let err = BUDGET.check(&dense).unwrap_err();
        assert_eq!(err.limit, BudgetLimit::OutputSamples);
        assert_eq!(err.fields, ["duration_s", "output_rate_hz"]);
        assert_eq!(err.cost, 600_000.0);
        assert_eq!(err.unit, "samples per signal");
    }

    #[test]
    fn a_long_run_is_refused_by_duration_first() {
        let short = CostBudget { max_duration_s: 30.0, ..BUDGET };
        let err = short.check(&spec(|s| s.duration_s = 60.0)).unwrap_err();
        assert_eq!((err.limit, err.fields.as_slice()), (BudgetLimit::Duration, &["duration_s".to_string()][..]));
        assert_eq!(err.limit.name(), "duration");
    }

    #[test]
    fn a_big_motor_names_the_motor_fields() {
        let motor = spec(|s| {
            s.motor.pole_pairs = 32;
            s.motor.slots = 192;
            s.motor.field_harmonics = 201;
        });
        let small = CostBudget { max_compute_steps: 200_000, ..BUDGET };
        let err = small.check(&motor).unwrap_err();
        assert_eq!(err.fields[0], "motor.pole_pairs", "{:?}", err.fields);
        assert!(err.fields.contains(&"motor.field_harmonics".to_string()));
    }

    #[test]
    fn a_pair_costs_the_sum() {
        let a = RunCost::of(&RunSpec::default());
        let pair = a.plus(a);
        assert_eq!(pair.compute_steps(), 2 * a.compute_steps());
        assert_eq!(pair.samples, 2 * a.samples);
        assert_eq!(pair.signals, a.signals);
    }
}
