use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::SpecError;
use super::field_rules::shown;
use super::field_table::{FieldInfo, FieldKind, field, fields};
use super::versions::{
    VERSION_PARAM, VERSIONS, Version, defaults_of, known_versions, link_defaults_in, newest_in, parse_version_in,
};
use crate::params::{MotorParams, RoadClass, RoadEnveloping, RoadGenerator, VehicleParams};

/// Which quarter-car model runs (the paper's comparison, spec §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
pub enum ModelVariant {
    /// Three masses; UMP from the instantaneous eccentricity is fed back.
    #[schemars(title = "HDD-AS (UMP fed back)")]
    #[serde(rename = "hdd-as")]
    HddAs,
    /// Same three masses; UMP computed at the static e₀ and applied from outside.
    #[schemars(title = "Traditional 3-DOF (UMP at e₀)")]
    #[serde(rename = "traditional-3dof")]
    Traditional3Dof,
    /// Motor lumped into the unsprung mass; UMP at e₀ applied to it from outside.
    #[schemars(title = "Traditional 2-DOF (motor in the unsprung mass)")]
    #[serde(rename = "traditional-2dof")]
    Traditional2Dof,
}

impl ModelVariant {
    pub const ALL: [ModelVariant; 3] = [Self::HddAs, Self::Traditional3Dof, Self::Traditional2Dof];
    pub fn name(self) -> &'static str {
        match self {
            Self::HddAs => "hdd-as",
            Self::Traditional3Dof => "traditional-3dof",
            Self::Traditional2Dof => "traditional-2dof",
        }
    }

    /// Whether the stator and the rotor are separate masses that move against each other on the
    /// bearing. Without (traditional 2-DOF, one unsprung mass) the eccentricity stays at e₀, the
    /// UMP at its static value, and there is no rotor–stator mode.
    pub fn has_rotor_stator_motion(self) -> bool {
        !matches!(self, Self::Traditional2Dof)
    }
}

/// Longitudinal dynamics of the vehicle (spec §5.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum LongitudinalModel {
    /// Vehicle speed held at the reference (bench drum); mean slip ≈ 0.
    #[schemars(title = "Prescribed speed (bench drum)")]
    PrescribedSpeed,
    /// The quarter vehicle has its own longitudinal degree of freedom,
    /// (m_s + m_st + m_r) v̇ = F_x − ½ ρ C_dA v²/4, so the tyre carries the drag and F_x has a mean.
    #[schemars(title = "Vehicle speed as a degree of freedom")]
    VehicleDof,
}

/// How the solver finds the instant a free-wheeling diode's current reaches zero
/// (`core/src/solver/stepper.rs`; `docs/model.md` §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum CurrentZeroSearch {
    /// Run-spec versions 1–3: four regula-falsi trials (RK4 steps of trial lengths) every time.
    #[schemars(title = "Four secant trials")]
    FourSecantTrials,
    /// A quadratic through the current at the step's start, its slope there and its value at
    /// the step's end gives the first trial; Illinois regula falsi refines it only while the
    /// current there is above 10⁻⁴ of the current at the start (one trial in the runs measured).
    #[schemars(title = "Quadratic first trial")]
    Quadratic,
    /// The root of the current's cubic in the step's dense output: no trial step at all; the
    /// state at the root is read from the same dense output.
    #[schemars(title = "Root of the dense output")]
    DenseOutput,
}

/// How the solver finds the instant the rotor touches the stator (`core/src/solver/stepper.rs`;
/// `docs/model.md` §8), at which the run stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum ContactSearch {
    /// Run-spec versions 1–5: the gap is checked at every step's start, and the run stops at
    /// the first step that starts in contact, with the |e| it has there (past the gap by up to
    /// what a step moves it: 2.17 mm for a 2 mm gap at 1 ms).
    #[schemars(title = "At the steps' starts")]
    StepStart,
    /// The instant |e| reaches the gap is the root of the step's dense output (the cubic the
    /// free-wheel ends are read from), found without a trial step: the run stops there, at
    /// |e| = g.
    #[schemars(title = "Located in the dense output")]
    DenseOutput,
}

/// How the solver's RK4 step follows from `time_step_s` (`docs/parameters.md`, `time_step_rule`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum TimeStepRule {
    /// Run-spec versions 1–4: the step is `time_step_s`, whose rate must be a whole multiple of
    /// the output rate.
    #[schemars(title = "Fixed step")]
    Fixed,
    /// The longest whole fraction of the output period that is at most `time_step_s` and keeps
    /// λh ≤ 2 for the rate λ at which the tyre's slip relaxes (RK4 is stable on a real
    /// eigenvalue for λh < 2.79): λ = C_s r²/(J v) (+ C_s/(m v) with the vehicle DOF), J the
    /// inertia the tyre turns (the wheel's, or the tread ring's), v the reference speed. At
    /// the defaults that is 1 ms from 130 rpm, 0.5 ms from 65 rpm and 1/3 ms below.
    #[schemars(title = "Slip-limited step")]
    SlipLimited,
}

/// How the six indices average their signals over the index window
/// (`core/src/solver/window_integrals.rs`; `docs/model.md` §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum IndexAveraging {
    /// Run-spec versions 1–4: one sample at the start of every solver step. A ripple whose
    /// period is a whole number of steps (500 rpm at a 0.5 ms step) folds onto the mean square,
    /// so the step has to stay short for the indices, not for the solution.
    #[schemars(title = "Samples at the steps")]
    StepSamples,
    /// Time averages: two-point Gauss–Legendre quadrature on every RK4 sub-step's dense
    /// output (between switching events, where the solution is smooth), so the indices are
    /// integrals over time and no longer depend on where the steps fall in the ripple.
    #[schemars(title = "Time averages of the dense output")]
    DenseOutputGauss,
}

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

    /// Parses a JSON run spec over today's defaults (see [`Self::from_json_str_over`]).
    pub fn from_json_str(text: &str) -> Result<Self, SpecError> {
        Self::from_json_str_over(&RunSpec::default(), text)
    }

    /// Parses a JSON run spec: fields missing from it keep `base`'s values; unknown fields,
    /// wrong types and out-of-range values are refused with the field named, and text that is
    /// not JSON with the line and column where the parser stopped. The object's members are
    /// read as [`Self::from_json_value_over`] reads them.
    pub fn from_json_str_over(base: &RunSpec, text: &str) -> Result<Self, SpecError> {
        if text.len() > MAX_SPEC_BYTES {
            return Err(SpecError::invalid(
                "(request)",
                format!("{} bytes", text.len()),
                format!("at most {MAX_SPEC_BYTES} bytes"),
                "the run spec is too large",
            ));
        }
        let value: Value = serde_json::from_str(text).map_err(|e| SpecError::malformed_json(text, &e))?;
        Self::from_json_value_over(base, &value)
    }

    /// Reads a spec from a JSON value over today's defaults (see [`Self::from_json_value_over`]).
    pub fn from_json_value(value: Value) -> Result<Self, SpecError> {
        Self::from_json_value_over(&RunSpec::default(), &value)
    }

    /// Reads a spec from a JSON object over `base` (today's defaults, or a run-spec version's):
    /// each member is a field by its dotted name (`"vehicle.sprung_mass_kg": 300`) or a group
    /// of fields nested as the spec nests them (`"vehicle": {"sprung_mass_kg": 300}`), in any
    /// mix; a field given twice (dotted and nested) is refused. Every value is typed by its
    /// field exactly as a share link's text is (see [`Self::from_pairs_over`]): the errors
    /// carry the value and the allowed range in the same words. `null` is the empty spec.
    pub fn from_json_value_over(base: &RunSpec, value: &Value) -> Result<Self, SpecError> {
        let mut leaves: Vec<(String, &Value)> = Vec::new();
        match value {
            Value::Null => {}
            Value::Object(members) => collect_members("", members, &mut leaves)?,
            other => {
                return Err(SpecError::invalid(
                    "(spec)",
                    shown(other),
                    "a JSON object of run-spec fields",
                    format!("a run spec is a JSON object of fields, not {}", json_kind(other)),
                ));
            }
        }
        for (i, (name, v)) in leaves.iter().enumerate() {
            if let Some((_, again)) = leaves[..i].iter().find(|(n, _)| n == name) {
                return Err(SpecError::invalid(
                    name,
                    format!("{}, {}", shown(again), shown(v)),
                    "one value per field",
                    format!("the spec gives `{name}` twice, by its dotted name and nested in its group; give it once"),
                ));
            }
        }
        Self::from_given_over(base, leaves.iter().map(|(name, v)| (name.as_str(), Given::Json(v))))
    }

    /// Builds a spec from `name=value` pairs over today's defaults (CLI flags, `--set`). Names
    /// are the dotted field paths of the JSON form; values are text and typed by the field; a
    /// later pair for the same name wins.
    pub fn from_pairs<'a>(pairs: impl IntoIterator<Item = (&'a str, &'a str)>) -> Result<Self, SpecError> {
        Self::from_pairs_over(&RunSpec::default(), pairs)
    }

    /// Builds a spec from the pairs of a share link or query string: `v` names the version
    /// whose defaults the other pairs apply to (none: version 1, see [`super::versions`]).
    /// Unlike [`from_pairs`](Self::from_pairs) (the CLI's `--set`, where a later pair wins), a
    /// link that gives a field twice is refused, naming the field: which value it meant is
    /// unknown.
    pub fn from_link_pairs<'a>(pairs: impl IntoIterator<Item = (&'a str, &'a str)>) -> Result<Self, SpecError> {
        Self::from_link_pairs_in(VERSIONS, pairs)
    }

    /// [`from_link_pairs`](Self::from_link_pairs) in the run-spec versions of `table` (this
    /// build's, or a test's with a version more): the pairs read over the defaults of the
    /// version `v` names, migrated to the table's newest.
    pub fn from_link_pairs_in<'a>(
        table: &[Version],
        pairs: impl IntoIterator<Item = (&'a str, &'a str)>,
    ) -> Result<Self, SpecError> {
        let pairs: Vec<(&str, &str)> = pairs.into_iter().collect();
        for (i, (name, _)) in pairs.iter().enumerate() {
            if *name == VERSION_PARAM {
                continue;
            }
            let values: Vec<&str> = pairs[i..].iter().filter(|(k, _)| k == name).map(|(_, v)| *v).collect();
            if values.len() > 1 && !pairs[..i].iter().any(|(k, _)| k == name) {
                return Err(SpecError::invalid(
                    shown_name(name),
                    values.join(", "),
                    "one value per field",
                    format!("the link gives `{name}` {} times ({}); give it once", values.len(), values.join(", ")),
                ));
            }
        }
        let mut versions = pairs.iter().filter(|(k, _)| *k == VERSION_PARAM);
        let raw = versions.next().map(|(_, v)| *v);
        if let Some((_, again)) = versions.next() {
            return Err(SpecError::invalid(
                VERSION_PARAM,
                *again,
                "one `v` per link",
                "the link names its version twice",
            ));
        }
        let version = parse_version_in(table, raw)?;
        let base = link_defaults_in(table, version).expect("parse_version_in returns known versions");
        Self::from_pairs_over(&base, pairs.into_iter().filter(|(k, _)| *k != VERSION_PARAM))
    }

    /// [`from_pairs`](Self::from_pairs) over the given defaults instead of today's (a later
    /// pair wins): the CLI's `--set` over a run-spec version's frozen defaults.
    pub fn from_pairs_over<'a>(
        base: &RunSpec,
        pairs: impl IntoIterator<Item = (&'a str, &'a str)>,
    ) -> Result<Self, SpecError> {
        Self::from_given_over(base, pairs.into_iter().map(|(name, raw)| (name, Given::Text(raw))))
    }

    /// The one path every source of a spec goes through: each named value typed by its field
    /// ([`typed`]) and set over `base` (a later one wins), then the ranges and the rules
    /// between fields checked, an error naming the field the source gave.
    fn from_given_over<'a>(
        base: &RunSpec,
        given: impl IntoIterator<Item = (&'a str, Given<'a>)>,
    ) -> Result<Self, SpecError> {
        let mut root = serde_json::to_value(base).expect("spec serialises");
        let mut names: Vec<&str> = Vec::new();
        for (name, value) in given {
            let info = field(name).ok_or_else(|| unknown_field(name, &value.shown()))?;
            let slot = lookup_mut(&mut root, name).expect("every field of the table is a leaf of the spec");
            *slot = typed(info, &value)?;
            names.push(name);
        }
        // Every value has its field's type now, so serde can only refuse a defect here.
        let spec: RunSpec = serde_path_to_error::deserialize(root).map_err(path_error)?;
        spec.validate_given(&|f| names.contains(&f))?;
        Ok(spec)
    }

    /// The fields that differ from the defaults, as dotted `name=value` pairs in declaration
    /// order.
    pub fn to_pairs_diff(&self) -> Vec<(String, String)> {
        self.to_pairs_diff_over(&RunSpec::default())
    }

    /// The fields that differ from `base`, as dotted `name=value` pairs in declaration order.
    pub fn to_pairs_diff_over(&self, base: &RunSpec) -> Vec<(String, String)> {
        let mine = serde_json::to_value(self).expect("spec serialises");
        let base = serde_json::to_value(base).expect("spec serialises");
        let mut out = Vec::new();
        diff_pairs("", &mine, &base, &mut out);
        out
    }

    /// The canonical content of a share link: `v` (this build's version), then the fields that
    /// differ from its defaults.
    pub fn to_link_pairs(&self) -> Vec<(String, String)> {
        self.to_link_pairs_in(VERSIONS)
    }

    /// [`to_link_pairs`](Self::to_link_pairs) in the run-spec versions of `table`: `v` its
    /// newest version, then the fields that differ from that version's defaults.
    pub fn to_link_pairs_in(&self, table: &[Version]) -> Vec<(String, String)> {
        let newest = newest_in(table);
        let base = link_defaults_in(table, newest).expect("the table has its newest version");
        std::iter::once((VERSION_PARAM.to_string(), newest.to_string())).chain(self.to_pairs_diff_over(&base)).collect()
    }

    /// Checks every field against its declared range (see [`super::field_table`]) and the
    /// rules that tie fields together ([`super::field_rules`]); the first violation is
    /// returned, a rule's naming the rule's first field.
    pub fn validate(&self) -> Result<(), SpecError> {
        self.validate_given(&|_| false)
    }

    /// [`Self::validate`] for a spec whose source named the fields `given` says: a broken
    /// rule is reported on the first of its fields the source gave.
    pub fn validate_given(&self, given: &dyn Fn(&str) -> bool) -> Result<(), SpecError> {
        let value = serde_json::to_value(self).expect("spec serialises");
        for field in fields() {
            let v = lookup(&value, &field.name);
            match field.kind {
                FieldKind::Number { min, max } => {
                    // A non-finite number serialises to null, and so is reported here as NaN.
                    let v = v.and_then(Value::as_f64).unwrap_or(f64::NAN);
                    if !(v >= min && v <= max) {
                        return Err(SpecError::out_of_range(&field.name, v, min, max, &field.unit));
                    }
                }
                FieldKind::Integer { min, max } => {
                    let v = v.and_then(Value::as_u64).unwrap_or(u64::MAX);
                    if !(min..=max).contains(&v) {
                        return Err(integer_out_of_range(field, &v.to_string()));
                    }
                }
                // Their values were typed against the choices when the spec was read.
                FieldKind::Choice { .. } | FieldKind::Boolean => {}
            }
        }
        super::field_rules::check_all(self, given)
    }

    /// The field table as JSON for the page (`hello.schema`): this build's version and
    /// defaults, every leaf field (see [`super::field_table::FieldInfo`]), and the defaults of every version a link
    /// may name, so the page can read an older link itself.
    pub fn field_table_json() -> Value {
        let versions: Vec<Value> = known_versions()
            .into_iter()
            .map(|v| serde_json::json!({ "version": v, "defaults": defaults_of(v) }))
            .collect();
        serde_json::json!({
            "version": super::SPEC_VERSION,
            "defaults": RunSpec::default(),
            "fields": fields(),
            "rules": super::field_rules::RULES,
            "versions": versions,
        })
    }
}

fn path_error(err: serde_path_to_error::Error<serde_json::Error>) -> SpecError {
    let field = err.path().to_string();
    let inner = err.into_inner();
    let field = if field == "." || field.is_empty() { "(spec)".to_string() } else { field };
    let allowed =
        super::field_table::field(&field).map_or_else(|| "a field of the run spec".to_string(), |f| f.allowed());
    SpecError::invalid(&field, "", allowed, inner.to_string())
}

/// A parameter name as an error names it: an empty one (`=x` in a link) as `(empty name)`.
fn shown_name(name: &str) -> &str {
    if name.is_empty() { "(empty name)" } else { name }
}

/// Whether `name` is a group of fields (`vehicle`, `motor`), not a field itself.
fn is_group(name: &str) -> bool {
    fields().iter().any(|f| f.name.strip_prefix(name).is_some_and(|rest| rest.starts_with('.')))
}

/// The refusal of a name that is no field: a group given one value, or an unknown name.
fn unknown_field(name: &str, shown_value: &str) -> SpecError {
    if is_group(name) {
        let example = fields().iter().find(|f| f.name.starts_with(&format!("{name}."))).map(|f| f.name.as_str());
        return SpecError::invalid(
            name,
            shown_value,
            format!("an object of its fields, or each field by its dotted name, e.g. {}", example.unwrap_or(name)),
            format!("`{name}` is a group of fields: a whole group cannot be set from one value"),
        );
    }
    SpecError::invalid(shown_name(name), shown_value, "a field of the run spec", format!("unknown field `{name}`"))
}

/// The members of a JSON spec object as (dotted field name, value), groups opened.
fn collect_members<'a>(
    prefix: &str,
    members: &'a serde_json::Map<String, Value>,
    out: &mut Vec<(String, &'a Value)>,
) -> Result<(), SpecError> {
    for (key, v) in members {
        let name = if prefix.is_empty() { key.clone() } else { format!("{prefix}.{key}") };
        match v {
            Value::Object(inner) if field(&name).is_none() && is_group(&name) => collect_members(&name, inner, out)?,
            _ if field(&name).is_some() => out.push((name, v)),
            _ => return Err(unknown_field(&name, &shown(v))),
        }
    }
    Ok(())
}

/// "an object", "a number", … for a message.
fn json_kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "true or false",
        Value::Number(_) => "a number",
        Value::String(_) => "text",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

fn lookup<'a>(root: &'a Value, dotted: &str) -> Option<&'a Value> {
    dotted.split('.').try_fold(root, |v, key| v.get(key))
}

fn lookup_mut<'a>(root: &'a mut Value, dotted: &str) -> Option<&'a mut Value> {
    let mut v = root;
    for key in dotted.split('.') {
        v = v.as_object_mut()?.get_mut(key)?;
    }
    // Whole sub-objects cannot be set from one value.
    if v.is_object() { None } else { Some(v) }
}

/// One value for one field as its source gives it: text (a share link's or the CLI's) or JSON
/// (a spec object's member).
#[derive(Debug, Clone, Copy)]
enum Given<'a> {
    Text(&'a str),
    Json(&'a Value),
}

impl Given<'_> {
    /// The value as an error shows it: text as it is (trimmed), a JSON string without its
    /// quotes, other JSON in its compact form.
    fn shown(&self) -> String {
        match self {
            Given::Text(raw) => raw.trim().to_string(),
            Given::Json(v) => shown(v),
        }
    }
}

/// The JSON value a given value stands for in `info`'s field, or the refusal naming the field,
/// the value and what is allowed. Text and JSON meet the same words: "`abc` is not a number",
/// allowed "a number in 200 to 10000 N·s/m". The range itself is checked with the rest of the
/// spec ([`RunSpec::validate_given`]), except for whole numbers outside `u64`.
fn typed(info: &FieldInfo, given: &Given) -> Result<Value, SpecError> {
    let name = info.name.as_str();
    let raw = given.shown();
    let refuse = |kind: &str, what: &str| {
        SpecError::invalid(name, raw.clone(), allowed_text(info, kind), format!("`{raw}` is not {what}"))
    };
    match &info.kind {
        FieldKind::Number { .. } => {
            let v = match given {
                Given::Text(t) => t.trim().parse::<f64>().map_err(|_| refuse("a number", "a number"))?,
                Given::Json(Value::Number(n)) => n.as_f64().ok_or_else(|| refuse("a number", "a number"))?,
                Given::Json(_) => return Err(refuse("a number", "a number")),
            };
            serde_json::Number::from_f64(v)
                .map(Value::Number)
                .ok_or_else(|| refuse("a finite number", "a finite number"))
        }
        FieldKind::Integer { .. } => {
            let whole: Option<i128> = match given {
                Given::Text(t) => t.trim().parse::<i128>().ok(),
                Given::Json(Value::Number(n)) => n
                    .as_u64()
                    .map(i128::from)
                    .or_else(|| n.as_i64().map(i128::from))
                    // JSON's 5.0 is the whole number 5 (as JSON Schema's `integer` reads it).
                    .or_else(|| n.as_f64().filter(|x| x.fract() == 0.0 && x.abs() <= 2f64.powi(63)).map(|x| x as i128)),
                Given::Json(_) => None,
            };
            let whole = whole.ok_or_else(|| refuse("a whole number", "a whole number"))?;
            u64::try_from(whole).map(Value::from).map_err(|_| integer_out_of_range(info, &raw))
        }
        FieldKind::Choice { options, .. } => {
            let choice = match given {
                Given::Text(t) => Some(t.trim()),
                Given::Json(v) => v.as_str(),
            };
            match choice {
                Some(c) if options.iter().any(|o| o == c) => Ok(Value::String(c.to_string())),
                _ => Err(SpecError::invalid(
                    name,
                    raw.clone(),
                    info.allowed(),
                    format!("`{raw}` is not a choice of {name} ({})", info.allowed()),
                )),
            }
        }
        FieldKind::Boolean => match given {
            Given::Text("true" | "1") | Given::Json(Value::Bool(true)) => Ok(Value::Bool(true)),
            Given::Text("false" | "0") | Given::Json(Value::Bool(false)) => Ok(Value::Bool(false)),
            _ => Err(SpecError::invalid(name, raw.clone(), info.allowed(), format!("`{raw}` is not true or false"))),
        },
    }
}

/// A whole number outside its field's range.
fn integer_out_of_range(info: &FieldInfo, shown_value: &str) -> SpecError {
    SpecError::invalid(
        &info.name,
        shown_value,
        info.allowed(),
        format!("{shown_value} is outside the allowed range {}", info.allowed()),
    )
}

/// "a number in 200 to 10000 N·s/m": the kind of value and, where the field has one, its range.
fn allowed_text(info: &FieldInfo, kind: &str) -> String {
    match info.kind {
        FieldKind::Number { .. } | FieldKind::Integer { .. } => format!("{kind} in {}", info.allowed()),
        _ => kind.to_string(),
    }
}

fn diff_pairs(prefix: &str, mine: &Value, base: &Value, out: &mut Vec<(String, String)>) {
    match (mine, base) {
        (Value::Object(m), Value::Object(b)) => {
            for (key, v) in m {
                let name = if prefix.is_empty() { key.clone() } else { format!("{prefix}.{key}") };
                diff_pairs(&name, v, b.get(key).unwrap_or(&Value::Null), out);
            }
        }
        _ if mine != base => {
            let text = match mine {
                Value::String(s) => s.clone(),
                // Rust's float Display is the shortest text that parses back to the same bits,
                // and writes 3600.0 as "3600", as a browser's String(x) does.
                Value::Number(n) if n.is_f64() => format!("{}", n.as_f64().unwrap_or(f64::NAN)),
                other => other.to_string(),
            };
            out.push((prefix.to_string(), text));
        }
        _ => {}
    }
}
