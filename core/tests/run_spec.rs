//! The run spec: defaults, validation messages, share-link round trips, presets.

use hddas_core::Preset;
use hddas_core::model::air_spring::AirSpring;
use hddas_core::run_spec::{ModelVariant, RoadClass, RunSpec};

#[test]
fn defaults_validate_and_expose_the_dashboard_fields() {
    let spec = RunSpec::default();
    spec.validate().unwrap();
    let v = serde_json::to_value(&spec).unwrap();
    for field in ["speed_rpm", "damping_ns_per_m", "eccentricity_mm", "road_class", "seed", "duration_s", "model"] {
        assert!(v.get(field).is_some(), "{field}");
    }
    assert_eq!(v["model"], "hdd-as");
    assert_eq!(v["road_class"], "B");
}

#[test]
fn dashboard_ranges_cover_the_papers_studies() {
    for (rpm, c) in [(100.0, 1200.0), (700.0, 3600.0)] {
        RunSpec { speed_rpm: rpm, damping_ns_per_m: c, ..RunSpec::default() }.validate().unwrap();
    }
    for e in [0.0, 0.5] {
        RunSpec { eccentricity_mm: e, ..RunSpec::default() }.validate().unwrap();
    }
    for class in RoadClass::ALL {
        RunSpec { road_class: class, ..RunSpec::default() }.validate().unwrap();
    }
}

#[test]
fn out_of_range_values_name_the_field_and_the_range() {
    let err = RunSpec { damping_ns_per_m: 99_999.0, ..RunSpec::default() }.validate().unwrap_err();
    assert_eq!(err.field, "damping_ns_per_m");
    assert!(err.allowed.contains("200") && err.allowed.contains("10000") && err.allowed.contains("N·s/m"), "{err:?}");
    let err = RunSpec { speed_rpm: f64::NAN, ..RunSpec::default() }.validate().unwrap_err();
    assert_eq!(err.field, "speed_rpm");
    assert!(err.message.contains("NaN"), "{err:?}");
    // The eccentricity bound follows the air gap.
    let mut spec = RunSpec { eccentricity_mm: 0.3, ..RunSpec::default() };
    spec.motor.air_gap_m = 0.001;
    let err = spec.validate().unwrap_err();
    assert_eq!(err.field, "eccentricity_mm");
    assert!(err.allowed.contains("0.25"), "{err:?}");
}

#[test]
fn json_errors_name_the_field() {
    let err = RunSpec::from_json_str(r#"{"damping_ns_per_m": "abc"}"#).unwrap_err();
    assert_eq!(err.field, "damping_ns_per_m", "{err:?}");
    let err = RunSpec::from_json_str(r#"{"vehicle": {"sprung_mass_kg": true}}"#).unwrap_err();
    assert_eq!(err.field, "vehicle.sprung_mass_kg", "{err:?}");
    let err = RunSpec::from_json_str(r#"{"dampin": 3}"#).unwrap_err();
    assert!(err.message.contains("dampin"), "{err:?}");
    let err = RunSpec::from_json_str(r#"{"model": "hdd"}"#).unwrap_err();
    assert_eq!(err.field, "model");
    assert!(err.message.contains("hdd-as"), "the allowed variants are listed: {err:?}");
    let big = format!(r#"{{"seed": 1, "pad": "{}"}}"#, "x".repeat(70_000));
    assert_eq!(RunSpec::from_json_str(&big).unwrap_err().field, "(request)");
}

#[test]
fn pairs_round_trip_through_share_links() {
    let mut spec = RunSpec {
        speed_rpm: 612.5,
        damping_ns_per_m: 3100.0,
        seed: 42,
        model: ModelVariant::Traditional3Dof,
        road_class: RoadClass::C,
        ..RunSpec::default()
    };
    spec.vehicle.sprung_mass_kg = 258.6;
    spec.eccentricity_mm = 0.1 + 0.2; // not exactly representable: the text must still round-trip
    let pairs = spec.to_pairs_diff();
    let names: Vec<&str> = pairs.iter().map(|(k, _)| k.as_str()).collect();
    assert!(names.contains(&"vehicle.sprung_mass_kg") && names.contains(&"seed"));
    assert!(!names.contains(&"duration_s"), "defaults are left out: {names:?}");
    let back = RunSpec::from_pairs(pairs.iter().map(|(k, v)| (k.as_str(), v.as_str()))).unwrap();
    assert_eq!(back, spec);
    assert!(RunSpec::default().to_pairs_diff().is_empty());
    // Whole numbers are written the way a browser writes them, and fields keep their order.
    let short = RunSpec { damping_ns_per_m: 3600.0, speed_rpm: 700.0, ..RunSpec::default() }.to_pairs_diff();
    assert_eq!(short, vec![("speed_rpm".into(), "700".into()), ("damping_ns_per_m".into(), "3600".into())]);
}

#[test]
fn bad_pairs_name_the_field() {
    let err = RunSpec::from_pairs([("damping_ns_per_m", "abc")]).unwrap_err();
    assert_eq!(err.field, "damping_ns_per_m");
    assert!(err.message.contains("abc"));
    assert_eq!(err.allowed, "a number in 200 to 10000 N·s/m");
    let err = RunSpec::from_pairs([("seed", "-3")]).unwrap_err();
    assert_eq!(err.field, "seed");
    let err = RunSpec::from_pairs([("nonsense", "1")]).unwrap_err();
    assert_eq!(err.field, "nonsense");
    let err = RunSpec::from_pairs([("vehicle", "1")]).unwrap_err();
    assert_eq!(err.field, "vehicle", "a whole group cannot be set from one value");
    let err = RunSpec::from_pairs([("motor.slots", "25")]).unwrap_err();
    assert_eq!(err.field, "motor.slots");
    assert!(err.allowed.contains("24"), "{err:?}");
    RunSpec::from_pairs([("motor.slots", "48"), ("motor.coil_pitch_slots", "6")]).unwrap();
    // A fixed step must divide the output period; the slip-limited rule divides it itself.
    let err = RunSpec::from_pairs([("output_rate_hz", "777"), ("time_step_rule", "fixed")]).unwrap_err();
    assert_eq!(err.field, "output_rate_hz");
    let spec = RunSpec::from_pairs([("output_rate_hz", "777")]).unwrap();
    assert_eq!(spec.steps_per_output(), 2, "1/777 s in two steps of at most 1 ms");
    assert!((spec.effective_time_step_s() - 0.5 / 777.0).abs() < 1e-18);
}

/// The slip-limited rule: the longest whole fraction of the output period with λh ≤ 2, λ the
/// tyre's slip relaxation rate C_s r²/(J v): at the defaults (C_s = 60 kN, r = 0.27 m,
/// J = 0.6 kg·m², so λ = 7 290/v) 1 ms from v = 3.645 m/s (129 rpm), 0.5 ms from 1.82 m/s
/// (64.5 rpm), 1/3 ms from 1.215 m/s (43 rpm); a `time_step_s` that divides the period is kept
/// as it is when the slip allows it.
#[test]
fn the_slip_limited_step_is_the_longest_fraction_of_the_output_period_with_lambda_h_at_most_2() {
    let at = |rpm: f64| RunSpec { speed_rpm: rpm, ..RunSpec::default() };
    let lambda = at(100.0).slip_relaxation_rate_per_s();
    let v = at(100.0).vehicle_speed_mps();
    assert!((lambda - 60_000.0 * 0.27 * 0.27 / (0.6 * v)).abs() < 1e-9 * lambda, "{lambda}");
    for (rpm, step) in
        [(1000.0, 1e-3), (130.0, 1e-3), (128.0, 0.5e-3), (65.0, 0.5e-3), (64.0, 1e-3 / 3.0), (50.0, 1e-3 / 3.0)]
    {
        let spec = at(rpm);
        assert_eq!(spec.effective_time_step_s(), step, "{rpm} rpm");
        assert!(spec.effective_time_step_s() * spec.slip_relaxation_rate_per_s() <= 2.0, "{rpm} rpm");
    }
    for h in [1e-4, 2e-4, 1e-5, 1e-6] {
        assert_eq!(RunSpec { time_step_s: h, ..at(700.0) }.effective_time_step_s(), 1e-3 / (1e-3 / h).round(), "{h}");
    }
    let fixed = RunSpec { time_step_rule: hddas_core::run_spec::TimeStepRule::Fixed, ..at(50.0) };
    assert_eq!(fixed.effective_time_step_s(), 1e-3, "a fixed step is taken as it is");
}

#[test]
fn bench_preset_matches_the_papers_test_bench() {
    let spec = Preset::Rig.spec();
    spec.validate().unwrap();
    assert_eq!(spec.vehicle.sprung_mass_kg, 258.6);
    assert_eq!(spec.road_class, RoadClass::A);
    // 20 km/h, rounded to 0.1 rpm so the link prints short.
    assert_eq!(spec.speed_rpm, 196.5);
    assert!((spec.vehicle_speed_mps() * 3.6 - 20.0).abs() < 0.01);
    let spring = AirSpring::new(&spec.vehicle);
    // α is rounded to six significant digits so the link prints short: k within 1e-5 of itself.
    assert!((spring.stiffness_n_per_m() - 18_000.0).abs() < 1e-5 * 18_000.0, "{}", spring.stiffness_n_per_m());
    let alpha = spec.vehicle.air_spring_area_rate_m.to_string();
    assert!(alpha.trim_start_matches(['-', '0', '.']).len() <= 6, "α prints as {alpha}");
    // The gauge pressure carries the bench load 2534.5 N (the paper's measured initial force).
    assert!((spring.force_n(0.0) - 2534.5).abs() < 1.0);
    // And the adjusted α is what the closed form gives.
    assert!((spec.vehicle.air_spring_area_rate_m - 0.0220).abs() < 2e-4, "{}", spec.vehicle.air_spring_area_rate_m);
    let h = 1e-6;
    let fd = (spring.force_n(h) - spring.force_n(-h)) / (2.0 * h);
    assert!((fd - 18_000.0).abs() < 1e-3 * 18_000.0, "finite difference {fd}");
}

#[test]
fn every_preset_is_valid_and_named() {
    for p in Preset::ALL {
        p.spec().validate().unwrap();
        assert_eq!(Preset::from_name(p.name()), Some(p));
    }
}

#[test]
fn field_table_json_lists_every_dashboard_field_with_its_range_and_the_versions() {
    let schema = RunSpec::field_table_json();
    let fields = schema["fields"].as_array().unwrap();
    let find = |n: &str| fields.iter().find(|f| f["name"] == n).unwrap_or_else(|| panic!("{n}"));
    assert_eq!(find("damping_ns_per_m")["min"], 200.0);
    assert_eq!(find("damping_ns_per_m")["type"], "number");
    assert_eq!(find("speed_rpm")["unit"], "rpm");
    assert_eq!(find("speed_rpm")["control"], "slider");
    assert_eq!(find("model")["options"].as_array().unwrap().len(), 3);
    assert_eq!(find("seed")["type"], "integer");
    assert!(find("vehicle.sprung_mass_kg").get("control").is_none());
    assert_eq!(schema["defaults"]["speed_rpm"], 500.0);
    assert_eq!(schema["version"], hddas_core::run_spec::SPEC_VERSION);
    assert_eq!(schema["versions"][0]["version"], 1);
}

#[test]
fn json_schema_is_standard_with_units_and_labels_as_extensions() {
    let schema = hddas_core::run_spec::field_table::json_schema();
    assert_eq!(schema["$schema"], "https://json-schema.org/draft/2020-12/schema");
    let speed = &schema["properties"]["speed_rpm"];
    assert_eq!(
        (speed["type"].as_str(), speed["minimum"].as_f64(), speed["maximum"].as_f64()),
        (Some("number"), Some(50.0), Some(1000.0))
    );
    assert_eq!(speed["x-unit"], "rpm");
    assert_eq!(speed["x-label"], "Motor speed n");
    assert_eq!(schema["$defs"]["VehicleParams"]["properties"]["sprung_mass_kg"]["x-unit"], "kg");
}
