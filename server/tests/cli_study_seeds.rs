//! `--seeds` on the studies from the real `hddas` binary: the spread over road seeds in the CSV
//! and JSON (mean, sample standard deviation, min, max of the seeds that finished), a band in the
//! figure, and the shard/merge round trip over grid × seeds.

use serde_json::Value;

use crate::common::study_cli;
use study_cli::{bar_count, hddas, read, scratch, series_count, write_shards};

/// Mean and sample standard deviation, the closed forms the CSV must hold.
fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    (mean, (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt())
}

const GRID: [&str; 8] =
    ["--speeds-rpm", "200,400", "--dampings-ns-per-m", "2300", "--duration-s", "2", "--transient-s", "1"];

#[test]
fn sweep_with_seeds_gives_each_index_mean_and_spread_and_a_band() {
    let dir = scratch("study-seeds", "sweep");
    let (csv, json, svg) = (
        dir.join("s.csv").display().to_string(),
        dir.join("s.json").display().to_string(),
        dir.join("s.svg").display().to_string(),
    );
    let mut args = vec!["sweep"];
    args.extend(GRID);
    args.extend(["--seeds", "1,2,3", "--csv", &csv, "--json-out", &json, "--svg", &svg]);
    let (code, _, err) = hddas(&args);
    assert_eq!(code, 0, "{err}");
    let doc: Value = serde_json::from_str(&read(&json)).unwrap();
    let points = doc["points"].as_array().unwrap();
    assert_eq!(points.len(), 2 * 3, "grid × seeds");
    assert_eq!(points[4]["seed"], 2, "seeds innermost");
    assert_eq!(doc["seeds"], serde_json::json!([1, 2, 3]));
    let text = read(&csv);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[4], "# seeds: 1;2;3");
    let header: Vec<&str> = lines[6].split(',').collect();
    assert_eq!(&header[..4], ["speed_rpm", "damping_ns_per_m", "finished_seeds", "contact_seeds"]);
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for (row, group) in lines[7..].iter().zip(points.chunks(3)) {
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(cells[2], "3");
        let values: Vec<f64> =
            group.iter().map(|p| p["indices"]["Ok"]["sprung_accel_rms_mps2"].as_f64().unwrap()).collect();
        let (mean, std) = mean_std(&values);
        let got = |c: &str| cells[col(c)].parse::<f64>().unwrap();
        assert!((got("sprung_accel_rms_mps2_mean") - mean).abs() <= 1e-15 * mean);
        assert!((got("sprung_accel_rms_mps2_std") - std).abs() <= 1e-12 * mean);
        assert_eq!(got("sprung_accel_rms_mps2_min"), values.iter().copied().fold(f64::INFINITY, f64::min));
        assert_eq!(got("sprung_accel_rms_mps2_max"), values.iter().copied().fold(f64::NEG_INFINITY, f64::max));
        assert!(std > 0.0, "different roads give different indices");
    }
    // Six panels, each the mean line and its two band lines for the one damping.
    assert_eq!(series_count(&read(&svg)), 6 * 3);
}

#[test]
fn one_seed_given_is_the_sweep_of_that_seed() {
    let dir = scratch("study-seeds", "one");
    let (a, b) = (dir.join("a.csv").display().to_string(), dir.join("b.csv").display().to_string());
    let mut args = vec!["sweep"];
    args.extend(GRID);
    let mut seeds = args.clone();
    seeds.extend(["--seeds", "5", "--csv", &a]);
    let mut seed = args.clone();
    seed.extend(["--seed", "5", "--csv", &b]);
    assert_eq!(hddas(&seeds).0, 0);
    assert_eq!(hddas(&seed).0, 0);
    // The rows (after the comment lines, whose query names the base spec's own seed) agree.
    let rows = |p: &str| read(p).lines().filter(|l| !l.starts_with('#')).map(String::from).collect::<Vec<_>>();
    assert_eq!(rows(&a), rows(&b));
}

#[test]
fn sweep_shards_over_grid_and_seeds_merge_to_the_unsharded_files() {
    let dir = scratch("study-seeds", "shards");
    let f = |name: &str| dir.join(name).display().to_string();
    let mut args = vec!["sweep"];
    args.extend(GRID);
    args.extend(["--seeds", "1,2"]);
    let mut whole = args.clone();
    let (csv, json, svg) = (f("w.csv"), f("w.json"), f("w.svg"));
    whole.extend(["--csv", &csv, "--json-out", &json, "--svg", &svg]);
    assert_eq!(hddas(&whole).0, 0);
    let shards: Vec<String> = (1..=3).map(|k| f(&format!("s{k}.json"))).collect();
    for shard in write_shards(&args, &shards) {
        assert_eq!(shard["total_cells"], 4, "2 speeds × 2 seeds");
        assert_eq!(shard["params"]["seeds"], serde_json::json!([1, 2]));
    }
    let (csv_m, json_m, svg_m) = (f("m.csv"), f("m.json"), f("m.svg"));
    let (code, _, err) =
        hddas(&["merge", &shards[1], &shards[2], &shards[0], "--csv", &csv_m, "--json-out", &json_m, "--svg", &svg_m]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(read(&csv_m), read(&csv));
    assert_eq!(read(&json_m), read(&json));
    assert_eq!(read(&svg_m), read(&svg));
}

#[test]
fn compare_bench_and_transmissibility_with_seeds_report_the_spread() {
    let dir = scratch("study-seeds", "others");
    let f = |name: &str| dir.join(name).display().to_string();
    let short = ["--duration-s", "4", "--transient-s", "1", "--seeds", "1,2,3"];

    let (csv, json, svg) = (f("c.csv"), f("c.json"), f("c.svg"));
    let mut args = vec!["compare"];
    args.extend(short);
    args.extend(["--csv", &csv, "--json-out", &json, "--svg", &svg]);
    let (code, _, err) = hddas(&args);
    assert_eq!(code, 0, "{err}");
    let doc: Value = serde_json::from_str(&read(&json)).unwrap();
    let cells = doc["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 9, "3 models × 3 seeds");
    // The 2-DOF ratio of the body acceleration: each seed's ratio, then their mean and std.
    let ratio = |j: usize| {
        cells[6 + j]["indices"]["sprung_accel_rms_mps2"].as_f64().unwrap()
            / cells[j]["indices"]["sprung_accel_rms_mps2"].as_f64().unwrap()
    };
    let (mean, std) = mean_std(&[ratio(0), ratio(1), ratio(2)]);
    let text = read(&csv);
    let header: Vec<&str> = text.lines().find(|l| l.starts_with("index,")).unwrap().split(',').collect();
    let row: Vec<&str> = text.lines().find(|l| l.starts_with("sprung_accel_rms_mps2,")).unwrap().split(',').collect();
    let col = |name: &str| row[header.iter().position(|h| *h == name).unwrap()].parse::<f64>().unwrap();
    assert!((col("traditional_2dof_over_hdd_as_mean") - mean).abs() <= 1e-14 * mean);
    assert!((col("traditional_2dof_over_hdd_as_std") - std).abs() <= 1e-12 * mean);
    assert_eq!(bar_count(&read(&svg)), 6 * 2, "each ratio's mean as a bar (its spread a whisker)");

    let (csv, svg) = (f("b.csv"), f("b.svg"));
    let mut args = vec!["bench"];
    args.extend(short);
    args.extend(["--csv", &csv, "--svg", &svg]);
    let (code, _, err) = hddas(&args);
    assert_eq!(code, 0, "{err}");
    let text = read(&csv);
    assert!(text.contains("# seeds: 1;2;3\n# finished_seeds: 3\n"), "{text}");
    assert!(
        text.contains(
            "\nfrequency_hz,accel_asd_mean,accel_asd_std,accel_asd_min,accel_asd_max,accel_asd_mean_db,peak\n"
        )
    );
    for row in text.lines().filter(|l| !l.starts_with('#') && !l.starts_with("frequency_hz")) {
        let v: Vec<f64> = row.split(',').take(5).map(|x| x.parse().unwrap()).collect();
        assert!(v[3] <= v[1] && v[1] <= v[4] && v[2] >= 0.0, "min ≤ mean ≤ max: {row}");
    }
    assert_eq!(series_count(&read(&svg)), 3 + 1, "mean, band, and the phase current");

    let (csv, svg) = (f("t.csv"), f("t.svg"));
    let mut args = vec!["transmissibility", "--segment-s", "1"];
    args.extend(short);
    args.extend(["--csv", &csv, "--svg", &svg]);
    let (code, _, err) = hddas(&args);
    assert_eq!(code, 0, "{err}");
    let text = read(&csv);
    assert!(text.contains(
        "\nresponse,frequency_hz,run_db_mean,magnitude_mean,magnitude_std,magnitude_min,magnitude_max,linear_db\n"
    ));
    assert_eq!(series_count(&read(&svg)), 4 * 4, "per response: mean, band, linear FRF");
}
