//! Property test over the whole accepted parameter box: every field drawn over its declared
//! range (from the field table, so a new field is covered as soon as it is declared), with
//! short runs to keep the test fast. Every spec the field table accepts and the default server
//! budget admits runs to its end with finite results, or stops with a typed run error; every
//! spec it refuses is refused with a typed error naming a field.
//!
//! The cases come from a fixed seed (the same cases every run; `HDDAS_PROPTEST_SEED=<u64>`
//! explores others).

use std::cell::Cell;

use hddas_core::run_spec::CostBudget;
use hddas_core::run_spec::field_table::{FieldKind, fields};
use hddas_core::{RunSpec, SimError, simulate};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use serde_json::Value;

/// The default budget of `hddas serve` (`ServerLimits::default()` in the server crate).
const SERVER_BUDGET: CostBudget =
    CostBudget { max_compute_steps: 10_000_000, max_samples: 250_000, max_duration_s: 120.0 };

const CASES: u32 = 128;

fn runner(cases: u32) -> TestRunner {
    let seed: u64 = std::env::var("HDDAS_PROPTEST_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(20_260_101);
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    let config = Config { cases, failure_persistence: None, ..Config::default() };
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &bytes))
}

/// A value over a numeric range: log-uniform over ranges of positive numbers wider than two
/// decades (stiffnesses, resistances …), uniform otherwise.
fn number_in(min: f64, max: f64) -> BoxedStrategy<f64> {
    if min > 0.0 && max / min > 100.0 {
        (min.ln()..=max.ln()).prop_map(move |l: f64| l.exp().clamp(min, max)).boxed()
    } else {
        (min..=max).boxed()
    }
}

/// One value for each leaf field of the spec, over its declared range or choices.
fn field_values() -> BoxedStrategy<Vec<(String, Value)>> {
    let per_field: Vec<BoxedStrategy<(String, Value)>> = fields()
        .iter()
        .map(|f| {
            let name = f.name.clone();
            match &f.kind {
                FieldKind::Number { min, max } => {
                    number_in(*min, *max).prop_map(move |v| (name.clone(), Value::from(v))).boxed()
                }
                FieldKind::Integer { min, max } => {
                    // Seeds span 2^53: draw them, and every other integer, uniformly.
                    (*min..=*max).prop_map(move |v| (name.clone(), Value::from(v))).boxed()
                }
                FieldKind::Choice { options, .. } => {
                    proptest::sample::select(options.clone()).prop_map(move |v| (name.clone(), Value::from(v))).boxed()
                }
                FieldKind::Boolean => any::<bool>().prop_map(move |v| (name.clone(), Value::from(v))).boxed(),
            }
        })
        .collect();
    per_field.boxed()
}

/// The whole box, with the run kept short (0.5–1 s at steps of 20 µs to 0.5 ms), the output
/// rate a whole fraction of the solver rate, a winding the real-time UMP model supports in three
/// cases of four (6·p·q slots; the fourth keeps the drawn slot count, mostly refused), and the
/// optional mechanisms (slot openings, rotor-fixed eccentricity, rigid-ring tyre) drawn in half
/// of the cases and off in the other half.
fn spec_json() -> impl Strategy<Value = Value> {
    let shape = (0.5f64..=1.0, 0.0f64..=1.0, number_in(2.0e-5, 5.0e-4), 1u32..=20, 1u32..=2, 0u8..4, any::<bool>());
    (field_values(), shape).prop_map(|(values, (duration, transient_share, step, k, q, winding, mechanisms))| {
        let mut root = serde_json::to_value(RunSpec::default()).unwrap();
        for (name, value) in values {
            let mut slot = &mut root;
            for key in name.split('.') {
                slot = slot.get_mut(key).unwrap();
            }
            *slot = value;
        }
        root["duration_s"] = duration.into();
        root["transient_s"] = (transient_share * (duration - 0.5)).into();
        root["time_step_s"] = step.into();
        root["output_rate_hz"] = (1.0 / (f64::from(k) * step)).clamp(10.0, 20_000.0).into();
        if !mechanisms {
            // Half of the cases with the optional mechanisms off: each has limits of its own
            // (the rigid ring's step, the slot openings' width, e₀ + e_d ≤ g/4), and drawn
            // all together they would refuse most of the box.
            root["motor"]["slotting"] = "smooth".into();
            root["dynamic_eccentricity_mm"] = 0.0.into();
            root["vehicle"]["tyre_model"] = "brush".into();
        }
        if winding != 0 {
            let p = root["motor"]["pole_pairs"].as_u64().unwrap();
            let slots = (6 * p * u64::from(q)).min(240);
            root["motor"]["slots"] = slots.into();
            let pitch = root["motor"]["coil_pitch_slots"].as_u64().unwrap().min(slots);
            root["motor"]["coil_pitch_slots"] = pitch.into();
        }
        root
    })
}

#[test]
fn every_accepted_spec_runs_to_its_end_with_finite_results_or_a_typed_error() {
    let (ran, refused, failed) = (Cell::new(0), Cell::new(0), Cell::new(0));
    runner(CASES)
        .run(&spec_json(), |json| {
            let spec = match RunSpec::from_json_value(json) {
                Err(err) => {
                    refused.set(refused.get() + 1);
                    prop_assert!(
                        hddas_core::run_spec::field_table::field(&err.field).is_some(),
                        "refused naming `{}`, not a field: {err}",
                        err.field
                    );
                    prop_assert!(!err.message.is_empty() && !err.allowed.is_empty(), "{err:?}");
                    return Ok(());
                }
                Ok(spec) => spec,
            };
            let cost = match SERVER_BUDGET.check(&spec) {
                Err(over) => {
                    prop_assert!(!over.fields.is_empty(), "{over:?}");
                    return Ok(());
                }
                Ok(cost) => cost,
            };
            match simulate(&spec, &mut ()) {
                Ok(result) => {
                    ran.set(ran.get() + 1);
                    prop_assert_eq!(result.outcome.steps as u64, cost.steps);
                    prop_assert_eq!(result.histories.len() as u64, cost.samples);
                    for column in &result.histories.columns {
                        prop_assert!(column.iter().all(|v| v.is_finite()), "a non-finite sample");
                    }
                    let indices = hddas_core::analysis::indices::Indices::of_run(&result);
                    for (name, value) in indices.entries() {
                        prop_assert!(value.is_finite(), "{} = {}", name, value);
                    }
                }
                Err(SimError::RotorStatorContact { time_s, .. } | SimError::NonFinite { time_s, .. }) => {
                    failed.set(failed.get() + 1);
                    prop_assert!((0.0..=spec.duration_s).contains(&time_s), "stopped at t = {time_s}");
                }
                Err(other) => prop_assert!(false, "an accepted spec stopped with {other:?}"),
            }
            Ok(())
        })
        .unwrap();
    let (ran, failed, refused) = (ran.get(), failed.get(), refused.get());
    eprintln!("{CASES} specs: {ran} ran to their end, {failed} stopped with a run error, {refused} refused");
    assert!(ran >= CASES / 8, "too few specs ran ({ran} of {CASES}): the box is not exercised");
}
