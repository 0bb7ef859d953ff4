//! Golden runs: the same spec gives the same indices, outcome, modes and histories, bit for
//! bit, as the code that wrote `tests/golden/runs.json`. Restructuring the solver, the analysis
//! or the spec must not move a single bit of these; a change of physics must rewrite the file
//! on purpose and say why.
//!
//! Every case is a spec of one run-spec version, over that version's frozen defaults (its golden
//! set, [`golden_set`]): the first nine are version 1 (written before the start-up ramp and tyre
//! enveloping existed, which version 1 does not have), the `vN-` cases version N; a case that ends in
//! rotor–stator contact keeps the error instead of indices and outcome. `HDDAS_BLESS_GOLDEN=1 cargo test -p
//! hddas-core --test golden` adds the cases missing from the file and leaves the others as they
//! are; `HDDAS_BLESS_GOLDEN=all` rewrites every case.
//!
//! Histories are compared through one FNV-1a 64 hash of the f64 bit patterns per signal (the
//! file stays small), with the first, middle and last sample kept in clear for a diagnosis.

mod common;

use common::overlay;
use hddas_core::Preset;
use hddas_core::analysis::indices::Indices;
use hddas_core::analysis::linear_model::LinearModel;
use hddas_core::params::{ContactLength, InverterModel, Slotting, TyreModel};
use hddas_core::run_spec::versions::{VERSIONS, defaults_of};
use hddas_core::run_spec::{LongitudinalModel, ModelVariant, RoadClass, RoadEnveloping, RoadGenerator, RunSpec};
use hddas_core::{Signal, SimError};
use serde_json::{Value, json};

const GOLDEN_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/runs.json");

/// The cases, with their run-spec version: every version of the table, with its golden set.
fn cases() -> Vec<(&'static str, u32, RunSpec)> {
    VERSIONS
        .iter()
        .flat_map(|v| golden_set(v.number).into_iter().map(move |(name, spec)| (name, v.number, spec)))
        .collect()
}

/// Each version's golden runs, over its frozen defaults: every model variant, road generator,
/// inverter and longitudinal model, the bench preset and a Fig. 11 corner (version 1); then what
/// each later version changed or added. A new version adds its set here.
fn golden_set(version: u32) -> Vec<(&'static str, RunSpec)> {
    match version {
        1 => v1_cases(),
        2 => v2_cases(),
        3 => v3_cases(),
        4 => v4_cases(),
        5 => v5_cases(),
        6 => v6_cases(),
        _ => panic!("run-spec version {version} has no golden runs: add its set to `golden_set`"),
    }
}

/// Version 6 (contact located at the root of the dense output): the defaults, which do not
/// touch and so compute what version 5 computed, and two runs that end in contact, on an ISO H
/// road at 300 rpm and with a rotor-fixed runout at 500 rpm (their error, time and |e|, and
/// the samples delivered before it).
fn v6_cases() -> Vec<(&'static str, RunSpec)> {
    let d = || defaults_of(6).unwrap();
    vec![
        ("v6-default", d()),
        ("v6-contact-class-h-300rpm", RunSpec { road_class: RoadClass::H, speed_rpm: 300.0, ..d() }),
        ("v6-contact-runout-class-h-500rpm", RunSpec { road_class: RoadClass::H, dynamic_eccentricity_mm: 0.2, ..d() }),
    ]
}

/// Version 5 (time-averaged indices, the dense-output current zero, the slip-limited 1 ms
/// step): the defaults, the bench's 700 rpm case, 50 rpm (where the rule takes 1/3 ms), and
/// the vehicle DOF with the rigid ring (whose step the rule shortens to 1/6 ms at 300 rpm).
fn v5_cases() -> Vec<(&'static str, RunSpec)> {
    let d = || defaults_of(5).unwrap();
    vec![
        ("v5-default", d()),
        ("v5-700rpm", RunSpec { speed_rpm: 700.0, ..d() }),
        ("v5-50rpm", RunSpec { speed_rpm: 50.0, ..d() }),
        // Written with version 6: a version-5 run that ends in contact stops at the step start.
        ("v5-contact-class-h-300rpm", RunSpec { road_class: RoadClass::H, speed_rpm: 300.0, ..d() }),
        ("v5-rigid-ring-vehicle-dof", {
            let mut s = RunSpec {
                speed_rpm: 300.0,
                longitudinal: LongitudinalModel::VehicleDof,
                duration_s: 3.0,
                transient_s: 1.0,
                ..d()
            };
            s.vehicle.tyre_model = TyreModel::RigidRing;
            s
        }),
    ]
}

/// Version 4 (the quadratic current-zero search): the defaults, the bench's 700 rpm case, and
/// the four mechanisms it added as options, all on at once with the vehicle DOF over a short
/// run (a step the rigid ring accepts at 500 rpm).
fn v4_cases() -> Vec<(&'static str, RunSpec)> {
    let d = || defaults_of(4).unwrap();
    vec![
        ("v4-default", d()),
        ("v4-700rpm", RunSpec { speed_rpm: 700.0, ..d() }),
        ("v4-slots-runout-load-dependent-rigid-ring-vehicle-dof", {
            let mut s = RunSpec {
                dynamic_eccentricity_mm: 0.05,
                longitudinal: LongitudinalModel::VehicleDof,
                duration_s: 3.0,
                transient_s: 1.0,
                ..d()
            };
            s.motor.slotting = Slotting::SlotOpenings;
            s.vehicle.contact_length = ContactLength::LoadDependent;
            s.vehicle.tyre_model = TyreModel::RigidRing;
            s
        }),
    ]
}

/// Version 3 (the 1/3000 s step): the defaults, the bench's 700 rpm case, and the vehicle DOF
/// on a harmonic road (the RK4 path that advances every state component).
fn v3_cases() -> Vec<(&'static str, RunSpec)> {
    let d = || defaults_of(3).unwrap();
    vec![
        ("v3-default", d()),
        ("v3-700rpm", RunSpec { speed_rpm: 700.0, ..d() }),
        (
            "v3-harmonic-vehicle-dof",
            RunSpec {
                road_generator: RoadGenerator::Harmonic,
                longitudinal: LongitudinalModel::VehicleDof,
                duration_s: 4.0,
                transient_s: 1.0,
                ..d()
            },
        ),
    ]
}

fn v2_cases() -> Vec<(&'static str, RunSpec)> {
    let d = || defaults_of(2).unwrap();
    vec![
        ("v2-default", d()),
        ("v2-enveloped-class-c-tire-damper", {
            let mut s = RunSpec { road_enveloping: RoadEnveloping::ContactAverage, road_class: RoadClass::C, ..d() };
            s.vehicle.tire_damping_ns_per_m = 300.0;
            s
        }),
        (
            "v2-harmonic-enveloped-vehicle-dof-short-ramp",
            RunSpec {
                road_generator: RoadGenerator::Harmonic,
                road_enveloping: RoadEnveloping::ContactAverage,
                longitudinal: LongitudinalModel::VehicleDof,
                startup_ramp_s: 0.4,
                duration_s: 4.0,
                transient_s: 1.0,
                ..d()
            },
        ),
    ]
}

fn v1_cases() -> Vec<(&'static str, RunSpec)> {
    let d = || defaults_of(1).unwrap();
    vec![
        ("default", d()),
        ("traditional-3dof", RunSpec { model: ModelVariant::Traditional3Dof, ..d() }),
        ("traditional-2dof", RunSpec { model: ModelVariant::Traditional2Dof, ..d() }),
        ("bench", Preset::Rig.spec_over(d())),
        ("fig11-700rpm-1200", Preset::Fig11HighSpeedLowDamping.spec_over(d())),
        (
            "harmonic-road-seed5-class-c-100rpm",
            RunSpec {
                road_generator: RoadGenerator::Harmonic,
                seed: 5,
                road_class: RoadClass::C,
                speed_rpm: 100.0,
                ..d()
            },
        ),
        ("flat-road", RunSpec { road_generator: RoadGenerator::Flat, duration_s: 4.0, transient_s: 1.0, ..d() }),
        ("two-phase-inverter", {
            let mut s = RunSpec { duration_s: 4.0, transient_s: 1.0, ..d() };
            s.motor.inverter = InverterModel::TwoPhase;
            s
        }),
        (
            "vehicle-dof-2khz",
            RunSpec {
                longitudinal: LongitudinalModel::VehicleDof,
                duration_s: 5.0,
                output_rate_hz: 2000.0,
                time_step_s: 1.0e-4,
                ..d()
            },
        ),
    ]
}

fn fnv1a(values: &[f64]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for v in values {
        for b in v.to_bits().to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    format!("{h:016x}")
}

/// Collects the samples a run delivers, for a run that ends in an error.
#[derive(Default)]
struct Collect(Vec<Vec<f64>>);

impl hddas_core::RunObserver for Collect {
    fn on_chunk(&mut self, chunk: &hddas_core::SignalChunk, _: f64) -> std::ops::ControlFlow<()> {
        self.0.resize(chunk.columns.len(), Vec::new());
        for (all, part) in self.0.iter_mut().zip(&chunk.columns) {
            all.extend_from_slice(part);
        }
        std::ops::ControlFlow::Continue(())
    }
}

fn histories_of(columns: &[Vec<f64>]) -> serde_json::Map<String, Value> {
    Signal::ALL
        .iter()
        .map(|&s| {
            let c = &columns[s.index()];
            (
                s.name().to_string(),
                json!({
                    "samples": c.len(),
                    "fnv1a64": fnv1a(c),
                    "first": c[0], "middle": c[c.len() / 2], "last": c[c.len() - 1],
                }),
            )
        })
        .collect()
}

fn record(version: u32, spec: &RunSpec) -> Value {
    let modes = LinearModel::for_spec(spec).modes();
    let mut collect = Collect::default();
    // Chunks of 10 samples, so that a run that stops early has delivered most of its samples;
    // and the histories as the observer got them, the result keeping none: the golden files then
    // also hold what a download streams, and show that keeping no histories changes nothing.
    let options = hddas_core::solver::SimOptions { chunk_samples: 10, keep_histories: false };
    let r = match hddas_core::solver::simulate_with(spec, options, &mut collect) {
        Ok(r) => r,
        // A case that ends in contact keeps the error (time, |e|, gap) and the samples delivered
        // before it.
        Err(e @ SimError::RotorStatorContact { .. }) => {
            return json!({
                "spec": spec,
                "error": e,
                "modes": modes,
                "histories": histories_of(&collect.0),
                "spec_version": version,
            });
        }
        Err(e) => panic!("golden run failed: {e}"),
    };
    let indices: Indices = Indices::of_run(&r);
    assert_eq!(r.histories.len(), 0, "a run that keeps no histories keeps none");
    let histories = histories_of(&collect.0);
    let mut out = json!({
        "spec": spec,
        "indices": indices,
        "outcome": r.outcome,
        "modes": modes,
        "sample_rate_hz": r.histories.sample_rate_hz,
        "histories": histories,
    });
    // Version-1 cases were written before cases carried a version: absent means 1.
    if version != 1 {
        out["spec_version"] = json!(version);
    }
    out
}

/// A case's spec as the golden file holds it, read over its version's defaults: a version-1
/// spec written before a field existed gets the value version 1 has for it.
fn golden_spec(case: &Value) -> Value {
    let version = case["spec_version"].as_u64().unwrap_or(1) as u32;
    let mut full = serde_json::to_value(defaults_of(version).unwrap()).unwrap();
    overlay(&mut full, &case["spec"]);
    full
}

#[test]
fn runs_match_the_golden_file_bit_for_bit() {
    let now: serde_json::Map<String, Value> =
        cases().into_iter().map(|(n, v, s)| (n.to_string(), record(v, &s))).collect();
    let text = std::fs::read_to_string(GOLDEN_PATH).expect("golden file present");
    let mut golden: Value = serde_json::from_str(&text).unwrap();
    match std::env::var("HDDAS_BLESS_GOLDEN").ok().as_deref() {
        None => {}
        Some("all") => return write_golden(&Value::Object(now.clone())),
        Some(_) => {
            // Add the new cases; the existing ones stay exactly as they were written.
            let map = golden.as_object_mut().unwrap();
            for (name, case) in &now {
                if !map.contains_key(name) {
                    map.insert(name.clone(), case.clone());
                }
            }
            write_golden(&golden);
        }
    }
    for (name, want) in golden.as_object().unwrap() {
        let got = &now[name];
        assert!(!got.is_null(), "case {name} is in the golden file but no longer run");
        assert_eq!(got["spec_version"], want["spec_version"], "case {name}: run-spec version");
        assert_eq!(got["spec"], golden_spec(want), "case {name}: `spec` differs from the golden file");
        for key in ["indices", "outcome", "error", "modes", "sample_rate_hz", "histories"] {
            // `wall_time_s` is not recorded; everything else must match exactly.
            assert_eq!(&got[key], &want[key], "case {name}: `{key}` differs from the golden file");
        }
    }
    assert_eq!(golden.as_object().unwrap().len(), now.len(), "a case was added: bless it");
}

fn write_golden(value: &Value) {
    let text = serde_json::to_string_pretty(value).unwrap() + "\n";
    std::fs::write(GOLDEN_PATH, text).unwrap();
}
