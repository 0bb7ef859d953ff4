//! Versions of the run spec, as one table: [`VERSIONS`]. A share link names the version whose
//! defaults its pairs were written against (`v=1`), so a link keeps meaning the same run after a
//! default changes. What each version changed and why is in the table and, generated from it,
//! in `docs/spec-versions.md`.
//!
//! Each version's defaults are frozen as published in `core/spec-versions/v<N>.json`: the
//! complete default spec of that version, every field it had named. A later version that adds a
//! field comes with a migration ([`Version::migrate`]): one small function that turns a complete
//! spec of the version before into the complete spec of the new version that describes the same
//! run (the new field at the value that gives the old behaviour). Reading an old link is then
//! "migrate, then read": the frozen defaults of the link's version are migrated up to this
//! version ([`defaults_in`]) and the link's pairs are read over them.
//!
//! Adding a version therefore touches three things: an entry at the end of [`VERSIONS`] (with its
//! frozen file), its migration, and its golden runs (`core/tests/golden.rs`). The tests in
//! `core/tests/spec_versions.rs` check the table against the frozen files, the migrations, the
//! defaults in the code and the golden runs, and fail until all agree.

use serde_json::{Map, Value};

use super::{RunSpec, SpecError};

/// A complete run spec as JSON: one object, groups nested as the spec nests them.
pub type SpecJson = Map<String, Value>;

/// One published run-spec version: a row of [`VERSIONS`].
#[derive(Debug, Clone, Copy)]
pub struct Version {
    /// The number a link names (`v=N`).
    pub number: u32,
    /// The day it was published (ISO 8601).
    pub date: &'static str,
    /// What changed against the version before, in a sentence or two.
    pub changed: &'static str,
    /// Why.
    pub why: &'static str,
    /// The dotted names of the fields whose default this version changed. The fields it added
    /// are not listed: the migration gives their earlier value.
    pub changed_defaults: &'static [&'static str],
    /// The version's defaults as published: the complete default spec of this version (JSON).
    pub frozen: &'static str,
    /// Turns a complete spec of the version before into the complete spec of this version that
    /// describes the same run. Version 1 has none before it and migrates nothing.
    pub migrate: fn(&mut SpecJson),
}

/// Every published version, oldest first; the last is this build's ([`SPEC_VERSION`]), whose
/// frozen file is [`RunSpec::default()`].
pub const VERSIONS: &[Version] = &[
    Version {
        number: 1,
        date: "2026-12-16",
        changed: "The first versioned defaults: the paper's quarter car, air spring, tyre and hub motor \
                  (`docs/parameters.md`), integrated with a fixed RK4 step of 2·10⁻⁴ s. Every link \
                  written before links named a version (no `v`) is version 1.",
        why: "A share link has to mean the same run after a default changes, so the defaults links \
              were written against were frozen.",
        changed_defaults: &[],
        frozen: include_str!("../../spec-versions/v1.json"),
        migrate: first_version,
    },
    Version {
        number: 2,
        date: "2026-12-16",
        changed: "Added the road's start-up ramp (`startup_ramp_s`, 1 s; version 1 had none, 0 s) and \
                  tyre enveloping (`road_enveloping`, `none` by default, as in version 1).",
        why: "A run started with the whole road under a car at rest; fading the road in (C¹ \
              smoothstep) starts it settled. Enveloping lets a rough road be seen through the tyre's \
              contact patch (`docs/model/road-and-spectra.md`).",
        changed_defaults: &["startup_ramp_s"],
        frozen: include_str!("../../spec-versions/v2.json"),
        migrate: v1_to_v2,
    },
    Version {
        number: 3,
        date: "2026-12-18",
        changed: "The RK4 step (`time_step_s`) from 2·10⁻⁴ s to 1/3000 s.",
        why: "30 % faster runs, inside the accuracy the convergence test proves (every default index \
              within 0.16 % of a 25 µs step, `docs/parameters.md`).",
        changed_defaults: &["time_step_s"],
        frozen: include_str!("../../spec-versions/v3.json"),
        migrate: v2_to_v3,
    },
    Version {
        number: 4,
        date: "2026-12-18",
        changed: "The end of a free-wheeling interval is found from a quadratic first trial \
                  (`current_zero_search` `quadratic`; versions 1–3 ran four regula-falsi trials, \
                  `four-secant-trials`). Added the mechanisms tried against the paper's findings as \
                  fields whose values keep version 3's behaviour: `motor.slotting`, \
                  `dynamic_eccentricity_mm`, `vehicle.contact_length`, `vehicle.tyre_model` and the \
                  tread ring's constants.",
        why: "One trial instead of four: 14 % fewer right-hand sides at 700 rpm, the same indices to \
              0.001 %. The mechanisms, as options, let the paper's findings be tried one by one \
              (`docs/paper-comparison.md`).",
        changed_defaults: &["current_zero_search"],
        frozen: include_str!("../../spec-versions/v4.json"),
        migrate: v3_to_v4,
    },
    Version {
        number: 5,
        date: "2026-12-18",
        changed: "The indices are time averages of the RK4 dense output (`index_averaging` \
                  `dense-output-gauss`; versions 1–4 sampled the step starts, `step-samples`), each \
                  free-wheel end is read from the same dense output (`current_zero_search` \
                  `dense-output`), and the step is 1 ms under a rule that shortens it where the \
                  tyre's slip relaxes fast (`time_step_s` 1 ms, `time_step_rule` `slip-limited`; \
                  versions 1–4: `fixed`).",
        why: "Every default index within 0.23 % of a 25 µs step at 50–1000 rpm, and a 700 rpm run in \
              about 0.6 of version 4's time.",
        changed_defaults: &["time_step_s", "time_step_rule", "current_zero_search", "index_averaging"],
        frozen: include_str!("../../spec-versions/v5.json"),
        migrate: v4_to_v5,
    },
    Version {
        number: 6,
        date: "2026-12-25",
        changed: "Rotor–stator contact is located inside the step, at the root of the step's dense \
                  output where |e| reaches the gap (`contact_search` `dense-output`; versions 1–5 \
                  stopped at the first step start in contact, `step-start`).",
        why: "A run that ends in contact reports the instant and |e| = g, instead of the next step's \
              start and up to 2.17 mm for a 2 mm gap; every run that does not touch computes what \
              version 5 computed, bit for bit.",
        changed_defaults: &["contact_search"],
        frozen: include_str!("../../spec-versions/v6.json"),
        migrate: v5_to_v6,
    },
];

/// The version this build writes into every share link: the last of [`VERSIONS`].
pub const SPEC_VERSION: u32 = VERSIONS[VERSIONS.len() - 1].number;

/// Query-string name of the version in a share link.
pub const VERSION_PARAM: &str = "v";

/// Version 1 has no version before it: nothing to migrate.
pub fn first_version(_: &mut SpecJson) {}

/// Version 1 → 2: version 1 had no start-up ramp (0 s) and no tyre enveloping (`none`).
pub fn v1_to_v2(spec: &mut SpecJson) {
    add(spec, "startup_ramp_s", Value::from(0.0));
    add(spec, "road_enveloping", Value::from("none"));
}

/// Version 2 → 3: version 3 only changed a default (`time_step_s`), which a complete spec of
/// version 2 names: nothing to migrate.
pub fn v2_to_v3(_: &mut SpecJson) {}

/// Version 3 → 4: version 3 ran four regula-falsi trials for a current zero, had no slot
/// openings, no rotor runout, a fixed contact length and the brush tyre. The tread ring's
/// constants matter only with the rigid-ring tyre, which version 3 did not have: version 4's.
pub fn v3_to_v4(spec: &mut SpecJson) {
    add(spec, "current_zero_search", Value::from("four-secant-trials"));
    add(spec, "motor.slotting", Value::from("smooth"));
    add(spec, "dynamic_eccentricity_mm", Value::from(0.0));
    add(spec, "vehicle.contact_length", Value::from("fixed"));
    add(spec, "vehicle.tyre_model", Value::from("brush"));
    add(spec, "vehicle.tread_ring_inertia_kg_m2", Value::from(0.3));
    add(spec, "vehicle.tread_ring_stiffness_n_m_per_rad", Value::from(9500.0));
    add(spec, "vehicle.tread_ring_damping_n_m_s_per_rad", Value::from(3.8));
}

/// Version 4 → 5: version 4 took the step as given (`fixed`) and sampled the indices at the step
/// starts (`step-samples`).
pub fn v4_to_v5(spec: &mut SpecJson) {
    add(spec, "time_step_rule", Value::from("fixed"));
    add(spec, "index_averaging", Value::from("step-samples"));
}

/// Version 5 → 6: version 5 stopped a run at the first step start in contact (`step-start`).
pub fn v5_to_v6(spec: &mut SpecJson) {
    add(spec, "contact_search", Value::from("step-start"));
}

/// Sets the field at a dotted name (`vehicle.contact_length`) of a complete spec. Its group must
/// be there: a migration adds fields, not groups.
fn add(spec: &mut SpecJson, dotted: &str, value: Value) {
    let (groups, leaf) = dotted.rsplit_once('.').map_or((None, dotted), |(g, l)| (Some(g), l));
    let mut slot = spec;
    for key in groups.into_iter().flat_map(|g| g.split('.')) {
        match slot.get_mut(key) {
            Some(Value::Object(inner)) => slot = inner,
            _ => panic!("a migration adds `{dotted}` to a spec without the group `{key}`"),
        }
    }
    slot.insert(leaf.to_string(), value);
}

/// A version's frozen defaults as JSON, as published.
pub fn frozen_json(version: &Version) -> SpecJson {
    // The files are checked in and parsed by a test; a failure here is a build defect.
    match serde_json::from_str(version.frozen) {
        Ok(Value::Object(map)) => map,
        Ok(_) => panic!("core/spec-versions/v{}.json: not a JSON object", version.number),
        Err(e) => panic!("core/spec-versions/v{}.json: {e}", version.number),
    }
}

/// The defaults links of `version` were written against, read in the versions of `table`: that
/// version's frozen spec migrated through every later version of the table. `None` for a
/// version the table does not have.
pub fn defaults_in(table: &[Version], version: u32) -> Option<RunSpec> {
    let start = table.iter().position(|v| v.number == version)?;
    let mut spec = frozen_json(&table[start]);
    for later in &table[start + 1..] {
        (later.migrate)(&mut spec);
    }
    Some(serde_json::from_value(Value::Object(spec)).unwrap_or_else(|e| panic!("v{version} migrated: {e}")))
}

/// The defaults links of `version` were written against, if the version is known.
pub fn defaults_of(version: u32) -> Option<RunSpec> {
    // This version's frozen file is the code's defaults (a test checks): no need to read it.
    if version == SPEC_VERSION { Some(RunSpec::default()) } else { defaults_in(VERSIONS, version) }
}

/// The defaults links of `version` were written against, in `table`: [`defaults_of`] for this
/// build's table, [`defaults_in`] for another (a test's).
pub fn link_defaults_in(table: &[Version], version: u32) -> Option<RunSpec> {
    if std::ptr::eq(table, VERSIONS) { defaults_of(version) } else { defaults_in(table, version) }
}

/// The newest version of `table`, the one its links are written in.
pub fn newest_in(table: &[Version]) -> u32 {
    table.last().expect("a version table has a version").number
}

/// Every version a link may name.
pub fn known_versions() -> Vec<u32> {
    VERSIONS.iter().map(|v| v.number).collect()
}

/// The version named by a link's `v` value; `None` (no `v`) is version 1, the version of
/// every link written before links carried one.
pub fn parse_version(raw: Option<&str>) -> Result<u32, SpecError> {
    parse_version_in(VERSIONS, raw)
}

/// [`parse_version`] against the versions of `table`.
pub fn parse_version_in(table: &[Version], raw: Option<&str>) -> Result<u32, SpecError> {
    let Some(raw) = raw else { return Ok(1) };
    let known: Vec<u32> = table.iter().map(|v| v.number).collect();
    let newest = known.last().copied().unwrap_or(0);
    let list = known.iter().map(u32::to_string).collect::<Vec<_>>().join(", ");
    match raw.trim().parse::<u32>() {
        Ok(v) if known.contains(&v) => Ok(v),
        Ok(v) if v > newest => Err(SpecError::invalid(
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

/// The dotted names (`vehicle.sprung_mass_kg`) and values of a spec's leaves, sorted by name:
/// how two versions' defaults, or a migration's output and a frozen file, are compared.
pub fn spec_leaves(spec: &SpecJson) -> Vec<(String, Value)> {
    fn walk(prefix: &str, map: &SpecJson, out: &mut Vec<(String, Value)>) {
        for (k, v) in map {
            let name = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
            match v {
                Value::Object(inner) => walk(&name, inner, out),
                _ => out.push((name, v.clone())),
            }
        }
    }
    let mut out = Vec::new();
    walk("", spec, &mut out);
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frozen(number: u32) -> SpecJson {
        frozen_json(&VERSIONS[number as usize - 1])
    }

    /// What a migration adds to the frozen spec of the version before it (name, value).
    fn added_by(migrate: fn(&mut SpecJson), before: u32) -> Vec<(String, Value)> {
        let old = spec_leaves(&frozen(before));
        let mut spec = frozen(before);
        migrate(&mut spec);
        let new = spec_leaves(&spec);
        assert!(old.iter().all(|leaf| new.contains(leaf)), "a migration only adds fields");
        new.into_iter().filter(|leaf| !old.contains(leaf)).collect()
    }

    fn pairs(list: &[(&str, Value)]) -> Vec<(String, Value)> {
        let mut out: Vec<(String, Value)> = list.iter().map(|(n, v)| (n.to_string(), v.clone())).collect();
        out.sort_by(|a, b| a.0.cmp(&b.0));
        out
    }

    fn sorted(mut v: Vec<(String, Value)>) -> Vec<(String, Value)> {
        v.sort_by(|a, b| a.0.cmp(&b.0));
        v
    }

    #[test]
    fn v1_to_v2_adds_no_ramp_and_no_enveloping() {
        let want = pairs(&[("road_enveloping", "none".into()), ("startup_ramp_s", 0.0.into())]);
        assert_eq!(sorted(added_by(v1_to_v2, 1)), want);
    }

    #[test]
    fn v2_to_v3_adds_nothing() {
        assert_eq!(added_by(v2_to_v3, 2), vec![]);
    }

    #[test]
    fn v3_to_v4_adds_the_mechanisms_switched_off_and_the_four_trials() {
        let want = pairs(&[
            ("current_zero_search", "four-secant-trials".into()),
            ("dynamic_eccentricity_mm", 0.0.into()),
            ("motor.slotting", "smooth".into()),
            ("vehicle.contact_length", "fixed".into()),
            ("vehicle.tread_ring_damping_n_m_s_per_rad", 3.8.into()),
            ("vehicle.tread_ring_inertia_kg_m2", 0.3.into()),
            ("vehicle.tread_ring_stiffness_n_m_per_rad", 9500.0.into()),
            ("vehicle.tyre_model", "brush".into()),
        ]);
        assert_eq!(sorted(added_by(v3_to_v4, 3)), want);
    }

    #[test]
    fn v4_to_v5_adds_the_fixed_step_and_the_step_samples() {
        let want = pairs(&[("index_averaging", "step-samples".into()), ("time_step_rule", "fixed".into())]);
        assert_eq!(sorted(added_by(v4_to_v5, 4)), want);
    }

    #[test]
    fn v5_to_v6_adds_the_step_start_contact() {
        assert_eq!(added_by(v5_to_v6, 5), pairs(&[("contact_search", "step-start".into())]));
    }

    #[test]
    fn the_table_counts_from_one_without_gaps() {
        for (i, v) in VERSIONS.iter().enumerate() {
            assert_eq!(v.number as usize, i + 1);
        }
        assert_eq!(known_versions().last(), Some(&SPEC_VERSION));
    }
}
