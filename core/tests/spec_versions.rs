//! Share links that last: a link names the run-spec version whose defaults it was written
//! against, every published version's defaults are frozen in `core/spec-versions/`, and a link
//! of an older version reproduces its run bit for bit after the defaults have moved on.
//!
//! Two builds run this file: the normal one (version 6), and a test build whose defaults differ
//! from version 6 (`cargo test -p hddas-core --features altered-defaults --test spec_versions`,
//! damping 2600 instead of 2300 N·s/m, version 7). In both, the links of versions 1 to 6 are
//! read with their frozen defaults and must give the golden runs' indices exactly.

use hddas_core::analysis::indices::Indices;
use hddas_core::run_spec::versions::{PUBLISHED, SPEC_VERSION, added_fields, defaults_of, known_versions};
use hddas_core::run_spec::{ContactSearch, CurrentZeroSearch, IndexAveraging, RoadEnveloping, TimeStepRule};
use hddas_core::{RunSpec, simulate};
use serde_json::Value;

fn golden() -> Value {
    serde_json::from_str(include_str!("golden/runs.json")).unwrap()
}

/// Removes the field at a dotted path (`motor.slotting`) from a spec's JSON, if it is there.
fn remove_dotted(spec: &mut Value, dotted: &str) {
    let mut keys: Vec<&str> = dotted.split('.').collect();
    let leaf = keys.pop().unwrap();
    let parent = keys.into_iter().try_fold(spec, |v, k| v.get_mut(k));
    if let Some(Value::Object(map)) = parent {
        map.remove(leaf);
    }
}

/// The spec as JSON without the fields added after `version` (its golden specs predate them).
fn as_of(spec: &RunSpec, version: u32) -> Value {
    let mut v = serde_json::to_value(spec).unwrap();
    for (since, name, _) in added_fields() {
        if since > version {
            remove_dotted(&mut v, name);
        }
    }
    v
}

fn link(q: &str) -> Result<RunSpec, hddas_core::SpecError> {
    RunSpec::from_link_pairs(q.split('&').filter(|p| !p.is_empty()).map(|p| p.split_once('=').unwrap_or((p, ""))))
}

#[test]
fn every_published_version_parses_and_is_valid() {
    for &(v, _) in PUBLISHED {
        let d = defaults_of(v).unwrap();
        d.validate().unwrap_or_else(|e| panic!("v{v}: {e}"));
    }
    assert!(known_versions().contains(&SPEC_VERSION));
}

#[test]
fn version_one_is_the_defaults_the_golden_runs_were_made_with() {
    let mut frozen: Value = serde_json::to_value(defaults_of(1).unwrap()).unwrap();
    // The fields added later, with the values that give version 1's behaviour...
    let d1 = defaults_of(1).unwrap();
    assert_eq!(d1.startup_ramp_s, 0.0, "version 1 had no start-up ramp");
    assert_eq!(d1.road_enveloping, RoadEnveloping::None, "version 1 had no tyre enveloping");
    // ...which today's defaults do not have, so serde's `default` alone would be wrong.
    assert_ne!(RunSpec::default().startup_ramp_s, 0.0);
    for (since, name, _) in added_fields() {
        let (_, text) = PUBLISHED.iter().find(|(v, _)| *v == 1).unwrap();
        assert!(!text.contains(&format!("\"{}\"", leaf(name))), "v1.json does not name {name}");
        assert!(since > 1);
        remove_dotted(&mut frozen, name);
    }
    assert_eq!(frozen, golden()["default"]["spec"]);
}

#[test]
fn version_two_is_the_defaults_of_the_v2_golden_runs() {
    let frozen = as_of(&defaults_of(2).unwrap(), 2);
    assert_eq!(frozen, golden()["v2-default"]["spec"]);
    assert_eq!(golden()["v2-default"]["spec_version"], 2);
    let (_, text) = PUBLISHED.iter().find(|(v, _)| *v == 2).unwrap();
    for (since, name, _) in added_fields() {
        let named = text.contains(&format!("\"{}\"", leaf(name)));
        assert_eq!(named, since <= 2, "v2.json names {name} if and only if version 2 had it");
    }
}

#[test]
fn version_three_is_the_defaults_of_the_v3_golden_runs_and_differs_from_two_only_in_the_step() {
    let frozen = as_of(&defaults_of(3).unwrap(), 3);
    assert_eq!(frozen, golden()["v3-default"]["spec"]);
    assert_eq!(golden()["v3-default"]["spec_version"], 3);
    let v2 = defaults_of(2).unwrap();
    let v3 = defaults_of(3).unwrap();
    assert_eq!(v3.time_step_s, 1.0 / 3000.0);
    assert_eq!(RunSpec { time_step_s: v2.time_step_s, ..v3 }, v2, "version 3 changed only the time step");
}

/// Version 4 changed one default, the current-zero search, and added fields whose defaults
/// keep the behaviour of version 3 (`added_fields`): with the search set back, its defaults
/// are version 3's. Its link reproduces its golden run.
#[test]
fn version_four_differs_from_three_only_in_the_current_zero_search_and_reproduces_its_golden_run() {
    let (v3, v4) = (defaults_of(3).unwrap(), defaults_of(4).unwrap());
    assert_eq!(v4.current_zero_search, CurrentZeroSearch::Quadratic);
    assert_eq!(v3.current_zero_search, CurrentZeroSearch::FourSecantTrials);
    assert_eq!(RunSpec { current_zero_search: CurrentZeroSearch::FourSecantTrials, ..v4 }, v3);
    let golden = golden();
    let case = &golden["v4-default"];
    assert_eq!(case["spec_version"], 4);
    let spec = link("v=4").unwrap();
    assert_eq!(as_of(&spec, 4), case["spec"]);
    let run = simulate(&spec, &mut ()).unwrap();
    assert_eq!(serde_json::to_value(Indices::of_run(&run)).unwrap(), case["indices"]);
    // A version-3 run written as a link of this build names the search it no longer defaults to.
    let pairs = link("v=3&seed=4").unwrap().to_link_pairs();
    assert!(pairs.contains(&("current_zero_search".to_string(), "four-secant-trials".to_string())), "{pairs:?}");
}

/// Version 5 changed the step (1 ms, slip-limited), the current-zero search (dense output) and
/// the indices (time averages), and nothing else: with those four set back, its defaults are
/// version 4's. Its link reproduces its golden run, and a version-4 run written as a link of
/// this build names what it no longer defaults to.
#[test]
fn version_five_differs_from_four_only_in_the_step_the_search_and_the_averaging() {
    let (v4, v5) = (defaults_of(4).unwrap(), defaults_of(5).unwrap());
    assert_eq!((v5.time_step_s, v5.time_step_rule), (1.0e-3, TimeStepRule::SlipLimited));
    assert_eq!(
        (v5.current_zero_search, v5.index_averaging),
        (CurrentZeroSearch::DenseOutput, IndexAveraging::DenseOutputGauss)
    );
    assert_eq!((v4.time_step_rule, v4.index_averaging), (TimeStepRule::Fixed, IndexAveraging::StepSamples));
    let back = RunSpec {
        time_step_s: v4.time_step_s,
        time_step_rule: TimeStepRule::Fixed,
        current_zero_search: CurrentZeroSearch::Quadratic,
        index_averaging: IndexAveraging::StepSamples,
        ..v5
    };
    assert_eq!(back, v4);
    let golden = golden();
    let case = &golden["v5-default"];
    assert_eq!(case["spec_version"], 5);
    let spec = link("v=5").unwrap();
    assert_eq!(as_of(&spec, 5), case["spec"]);
    let run = simulate(&spec, &mut ()).unwrap();
    assert_eq!(serde_json::to_value(Indices::of_run(&run)).unwrap(), case["indices"]);
    let pairs = link("v=4&seed=4").unwrap().to_link_pairs();
    for (name, value) in
        [("time_step_rule", "fixed"), ("index_averaging", "step-samples"), ("current_zero_search", "quadratic")]
    {
        assert!(pairs.contains(&(name.to_string(), value.to_string())), "{name}: {pairs:?}");
    }
}

/// Version 6 changed the contact search (dense output) and nothing else: with it set back, its
/// defaults are version 5's. Its link reproduces its golden run, which does not touch and so
/// is version 5's default run bit for bit; a version-5 link that ends in contact stops at the
/// step start, a version-6 one where |e| reaches the gap; and a version-5 run written as a
/// link of this build names the search it no longer defaults to.
#[test]
fn version_six_differs_from_five_only_in_the_contact_search() {
    let (v5, v6) = (defaults_of(5).unwrap(), defaults_of(6).unwrap());
    assert_eq!((v5.contact_search, v6.contact_search), (ContactSearch::StepStart, ContactSearch::DenseOutput));
    assert_eq!(RunSpec { contact_search: ContactSearch::StepStart, ..v6 }, v5);
    let golden = golden();
    let case = &golden["v6-default"];
    assert_eq!(case["spec_version"], 6);
    let spec = link("v=6").unwrap();
    assert_eq!(as_of(&spec, 6), case["spec"]);
    let run = simulate(&spec, &mut ()).unwrap();
    assert_eq!(serde_json::to_value(Indices::of_run(&run)).unwrap(), case["indices"]);
    assert_eq!(case["indices"], golden["v5-default"]["indices"]);
    for (v, name) in [(5, "v5-contact-class-h-300rpm"), (6, "v6-contact-class-h-300rpm")] {
        let spec = link(&format!("v={v}&road_class=H&speed_rpm=300")).unwrap();
        let error = simulate(&spec, &mut ()).unwrap_err();
        assert_eq!(serde_json::to_value(&error).unwrap(), golden[name]["error"], "{name}");
    }
    let pairs = link("v=5&seed=4").unwrap().to_link_pairs();
    assert!(pairs.contains(&("contact_search".to_string(), "step-start".to_string())), "{pairs:?}");
}

/// A link of version 3 names the v3 defaults plus its pairs, in every build.
#[test]
fn a_version_three_link_reproduces_the_golden_run_bit_for_bit() {
    let golden = golden();
    let case = &golden["v3-default"];
    let spec = link("v=3").unwrap();
    assert_eq!(as_of(&spec, 3), case["spec"]);
    let run = simulate(&spec, &mut ()).unwrap();
    assert_eq!(serde_json::to_value(Indices::of_run(&run)).unwrap(), case["indices"]);
    // A version-2 run written as a link of this build names the step it no longer defaults to.
    let pairs = link("v=2&seed=4").unwrap().to_link_pairs();
    assert!(pairs.contains(&("time_step_s".to_string(), "0.0002".to_string())), "{pairs:?}");
}

/// A link of version 2 names the v2 defaults plus its pairs, in every build.
#[test]
fn a_version_two_link_reproduces_the_golden_run_bit_for_bit() {
    let golden = golden();
    let case = &golden["v2-default"];
    let spec = link("v=2").unwrap();
    assert_eq!(as_of(&spec, 2), case["spec"]);
    let run = simulate(&spec, &mut ()).unwrap();
    assert_eq!(serde_json::to_value(Indices::of_run(&run)).unwrap(), case["indices"]);
    let case = &golden["v2-enveloped-class-c-tire-damper"];
    let spec = link("v=2&road_class=C&road_enveloping=contact-average&vehicle.tire_damping_ns_per_m=300").unwrap();
    assert_eq!(as_of(&spec, 2), case["spec"]);
    let run = simulate(&spec, &mut ()).unwrap();
    assert_eq!(serde_json::to_value(Indices::of_run(&run)).unwrap(), case["indices"]);
}

/// This build's link for a version-1 run names the ramp it did not have.
#[test]
fn a_version_one_run_written_as_a_current_link_keeps_its_zero_ramp() {
    let spec = link("v=1&speed_rpm=700").unwrap();
    let pairs = spec.to_link_pairs();
    assert!(pairs.contains(&("startup_ramp_s".to_string(), "0".to_string())), "{pairs:?}");
    assert_eq!(RunSpec::from_link_pairs(pairs.iter().map(|(k, v)| (k.as_str(), v.as_str()))).unwrap(), spec);
}

#[cfg(not(feature = "altered-defaults"))]
#[test]
fn the_current_version_is_frozen() {
    let (last, _) = PUBLISHED.last().unwrap();
    assert_eq!(*last, SPEC_VERSION, "bump SPEC_VERSION only together with a frozen file");
    let (_, text) = PUBLISHED.last().unwrap();
    let frozen: RunSpec = serde_json::from_str(text).unwrap();
    assert_eq!(
        frozen,
        RunSpec::default(),
        "a default changed without a new run-spec version: freeze the new defaults as \
         core/spec-versions/v{}.json and bump SPEC_VERSION (see core/src/run_spec/versions.rs)",
        SPEC_VERSION + 1
    );
}

#[test]
fn links_carry_the_version_first_and_round_trip() {
    let spec = RunSpec { speed_rpm: 700.0, seed: 3, ..RunSpec::default() };
    let pairs = spec.to_link_pairs();
    assert_eq!(pairs[0], ("v".to_string(), SPEC_VERSION.to_string()));
    let back = RunSpec::from_link_pairs(pairs.iter().map(|(k, v)| (k.as_str(), v.as_str()))).unwrap();
    assert_eq!(back, spec);
    assert_eq!(RunSpec::default().to_link_pairs().len(), 1, "the default run is `v=N` alone");
}

#[test]
fn unknown_or_repeated_versions_are_refused_naming_v() {
    for q in ["v=99&seed=2", "v=abc", "v=0", "v=1&v=1"] {
        let e = link(q).unwrap_err();
        assert_eq!(e.field, "v", "{q}");
        assert!(!e.allowed.is_empty(), "{q}");
    }
    assert!(link("v=99").unwrap_err().message.contains("newer"));
}

/// The last component of a dotted name, as a frozen file spells the field.
fn leaf(dotted: &str) -> &str {
    dotted.rsplit('.').next().unwrap_or(dotted)
}

/// A link of version 1 names the v1 defaults plus its pairs, in every build.
#[test]
fn a_version_one_link_reproduces_the_golden_run_bit_for_bit() {
    let golden = golden();
    let case = &golden["fig11-700rpm-1200"];
    for q in ["v=1&speed_rpm=700&damping_ns_per_m=1200", "speed_rpm=700&damping_ns_per_m=1200"] {
        let spec = link(q).unwrap();
        assert_eq!((spec.startup_ramp_s, spec.road_enveloping), (0.0, RoadEnveloping::None), "{q}");
        assert_eq!(as_of(&spec, 1), case["spec"], "{q}");
        let run = simulate(&spec, &mut ()).unwrap();
        assert_eq!(serde_json::to_value(Indices::of_run(&run)).unwrap(), case["indices"], "{q}");
    }
    // A v1 link that leaves the damping out means v1's damping, whatever today's default is.
    let spec = link("v=1&seed=4").unwrap();
    assert_eq!(spec.damping_ns_per_m, 2300.0);
    assert_eq!(as_of(&spec, 1)["vehicle"], golden["default"]["spec"]["vehicle"]);
}

#[cfg(feature = "altered-defaults")]
#[test]
fn in_a_build_with_changed_defaults_the_current_links_use_the_new_ones() {
    assert_eq!(SPEC_VERSION, 7);
    assert_ne!(RunSpec::default(), defaults_of(6).unwrap(), "this build really changed a default");
    assert_eq!(link("v=7&seed=4").unwrap().damping_ns_per_m, RunSpec::default().damping_ns_per_m);
    assert_eq!(link("v=6&seed=4").unwrap().damping_ns_per_m, 2300.0);
    assert_eq!(link("v=5&seed=4").unwrap().damping_ns_per_m, 2300.0);
    assert_eq!(link("v=4&seed=4").unwrap().damping_ns_per_m, 2300.0);
    assert_eq!(link("v=3&seed=4").unwrap().damping_ns_per_m, 2300.0);
    assert_eq!(link("v=2&seed=4").unwrap().damping_ns_per_m, 2300.0);
    // The link this build writes for the golden run names the damping it no longer defaults to.
    let spec = link("v=1&speed_rpm=700").unwrap();
    let pairs = spec.to_link_pairs();
    assert!(pairs.contains(&("damping_ns_per_m".to_string(), "2300".to_string())), "{pairs:?}");
    assert_eq!(RunSpec::from_link_pairs(pairs.iter().map(|(k, v)| (k.as_str(), v.as_str()))).unwrap(), spec);
}

#[test]
fn a_link_that_gives_a_field_twice_is_refused_naming_it_while_set_pairs_let_the_later_win() {
    let err = link("v=1&speed_rpm=300&seed=2&speed_rpm=400").unwrap_err();
    assert_eq!(err.field, "speed_rpm");
    assert_eq!(err.value, "300, 400");
    assert!(err.message.contains("`speed_rpm` 2 times"), "{}", err.message);
    // Same value twice is still two answers to one question.
    assert_eq!(link("seed=2&seed=2").unwrap_err().field, "seed");
    // The CLI's --set pairs: the later one wins.
    let spec = RunSpec::from_pairs([("speed_rpm", "300"), ("speed_rpm", "400")]).unwrap();
    assert_eq!(spec.speed_rpm, 400.0);
    // A range reads in plain words.
    let range = link("speed_rpm=5000").unwrap_err();
    assert_eq!(range.allowed, "50 to 1000 rpm");
    assert_eq!(range.message, "5000 is outside the allowed range 50 to 1000 rpm");
}
