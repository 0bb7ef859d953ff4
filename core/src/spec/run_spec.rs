use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::SpecError;
use crate::params::{MotorParams, VehicleParams};

/// Which quarter-car model runs (the paper's comparison, spec §8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ModelVariant {
    /// Three masses; UMP from the instantaneous eccentricity is fed back.
    #[serde(rename = "hdd-as")]
    HddAs,
    /// Same three masses; UMP computed at the static e₀ and applied from outside.
    #[serde(rename = "traditional-3dof")]
    Traditional3Dof,
    /// Motor lumped into the unsprung mass; UMP at e₀ applied to it from outside.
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
}

/// ISO 8608 road class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum RoadClass {
    A,
    B,
    C,
    D,
    E,
    F,
    G,
    H,
}

impl RoadClass {
    pub const ALL: [RoadClass; 8] = [Self::A, Self::B, Self::C, Self::D, Self::E, Self::F, Self::G, Self::H];
    /// Class index, 0 for A.
    pub fn index(self) -> usize {
        self as usize
    }
    pub fn letter(self) -> char {
        (b'A' + self as u8) as char
    }
}

/// How the random road is generated (spec §6.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RoadGenerator {
    /// First-order filtered white noise, generated along distance.
    FilteredNoise,
    /// Sum of cosines with random phases over the ISO band.
    Harmonic,
    /// A perfectly flat road (q ≡ 0): isolates the motor's own excitation.
    Flat,
}

/// Longitudinal dynamics of the vehicle (spec §5.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LongitudinalModel {
    /// Vehicle speed held at the reference (bench drum); mean slip ≈ 0.
    PrescribedSpeed,
    /// The quarter vehicle has its own longitudinal degree of freedom,
    /// (m_s + m_st + m_r) v̇ = F_x − ½ ρ C_dA v²/4, so the tyre carries the drag and F_x has a mean.
    VehicleDof,
}

/// One run, completely described. Every field has a unit in its name and a default; see
/// [`RunSpec::validate`] for the ranges and `docs/parameters.md` for the sources.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunSpec {
    /// Model variant.
    pub model: ModelVariant,
    /// Commanded motor (= wheel) speed n (rpm); the vehicle speed is v = π n r / 30.
    pub speed_rpm: f64,
    /// Suspension damping c (N·s/m).
    pub damping_ns_per_m: f64,
    /// Static (assembly) eccentricity e₀ of the stator in the rotor (mm).
    pub eccentricity_mm: f64,
    /// ISO 8608 road class.
    pub road_class: RoadClass,
    /// Road generator.
    pub road_generator: RoadGenerator,
    /// Lower cut-off spatial frequency of the road n₀₀ (cycles/m).
    pub road_cutoff_cycles_per_m: f64,
    /// Random seed of the road.
    pub seed: u64,
    /// Simulated time (s).
    pub duration_s: f64,
    /// Start-up transient dropped from the indices and spectra (s).
    pub transient_s: f64,
    /// Fixed integration step of the RK4 solver (s).
    pub time_step_s: f64,
    /// Rate of the recorded time histories (Hz); must divide 1/time_step_s.
    pub output_rate_hz: f64,
    /// Longitudinal dynamics.
    pub longitudinal: LongitudinalModel,
    /// Quarter-car, air-spring and tyre parameters.
    pub vehicle: VehicleParams,
    /// Hub-motor parameters.
    pub motor: MotorParams,
}

impl Default for RunSpec {
    fn default() -> Self {
        Self {
            model: ModelVariant::HddAs,
            speed_rpm: 500.0,
            damping_ns_per_m: 2300.0,
            eccentricity_mm: 0.1,
            road_class: RoadClass::B,
            road_generator: RoadGenerator::FilteredNoise,
            road_cutoff_cycles_per_m: 0.011,
            seed: 1,
            duration_s: 10.0,
            transient_s: 2.0,
            time_step_s: 2.0e-4,
            output_rate_hz: 1000.0,
            longitudinal: LongitudinalModel::PrescribedSpeed,
            vehicle: VehicleParams::default(),
            motor: MotorParams::default(),
        }
    }
}

/// The largest seed that survives a round trip through a JavaScript number (2^53 − 1).
pub const MAX_SEED: u64 = (1 << 53) - 1;

/// Range of a numeric field: (dotted name, min, max, unit, description).
type NumericRange = (&'static str, f64, f64, &'static str, &'static str);

/// Ranges of the top-level numeric fields. `eccentricity_mm` is further limited to a quarter
/// of the air gap (see [`RunSpec::validate`]).
const TOP_RANGES: &[NumericRange] = &[
    ("speed_rpm", 50.0, 1000.0, "rpm", "motor speed"),
    ("damping_ns_per_m", 200.0, 10_000.0, "N·s/m", "suspension damping"),
    ("eccentricity_mm", 0.0, 0.5, "mm", "static eccentricity e₀ (at most a quarter of the air gap)"),
    ("road_cutoff_cycles_per_m", 0.001, 0.1, "cycles/m", "lower cut-off of the road spectrum"),
    ("duration_s", 0.5, 120.0, "s", "simulated time"),
    ("transient_s", 0.0, 30.0, "s", "start-up transient excluded from the indices"),
    ("time_step_s", 1.0e-6, 5.0e-4, "s", "RK4 step"),
    ("output_rate_hz", 10.0, 20_000.0, "Hz", "rate of the recorded time histories"),
];

/// Ranges of the nested physical parameters: broad, physically sensible bounds.
const PARAM_RANGES: &[NumericRange] = &[
    ("vehicle.sprung_mass_kg", 50.0, 2000.0, "kg", "sprung mass"),
    ("vehicle.stator_mass_kg", 1.0, 500.0, "kg", "stator + axle mass"),
    ("vehicle.rotor_mass_kg", 1.0, 500.0, "kg", "rotor + wheel mass"),
    ("vehicle.bearing_stiffness_n_per_m", 1.0e4, 1.0e10, "N/m", "bearing stiffness"),
    ("vehicle.tire_stiffness_n_per_m", 1.0e4, 1.0e7, "N/m", "tyre stiffness"),
    ("vehicle.tire_damping_ns_per_m", 0.0, 1.0e4, "N·s/m", "tyre damping"),
    ("vehicle.air_spring_area_m2", 1.0e-3, 0.2, "m²", "air-spring effective area"),
    ("vehicle.air_spring_volume_m3", 1.0e-4, 0.1, "m³", "air-spring volume"),
    ("vehicle.air_spring_volume_rate_m2", 0.0, 0.2, "m²", "active-volume rate β"),
    ("vehicle.air_spring_area_rate_m", -0.2, 0.2, "m", "active-area rate α"),
    ("vehicle.atmospheric_pressure_pa", 5.0e4, 1.2e5, "Pa", "atmospheric pressure"),
    ("vehicle.polytropic_exponent", 1.0, 1.67, "", "polytropic exponent"),
    ("vehicle.rolling_radius_m", 0.1, 1.0, "m", "rolling radius"),
    ("vehicle.rolling_resistance_coeff", 0.0, 0.1, "", "rolling-resistance coefficient"),
    ("vehicle.friction_coeff", 0.05, 2.0, "", "friction coefficient"),
    ("vehicle.tread_stiffness_n_per_m2", 1.0e5, 1.0e9, "N/m²", "tread stiffness"),
    ("vehicle.contact_half_length_m", 0.005, 0.3, "m", "half contact length"),
    ("vehicle.slip_min_speed_mps", 0.01, 5.0, "m/s", "slip regularisation speed"),
    ("vehicle.gravity_mps2", 9.0, 10.5, "m/s²", "gravity"),
    ("vehicle.drag_area_m2", 0.0, 5.0, "m²", "drag area C_d·A of the whole vehicle"),
    ("vehicle.air_density_kg_per_m3", 0.5, 1.5, "kg/m³", "air density"),
    ("motor.dc_link_voltage_v", 5.0, 1000.0, "V", "DC-link voltage"),
    ("motor.stator_outer_radius_m", 0.02, 1.0, "m", "stator outer radius"),
    ("motor.air_gap_m", 2.0e-4, 0.02, "m", "air gap"),
    ("motor.magnet_thickness_m", 5.0e-4, 0.05, "m", "magnet thickness"),
    ("motor.stack_length_m", 0.005, 0.5, "m", "stack length"),
    ("motor.remanence_t", 0.1, 1.6, "T", "remanence"),
    ("motor.recoil_permeability", 1.0, 1.5, "", "recoil permeability"),
    ("motor.pole_arc_ratio", 0.3, 1.0, "", "pole-arc ratio"),
    ("motor.slot_opening_m", 0.0, 0.02, "m", "slot opening"),
    ("motor.phase_resistance_ohm", 1.0e-4, 10.0, "Ω", "phase resistance"),
    ("motor.inductance_h", 1.0e-6, 0.1, "H", "phase inductance L − M"),
    ("motor.emf_constant_v_s_per_rad", 0.01, 10.0, "V·s/rad", "EMF constant"),
    ("motor.inertia_kg_m2", 0.01, 50.0, "kg·m²", "inertia"),
    ("motor.friction_n_m_s_per_rad", 0.0, 10.0, "N·m·s/rad", "viscous friction"),
    ("motor.speed_kp_v_s_per_rad", 0.0, 1000.0, "V·s/rad", "speed-loop K_p"),
    ("motor.speed_ki_v_per_rad", 0.0, 1.0e4, "V/rad", "speed-loop K_i"),
    ("motor.commutation_offset_deg", -360.0, 360.0, "deg", "commutation offset"),
];

/// Integer fields: (dotted name, min, max, description).
const INTEGER_RANGES: &[(&str, u64, u64, &str)] = &[
    ("seed", 0, MAX_SEED, "road seed"),
    ("motor.pole_pairs", 2, 32, "pole pairs"),
    ("motor.slots", 3, 240, "slots"),
    ("motor.turns_per_coil", 1, 1000, "turns per coil"),
    ("motor.parallel_branches", 1, 32, "parallel branches"),
    ("motor.coil_pitch_slots", 1, 60, "coil pitch (slots)"),
    ("motor.field_harmonics", 1, 201, "highest odd field harmonic"),
];

/// Largest JSON request the parsers accept (bytes).
pub const MAX_SPEC_BYTES: usize = 64 * 1024;

impl RunSpec {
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

    /// Solver steps between two recorded samples.
    pub fn steps_per_output(&self) -> usize {
        (1.0 / (self.output_rate_hz * self.time_step_s)).round().max(1.0) as usize
    }

    /// Number of recorded samples of the run (one every `steps_per_output` steps from t = 0).
    pub fn total_samples(&self) -> usize {
        self.total_steps().div_ceil(self.steps_per_output())
    }

    /// Number of solver steps of the run.
    pub fn total_steps(&self) -> usize {
        (self.duration_s / self.time_step_s).round() as usize
    }

    /// Parses a JSON run spec. Missing fields take their defaults; unknown fields, wrong
    /// types and out-of-range values are refused with the field named.
    pub fn from_json_str(text: &str) -> Result<Self, SpecError> {
        if text.len() > MAX_SPEC_BYTES {
            return Err(SpecError::invalid(
                "(request)",
                format!("{} bytes", text.len()),
                format!("at most {MAX_SPEC_BYTES} bytes"),
                "the run spec is too large",
            ));
        }
        let de = &mut serde_json::Deserializer::from_str(text);
        let spec: RunSpec = serde_path_to_error::deserialize(de).map_err(path_error)?;
        spec.validate()?;
        Ok(spec)
    }

    /// Parses a spec from a JSON value (for example one field of a websocket message).
    pub fn from_json_value(value: Value) -> Result<Self, SpecError> {
        let spec: RunSpec = serde_path_to_error::deserialize(value).map_err(path_error)?;
        spec.validate()?;
        Ok(spec)
    }

    /// Builds a spec from `name=value` pairs (query strings, share links, CLI flags). Names
    /// are the dotted field paths of the JSON form; values are text and typed by the field.
    pub fn from_pairs<'a>(pairs: impl IntoIterator<Item = (&'a str, &'a str)>) -> Result<Self, SpecError> {
        let mut root = serde_json::to_value(RunSpec::default()).expect("default spec serialises");
        for (name, raw) in pairs {
            let slot = lookup_mut(&mut root, name).ok_or_else(|| {
                SpecError::invalid(name, raw, "a field of the run spec", format!("unknown field `{name}`"))
            })?;
            *slot = typed_value(name, raw, slot)?;
        }
        Self::from_json_value(root)
    }

    /// The fields that differ from the defaults, as dotted `name=value` pairs in declaration
    /// order: the canonical content of a share link.
    pub fn to_pairs_diff(&self) -> Vec<(String, String)> {
        let mine = serde_json::to_value(self).expect("spec serialises");
        let base = serde_json::to_value(RunSpec::default()).expect("default spec serialises");
        let mut out = Vec::new();
        diff_pairs("", &mine, &base, &mut out);
        out
    }

    /// Checks every field against its range; the first violation is returned.
    pub fn validate(&self) -> Result<(), SpecError> {
        let value = serde_json::to_value(self).expect("spec serialises");
        for &(name, min, max, unit, _) in TOP_RANGES.iter().chain(PARAM_RANGES) {
            // A non-finite number serialises to null, and so is reported here as NaN.
            let v = lookup(&value, name).and_then(Value::as_f64).unwrap_or(f64::NAN);
            if !(v >= min && v <= max) {
                return Err(SpecError::out_of_range(name, v, min, max, unit));
            }
        }
        for &(name, min, max, _) in INTEGER_RANGES {
            let v = lookup(&value, name).and_then(Value::as_u64).unwrap_or(u64::MAX);
            if !(min..=max).contains(&v) {
                return Err(SpecError::invalid(
                    name,
                    v.to_string(),
                    format!("{min} ..= {max}"),
                    format!("{v} is outside the allowed range {min} ..= {max}"),
                ));
            }
        }
        let gap_mm = self.motor.air_gap_m * 1e3;
        if self.eccentricity_mm > 0.25 * gap_mm {
            return Err(SpecError::out_of_range("eccentricity_mm", self.eccentricity_mm, 0.0, 0.25 * gap_mm, "mm"));
        }
        if self.transient_s >= self.duration_s {
            return Err(SpecError::invalid(
                "transient_s",
                format!("{}", self.transient_s),
                format!("0 ..< duration_s ({} s)", self.duration_s),
                "the transient window must be shorter than the run",
            ));
        }
        if self.duration_s - self.transient_s < 0.5 {
            return Err(SpecError::invalid(
                "transient_s",
                format!("{}", self.transient_s),
                format!("at most duration_s − 0.5 = {} s", self.duration_s - 0.5),
                "at least 0.5 s must remain after the transient for the indices",
            ));
        }
        let ratio = 1.0 / (self.output_rate_hz * self.time_step_s);
        if ratio < 0.999 || (ratio - ratio.round()).abs() > 1e-6 * ratio {
            return Err(SpecError::invalid(
                "output_rate_hz",
                format!("{}", self.output_rate_hz),
                format!("1/(k · time_step_s) for a whole k ≥ 1, e.g. {} Hz", 0.1 / self.time_step_s),
                "the output rate must be a whole fraction of the solver rate",
            ));
        }
        // The real-time UMP evaluation is exact for windings whose field harmonics are odd
        // multiples of p; for others only the brute-force quadrature would do, at ~10⁴× the cost
        // (minutes per run), which the dashboard cannot offer.
        if !crate::model::winding::Winding::new(&self.motor).has_pole_symmetry() {
            return Err(SpecError::invalid(
                "motor.slots",
                self.motor.slots.to_string(),
                format!(
                    "a slot count whose winding repeats every pole pair, e.g. 6·p·q = {} for q = 1 (p = {})",
                    6 * self.motor.pole_pairs,
                    self.motor.pole_pairs
                ),
                format!(
                    "{} slots with {} pole pairs and a pitch of {} slots give a fractional-slot winding, \
                     which the real-time UMP model does not support",
                    self.motor.slots, self.motor.pole_pairs, self.motor.coil_pitch_slots
                ),
            ));
        }
        if self.motor.coil_pitch_slots > self.motor.slots {
            return Err(SpecError::invalid(
                "motor.coil_pitch_slots",
                self.motor.coil_pitch_slots.to_string(),
                format!("1 ..= motor.slots ({})", self.motor.slots),
                "the coil pitch cannot exceed the number of slots",
            ));
        }
        Ok(())
    }

    /// Defaults, ranges, units and choices of every field, as JSON (for UIs and scripts).
    pub fn schema() -> Value {
        let defaults = serde_json::to_value(RunSpec::default()).expect("default spec serialises");
        let mut fields = Vec::new();
        for &(name, min, max, unit, about) in TOP_RANGES.iter().chain(PARAM_RANGES) {
            fields.push(serde_json::json!({
                "name": name, "type": "number", "min": min, "max": max, "unit": unit,
                "description": about, "default": lookup(&defaults, name),
            }));
        }
        for &(name, min, max, about) in INTEGER_RANGES {
            fields.push(serde_json::json!({
                "name": name, "type": "integer", "min": min, "max": max, "unit": "",
                "description": about, "default": lookup(&defaults, name),
            }));
        }
        let choice = |name: &str, about: &str, options: Vec<&str>| {
            serde_json::json!({ "name": name, "type": "choice", "options": options,
                "description": about, "default": lookup(&defaults, name) })
        };
        fields.push(choice("model", "model variant", ModelVariant::ALL.iter().map(|m| m.name()).collect()));
        fields.push(choice("road_class", "ISO 8608 road class", vec!["A", "B", "C", "D", "E", "F", "G", "H"]));
        fields.push(choice("road_generator", "road generator", vec!["filtered-noise", "harmonic", "flat"]));
        fields.push(choice("longitudinal", "longitudinal dynamics", vec!["prescribed-speed", "vehicle-dof"]));
        fields.push(choice("motor.inverter", "inverter model", vec!["three-phase", "two-phase"]));
        serde_json::json!({ "defaults": defaults, "fields": fields })
    }
}

fn path_error(err: serde_path_to_error::Error<serde_json::Error>) -> SpecError {
    let field = err.path().to_string();
    let inner = err.into_inner();
    let field = if field == "." || field.is_empty() { "(spec)".to_string() } else { field };
    let text = inner.to_string();
    // serde_json appends " at line L column C"; the field name says more.
    let message = match text.find(" at line ") {
        Some(i) => text[..i].to_string(),
        None => text,
    };
    SpecError::invalid(&field, "", "see the field's type in the schema", message)
}

fn lookup<'a>(root: &'a Value, dotted: &str) -> Option<&'a Value> {
    dotted.split('.').try_fold(root, |v, key| v.get(key))
}

fn lookup_mut<'a>(root: &'a mut Value, dotted: &str) -> Option<&'a mut Value> {
    let mut v = root;
    for key in dotted.split('.') {
        v = v.as_object_mut()?.get_mut(key)?;
    }
    // Whole sub-objects cannot be set from one text value.
    if v.is_object() { None } else { Some(v) }
}

fn typed_value(name: &str, raw: &str, current: &Value) -> Result<Value, SpecError> {
    let raw = raw.trim();
    match current {
        Value::Number(n) if n.is_u64() => raw.parse::<u64>().map(Value::from).map_err(|_| {
            SpecError::invalid(
                name,
                raw,
                allowed_text(name, "a whole number"),
                format!("`{raw}` is not a whole number"),
            )
        }),
        Value::Number(_) => {
            let v: f64 = raw.parse().map_err(|_| {
                SpecError::invalid(name, raw, allowed_text(name, "a number"), format!("`{raw}` is not a number"))
            })?;
            serde_json::Number::from_f64(v).map(Value::Number).ok_or_else(|| {
                SpecError::invalid(
                    name,
                    raw,
                    allowed_text(name, "a finite number"),
                    format!("`{raw}` is not a finite number"),
                )
            })
        }
        Value::Bool(_) => match raw {
            "true" | "1" => Ok(Value::Bool(true)),
            "false" | "0" => Ok(Value::Bool(false)),
            _ => Err(SpecError::invalid(name, raw, "true or false", format!("`{raw}` is not true or false"))),
        },
        _ => Ok(Value::String(raw.to_string())),
    }
}

/// "a number in 200 ..= 10000 N·s/m": the kind of value and, where the field has one, its range.
fn allowed_text(name: &str, kind: &str) -> String {
    if let Some(&(_, min, max, unit, _)) = TOP_RANGES.iter().chain(PARAM_RANGES).find(|r| r.0 == name) {
        let unit = if unit.is_empty() { String::new() } else { format!(" {unit}") };
        return format!("{kind} in {min} ..= {max}{unit}");
    }
    if let Some(&(_, min, max, _)) = INTEGER_RANGES.iter().find(|r| r.0 == name) {
        return format!("{kind} in {min} ..= {max}");
    }
    kind.to_string()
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
