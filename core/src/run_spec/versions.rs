//! Versions of the run spec. A share link names the version whose defaults its pairs were
//! written against (`v=1`), so a link keeps meaning the same run after a default changes:
//! every published version's defaults are frozen in a checked-in file
//! (`core/spec-versions/v<N>.json`, the full default spec as it was published), and a link of
//! version N is read over version N's defaults.
//!
//! Changing a default therefore means: bump [`SPEC_VERSION`], freeze the new defaults as the
//! next file and list it in [`PUBLISHED`]. A field added later must default to the behaviour
//! the older versions had, because their files do not name it: it is listed in
//! [`ADDED_FIELDS`] with that value, which [`defaults_of`] puts into the older files (serde's
//! `default` would give today's default instead). A field removed or renamed needs a migration
//! here too. The test `the_current_version_is_frozen` fails until this is done.
//!
//! Version 2 added the road's start-up ramp (`startup_ramp_s`, 1 s; version 1 had none, 0 s)
//! and tyre enveloping (`road_enveloping`, default `none` as in version 1). Version 3 lengthened
//! the RK4 step (`time_step_s`) from 2·10⁻⁴ s to 1/3000 s, inside the accuracy the convergence
//! test proves (`docs/parameters.md`), for 30 % faster runs. Version 4 finds the end of a
//! free-wheeling interval from a quadratic first trial (`current_zero_search`, `quadratic`;
//! versions 1–3 ran four regula-falsi trials, `four-secant-trials`): one trial instead of four,
//! 14 % fewer right-hand sides at 700 rpm, the same indices to 0.001 %; it also added the
//! mechanisms tried against the paper's findings (`docs/paper-comparison.md`) as fields whose
//! defaults keep version 3's behaviour: `motor.slotting`, `dynamic_eccentricity_mm`,
//! `vehicle.contact_length`, `vehicle.tyre_model` and the tread ring's constants. Version 5
//! takes the indices as time averages of the RK4 dense output (`index_averaging`,
//! `dense-output-gauss`; versions 1–4 sampled the step starts, `step-samples`), reads each
//! free-wheel end from the same dense output (`current_zero_search`, `dense-output`) and
//! lengthens the step to 1 ms under a rule that shortens it where the tyre's slip relaxes
//! fast (`time_step_s` 1 ms, `time_step_rule`, `slip-limited`; versions 1–4: `fixed`): every
//! index within 0.23 % of a 25 µs step at 50–1000 rpm, a 700 rpm run in about 0.6 of the time.
//! Version 6 locates rotor–stator contact inside the step, at the root of the step's dense
//! output where |e| reaches the gap (`contact_search`, `dense-output`; versions 1–5 stopped at
//! the first step start in contact, `step-start`): a run that ends in contact reports the
//! instant and |e| = g instead of the next step's start and up to 2.17 mm for a 2 mm gap; every
//! run that does not touch computes what version 5 computed, bit for bit.

use serde_json::Value;

use super::{RunSpec, SpecError};

/// The version this build writes into every share link.
#[cfg(not(feature = "altered-defaults"))]
pub const SPEC_VERSION: u32 = 6;
/// A test build whose defaults differ from version 6 (feature `altered-defaults`).
#[cfg(feature = "altered-defaults")]
pub const SPEC_VERSION: u32 = 7;

/// Query-string name of the version in a share link.
pub const VERSION_PARAM: &str = "v";

/// Every published version and its frozen defaults (JSON of the full spec), oldest first.
pub const PUBLISHED: &[(u32, &str)] = &[
    (1, include_str!("../../spec-versions/v1.json")),
    (2, include_str!("../../spec-versions/v2.json")),
    (3, include_str!("../../spec-versions/v3.json")),
    (4, include_str!("../../spec-versions/v4.json")),
    (5, include_str!("../../spec-versions/v5.json")),
    (6, include_str!("../../spec-versions/v6.json")),
];

/// Fields added after version 1: (the first version that has it, its dotted name, the value
/// that gives the behaviour of every version before). The frozen files of those versions do
/// not name the field; [`defaults_of`] fills it in with this value.
pub fn added_fields() -> Vec<(u32, &'static str, Value)> {
    vec![
        (2, "road_enveloping", Value::from("none")),
        (2, "startup_ramp_s", Value::from(0.0)),
        (4, "current_zero_search", Value::from("four-secant-trials")),
        (4, "motor.slotting", Value::from("smooth")),
        (4, "dynamic_eccentricity_mm", Value::from(0.0)),
        (4, "vehicle.contact_length", Value::from("fixed")),
        (4, "vehicle.tyre_model", Value::from("brush")),
        // Used only with the rigid-ring tyre, which versions 1–3 did not have: today's values.
        (4, "vehicle.tread_ring_inertia_kg_m2", Value::from(crate::params::DEFAULT_TREAD_RING_INERTIA_KG_M2)),
        (
            4,
            "vehicle.tread_ring_stiffness_n_m_per_rad",
            Value::from(crate::params::DEFAULT_TREAD_RING_STIFFNESS_N_M_PER_RAD),
        ),
        (
            4,
            "vehicle.tread_ring_damping_n_m_s_per_rad",
            Value::from(crate::params::DEFAULT_TREAD_RING_DAMPING_N_M_S_PER_RAD),
        ),
        (5, "time_step_rule", Value::from("fixed")),
        (5, "index_averaging", Value::from("step-samples")),
        (6, "contact_search", Value::from("step-start")),
    ]
}

/// The defaults links of `version` were written against, if the version is known.
pub fn defaults_of(version: u32) -> Option<RunSpec> {
    if version == SPEC_VERSION {
        return Some(RunSpec::default());
    }
    let (_, text) = PUBLISHED.iter().find(|(v, _)| *v == version)?;
    // The files are checked in and parsed by a test; a failure here is a build defect.
    let fail = |e: &dyn std::fmt::Display| -> ! { panic!("core/spec-versions/v{version}.json: {e}") };
    let mut value: Value = serde_json::from_str(text).unwrap_or_else(|e| fail(&e));
    let Value::Object(map) = &mut value else { fail(&"not a JSON object") };
    for (since, name, old) in added_fields() {
        if version < since {
            // A dotted name is a field of a sub-object (`vehicle.contact_length`); a frozen file
            // that already names the field is a defect.
            let (parents, leaf) = match name.rsplit_once('.') {
                Some((parents, leaf)) => (Some(parents), leaf),
                None => (None, name),
            };
            let mut slot = &mut *map;
            for key in parents.into_iter().flat_map(|p| p.split('.')) {
                match slot.get_mut(key) {
                    Some(Value::Object(inner)) => slot = inner,
                    _ => fail(&format!("has no object `{key}` for `{name}`")),
                }
            }
            if slot.insert(leaf.to_string(), old).is_some() {
                fail(&format!("names `{name}`, which version {since} added"));
            }
        }
    }
    Some(serde_json::from_value(value).unwrap_or_else(|e| fail(&e)))
}

/// Every version a link may name: the published ones and this build's.
pub fn known_versions() -> Vec<u32> {
    let mut out: Vec<u32> = PUBLISHED.iter().map(|(v, _)| *v).collect();
    if !out.contains(&SPEC_VERSION) {
        out.push(SPEC_VERSION);
    }
    out
}

/// The version named by a link's `v` value; `None` (no `v`) is version 1, the version of
/// every link written before links carried one.
pub fn parse_version(raw: Option<&str>) -> Result<u32, SpecError> {
    let Some(raw) = raw else { return Ok(1) };
    let known = known_versions();
    let list = known.iter().map(u32::to_string).collect::<Vec<_>>().join(", ");
    match raw.trim().parse::<u32>() {
        Ok(v) if known.contains(&v) => Ok(v),
        Ok(v) if v > SPEC_VERSION => Err(SpecError::invalid(
            VERSION_PARAM,
            raw,
            format!("a version this server knows: {list}"),
            format!("the link was made by a newer version of HDD-AS Lab (run-spec version {v}; this one knows {list})"),
        )),
        _ => Err(SpecError::invalid(
            VERSION_PARAM,
            raw,
            format!("a version this server knows: {list}"),
            format!("`{raw}` is not a run-spec version this server knows ({list})"),
        )),
    }
}
