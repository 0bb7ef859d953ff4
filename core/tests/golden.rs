//! Golden runs: the same spec gives the same indices, outcome, modes and histories, bit for
//! bit, as the code that wrote `tests/golden/runs.json`. Restructuring the solver, the analysis
//! or the spec must not move a single bit of these; a change of physics must rewrite the file
//! on purpose (`HDDAS_BLESS_GOLDEN=1 cargo test -p hddas-core --test golden`) and say why.
//!
//! Histories are compared through one FNV-1a 64 hash of the f64 bit patterns per signal (the
//! file stays small), with the first, middle and last sample kept in clear for a diagnosis.

use hddas_core::Preset;
use hddas_core::analysis::indices::Indices;
use hddas_core::analysis::linear_model::LinearModel;
use hddas_core::params::InverterModel;
use hddas_core::spec::{LongitudinalModel, ModelVariant, RoadClass, RoadGenerator, RunSpec};
use hddas_core::{Signal, simulate};
use serde_json::{Value, json};

const GOLDEN_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/runs.json");

/// The cases: every model variant, road generator, inverter and longitudinal model, the
/// bench preset and a Fig. 11 corner.
fn cases() -> Vec<(&'static str, RunSpec)> {
    let d = RunSpec::default;
    vec![
        ("default", d()),
        ("traditional-3dof", RunSpec { model: ModelVariant::Traditional3Dof, ..d() }),
        ("traditional-2dof", RunSpec { model: ModelVariant::Traditional2Dof, ..d() }),
        ("bench", Preset::Bench.spec()),
        ("fig11-700rpm-1200", Preset::Fig11HighSpeedLowDamping.spec()),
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

fn record(spec: &RunSpec) -> Value {
    let r = simulate(spec, &mut ()).unwrap_or_else(|e| panic!("golden run failed: {e}"));
    let indices: Indices = Indices::of_run(&r);
    let modes = LinearModel::for_spec(spec).modes();
    let histories: serde_json::Map<String, Value> = Signal::ALL
        .iter()
        .map(|&s| {
            let c = r.histories.column(s);
            (
                s.name().to_string(),
                json!({
                    "samples": c.len(),
                    "fnv1a64": fnv1a(c),
                    "first": c[0], "middle": c[c.len() / 2], "last": c[c.len() - 1],
                }),
            )
        })
        .collect();
    json!({
        "spec": spec,
        "indices": indices,
        "outcome": r.outcome,
        "modes": modes,
        "sample_rate_hz": r.histories.sample_rate_hz,
        "histories": histories,
    })
}

#[test]
fn runs_match_the_golden_file_bit_for_bit() {
    let now: serde_json::Map<String, Value> = cases().into_iter().map(|(n, s)| (n.to_string(), record(&s))).collect();
    let now = Value::Object(now);
    if std::env::var_os("HDDAS_BLESS_GOLDEN").is_some() {
        let text = serde_json::to_string_pretty(&now).unwrap() + "\n";
        std::fs::write(GOLDEN_PATH, text).unwrap();
        return;
    }
    let text = std::fs::read_to_string(GOLDEN_PATH).expect("golden file present");
    let golden: Value = serde_json::from_str(&text).unwrap();
    for (name, want) in golden.as_object().unwrap() {
        let got = &now[name];
        assert!(!got.is_null(), "case {name} is in the golden file but no longer run");
        for key in ["spec", "indices", "outcome", "modes", "sample_rate_hz", "histories"] {
            // `wall_time_s` is not recorded; everything else must match exactly.
            assert_eq!(&got[key], &want[key], "case {name}: `{key}` differs from the golden file");
        }
    }
    assert_eq!(golden.as_object().unwrap().len(), now.as_object().unwrap().len(), "a case was added: bless it");
}
