//! The rules between fields of the run spec: the one table from which validation
//! ([`RunSpec::validate`]), the schema's `x-rules` (and its conditions for a field whose other
//! fields are left at their defaults, see [`super::schema`]) and the page's field table all
//! derive. Each rule has its words ([`FieldRule::text`]); a spec that breaks it is refused with
//! a [`SpecError`] whose `rule` is the rule's id and whose message repeats those words.
//!
//! A single field's own type and range are not here: they are declared on the field
//! ([`super::field_table`]).

use serde::Serialize;
use serde_json::Value;

use super::spec_error::SpecError;
use super::{RunSpec, TimeStepRule};
use crate::params::{MotorParams, Slotting, TyreModel};

/// One rule between fields.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct FieldRule {
    /// Stable name: the error's `rule` and the `id` in the schema's `x-rules`.
    pub id: &'static str,
    /// Every field the rule reads, dotted; an error names the first of them the spec gave
    /// (the first of all when it gave none of them).
    pub fields: &'static [&'static str],
    /// The rule in words, as the schema states it and every error it raises repeats it.
    pub text: &'static str,
    /// What the spec has, in words, when it breaks the rule; `None` when it keeps it.
    #[serde(skip)]
    breach: fn(&RunSpec) -> Option<String>,
    /// What one of `fields` may be, the others as they are in the spec.
    #[serde(skip)]
    allowed: fn(&RunSpec, &str) -> String,
    /// Whether the schema may bound a field of this rule for the case where the rule's other
    /// fields are left at their defaults (see [`super::schema`]).
    #[serde(skip)]
    pub bounds_in_schema: bool,
}

/// A number as a message shows it: 12 significant digits, so that 0.5 − 0.1 reads 0.4 and not
/// 0.39999999999999997.
fn tidy(x: f64) -> f64 {
    format!("{x:.11e}").parse().unwrap_or(x)
}

fn gap_mm(spec: &RunSpec) -> f64 {
    spec.motor.air_gap_m * 1e3
}

/// Every rule, in the order validation checks them (after each field's own range).
pub const RULES: &[FieldRule] = &[
    FieldRule {
        id: "eccentricity-within-quarter-gap",
        fields: &["eccentricity_mm", "motor.air_gap_m"],
        text: "the static eccentricity is at most a quarter of the air gap: eccentricity_mm ≤ \
               motor.air_gap_m / 4 (in mm)",
        breach: |s| {
            (s.eccentricity_mm > 0.25 * gap_mm(s)).then(|| {
                format!("e₀ = {} mm exceeds a quarter of the {} mm air gap", s.eccentricity_mm, tidy(gap_mm(s)))
            })
        },
        allowed: |s, field| match field {
            "motor.air_gap_m" => {
                format!("at least 4 · eccentricity_mm = {} m", tidy(4.0 * s.eccentricity_mm * 1e-3))
            }
            _ => format!("0 to {} mm (a quarter of motor.air_gap_m = {} m)", tidy(0.25 * gap_mm(s)), s.motor.air_gap_m),
        },
        bounds_in_schema: true,
    },
    FieldRule {
        id: "eccentricities-within-quarter-gap",
        fields: &["dynamic_eccentricity_mm", "eccentricity_mm", "motor.air_gap_m"],
        text: "the static and the rotating eccentricity line up once per turn, so together they are at \
               most a quarter of the air gap: eccentricity_mm + dynamic_eccentricity_mm ≤ motor.air_gap_m / 4 (in mm)",
        breach: |s| {
            (s.eccentricity_mm + s.dynamic_eccentricity_mm > 0.25 * gap_mm(s)).then(|| {
                format!(
                    "e₀ + e_d = {} mm exceeds a quarter of the {} mm air gap",
                    tidy(s.eccentricity_mm + s.dynamic_eccentricity_mm),
                    tidy(gap_mm(s))
                )
            })
        },
        allowed: |s, field| {
            let quarter = tidy(0.25 * gap_mm(s));
            match field {
                "eccentricity_mm" => format!(
                    "0 to {} mm (a quarter of the air gap, {quarter} mm, less e_d = {} mm)",
                    tidy(0.25 * gap_mm(s) - s.dynamic_eccentricity_mm).max(0.0),
                    s.dynamic_eccentricity_mm
                ),
                "motor.air_gap_m" => format!(
                    "at least 4 · (eccentricity_mm + dynamic_eccentricity_mm) = {} m",
                    tidy(4.0 * (s.eccentricity_mm + s.dynamic_eccentricity_mm) * 1e-3)
                ),
                _ => format!(
                    "0 to {} mm (a quarter of the air gap, {quarter} mm, less e₀ = {} mm)",
                    tidy(0.25 * gap_mm(s) - s.eccentricity_mm).max(0.0),
                    s.eccentricity_mm
                ),
            }
        },
        bounds_in_schema: true,
    },
    FieldRule {
        id: "transient-ends-before-the-run",
        fields: &["transient_s", "duration_s"],
        text: "the start-up transient ends at least 0.5 s before the run does, so that the indices \
               average over 0.5 s or more: transient_s ≤ duration_s − 0.5 s",
        breach: |s| {
            (s.duration_s - s.transient_s < 0.5).then(|| {
                format!(
                    "transient_s = {} s and duration_s = {} s leave {} s for the indices",
                    s.transient_s,
                    s.duration_s,
                    tidy((s.duration_s - s.transient_s).max(0.0))
                )
            })
        },
        allowed: |s, field| match field {
            "duration_s" => format!("at least transient_s + 0.5 s = {} s", tidy(s.transient_s + 0.5)),
            _ => format!("0 to duration_s − 0.5 s = {} s", tidy(s.duration_s - 0.5)),
        },
        bounds_in_schema: true,
    },
    FieldRule {
        id: "fixed-step-divides-the-output-period",
        fields: &["output_rate_hz", "time_step_s", "time_step_rule"],
        text: "with time_step_rule = fixed, a recorded sample falls on a step: 1/(output_rate_hz · \
               time_step_s) is a whole number k ≥ 1 (the slip-limited rule makes its step so itself)",
        breach: |s| {
            let ratio = 1.0 / (s.output_rate_hz * s.time_step_s);
            (s.time_step_rule == TimeStepRule::Fixed && (ratio < 0.999 || (ratio - ratio.round()).abs() > 1e-6 * ratio))
                .then(|| {
                    format!(
                        "1/(output_rate_hz · time_step_s) = 1/({} Hz · {} s) = {} is not a whole number ≥ 1",
                        s.output_rate_hz,
                        s.time_step_s,
                        tidy(ratio)
                    )
                })
        },
        allowed: |s, field| match field {
            "time_step_s" => {
                format!("1/(k · output_rate_hz) for a whole k ≥ 1, e.g. {} s", tidy(1.0 / (10.0 * s.output_rate_hz)))
            }
            "time_step_rule" => "slip-limited, or fixed with a step that divides the output period".to_string(),
            _ => format!("1/(k · time_step_s) for a whole k ≥ 1, e.g. {} Hz", tidy(0.1 / s.time_step_s)),
        },
        bounds_in_schema: true,
    },
    FieldRule {
        id: "coil-pitch-within-the-slots",
        fields: &["motor.coil_pitch_slots", "motor.slots"],
        text: "a coil spans at most all the slots: motor.coil_pitch_slots ≤ motor.slots",
        breach: |s| {
            (s.motor.coil_pitch_slots > s.motor.slots).then(|| {
                format!(
                    "a pitch of {} slots exceeds the {} slots of the stator",
                    s.motor.coil_pitch_slots, s.motor.slots
                )
            })
        },
        allowed: |s, field| match field {
            "motor.slots" => format!("at least motor.coil_pitch_slots = {}", s.motor.coil_pitch_slots),
            _ => format!("1 to motor.slots ({})", s.motor.slots),
        },
        bounds_in_schema: true,
    },
    FieldRule {
        id: "winding-repeats-every-pole-pair",
        fields: &["motor.slots", "motor.pole_pairs", "motor.coil_pitch_slots"],
        text: "the winding repeats every pole pair (an integral-slot winding such as motor.slots = \
               6 · motor.pole_pairs · q): the real-time UMP model is exact only for windings whose field \
               harmonics are odd multiples of p, and the brute-force quadrature the others would need \
               costs ~10⁴× as much",
        breach: |s| {
            (!crate::params::winding::Winding::new(&s.motor).has_pole_symmetry()).then(|| {
                format!(
                    "{} slots with {} pole pairs and a pitch of {} slots give a fractional-slot winding",
                    s.motor.slots, s.motor.pole_pairs, s.motor.coil_pitch_slots
                )
            })
        },
        allowed: |s, field| match field {
            "motor.pole_pairs" => format!(
                "a pole-pair count for which {} slots make an integral-slot winding, e.g. {} for q = 1",
                s.motor.slots,
                s.motor.slots / 6
            ),
            "motor.coil_pitch_slots" => "a pitch with which the winding repeats every pole pair".to_string(),
            _ => format!(
                "a slot count whose winding repeats every pole pair, e.g. 6·p·q = {} for q = 1 (p = {})",
                6 * s.motor.pole_pairs,
                s.motor.pole_pairs
            ),
        },
        bounds_in_schema: true,
    },
    FieldRule {
        id: "slot-openings-fit",
        fields: &[
            "motor.slot_opening_m",
            "motor.slotting",
            "motor.slots",
            "motor.stator_outer_radius_m",
            "motor.air_gap_m",
            "motor.magnet_thickness_m",
            "motor.recoil_permeability",
        ],
        text: "with motor.slotting = slot-openings, each opening's permeance dip fits in a slot pitch \
               (1.6 · motor.slot_opening_m ≤ 2π · motor.stator_outer_radius_m / motor.slots) and keeps the \
               permeance at the slot centre non-negative (1 − 2β ≥ 0, β from Carter's coefficient on the \
               magnetic gap)",
        breach: |s| {
            (s.motor.slotting == Slotting::SlotOpenings && !slot_openings_fit(&s.motor)).then(|| {
                let pitch_mm =
                    2.0 * std::f64::consts::PI * s.motor.stator_outer_radius_m / f64::from(s.motor.slots.max(1)) * 1e3;
                format!(
                    "a slot opening of {} mm is too wide for the slot-opening permeance (slot pitch {pitch_mm:.2} mm, \
                     magnetic gap {:.2} mm)",
                    tidy(s.motor.slot_opening_m * 1e3),
                    s.motor.effective_gap_m() * 1e3
                )
            })
        },
        allowed: |s, field| match field {
            "motor.slot_opening_m" => {
                format!("0 to {:.6} m with motor.slotting = slot-openings", widest_slot_opening_m(&s.motor))
            }
            "motor.slotting" => format!(
                "smooth, or slot-openings with motor.slot_opening_m at most {:.6} m",
                widest_slot_opening_m(&s.motor)
            ),
            _ => format!("a value with which motor.slot_opening_m = {} m fits the rule", s.motor.slot_opening_m),
        },
        bounds_in_schema: true,
    },
    FieldRule {
        id: "slot-openings-need-whole-pole-pairs",
        fields: &["motor.slotting", "motor.slots", "motor.pole_pairs"],
        text: "with motor.slotting = slot-openings, motor.slots is a multiple of 2 · motor.pole_pairs: the \
               real-time UMP model needs the slot orders to be multiples of 2p",
        breach: |s| {
            (s.motor.slotting == Slotting::SlotOpenings && !s.motor.slots.is_multiple_of(2 * s.motor.pole_pairs))
                .then(|| format!("{} slots are not a multiple of 2p = {}", s.motor.slots, 2 * s.motor.pole_pairs))
        },
        allowed: |s, field| match field {
            "motor.slots" => format!("a multiple of 2p = {} with slot openings", 2 * s.motor.pole_pairs),
            "motor.pole_pairs" => format!("a p for which {} slots are a multiple of 2p", s.motor.slots),
            _ => format!("smooth, or motor.slots a multiple of 2p = {}", 2 * s.motor.pole_pairs),
        },
        bounds_in_schema: true,
    },
    FieldRule {
        id: "tread-ring-lighter-than-the-wheel",
        fields: &["vehicle.tread_ring_inertia_kg_m2", "motor.inertia_kg_m2", "vehicle.tyre_model"],
        text: "with vehicle.tyre_model = rigid-ring, the tread ring is part of the wheel: \
               vehicle.tread_ring_inertia_kg_m2 < motor.inertia_kg_m2",
        breach: |s| {
            (s.vehicle.tyre_model == TyreModel::RigidRing
                && s.vehicle.tread_ring_inertia_kg_m2 >= s.motor.inertia_kg_m2)
                .then(|| {
                    format!(
                        "a tread ring of {} kg·m² on a wheel of {} kg·m²",
                        s.vehicle.tread_ring_inertia_kg_m2, s.motor.inertia_kg_m2
                    )
                })
        },
        allowed: |s, field| match field {
            "motor.inertia_kg_m2" => {
                format!("more than vehicle.tread_ring_inertia_kg_m2 ({} kg·m²)", s.vehicle.tread_ring_inertia_kg_m2)
            }
            "vehicle.tyre_model" => "brush, or rigid-ring with a tread ring lighter than the wheel".to_string(),
            _ => format!("less than motor.inertia_kg_m2 ({} kg·m²)", s.motor.inertia_kg_m2),
        },
        bounds_in_schema: true,
    },
    FieldRule {
        id: "rigid-ring-step-resolves-the-ring",
        fields: &[
            "time_step_s",
            "time_step_rule",
            "speed_rpm",
            "vehicle.tyre_model",
            "vehicle.tread_ring_inertia_kg_m2",
            "vehicle.tread_stiffness_n_per_m2",
            "vehicle.contact_half_length_m",
            "vehicle.contact_length",
            "vehicle.rolling_radius_m",
            "vehicle.slip_min_speed_mps",
            "output_rate_hz",
        ],
        text: "with vehicle.tyre_model = rigid-ring, the RK4 step resolves the tread ring's coupling to the \
               road: step · λ ≤ 2 for λ = C_s r² / (J_ring v), the rate at which the ring's speed relaxes to \
               the road's (RK4 is stable on a real eigenvalue for λh < 2.78; time_step_rule = slip-limited \
               keeps this by itself)",
        breach: |s| {
            if s.vehicle.tyre_model != TyreModel::RigidRing {
                return None;
            }
            let rate = ring_rate_per_s(s);
            (s.effective_time_step_s() > 2.0 / rate * (1.0 + 1e-12)).then(|| {
                format!(
                    "the tread ring's coupling to the road relaxes at {rate:.0} 1/s at {} rpm, too fast for a step of {} s",
                    s.speed_rpm,
                    tidy(s.effective_time_step_s())
                )
            })
        },
        allowed: |s, field| match field {
            "time_step_s" => format!(
                "at most {:.3e} s with the rigid-ring tyre at {} rpm (or time_step_rule = slip-limited)",
                2.0 / ring_rate_per_s(s),
                s.speed_rpm
            ),
            "time_step_rule" => "slip-limited, or fixed with a step the ring's coupling allows".to_string(),
            _ => format!("a value for which time_step_s = {} s resolves the ring (see the rule)", s.time_step_s),
        },
        bounds_in_schema: true,
    },
];

/// The ring's relaxation rate λ = C_s r²/(J_ring v) (1/s): [`RunSpec::slip_rate_per_s`] for the
/// tread ring's inertia, without the vehicle's mass.
fn ring_rate_per_s(s: &RunSpec) -> f64 {
    s.slip_rate_per_s(s.vehicle.tread_ring_inertia_kg_m2, false)
}

/// With slotting on, the dip of each opening must fit in a slot pitch (1.6 b₀ ≤ t) and keep the
/// permeance non-negative at the slot centre (1 − 2β ≥ 0).
fn slot_openings_fit(motor: &MotorParams) -> bool {
    let lam = crate::model::slot_permeance::SlotPermeance::new(motor);
    lam.dip_fits() && lam.minimum() >= 0.0
}

/// The widest slot opening (m) both slot-opening rules allow for this motor: Carter's σ grows
/// with b₀/δ_eff, so bisect.
fn widest_slot_opening_m(motor: &MotorParams) -> f64 {
    let fits = |b0_m: f64| slot_openings_fit(&MotorParams { slot_opening_m: b0_m, ..motor.clone() });
    let (mut lo, mut hi) = (0.0, motor.slot_opening_m.max(1e-9));
    if fits(hi) {
        return hi;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if fits(mid) { lo = mid } else { hi = mid }
    }
    lo
}

impl FieldRule {
    /// Whether `spec` keeps the rule.
    pub fn holds(&self, spec: &RunSpec) -> bool {
        (self.breach)(spec).is_none()
    }

    /// The rule's error for `spec`, if it breaks it. `given` says which fields the spec's
    /// source named: the error names the first of the rule's fields it gave, and says which of
    /// the others were left at their defaults.
    pub fn check(&self, spec: &RunSpec, given: &dyn Fn(&str) -> bool) -> Result<(), SpecError> {
        let Some(breach) = (self.breach)(spec) else { return Ok(()) };
        let named = self.fields.iter().copied().find(|f| given(f)).unwrap_or(self.fields[0]);
        let mut message = format!("{breach}: {}", self.text);
        let gave_any = self.fields.iter().any(|f| given(f));
        let defaulted: Vec<&str> = self.fields.iter().copied().filter(|f| !given(f)).collect();
        if gave_any && !defaulted.is_empty() {
            // Only the fields whose value takes part in the breach are worth naming: those the
            // breach's words or the named field's allowed range mention.
            let allowed = (self.allowed)(spec, named);
            let relevant: Vec<&str> =
                defaulted.into_iter().filter(|f| breach.contains(*f) || allowed.contains(*f)).collect();
            if !relevant.is_empty() {
                message.push_str(&format!(
                    " ({} left at {} default{}: give {} too to change {})",
                    relevant.join(", "),
                    if relevant.len() == 1 { "its" } else { "their" },
                    if relevant.len() == 1 { "" } else { "s" },
                    if relevant.len() == 1 { "it" } else { "them" },
                    if relevant.len() == 1 { "it" } else { "them" },
                ));
            }
        }
        let value = serde_json::to_value(spec).ok().and_then(|v| lookup(&v, named).map(shown)).unwrap_or_default();
        Err(SpecError {
            rule: Some(self.id.to_string()),
            ..SpecError::invalid(named, value, (self.allowed)(spec, named), message)
        })
    }
}

/// The rule named `id`.
pub fn rule(id: &str) -> Option<&'static FieldRule> {
    RULES.iter().find(|r| r.id == id)
}

/// The first rule `spec` breaks, as its error (see [`FieldRule::check`]).
pub fn check_all(spec: &RunSpec, given: &dyn Fn(&str) -> bool) -> Result<(), SpecError> {
    RULES.iter().try_for_each(|r| r.check(spec, given))
}

fn lookup<'a>(root: &'a Value, dotted: &str) -> Option<&'a Value> {
    dotted.split('.').try_fold(root, |v, key| v.get(key))
}

/// A JSON value as an error shows it: a string without its quotes, a number in its shortest
/// form.
pub(super) fn shown(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Number(n) if n.is_f64() => format!("{}", n.as_f64().unwrap_or(f64::NAN)),
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::super::field_table::field;
    use super::*;

    #[test]
    fn every_rule_names_real_fields_and_the_defaults_keep_every_rule() {
        let spec = RunSpec::default();
        let mut ids = std::collections::HashSet::new();
        for r in RULES {
            assert!(ids.insert(r.id), "{} twice", r.id);
            for f in r.fields {
                assert!(field(f).is_some(), "{}: no field {f}", r.id);
            }
            assert!(r.holds(&spec), "{}", r.id);
            for v in 1..=super::super::SPEC_VERSION {
                assert!(r.holds(&super::super::versions::defaults_of(v).unwrap()), "{} at version {v}", r.id);
            }
        }
    }

    #[test]
    fn an_error_repeats_the_rule_and_names_the_field_given() {
        let spec = RunSpec { duration_s: 1.0, ..RunSpec::default() };
        let err = check_all(&spec, &|f| f == "duration_s").unwrap_err();
        let r = rule("transient-ends-before-the-run").unwrap();
        assert_eq!(err.rule.as_deref(), Some(r.id));
        assert_eq!((err.field.as_str(), err.value.as_str()), ("duration_s", "1"));
        assert_eq!(err.allowed, "at least transient_s + 0.5 s = 2.5 s");
        assert!(err.message.contains(r.text), "{}", err.message);
        assert!(err.message.contains("transient_s left at its default"), "{}", err.message);
        // Given nothing (a spec built in code), the rule's first field.
        let err = check_all(&spec, &|_| false).unwrap_err();
        assert_eq!((err.field.as_str(), err.value.as_str()), ("transient_s", "2"));
        assert_eq!(err.allowed, "0 to duration_s − 0.5 s = 0.5 s");
    }
}
