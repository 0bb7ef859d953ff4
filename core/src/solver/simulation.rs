use std::ops::ControlFlow;
use std::time::Instant;

use serde::Serialize;

use super::plant::{Aux, E_CU, E_DC, E_EM, IA, OMEGA, Plant, State, THETA, VEH_V, ZR, ZS, ZST, stator_offset_m};
use super::{SIGNAL_COUNT, Signal, SignalChunk, TimeHistories, WindowIntegrals};
use crate::run_spec::{IndexAveraging, RunSpec, SpecError};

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
    /// Whether the result keeps every recorded sample (`RunResult::histories`); without, the
    /// samples reach the observer only and the result's histories are empty (a CSV download,
    /// which writes each chunk as it comes, holds a chunk instead of the whole run).
    pub keep_histories: bool,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self { chunk_samples: 250, keep_histories: true }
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

/// A person's description of one reported quantity (a [`RunOutcome`] field, an index): its
/// name where it is serialised, a label and its SI unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct QuantityInfo {
    /// The quantity's name where it is serialised.
    pub name: &'static str,
    pub label: &'static str,
    /// SI unit ("" for a count or a yes/no).
    pub unit: &'static str,
}

/// Every field of [`RunOutcome`], in its serialisation order (a test checks the two agree).
pub const OUTCOME_INFO: [QuantityInfo; 9] = [
    QuantityInfo { name: "eccentricity_mean_m", label: "Mean eccentricity (index window)", unit: "m" },
    QuantityInfo { name: "rotor_speed_mean_rpm", label: "Mean rotor speed (index window)", unit: "rpm" },
    QuantityInfo { name: "eccentricity_max_abs_m", label: "Largest |eccentricity|", unit: "m" },
    QuantityInfo { name: "tire_lift_off", label: "Tyre left the road", unit: "" },
    QuantityInfo { name: "dc_link_energy_j", label: "Energy from the DC link", unit: "J" },
    QuantityInfo { name: "copper_loss_j", label: "Copper losses", unit: "J" },
    QuantityInfo { name: "magnetic_energy_change_j", label: "Change of magnetic energy", unit: "J" },
    QuantityInfo { name: "electromagnetic_work_j", label: "Electromagnetic work ∫ Tₑ ω dt", unit: "J" },
    QuantityInfo { name: "steps", label: "Solver steps", unit: "" },
];

/// A finished run: what the integration produced. Indices, spectra and modes are computed
/// from it by `analysis` (`Indices::of_run`, `LinearModel::for_spec(&run.spec).modes()`).
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The spec that was run.
    pub spec: RunSpec,
    /// Recorded signals at `spec.output_rate_hz`.
    pub histories: TimeHistories,
    /// Sums over the solver steps in [transient_s, duration_s], behind the six indices.
    pub integrals: WindowIntegrals,
    pub outcome: RunOutcome,
    /// Wall time of the integration (s).
    pub wall_time_s: f64,
}

/// Runs `spec` to the end, handing chunks to `observer`.
pub fn simulate(spec: &RunSpec, observer: &mut dyn RunObserver) -> Result<RunResult, SimError> {
    simulate_with(spec, SimOptions::default(), observer)
}

/// [`simulate`] with delivery options.
pub fn simulate_with(
    spec: &RunSpec,
    options: SimOptions,
    observer: &mut dyn RunObserver,
) -> Result<RunResult, SimError> {
    spec.validate().map_err(SimError::Spec)?;
    let started = Instant::now();
    let plant = Plant::new(spec);
    let mut run = plant.run(options, observer)?;
    run.wall_time_s = started.elapsed().as_secs_f64();
    Ok(run)
}

impl Plant {
    fn run(&self, options: SimOptions, observer: &mut dyn RunObserver) -> Result<RunResult, SimError> {
        let spec = &self.spec;
        let h = spec.effective_time_step_s();
        let steps = spec.total_steps();
        let per_output = spec.steps_per_output();
        let samples = spec.total_samples();
        let chunk_len = options.chunk_samples.max(1);
        let keep = options.keep_histories;
        let mut histories = TimeHistories::new(1.0 / (h * per_output as f64), if keep { samples } else { 0 });
        let mut chunk = SignalChunk {
            first_sample: 0,
            columns: (0..SIGNAL_COUNT).map(|_| Vec::with_capacity(chunk_len)).collect(),
        };
        let mut integrals = WindowIntegrals::default();
        let (mut e_sum, mut rpm_sum, mut e_max, mut lift_off) = (0.0, 0.0, 0.0f64, false);
        let window_start_step = (spec.transient_s / h).round() as usize;
        let time_averages = spec.index_averaging == IndexAveraging::DenseOutputGauss;

        let mut y = self.initial_state();
        let initial_magnetic = self.magnetic_energy_j(&y);
        for n in 0..steps {
            let t = n as f64 * h;
            let mode = self.mode_for(&y);
            let (k1, aux) = self.derivatives(t, &y, &mode);
            self.check_state(t, &y, &aux)?;
            e_max = e_max.max(aux.eccentricity_m.abs());
            lift_off |= aux.tyre_vertical_force_n <= 0.0;
            let in_window = n >= window_start_step;
            if in_window {
                if time_averages {
                    // The sums come from the sub-steps (in `advance`); the step is still counted.
                    integrals.count += 1;
                } else {
                    integrals.push(
                        y[ZS] - y[ZST],
                        self.tyre.static_load_n - aux.tyre_vertical_force_n,
                        aux.accel_mps2[0],
                        aux.eccentricity_m,
                        aux.driving_force_n,
                        aux.load_torque_nm,
                    );
                }
                e_sum += aux.eccentricity_m;
                rpm_sum += y[OMEGA] * 30.0 / std::f64::consts::PI;
            }
            if n % per_output == 0 {
                for (col, v) in chunk.columns.iter_mut().zip(self.sample(t, &y, &aux)) {
                    col.push(v);
                }
                if chunk.len() == chunk_len {
                    self.emit(&mut chunk, keep.then_some(&mut histories), observer, (n + 1) as f64 / steps as f64, t)?;
                }
            }
            let indices = (in_window && time_averages).then_some(&mut integrals);
            if let Some(contact) = self.advance(t, &mut y, h, k1, indices) {
                return Err(SimError::RotorStatorContact {
                    time_s: contact.time_s,
                    eccentricity_mm: contact.offset_m * 1e3,
                    air_gap_mm: self.air_gap_m * 1e3,
                });
            }
        }
        if !chunk.is_empty() {
            self.emit(&mut chunk, keep.then_some(&mut histories), observer, 1.0, spec.duration_s)?;
        }

        let window = integrals.count.max(1) as f64;
        let outcome = RunOutcome {
            eccentricity_mean_m: e_sum / window,
            rotor_speed_mean_rpm: rpm_sum / window,
            eccentricity_max_abs_m: e_max,
            tire_lift_off: lift_off,
            dc_link_energy_j: y[E_DC],
            copper_loss_j: y[E_CU],
            magnetic_energy_change_j: self.magnetic_energy_j(&y) - initial_magnetic,
            electromagnetic_work_j: y[E_EM],
            steps,
        };
        Ok(RunResult { spec: spec.clone(), histories, integrals, outcome, wall_time_s: 0.0 })
    }

    fn magnetic_energy_j(&self, y: &State) -> f64 {
        0.5 * self.inductance_h * (y[IA] * y[IA] + y[IA + 1] * y[IA + 1] + y[IA + 2] * y[IA + 2])
    }

    fn check_state(&self, t: f64, y: &State, aux: &Aux) -> Result<(), SimError> {
        if let Some(j) = y.iter().position(|v| !v.is_finite()) {
            return Err(SimError::NonFinite { time_s: t, what: format!("state component {j}") });
        }
        if !aux.ump.fy_n.is_finite() || !aux.tyre_vertical_force_n.is_finite() {
            return Err(SimError::NonFinite { time_s: t, what: "forces".into() });
        }
        // With a rotor-fixed eccentricity the gap closes by the whole offset vector.
        let offset_m = match self.rotor_runout_m {
            None => aux.eccentricity_m.abs(),
            Some(e_d) => {
                let (x, y_off) = stator_offset_m(aux.eccentricity_m, e_d, y[THETA]);
                x.hypot(y_off)
            }
        };
        if offset_m >= self.air_gap_m {
            return Err(SimError::RotorStatorContact {
                time_s: t,
                eccentricity_mm: offset_m * 1e3,
                air_gap_mm: self.air_gap_m * 1e3,
            });
        }
        Ok(())
    }

    /// One recorded sample, in [`Signal::ALL`] order.
    fn sample(&self, t: f64, y: &State, aux: &Aux) -> [f64; SIGNAL_COUNT] {
        let mut s = [0.0; SIGNAL_COUNT];
        let mut put = |sig: Signal, v: f64| s[sig.index()] = v;
        put(Signal::Time, t);
        put(Signal::Road, aux.road_m);
        put(Signal::SprungDisplacement, y[ZS]);
        put(Signal::StatorDisplacement, y[ZST]);
        put(Signal::RotorDisplacement, y[ZR]);
        put(Signal::SprungAccel, aux.accel_mps2[0]);
        put(Signal::SuspensionDeflection, y[ZS] - y[ZST]);
        put(Signal::TyreDynamicLoad, self.tyre.static_load_n - aux.tyre_vertical_force_n);
        put(Signal::TyreVerticalForce, aux.tyre_vertical_force_n);
        put(Signal::Eccentricity, aux.eccentricity_m);
        put(Signal::UmpFy, aux.ump.fy_n);
        put(Signal::UmpFx, aux.ump.fx_n);
        put(Signal::DrivingForce, aux.driving_force_n);
        put(Signal::SlipRatio, aux.slip);
        put(Signal::LoadTorque, aux.load_torque_nm);
        put(Signal::ElectromagneticTorque, aux.em_torque_nm);
        put(Signal::CurrentA, y[IA]);
        put(Signal::CurrentB, y[IA + 1]);
        put(Signal::CurrentC, y[IA + 2]);
        put(Signal::RotorSpeed, y[OMEGA] * 30.0 / std::f64::consts::PI);
        put(Signal::VoltageCommand, aux.voltage_command_v);
        put(Signal::VehicleSpeed, y[VEH_V]);
        s
    }

    fn emit(
        &self,
        chunk: &mut SignalChunk,
        histories: Option<&mut TimeHistories>,
        observer: &mut dyn RunObserver,
        fraction: f64,
        t: f64,
    ) -> Result<(), SimError> {
        let flow = observer.on_chunk(chunk, fraction);
        let emitted = chunk.columns.first().map_or(0, Vec::len);
        if let Some(histories) = histories {
            for (all, part) in histories.columns.iter_mut().zip(chunk.columns.iter()) {
                all.extend_from_slice(part);
            }
        }
        for part in &mut chunk.columns {
            part.clear();
        }
        chunk.first_sample += emitted;
        match flow {
            ControlFlow::Continue(()) => Ok(()),
            ControlFlow::Break(()) => Err(SimError::Cancelled { time_s: t }),
        }
    }
}
