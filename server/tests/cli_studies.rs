//! `hddas sweep` and `hddas compare` against the library.

use hddas_core::RunSpec;
use hddas_core::analysis::indices::Indices;
use hddas_core::analysis::study::compare::compare_models;

use crate::common::study_cli;
use study_cli::hddas;

#[test]
fn sweep_json_reports_every_grid_point_with_the_librarys_indices() {
    let (code, out, err) =
        hddas(&["sweep", "--speeds-rpm", "100,700", "--dampings-ns-per-m", "1200,3600", "--duration-s", "3", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 4);
    let first = &points[0];
    assert_eq!((first["speed_rpm"].as_f64(), first["damping_ns_per_m"].as_f64()), (Some(100.0), Some(1200.0)));
    let spec = RunSpec { speed_rpm: 100.0, damping_ns_per_m: 1200.0, duration_s: 3.0, ..RunSpec::default() };
    let direct = Indices::of_run(&hddas_core::simulate(&spec, &mut ()).unwrap());
    let reported = first["indices"]["Ok"]["suspension_deflection_rms_m"].as_f64().unwrap();
    assert_eq!(reported, direct.suspension_deflection_rms_m);
}

#[test]
fn sweep_refuses_a_grid_point_out_of_range_naming_the_field() {
    let (code, _, err) = hddas(&["sweep", "--speeds-rpm", "100,5000"]);
    assert_eq!(code, 2);
    assert!(err.contains("speed_rpm") && err.contains("50 to 1000"), "{err}");
}

#[test]
fn compare_prints_the_traditional_over_hdd_as_ratios() {
    let (code, out, err) = hddas(&["compare", "--duration-s", "3", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let spec = RunSpec { duration_s: 3.0, ..RunSpec::default() };
    let direct = compare_models(&spec).unwrap();
    let ratios = v["comparison"]["ratios"].as_array().unwrap();
    assert_eq!(ratios.len(), 6);
    assert_eq!(ratios[3][0], "eccentricity_rms_m");
    assert_eq!(ratios[3][1].as_f64().unwrap(), direct.ratios[3].1);
}

#[test]
fn road_transmissibility_from_a_run_agrees_with_the_linear_model_at_wheel_hop() {
    let (code, out, err) = hddas(&["transmissibility", "--duration-s", "30", "--frequencies-hz", "8", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 4);
    for row in rows {
        let (run, lin, coh) =
            (row["run_db"].as_f64().unwrap(), row["linear_db"].as_f64().unwrap(), row["coherence"].as_f64().unwrap());
        assert!(coh > 0.95, "{row}");
        assert!((run - lin).abs() < 1.0, "{row}");
    }
}
