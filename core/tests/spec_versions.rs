//! Share links that last: a link names the run-spec version whose defaults it was written
//! against, every version's defaults are frozen (`core/spec-versions/`), one table lists the
//! versions (`VERSIONS`), and a link of an older version reproduces its run bit for bit after the
//! defaults have moved on.
//!
//! The checks are written once, for any version table: [`check_table`] (the frozen files against
//! the migrations and the table's list of changed defaults) and [`golden_runs_read_through_links`]
//! (every golden run of every version, written as that version's link, reads back to its spec,
//! and each version's first golden run reproduces bit for bit). They run over this build's table
//! and over a table with a fake version 7 that changes a default, as the next version would.
//! `docs/spec-versions.md` is generated from the table and checked here.

mod common;

use common::overlay;
use hddas_core::analysis::indices::Indices;
use hddas_core::run_spec::RoadEnveloping;
use hddas_core::run_spec::versions::{
    SPEC_VERSION, SpecJson, VERSIONS, Version, defaults_in, defaults_of, frozen_json, known_versions, spec_leaves,
};
use hddas_core::{RunSpec, simulate};
use serde_json::Value;

fn golden() -> Value {
    serde_json::from_str(include_str!("golden/runs.json")).unwrap()
}

/// A golden case's run-spec version (version-1 cases were written before cases carried one).
fn version_of(case: &Value) -> u32 {
    case["spec_version"].as_u64().unwrap_or(1) as u32
}

/// A golden case's spec, read over its version's defaults (a version-1 case predates the fields
/// added later, which its version's defaults give).
fn golden_spec(case: &Value) -> RunSpec {
    let mut full = serde_json::to_value(defaults_of(version_of(case)).unwrap()).unwrap();
    overlay(&mut full, &case["spec"]);
    serde_json::from_value(full).unwrap()
}

fn names(leaves: &[(String, Value)]) -> Vec<&str> {
    leaves.iter().map(|(n, _)| n.as_str()).collect()
}

/// A version's predecessor's frozen spec, migrated to it: what the version's own file is
/// compared with.
fn migrated_predecessor(table: &[Version], i: usize) -> SpecJson {
    let mut spec = frozen_json(&table[i - 1]);
    (table[i].migrate)(&mut spec);
    spec
}

/// A version table is consistent: numbered 1, 2, … with dates in order; each frozen file names
/// exactly the fields of the version before plus those its migration adds (so every version,
/// migrated up, names every field and no default of today's code slips into an old link), and
/// differs from the version before, migrated, in exactly the defaults its row lists; the newest
/// file names every field of the run spec; and every version's defaults are a valid spec.
fn check_table(table: &[Version]) {
    let all = serde_json::to_value(RunSpec::default()).unwrap();
    let all = spec_leaves(all.as_object().unwrap());
    for (i, v) in table.iter().enumerate() {
        let n = v.number;
        assert_eq!(n as usize, i + 1, "versions are numbered 1, 2, …");
        let date = v.date.as_bytes();
        assert!(date.len() == 10 && date[4] == b'-' && date[7] == b'-', "v{n}: date {}", v.date);
        assert!(!v.changed.is_empty() && !v.why.is_empty(), "v{n} says what changed and why");
        let own = spec_leaves(&frozen_json(v));
        if i > 0 {
            assert!(table[i - 1].date <= v.date, "v{n}: dates in order");
            let before = spec_leaves(&migrated_predecessor(table, i));
            assert_eq!(
                names(&own),
                names(&before),
                "v{n}.json names the fields of version {} and those its migration adds",
                n - 1
            );
            let changed: Vec<&str> =
                own.iter().zip(&before).filter(|((_, a), (_, b))| a != b).map(|((name, _), _)| name.as_str()).collect();
            let mut listed = v.changed_defaults.to_vec();
            listed.sort_unstable();
            assert_eq!(changed, listed, "v{n} changed the defaults its row lists, and no other");
        }
        let defaults = defaults_in(table, n).unwrap();
        defaults.validate().unwrap_or_else(|e| panic!("v{n}: {e}"));
    }
    let newest = spec_leaves(&frozen_json(table.last().unwrap()));
    assert_eq!(names(&newest), names(&all), "the newest version names every field of the run spec");
}

fn pairs_of(q: &str) -> Vec<(&str, &str)> {
    q.split('&').filter(|p| !p.is_empty()).map(|p| p.split_once('=').unwrap_or((p, ""))).collect()
}

fn link(q: &str) -> Result<RunSpec, hddas_core::SpecError> {
    RunSpec::from_link_pairs(pairs_of(q))
}

fn link_in(table: &[Version], q: &str) -> RunSpec {
    RunSpec::from_link_pairs_in(table, pairs_of(q)).unwrap_or_else(|e| panic!("{q}: {e}"))
}

fn read_pairs(table: &[Version], pairs: &[(String, String)]) -> RunSpec {
    RunSpec::from_link_pairs_in(table, pairs.iter().map(|(k, v)| (k.as_str(), v.as_str())))
        .unwrap_or_else(|e| panic!("{pairs:?}: {e}"))
}

/// The run of `spec` as the golden file holds it: its indices and outcome, or its error.
fn outcome_matches(spec: &RunSpec, case: &Value) -> bool {
    match simulate(spec, &mut ()) {
        Ok(run) => {
            serde_json::to_value(Indices::of_run(&run)).unwrap() == case["indices"]
                && serde_json::to_value(&run.outcome).unwrap() == case["outcome"]
        }
        Err(e) => serde_json::to_value(&e).unwrap() == case["error"],
    }
}

/// Every golden run of every version of this build, written as a link of its version (`v=N`
/// and the fields that differ from version N's defaults), reads back in `table` to its spec,
/// and a link of `table`'s newest version written for it reads back to it too; each version's
/// first golden run reproduces through its link bit for bit.
fn golden_runs_read_through_links(table: &[Version]) {
    let golden = golden();
    for v in VERSIONS {
        let n = v.number;
        assert_eq!(
            defaults_in(table, n),
            defaults_of(n),
            "v{n}: the table reads version {n}'s defaults as this build does"
        );
        let cases: Vec<(&String, &Value)> =
            golden.as_object().unwrap().iter().filter(|(_, case)| version_of(case) == n).collect();
        assert!(!cases.is_empty(), "version {n} has golden runs");
        for (i, (name, case)) in cases.iter().enumerate() {
            let spec = golden_spec(case);
            let mut pairs = vec![("v".to_string(), n.to_string())];
            pairs.extend(spec.to_pairs_diff_over(&defaults_of(n).unwrap()));
            let read = read_pairs(table, &pairs);
            assert_eq!(read, spec, "{name}: its version-{n} link reads back to its spec");
            let newest = spec.to_link_pairs_in(table);
            assert_eq!(read_pairs(table, &newest), spec, "{name}: its link in the newest version reads back");
            if i == 0 {
                assert!(outcome_matches(&read, case), "{name}: its link reproduces the golden run bit for bit");
            }
        }
    }
}

#[test]
fn the_version_table_agrees_with_the_frozen_files() {
    check_table(VERSIONS);
    assert_eq!(SPEC_VERSION, VERSIONS.last().unwrap().number);
    assert_eq!(known_versions(), (1..=SPEC_VERSION).collect::<Vec<_>>());
}

#[test]
fn the_newest_version_is_frozen() {
    let newest: RunSpec = serde_json::from_str(VERSIONS.last().unwrap().frozen).unwrap();
    assert_eq!(
        newest,
        RunSpec::default(),
        "a default changed without a new run-spec version: add version {} to VERSIONS with its \
         frozen file (core/spec-versions/v{}.json), its migration and its golden runs \
         (docs/spec-versions.md)",
        SPEC_VERSION + 1,
        SPEC_VERSION + 1
    );
    assert_eq!(defaults_in(VERSIONS, SPEC_VERSION).unwrap(), RunSpec::default());
}

#[test]
fn every_golden_run_of_every_version_reads_through_its_link_bit_for_bit() {
    golden_runs_read_through_links(VERSIONS);
}

/// Version 7 as the next version would add it, in a test: its row (a changed default, the
/// damping 2600 instead of 2300 N·s/m), its migration (none needed: it adds no field) and its
/// golden set. Nothing else changes: every older link still reads to its spec and reproduces
/// its golden run bit for bit, links of version 7 get the new damping, and a version-7 link
/// written for an older run names the damping it no longer defaults to.
#[test]
fn a_new_version_that_changes_a_default_keeps_every_older_link() {
    fn v6_to_v7(_: &mut SpecJson) {}
    let mut v7 = frozen_json(VERSIONS.last().unwrap());
    v7.insert("damping_ns_per_m".to_string(), Value::from(2600.0));
    let frozen: &'static str = serde_json::to_string_pretty(&v7).unwrap().leak();
    let table: Vec<Version> = VERSIONS
        .iter()
        .copied()
        .chain([Version {
            number: 7,
            date: "2027-01-01",
            changed: "A stiffer default damper (`damping_ns_per_m` 2600 N·s/m; versions 1–6: 2300).",
            why: "A test of what a changed default does to older links.",
            changed_defaults: &["damping_ns_per_m"],
            frozen,
            migrate: v6_to_v7,
        }])
        .collect();
    check_table(&table);
    golden_runs_read_through_links(&table);

    // Version 7's golden set: its default run, read through its link, is a run of the new damper.
    let d7 = defaults_in(&table, 7).unwrap();
    assert_eq!(d7, RunSpec { damping_ns_per_m: 2600.0, ..RunSpec::default() });
    for (name, spec) in [("v7-default", d7.clone()), ("v7-700rpm", RunSpec { speed_rpm: 700.0, ..d7.clone() })] {
        let pairs = spec.to_link_pairs_in(&table);
        assert_eq!(pairs[0], ("v".to_string(), "7".to_string()), "{name}");
        assert_eq!(read_pairs(&table, &pairs), spec, "{name}");
    }
    let run = simulate(&link_in(&table, "v=7"), &mut ()).unwrap();
    let indices = serde_json::to_value(Indices::of_run(&run)).unwrap();
    assert_ne!(indices, golden()["v6-default"]["indices"], "version 7's default run is another run");

    assert_eq!(link_in(&table, "v=7&seed=4").damping_ns_per_m, 2600.0);
    for v in 1..=6 {
        assert_eq!(link_in(&table, &format!("v={v}&seed=4")).damping_ns_per_m, 2300.0, "v{v}");
    }
    // A version-1 run written as a link of version 7 names the damping (and the ramp) it no
    // longer defaults to, and reads back to the same run.
    let spec = link_in(&table, "v=1&speed_rpm=700");
    let pairs = spec.to_link_pairs_in(&table);
    assert_eq!(pairs[0], ("v".to_string(), "7".to_string()));
    for (name, value) in [("damping_ns_per_m", "2300"), ("startup_ramp_s", "0")] {
        assert!(pairs.contains(&(name.to_string(), value.to_string())), "{name}: {pairs:?}");
    }
    assert_eq!(read_pairs(&table, &pairs), spec);
    // This build's own links are unchanged by a table it does not use.
    assert_eq!(link("v=6&seed=4").unwrap(), link_in(VERSIONS, "v=6&seed=4"));
}

/// A link without `v` is version 1, as every link written before links named a version.
#[test]
fn a_link_without_a_version_is_version_one() {
    let golden = golden();
    let case = &golden["fig11-700rpm-1200"];
    for q in ["v=1&speed_rpm=700&damping_ns_per_m=1200", "speed_rpm=700&damping_ns_per_m=1200"] {
        let spec = link(q).unwrap();
        assert_eq!((spec.startup_ramp_s, spec.road_enveloping), (0.0, RoadEnveloping::None), "{q}");
        assert_eq!(spec, golden_spec(case), "{q}");
    }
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

const DOC_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/spec-versions.md");
const DOC_MARK: &str = "<!-- Generated from VERSIONS (core/src/run_spec/versions.rs) by core/tests/spec_versions.rs; \
                        `HDDAS_BLESS_DOCS=1 cargo test -p hddas-core --test spec_versions` rewrites what follows. -->";

/// Text wrapped at 100 columns.
fn wrap(text: &str) -> String {
    let mut out = String::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > 100 {
            out.push_str(&line);
            out.push('\n');
            line.clear();
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    out + &line
}

fn shown(v: &Value) -> String {
    match v {
        Value::String(s) => format!("`{s}`"),
        other => other.to_string(),
    }
}

/// The versions as `docs/spec-versions.md` lists them, newest first: what changed, why, and a
/// table of the defaults it changed and the fields it added (with the value that keeps the
/// behaviour before).
fn render(table: &[Version]) -> String {
    let mut out = String::new();
    for (i, v) in table.iter().enumerate().rev() {
        let n = v.number;
        out += &format!(
            "\n## Version {n} ({})\n\n{}\n\n{}\n",
            v.date,
            wrap(v.changed),
            wrap(&format!("**Why.** {}", v.why))
        );
        if i == 0 {
            continue;
        }
        let own = spec_leaves(&frozen_json(v));
        let before = spec_leaves(&frozen_json(&table[i - 1]));
        let migrated = spec_leaves(&migrated_predecessor(table, i));
        let mut rows = String::new();
        for ((name, now), (_, was)) in own.iter().zip(&migrated) {
            let added = !before.iter().any(|(b, _)| b == name);
            if added {
                rows += &format!("| `{name}` | added; {} before | {} |\n", shown(was), shown(now));
            } else if now != was {
                rows += &format!("| `{name}` | {} | {} |\n", shown(was), shown(now));
            }
        }
        if !rows.is_empty() {
            out += &format!("\n| field | version {} | version {n} |\n|---|---|---|\n{rows}", n - 1);
        }
    }
    out
}

#[test]
fn docs_spec_versions_is_generated_from_the_table() {
    let text = std::fs::read_to_string(DOC_PATH).expect("docs/spec-versions.md");
    let head = text.find(DOC_MARK).map(|at| &text[..at + DOC_MARK.len()]).expect("docs/spec-versions.md has the mark");
    let want = format!("{head}\n{}", render(VERSIONS));
    if std::env::var_os("HDDAS_BLESS_DOCS").is_some() {
        std::fs::write(DOC_PATH, &want).unwrap();
        return;
    }
    assert!(
        text == want,
        "docs/spec-versions.md differs from VERSIONS: `HDDAS_BLESS_DOCS=1 cargo test -p hddas-core --test \
         spec_versions` rewrites it"
    );
}
