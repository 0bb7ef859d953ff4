use std::ops::ControlFlow;
use std::time::Instant;

use serde::Serialize;

use super::{SIGNAL_COUNT, Signal, SignalChunk, TimeHistories};
use crate::analysis::indices::IndexAccumulator;
use crate::analysis::linear_model::LinearModel;
use crate::model::back_emf::phase_emf_constants;
use crate::model::commutation::{next_boundary_rad, sector, sector_phases};
use crate::model::quarter_car::{QuarterCar, Topology, VerticalState};
use crate::model::road::RoadProfile;
use crate::model::speed_controller::SpeedController;
use crate::model::tire_model::TireModel;
use crate::model::ump_model::{MagneticForces, UmpModel, shared_ump_model};
use crate::params::{InverterModel, VehicleParams};
use crate::spec::{LongitudinalModel, ModelVariant};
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
    let started = Instant::now();
    let plant = Plant::new(spec);
    let mut run = plant.run(options, observer)?;
    run.wall_time_s = started.elapsed().as_secs_f64();
    Ok(run)
}

// State vector layout.
const ZS: usize = 0;
const VS: usize = 1;
const ZST: usize = 2;
const VST: usize = 3;
const ZR: usize = 4;
const VR: usize = 5;
/// Phase currents i_a, i_b, i_c occupy IA, IA + 1, IA + 2.
const IA: usize = 6;
const OMEGA: usize = 9;
const THETA: usize = 10;
const INTEGRAL: usize = 11;
const E_DC: usize = 12;
const E_CU: usize = 13;
const E_EM: usize = 14;
/// Vehicle speed (m/s) and distance travelled (m): states only with the longitudinal DOF.
const VEH_V: usize = 15;
const VEH_X: usize = 16;
const N: usize = 17;
type State = [f64; N];

/// Electrical angle past a sector boundary at which the next sector is taken to have begun
/// (rad el.); it absorbs the rounding of the step that lands on the boundary.
const BOUNDARY_TOLERANCE_RAD: f64 = 1e-9;

/// Which phases the inverter connects during a (sub)step.
#[derive(Debug, Clone, Copy, PartialEq)]
struct DriveMode {
    high: usize,
    low: usize,
    floating: usize,
    /// Terminal voltage (V) of the floating phase while its diode conducts, if it does.
    freewheel_terminal_v: Option<f64>,
}

/// Algebraic quantities that come with a derivative evaluation.
#[derive(Debug, Clone, Copy, Default)]
struct Aux {
    road_m: f64,
    accel_mps2: [f64; 3],
    tire_vertical_force_n: f64,
    eccentricity_m: f64,
    ump: MagneticForces,
    slip: f64,
    driving_force_n: f64,
    load_torque_nm: f64,
    em_torque_nm: f64,
    voltage_command_v: f64,
}

/// Everything a run needs, resolved once from the spec.
struct Plant {
    spec: RunSpec,
    car: QuarterCar,
    tire: TireModel,
    ump: std::sync::Arc<UmpModel>,
    road: RoadProfile,
    controller: SpeedController,
    /// UMP uses the instantaneous eccentricity (HDD-AS) or the static one (traditional).
    ump_feedback: bool,
    e0_m: f64,
    air_gap_m: f64,
    pole_pairs: f64,
    theta_offset_rad: f64,
    emf_constant: f64,
    resistance_ohm: f64,
    inductance_h: f64,
    dc_link_v: f64,
    /// 1/J and 1/L₁: the inner loop multiplies instead of dividing.
    inv_inertia: f64,
    inv_inductance: f64,
    friction: f64,
    vehicle_speed_mps: f64,
    omega_ref_rad_s: f64,
    /// Vehicle speed is a state (true) or held at the reference (false).
    vehicle_dof: bool,
    vehicle: VehicleParams,
    inv_quarter_mass: f64,
    three_phase_inverter: bool,
}

impl Plant {
    fn new(spec: &RunSpec) -> Self {
        let topology = match spec.model {
            ModelVariant::Traditional2Dof => Topology::TwoMass,
            _ => Topology::ThreeMass,
        };
        let v = spec.vehicle_speed_mps();
        let m = &spec.motor;
        // With a longitudinal DOF the vehicle can run a little faster than V_ref; leave room.
        let road_length_m = 1.1 * v * spec.duration_s + 10.0;
        Self {
            spec: spec.clone(),
            car: QuarterCar::new(&spec.vehicle, spec.damping_ns_per_m, topology),
            tire: TireModel::new(&spec.vehicle),
            ump: shared_ump_model(m),
            road: RoadProfile::generate(spec.road_class, spec.road_generator, spec.road_cutoff_cycles_per_m, spec.seed, road_length_m),
            controller: SpeedController {
                kp_v_s_per_rad: m.speed_kp_v_s_per_rad,
                ki_v_per_rad: m.speed_ki_v_per_rad,
                max_output_v: m.dc_link_voltage_v,
            },
            ump_feedback: spec.model == ModelVariant::HddAs,
            e0_m: spec.eccentricity_m(),
            air_gap_m: m.air_gap_m,
            pole_pairs: m.pole_pairs as f64,
            theta_offset_rad: m.commutation_offset_deg.to_radians(),
            emf_constant: m.emf_constant_v_s_per_rad,
            resistance_ohm: m.phase_resistance_ohm,
            inductance_h: m.inductance_h,
            dc_link_v: m.dc_link_voltage_v,
            inv_inertia: 1.0 / m.inertia_kg_m2,
            inv_inductance: 1.0 / m.inductance_h,
            friction: m.friction_n_m_s_per_rad,
            vehicle_speed_mps: v,
            omega_ref_rad_s: v / spec.vehicle.rolling_radius_m,
            vehicle_dof: spec.longitudinal == LongitudinalModel::VehicleDof,
            vehicle: spec.vehicle.clone(),
            inv_quarter_mass: 1.0 / spec.vehicle.quarter_mass_kg(),
            three_phase_inverter: m.inverter == InverterModel::ThreePhase,
        }
    }

    #[inline]
    fn theta_e(&self, y: &State) -> f64 {
        self.pole_pairs * y[THETA] + self.theta_offset_rad
    }

    /// The inverter state for the sector the rotor is in; a floating phase that still carries
    /// current free-wheels through the diode its current direction opens.
    fn mode_for(&self, y: &State) -> DriveMode {
        let (high, low, floating) = sector_phases(sector(self.theta_e(y) + BOUNDARY_TOLERANCE_RAD));
        let i_f = y[IA + floating];
        let freewheel_terminal_v = if !self.three_phase_inverter || i_f == 0.0 {
            None
        } else if i_f > 0.0 {
            Some(0.0)
        } else {
            Some(self.dc_link_v)
        };
        DriveMode { high, low, floating, freewheel_terminal_v }
    }

    /// Start in the steady state of a flat road: masses at rest on the road height under the
    /// tyre, wheel at the reference speed, the conducting pair carrying the current that
    /// balances rolling resistance and friction, the integrator holding the voltage for it.
    fn initial_state(&self) -> State {
        let mut y = [0.0; N];
        let q0 = self.road.height_m(0.0);
        for k in [ZS, ZST, ZR] {
            y[k] = q0;
        }
        y[OMEGA] = self.omega_ref_rad_s;
        y[VEH_V] = self.vehicle_speed_mps;
        let drag = if self.vehicle_dof { self.vehicle.quarter_drag_n(self.vehicle_speed_mps) } else { 0.0 };
        let steady_torque = self.tire.load_torque_nm(drag, self.tire.static_load_n) + self.friction * self.omega_ref_rad_s;
        let current = steady_torque / (2.0 * self.emf_constant);
        let mode = self.mode_for(&y);
        y[IA + mode.high] = current;
        y[IA + mode.low] = -current;
        let voltage = 2.0 * self.resistance_ohm * current + 2.0 * self.emf_constant * self.omega_ref_rad_s;
        y[INTEGRAL] = self.controller.integral_for_output(voltage.min(self.dc_link_v));
        y
    }

    /// Right-hand side dy/dt at time `t_s` under a fixed inverter mode.
    #[inline]
    fn derivatives(&self, t_s: f64, y: &State, mode: &DriveMode) -> (State, Aux) {
        let mut dy = [0.0; N];
        let (speed, x_m) =
            if self.vehicle_dof { (y[VEH_V], y[VEH_X]) } else { (self.vehicle_speed_mps, self.vehicle_speed_mps * t_s) };
        let road_m = self.road.height_m(x_m);
        // The road's slope only matters through a tyre damper.
        let road_rate = if self.tire.vertical_damping_ns_per_m == 0.0 {
            0.0
        } else {
            self.road.slope(x_m) * speed
        };
        let vertical = VerticalState { z_s: y[ZS], v_s: y[VS], z_st: y[ZST], v_st: y[VST], z_r: y[ZR], v_r: y[VR] };

        let eccentricity_m = self.e0_m + (y[ZST] - y[ZR]);
        let ump_eccentricity = if self.ump_feedback { eccentricity_m } else { self.e0_m };
        let currents = [y[IA], y[IA + 1], y[IA + 2]];
        let ump = self.ump.forces(ump_eccentricity, y[THETA], currents);

        let fz = self.tire.vertical_force_n(road_m, road_rate, y[ZR], y[VR]);
        let accel = self.car.accelerations(&vertical, ump.fy_n, fz - self.tire.static_load_n);
        dy[ZS] = y[VS];
        dy[VS] = accel[0];
        dy[ZST] = y[VST];
        dy[VST] = accel[1];
        dy[ZR] = y[VR];
        dy[VR] = accel[2];

        let omega = y[OMEGA];
        let slip = self.tire.slip_ratio(omega, speed);
        let fx = self.tire.longitudinal_force_n(slip, fz);
        let load_torque = self.tire.load_torque_nm(fx, fz);

        let k = phase_emf_constants(self.emf_constant, self.theta_e(y));
        let emf = k.map(|kx| kx * omega);
        let em_torque = k[0] * currents[0] + k[1] * currents[1] + k[2] * currents[2];

        let speed_error = self.omega_ref_rad_s - omega;
        let u_cmd = self.controller.output_v(speed_error, y[INTEGRAL]);
        dy[INTEGRAL] = self.controller.integral_rate(speed_error, y[INTEGRAL]);

        let r = self.resistance_ohm;
        let dc_power = match mode.freewheel_terminal_v {
            Some(u_f) => {
                // All three phases connected: u_xG = R i_x + L₁ di_x/dt + e_x + u_N, Σ i = 0.
                let mut u = [0.0; 3];
                u[mode.high] = u_cmd;
                u[mode.low] = 0.0;
                u[mode.floating] = u_f;
                let u_n = (u[0] + u[1] + u[2] - emf[0] - emf[1] - emf[2]) / 3.0;
                for x in 0..3 {
                    dy[IA + x] = (u[x] - r * currents[x] - emf[x] - u_n) * self.inv_inductance;
                }
                u[0] * currents[0] + u[1] * currents[1] + u[2] * currents[2]
            }
            None => {
                // Conducting pair in series: u* = 2R i + 2L₁ di/dt + (e_high − e_low).
                let i = currents[mode.high];
                let drive = u_cmd - 2.0 * r * i - (emf[mode.high] - emf[mode.low]);
                // The diodes block a reversal: at zero current the pair stays off.
                let di = if i <= 0.0 && drive < 0.0 { 0.0 } else { 0.5 * drive * self.inv_inductance };
                dy[IA + mode.high] = di;
                dy[IA + mode.low] = -di;
                u_cmd * i
            }
        };

        dy[OMEGA] = (em_torque - load_torque - self.friction * omega) * self.inv_inertia;
        dy[THETA] = omega;
        dy[E_DC] = dc_power;
        dy[E_CU] = r * (currents[0] * currents[0] + currents[1] * currents[1] + currents[2] * currents[2]);
        dy[E_EM] = em_torque * omega;
        if self.vehicle_dof {
            dy[VEH_V] = (fx - self.vehicle.quarter_drag_n(speed)) * self.inv_quarter_mass;
            dy[VEH_X] = speed;
        }

        let aux = Aux {
            road_m,
            accel_mps2: accel,
            tire_vertical_force_n: fz,
            eccentricity_m,
            ump,
            slip,
            driving_force_n: fx,
            load_torque_nm: load_torque,
            em_torque_nm: em_torque,
            voltage_command_v: u_cmd,
        };
        (dy, aux)
    }

    /// One classical RK4 step of length `h` from (t, y) with the first stage `k1` given.
    #[inline]
    fn rk4(&self, t: f64, y: &State, h: f64, k1: &State, mode: &DriveMode) -> State {
        let stage = |base: &State, k: &State, a: f64| -> State {
            let mut out = *base;
            for j in 0..N {
                out[j] += a * k[j];
            }
            out
        };
        let k2 = self.derivatives(t + 0.5 * h, &stage(y, k1, 0.5 * h), mode).0;
        let k3 = self.derivatives(t + 0.5 * h, &stage(y, &k2, 0.5 * h), mode).0;
        let k4 = self.derivatives(t + h, &stage(y, &k3, h), mode).0;
        let mut out = *y;
        for j in 0..N {
            out[j] += h / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]);
        }
        out
    }

    /// Advances `y` from `t` over one solver step `h`, splitting the step at commutation
    /// instants and where a free-wheeling current reaches zero, so that no switching event is
    /// smeared over a step (this keeps the result converging as the step is refined).
    fn advance(&self, t0: f64, y: &mut State, h: f64, k1_at_t0: State) {
        let t_end = t0 + h;
        let mut t = t0;
        let mut k1 = Some(k1_at_t0);
        let mut mode = self.mode_for(y);
        // A bound on sub-steps guards against a degenerate event loop.
        for _ in 0..64 {
            let remaining = t_end - t;
            if remaining <= 1e-12 * h {
                break;
            }
            let k1_now = k1.take().unwrap_or_else(|| self.derivatives(t, y, &mode).0);
            let mut sub = remaining;
            let mut commutates = false;
            let omega_e = self.pole_pairs * y[OMEGA];
            if omega_e > 0.0 {
                let theta = self.theta_e(y);
                let to_boundary = (next_boundary_rad(theta + BOUNDARY_TOLERANCE_RAD) - theta) / omega_e;
                if to_boundary < sub {
                    sub = to_boundary;
                    commutates = true;
                }
            }
            let mut next = self.rk4(t, y, sub, &k1_now, &mode);
            if mode.freewheel_terminal_v.is_some() {
                let f = IA + mode.floating;
                if next[f] == 0.0 || next[f].signum() != y[f].signum() {
                    // Secant search for the instant the diode current reaches zero.
                    let (mut lo, mut hi) = (0.0, sub);
                    let (mut i_lo, mut i_hi) = (y[f], next[f]);
                    let mut s = sub;
                    for _ in 0..4 {
                        s = lo + (hi - lo) * i_lo / (i_lo - i_hi);
                        let trial = self.rk4(t, y, s, &k1_now, &mode);
                        if trial[f] != 0.0 && trial[f].signum() == y[f].signum() {
                            lo = s;
                            i_lo = trial[f];
                        } else {
                            hi = s;
                            i_hi = trial[f];
                        }
                        next = trial;
                        if (hi - lo) < 1e-6 * h {
                            break;
                        }
                    }
                    // Land exactly on zero; keep Σ i = 0 by splitting the residue over the pair.
                    let residue = next[f];
                    next[f] = 0.0;
                    next[IA + mode.high] += 0.5 * residue;
                    next[IA + mode.low] += 0.5 * residue;
                    sub = s;
                    commutates = false;
                }
            }
            t += sub;
            *y = next;
            if !self.three_phase_inverter && commutates {
                // Two-phase equivalent: the pair current moves to the new pair at once.
                let old = mode;
                let current = 0.5 * (y[IA + old.high] - y[IA + old.low]);
                let new = self.mode_for(y);
                y[IA..IA + 3].fill(0.0);
                y[IA + new.high] = current;
                y[IA + new.low] = -current;
            }
            mode = self.mode_for(y);
            if mode.freewheel_terminal_v.is_none() && y[IA + mode.high] < 0.0 {
                // RK4 may carry a blocked pair a hair below zero; the diodes do not allow it.
                y[IA + mode.high] = 0.0;
                y[IA + mode.low] = 0.0;
            }
        }
    }

    fn run(&self, options: SimOptions, observer: &mut dyn RunObserver) -> Result<RunResult, SimError> {
        let spec = &self.spec;
        let h = spec.time_step_s;
        let steps = spec.total_steps();
        let per_output = spec.steps_per_output();
        let samples = spec.total_samples();
        let chunk_len = options.chunk_samples.max(1);
        let mut histories = TimeHistories::new(1.0 / (h * per_output as f64), samples);
        let mut chunk = SignalChunk { first_sample: 0, columns: vec![Vec::with_capacity(chunk_len); SIGNAL_COUNT] };
        let mut acc = IndexAccumulator::default();
        let (mut e_sum, mut rpm_sum, mut e_max, mut lift_off) = (0.0, 0.0, 0.0f64, false);
        let window_start_step = (spec.transient_s / h).round() as usize;

        let mut y = self.initial_state();
        let initial_magnetic = self.magnetic_energy_j(&y);
        for n in 0..steps {
            let t = n as f64 * h;
            let mode = self.mode_for(&y);
            let (k1, aux) = self.derivatives(t, &y, &mode);
            self.check_state(t, &y, &aux)?;
            e_max = e_max.max(aux.eccentricity_m.abs());
            lift_off |= aux.tire_vertical_force_n <= 0.0;
            if n >= window_start_step {
                acc.push(
                    y[ZS] - y[ZST],
                    self.tire.static_load_n - aux.tire_vertical_force_n,
                    aux.accel_mps2[0],
                    aux.eccentricity_m,
                    aux.driving_force_n,
                    aux.load_torque_nm,
                );
                e_sum += aux.eccentricity_m;
                rpm_sum += y[OMEGA] * 30.0 / std::f64::consts::PI;
            }
            if n % per_output == 0 {
                for (col, v) in chunk.columns.iter_mut().zip(self.sample(t, &y, &aux)) {
                    col.push(v);
                }
                if chunk.len() == chunk_len {
                    self.emit(&mut chunk, &mut histories, observer, (n + 1) as f64 / steps as f64, t)?;
                }
            }
            self.advance(t, &mut y, h, k1);
        }
        if !chunk.is_empty() {
            self.emit(&mut chunk, &mut histories, observer, 1.0, spec.duration_s)?;
        }

        let window = acc.count().max(1) as f64;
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
        let modes = LinearModel::new(spec, self.ump.stiffness_n_per_m()).modes();
        Ok(RunResult { spec: spec.clone(), histories, indices: acc.finish(), modes, outcome, wall_time_s: 0.0 })
    }

    fn magnetic_energy_j(&self, y: &State) -> f64 {
        0.5 * self.inductance_h * (y[IA] * y[IA] + y[IA + 1] * y[IA + 1] + y[IA + 2] * y[IA + 2])
    }

    fn check_state(&self, t: f64, y: &State, aux: &Aux) -> Result<(), SimError> {
        if let Some(j) = y.iter().position(|v| !v.is_finite()) {
            return Err(SimError::NonFinite { time_s: t, what: format!("state component {j}") });
        }
        if !aux.ump.fy_n.is_finite() || !aux.tire_vertical_force_n.is_finite() {
            return Err(SimError::NonFinite { time_s: t, what: "forces".into() });
        }
        if aux.eccentricity_m.abs() >= self.air_gap_m {
            return Err(SimError::RotorStatorContact {
                time_s: t,
                eccentricity_mm: aux.eccentricity_m.abs() * 1e3,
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
        put(Signal::TireDynamicLoad, self.tire.static_load_n - aux.tire_vertical_force_n);
        put(Signal::TireVerticalForce, aux.tire_vertical_force_n);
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
        histories: &mut TimeHistories,
        observer: &mut dyn RunObserver,
        fraction: f64,
        t: f64,
    ) -> Result<(), SimError> {
        let flow = observer.on_chunk(chunk, fraction);
        for (all, part) in histories.columns.iter_mut().zip(chunk.columns.iter_mut()) {
            all.extend_from_slice(part);
            part.clear();
        }
        chunk.first_sample = histories.len();
        match flow {
            ControlFlow::Continue(()) => Ok(()),
            ControlFlow::Break(()) => Err(SimError::Cancelled { time_s: t }),
        }
    }
}
