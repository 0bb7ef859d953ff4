//! The run spec itself: the fields of one run, their defaults, and the quantities that follow
//! from them (vehicle speed, the RK4 step the solver takes, sample and step counts). Reading and
//! writing a spec is in `link_pairs.rs`, checking it in `validation.rs`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::{ContactSearch, CurrentZeroSearch, IndexAveraging, LongitudinalModel, ModelVariant, TimeStepRule};
use crate::params::{MotorParams, RoadClass, RoadEnveloping, RoadGenerator, VehicleParams};

/// One run, completely described. Each field declares, next to itself, its unit (`x-unit`), its
/// label (`x-label`), its range and, for the dashboard's sidebar, its control (`x-control`);
/// the doc comment is its help text. Validation, `/api/schema`, the CLI flags and the page's
/// controls are all derived from these declarations (see [`super::field_table`]); the sources
/// of the defaults are in `docs/parameters.md`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct RunSpec {
    /// Which quarter-car model runs: the coupled HDD-AS model or one of the two traditional ones.
    #[schemars(extend("x-label" = "Model", "x-control" = "select"))]
    pub model: ModelVariant,
    /// Commanded motor (= wheel) speed n; the vehicle speed is v = π n r / 30.
    #[schemars(range(min = 50.0, max = 1000.0), extend("x-unit" = "rpm", "x-label" = "Motor speed n", "x-control" = "slider"))]
    pub speed_rpm: f64,
    /// Suspension damping coefficient c of the damper between body and stator.
    #[schemars(range(min = 200.0, max = 10_000.0), extend("x-unit" = "N·s/m", "x-label" = "Damping c", "x-control" = "slider"))]
    pub damping_ns_per_m: f64,
    /// Static (assembly) eccentricity e₀ of the stator in the rotor; at most a quarter of the air gap.
    #[schemars(range(min = 0.0, max = 0.5), extend("x-unit" = "mm", "x-label" = "Static eccentricity e₀", "x-control" = "slider"))]
    pub eccentricity_mm: f64,
    /// Dynamic (rotor-fixed) eccentricity e_d: a runout of the rotor's magnetic centre about its
    /// axis (bearing or rim runout) that turns with the rotor and adds as a vector to the vertical
    /// stator–rotor offset, so the UMP gains the once-per-revolution order. e₀ + e_d is at most a
    /// quarter of the air gap.
    #[schemars(range(min = 0.0, max = 0.5), extend("x-unit" = "mm", "x-label" = "Dynamic eccentricity e_d"))]
    pub dynamic_eccentricity_mm: f64,
    /// ISO 8608 road class, A (very good) to H.
    #[schemars(extend("x-label" = "Road class (ISO 8608)", "x-control" = "select"))]
    pub road_class: RoadClass,
    /// How the random road profile is generated.
    #[schemars(extend("x-label" = "Road generator"))]
    pub road_generator: RoadGenerator,
    /// Lower cut-off spatial frequency n₀₀ of the road spectrum.
    #[schemars(range(min = 0.001, max = 0.1), extend("x-unit" = "cycles/m", "x-label" = "Road cut-off n₀₀"))]
    pub road_cutoff_cycles_per_m: f64,
    /// Random seed of the road: the same seed gives the same road at every speed and step.
    #[schemars(range(min = 0, max = MAX_SEED), extend("x-unit" = "", "x-label" = "Road seed", "x-control" = "select", "x-suggestions" = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10]))]
    pub seed: u64,
    /// Tyre enveloping: the road point by point, or averaged over the tyre's contact length.
    #[schemars(extend("x-label" = "Tyre enveloping", "x-control" = "select"))]
    pub road_enveloping: RoadEnveloping,
    /// Start-up window over which the road fades in (C¹ smoothstep from the flat height under the
    /// tyre at t = 0); 0 puts the whole road on at once. It ends at the latest when the start-up
    /// transient does, so the indices always see the whole road.
    #[schemars(range(min = 0.0, max = 10.0), extend("x-unit" = "s", "x-label" = "Road start-up ramp"))]
    pub startup_ramp_s: f64,
    /// Simulated time. It must exceed `transient_s` by at least 0.5 s (the indices average over
    /// what follows the transient), so with the default 2 s transient a run is at least 2.5 s.
    #[schemars(range(min = 0.5, max = 120.0), extend("x-unit" = "s", "x-label" = "Duration", "x-control" = "select", "x-suggestions" = [3, 5, 10, 20, 30, 60, 120]))]
    pub duration_s: f64,
    /// Start-up transient dropped from the indices and spectra; it must end at least 0.5 s before
    /// the run does (`transient_s ≤ duration_s − 0.5 s`), so with the default 10 s run it is at
    /// most 9.5 s.
    #[schemars(range(min = 0.0, max = 30.0), extend("x-unit" = "s", "x-label" = "Start-up transient"))]
    pub transient_s: f64,
    /// Integration step of the RK4 solver: the step itself, or its upper bound when the time-step
    /// rule limits it further.
    #[schemars(range(min = 1.0e-6, max = 1.0e-3), extend("x-unit" = "s", "x-label" = "Time step"))]
    pub time_step_s: f64,
    /// Whether the step is `time_step_s` as given, or the longest whole fraction of the output
    /// period up to it that the tyre's slip dynamics allow at this speed.
    #[schemars(extend("x-label" = "Time-step rule"))]
    pub time_step_rule: TimeStepRule,
    /// How the solver finds the end of a free-wheeling interval (a floating phase's current
    /// reaching zero), which it steps onto exactly.
    #[schemars(extend("x-label" = "Current-zero search"))]
    pub current_zero_search: CurrentZeroSearch,
    /// How the indices average over the window: samples at the solver steps, or time integrals
    /// of the solution between the steps.
    #[schemars(extend("x-label" = "Index averaging"))]
    pub index_averaging: IndexAveraging,
    /// How the solver finds the instant the rotor touches the stator, where the run stops: at
    /// the start of the step that is already in contact, or located inside the step.
    #[schemars(extend("x-label" = "Contact search"))]
    pub contact_search: ContactSearch,
    /// Rate of the recorded time histories; 1/time_step_s must be a whole multiple of it.
    #[schemars(range(min = 10.0, max = 20_000.0), extend("x-unit" = "Hz", "x-label" = "Output rate"))]
    pub output_rate_hz: f64,
    /// Longitudinal dynamics: speed prescribed (bench drum) or a vehicle degree of freedom.
    #[schemars(extend("x-label" = "Longitudinal dynamics"))]
    pub longitudinal: LongitudinalModel,
    /// Quarter-car, air-spring and tyre parameters.
    #[schemars(extend("x-label" = "Vehicle parameters"))]
    pub vehicle: VehicleParams,
    /// Hub-motor parameters.
    #[schemars(extend("x-label" = "Motor parameters"))]
    pub motor: MotorParams,
}

impl Default for RunSpec {
    fn default() -> Self {
        Self {
            model: ModelVariant::HddAs,
            speed_rpm: 500.0,
            damping_ns_per_m: DEFAULT_DAMPING_NS_PER_M,
            eccentricity_mm: 0.1,
            dynamic_eccentricity_mm: 0.0,
            road_class: RoadClass::B,
            road_generator: RoadGenerator::FilteredNoise,
            road_cutoff_cycles_per_m: 0.011,
            seed: 1,
            road_enveloping: DEFAULT_ROAD_ENVELOPING,
            startup_ramp_s: DEFAULT_STARTUP_RAMP_S,
            duration_s: 10.0,
            transient_s: 2.0,
            time_step_s: DEFAULT_TIME_STEP_S,
            time_step_rule: TimeStepRule::SlipLimited,
            current_zero_search: CurrentZeroSearch::DenseOutput,
            index_averaging: IndexAveraging::DenseOutputGauss,
            contact_search: ContactSearch::DenseOutput,
            output_rate_hz: 1000.0,
            longitudinal: LongitudinalModel::PrescribedSpeed,
            vehicle: VehicleParams::default(),
            motor: MotorParams::default(),
        }
    }
}

/// Default damping (N·s/m).
const DEFAULT_DAMPING_NS_PER_M: f64 = 2300.0;

/// Default longest RK4 step (s), since run-spec version 5 (versions 1 and 2: 2·10⁻⁴ s, 3 and 4:
/// 1/3000 s, both fixed): 1 ms, one step per sample of the 1 kHz output, shortened at low
/// speed by the slip-limited rule. With the indices as time averages of the dense output and the
/// free-wheel ends read from it, every default index at 50–1000 rpm is within 0.23 % of a 25 µs
/// step (measured every 10 rpm, `docs/parameters.md`), under half the 0.5 % the convergence
/// test allows, and a 700 rpm run takes about 0.6 of version 4's time.
pub const DEFAULT_TIME_STEP_S: f64 = 1.0e-3;

/// Default start-up ramp (s), since run-spec version 2 (version 1 had none: 0 s).
pub const DEFAULT_STARTUP_RAMP_S: f64 = 1.0;

/// Default tyre enveloping: none, as in version 1 (the paper's point-follower tyre; turning it
/// on moves the tyre-load index of ISO A–B runs by 3–18 %, see `docs/parameters.md`).
pub const DEFAULT_ROAD_ENVELOPING: RoadEnveloping = RoadEnveloping::None;

/// The largest seed that survives a round trip through a JavaScript number (2^53 − 1).
pub const MAX_SEED: u64 = (1 << 53) - 1;

/// Largest JSON request the parsers accept (bytes).
pub const MAX_SPEC_BYTES: usize = 64 * 1024;

impl RunSpec {
    /// The start-up window the run uses (s): `startup_ramp_s`, at most `transient_s`.
    pub fn effective_startup_ramp_s(&self) -> f64 {
        self.startup_ramp_s.min(self.transient_s)
    }

    /// Vehicle speed v = ω r (m/s) that corresponds to `speed_rpm`.
    pub fn vehicle_speed_mps(&self) -> f64 {
        self.speed_rpm * std::f64::consts::PI / 30.0 * self.vehicle.rolling_radius_m
    }

    /// Motor speed (rpm) that gives a vehicle speed in km/h with this spec's rolling radius.
    pub fn rpm_for_kmh(&self, kmh: f64) -> f64 {
        kmh / 3.6 / self.vehicle.rolling_radius_m * 30.0 / std::f64::consts::PI
    }

    /// Static eccentricity e₀ (m).
    pub fn eccentricity_m(&self) -> f64 {
        self.eccentricity_mm * 1.0e-3
    }

    /// Dynamic (rotor-fixed) eccentricity e_d (m).
    pub fn dynamic_eccentricity_m(&self) -> f64 {
        self.dynamic_eccentricity_mm * 1.0e-3
    }

    /// The RK4 step the solver takes (s): `time_step_s`, or what [`TimeStepRule::SlipLimited`]
    /// makes of it.
    pub fn effective_time_step_s(&self) -> f64 {
        match self.time_step_rule {
            TimeStepRule::Fixed => self.time_step_s,
            TimeStepRule::SlipLimited => {
                let period = 1.0 / self.output_rate_hz;
                let longest = self.time_step_s.min(2.0 / self.slip_relaxation_rate_per_s());
                // The fewest steps per sample that keep the step within `longest`; the small
                // margin keeps a `time_step_s` that divides the period exactly from rounding up.
                let per_sample = (period / longest * (1.0 - 1e-12)).ceil().max(1.0);
                period / per_sample
            }
        }
    }

    /// The rate λ = C_s r²/(J v) (1/s) at which the tyre's slip relaxes: the wheel's inertia J
    /// (the tread ring's with the rigid-ring tyre) turned by the slip stiffness C_s (at twice
    /// the static load with a load-dependent contact length) at the reference speed v (at least
    /// `vehicle.slip_min_speed_mps`); with the vehicle DOF the vehicle's mass adds C_s/(m v).
    pub fn slip_relaxation_rate_per_s(&self) -> f64 {
        let inertia = match self.vehicle.tyre_model {
            crate::params::TyreModel::Brush => self.motor.inertia_kg_m2,
            crate::params::TyreModel::RigidRing => self.vehicle.tread_ring_inertia_kg_m2,
        };
        self.slip_rate_per_s(inertia, self.longitudinal == LongitudinalModel::VehicleDof)
    }

    /// λ = C_s r²/(J v) (1/s) for the inertia `inertia_kg_m2` the tyre turns, plus C_s/(m v) of
    /// the vehicle's mass if `with_vehicle`; C_s and v as in [`Self::slip_relaxation_rate_per_s`].
    pub(super) fn slip_rate_per_s(&self, inertia_kg_m2: f64, with_vehicle: bool) -> f64 {
        let v = &self.vehicle;
        let load_factor = if v.contact_length == crate::params::ContactLength::LoadDependent { 2.0 } else { 1.0 };
        let speed = self.vehicle_speed_mps().max(v.slip_min_speed_mps);
        let stiffness = load_factor * v.slip_stiffness_n();
        let wheel = stiffness * v.rolling_radius_m.powi(2) / (inertia_kg_m2 * speed);
        if with_vehicle { wheel + stiffness / (v.quarter_mass_kg() * speed) } else { wheel }
    }

    /// Solver steps between two recorded samples.
    pub fn steps_per_output(&self) -> usize {
        (1.0 / (self.output_rate_hz * self.effective_time_step_s())).round().max(1.0) as usize
    }

    /// Number of recorded samples of the run (one every `steps_per_output` steps from t = 0).
    pub fn total_samples(&self) -> usize {
        self.total_steps().div_ceil(self.steps_per_output())
    }

    /// Number of solver steps of the run.
    pub fn total_steps(&self) -> usize {
        (self.duration_s / self.effective_time_step_s()).round() as usize
    }

    /// What the run costs in compute and output (see [`super::run_cost`]).
    pub fn cost(&self) -> super::RunCost {
        super::RunCost::of(self)
    }
}
