//! The studies' files (`--csv`, `--json-out`, `--svg`) and the shard/merge round trip, from the
//! real `hddas` binary.

use serde_json::Value;

use crate::common::study_cli;
use study_cli::{bar_count, hddas, path, read, scratch, series_count, write_shards};

fn texts_starting(svg: &str, prefix: &str) -> usize {
    let doc = roxmltree::Document::parse(svg).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("text") && n.text().is_some_and(|t| t.trim_start().starts_with(prefix)))
        .count()
}

const GRID: [&str; 10] = study_cli::CONTACT_GRID;

#[test]
fn sweep_writes_its_csv_json_and_the_papers_figure() {
    let dir = scratch("study-outputs", "sweep");
    let (csv, json, svg) = (path(&dir, "s.csv"), path(&dir, "s.json"), path(&dir, "s.svg"));
    let mut args = vec!["sweep"];
    args.extend(GRID);
    args.extend(["--csv", &csv, "--json-out", &json, "--svg", &svg]);
    let (code, _, err) = hddas(&args);
    assert_eq!(code, 0, "{err}");

    let doc: Value = serde_json::from_str(&read(&json)).unwrap();
    let points = doc["points"].as_array().unwrap();
    assert_eq!(points.len(), 6);
    let contact: Vec<f64> = points.iter().filter_map(|p| p["indices"]["Err"]["time_s"].as_f64()).collect();
    assert!(!contact.is_empty() && contact.len() < 6, "the grid mixes finished and contact cells: {contact:?}");

    let text = read(&csv);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "# study: sweep");
    assert_eq!(lines[1], format!("# query: {}", doc["query"].as_str().unwrap()));
    assert!(lines[1].contains("eccentricity_mm=0.5") && lines[1].contains("road_class=C"), "{}", lines[1]);
    assert_eq!(lines[2], "# speeds_rpm: 100;200;1000");
    assert_eq!(lines[3], "# dampings_ns_per_m: 1200;3600");
    assert!(lines[4].starts_with("speed_rpm,damping_ns_per_m,suspension_deflection_rms_m,"), "{}", lines[4]);
    assert!(lines[4].ends_with(",contact_time_s,stopped"));
    let rows: Vec<Vec<&str>> = lines[5..].iter().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 6);
    for (row, p) in rows.iter().zip(points) {
        assert_eq!(row.len(), 10);
        match p["indices"]["Ok"]["eccentricity_rms_m"].as_f64() {
            Some(e) => assert_eq!(row[5].parse::<f64>().unwrap(), e),
            None => {
                assert_eq!(row[8].parse::<f64>().unwrap(), p["indices"]["Err"]["time_s"].as_f64().unwrap());
                assert_eq!(row[9], "rotor-stator-contact");
            }
        }
    }

    let figure = read(&svg);
    // Six index panels, one line per damping in each.
    assert_eq!(series_count(&figure), 6 * 2);
    // Every contact cell marked with its time in every panel.
    assert_eq!(texts_starting(&figure, "contact "), 6 * contact.len());
    assert!(figure.contains("motor speed (rpm)") && figure.contains("Suspension deflection RMS (mm)"));
}

#[test]
fn sweep_shards_merged_are_byte_for_byte_the_unsharded_sweep() {
    let dir = scratch("study-outputs", "shards");
    let whole = |ext: &str| path(&dir, &format!("whole.{ext}"));
    let merged = |ext: &str| path(&dir, &format!("merged.{ext}"));
    let mut args = vec!["sweep"];
    args.extend(GRID);
    let (csv, json, svg) = (whole("csv"), whole("json"), whole("svg"));
    let mut whole_args = args.clone();
    whole_args.extend(["--csv", &csv, "--json-out", &json, "--svg", &svg, "--json"]);
    let (code, whole_stdout, err) = hddas(&whole_args);
    assert_eq!(code, 0, "{err}");

    let shards: Vec<String> = (1..=3).map(|k| path(&dir, &format!("shard-{k}.json"))).collect();
    for shard in write_shards(&args, &shards) {
        assert_eq!(shard["cells"].as_array().unwrap().len(), 2, "6 cells in 3 shards");
        assert_eq!(shard["study"], "sweep");
    }
    let (csv_m, json_m, svg_m) = (merged("csv"), merged("json"), merged("svg"));
    // Any order of the shard files.
    let (code, merged_stdout, err) = hddas(&[
        "merge",
        &shards[2],
        &shards[0],
        &shards[1],
        "--csv",
        &csv_m,
        "--json-out",
        &json_m,
        "--svg",
        &svg_m,
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(read(&csv_m), read(&csv));
    assert_eq!(read(&json_m), read(&json));
    assert_eq!(read(&svg_m), read(&svg));
    assert_eq!(merged_stdout, whole_stdout);
}

#[test]
fn merge_refuses_mismatched_missing_and_repeated_shards() {
    let dir = scratch("study-outputs", "refuse");
    let shard = |k: &str, speeds: &str, file: &str| {
        let out = path(&dir, file);
        let (code, _, err) = hddas(&[
            "sweep",
            "--speeds-rpm",
            speeds,
            "--dampings-ns-per-m",
            "2300",
            "--duration-s",
            "2",
            "--transient-s",
            "1",
            "--shard",
            k,
            "--shard-out",
            &out,
        ]);
        assert_eq!(code, 0, "{err}");
        out
    };
    let (a, b, other) =
        (shard("1/2", "100,200", "a.json"), shard("2/2", "100,200", "b.json"), shard("2/2", "100,300", "c.json"));
    let (code, _, err) = hddas(&["merge", &a, &other]);
    assert_eq!(code, 2);
    assert!(err.contains("different studies") && err.contains("parameters"), "{err}");
    let (code, _, err) = hddas(&["merge", &a]);
    assert_eq!(code, 2);
    assert!(err.contains("missing shard(s) 2/2"), "{err}");
    let (code, _, err) = hddas(&["merge", &a, &a, &b]);
    assert_eq!(code, 2);
    assert!(err.contains("given twice"), "{err}");
    let (code, _, err) = hddas(&["sweep", "--shard", "1/3", "--csv", "x.csv"]);
    assert_eq!(code, 2, "a shard writes a shard file; the tables come from merge");
    assert!(err.contains("--csv") && err.contains("--shard"), "{err}");
    let (code, _, err) = hddas(&["sweep", "--shard", "4/3"]);
    assert_eq!(code, 2);
    assert!(err.contains("--shard") && err.contains("1 ≤ K ≤ N"), "{err}");
}

#[test]
fn compare_writes_its_ratios_as_csv_json_and_svg() {
    let dir = scratch("study-outputs", "compare");
    let (csv, json, svg) = (path(&dir, "c.csv"), path(&dir, "c.json"), path(&dir, "c.svg"));
    let (code, _, err) = hddas(&["compare", "--duration-s", "3", "--csv", &csv, "--json-out", &json, "--svg", &svg]);
    assert_eq!(code, 0, "{err}");
    let doc: Value = serde_json::from_str(&read(&json)).unwrap();
    let text = read(&csv);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "# study: compare");
    assert_eq!(lines[1], format!("# query: {}", doc["query"].as_str().unwrap()));
    let header = lines.iter().position(|l| !l.starts_with('#')).unwrap();
    assert!(lines[header].starts_with("index,unit,hdd_as,"));
    let rows = &lines[header + 1..];
    assert_eq!(rows.len(), 6);
    for (row, ratio) in rows.iter().zip(doc["comparison"]["ratios"].as_array().unwrap()) {
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(cells[0], ratio[0].as_str().unwrap());
        assert_eq!(cells[5].parse::<f64>().unwrap(), ratio[1].as_f64().unwrap());
        assert_eq!(cells[6].parse::<f64>().unwrap(), ratio[2].as_f64().unwrap());
    }
    assert_eq!(bar_count(&read(&svg)), 6 * 2, "per index, a bar per traditional model");
}

#[test]
fn transmissibility_writes_its_rows_as_csv_json_and_svg() {
    let dir = scratch("study-outputs", "transmissibility");
    let (csv, json, svg) = (path(&dir, "t.csv"), path(&dir, "t.json"), path(&dir, "t.svg"));
    let (code, _, err) = hddas(&[
        "transmissibility",
        "--duration-s",
        "6",
        "--segment-s",
        "2",
        "--frequencies-hz",
        "1,8",
        "--csv",
        &csv,
        "--json-out",
        &json,
        "--svg",
        &svg,
    ]);
    assert_eq!(code, 0, "{err}");
    let doc: Value = serde_json::from_str(&read(&json)).unwrap();
    let rows = doc["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 4 * 2);
    let text = read(&csv);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "# study: transmissibility");
    assert_eq!(lines[1], format!("# query: {}", doc["query"].as_str().unwrap()));
    assert!(lines.contains(&"# frequencies_hz: 1;8"));
    let header = lines.iter().position(|l| !l.starts_with('#')).unwrap();
    assert_eq!(lines[header], "response,frequency_hz,run_db,coherence,linear_db");
    for (line, row) in lines[header + 1..].iter().zip(rows) {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells[0], row["response"].as_str().unwrap());
        assert_eq!(cells[4].parse::<f64>().unwrap(), row["linear_db"].as_f64().unwrap());
    }
    // Four responses, each the run's estimate and the linear FRF.
    assert_eq!(series_count(&read(&svg)), 4 * 2);
}

#[test]
fn bench_writes_its_spectrum_peaks_and_phase_current() {
    let dir = scratch("study-outputs", "bench");
    let (csv, json, svg, current) =
        (path(&dir, "b.csv"), path(&dir, "b.json"), path(&dir, "b.svg"), path(&dir, "i.csv"));
    let (code, _, err) =
        hddas(&["bench", "--csv", &csv, "--json-out", &json, "--svg", &svg, "--current-csv", &current]);
    assert_eq!(code, 0, "{err}");
    let doc: Value = serde_json::from_str(&read(&json)).unwrap();
    assert_eq!(doc["spec"]["vehicle"]["sprung_mass_kg"].as_f64(), Some(258.6), "the bench preset is the base");
    let report = &doc["report"];
    let freqs = report["frequency_hz"].as_array().unwrap();
    assert_eq!(freqs.first().and_then(Value::as_f64), Some(1.0));
    assert_eq!(freqs.last().and_then(Value::as_f64), Some(70.0));
    let peaks: Vec<f64> = report["peaks"].as_array().unwrap().iter().map(|p| p["x"].as_f64().unwrap()).collect();
    // The wheel-hop and rotor–stator modes (which move the rotor) each have a peak within their
    // half-power half-width ζ f_n plus one 0.5 Hz bin.
    for name in ["wheel hop", "rotor–stator"] {
        let mode = doc["modes"].as_array().unwrap().iter().find(|m| m["name"] == name).unwrap();
        let (f_n, zeta) = (mode["natural_frequency_hz"].as_f64().unwrap(), mode["damping_ratio"].as_f64().unwrap());
        assert!(peaks.iter().any(|p| (p - f_n).abs() <= zeta * f_n + 0.5), "{name} at {f_n} Hz: peaks {peaks:?}");
    }

    let text = read(&csv);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "# study: bench");
    assert_eq!(lines[1], format!("# query: {}", doc["query"].as_str().unwrap()));
    assert!(lines[1].contains("speed_rpm=196.5"), "{}", lines[1]);
    let header = lines.iter().position(|l| !l.starts_with('#')).unwrap();
    assert_eq!(lines[header], "frequency_hz,accel_asd_mps2_per_sqrt_hz,accel_asd_db,peak");
    let rows = &lines[header + 1..];
    assert_eq!(rows.len(), freqs.len());
    assert_eq!(rows.iter().filter(|r| r.ends_with(",peak")).count(), peaks.len());

    let current_text = read(&current);
    let current_rows = current_text.lines().filter(|l| !l.starts_with('#')).skip(1).count();
    assert_eq!(current_rows, report["current_a_a"].as_array().unwrap().len());

    let figure = read(&svg);
    assert_eq!(series_count(&figure), 2, "the spectrum and the phase current");
    assert_eq!(texts_starting(&figure, "peak "), peaks.len());
}

const CAMPBELL: [&str; 10] =
    ["campbell", "--from-rpm", "300", "--to-rpm", "900", "--speed-count", "3", "--seeds", "1,2", "--duration-s"];

#[test]
fn campbell_writes_its_frequency_by_speed_table_and_spectrogram() {
    let dir = scratch("study-outputs", "campbell");
    let (csv, json, svg) = (path(&dir, "c.csv"), path(&dir, "c.json"), path(&dir, "c.svg"));
    let mut args = CAMPBELL.to_vec();
    args.extend(["3", "--csv", &csv, "--json-out", &json, "--svg", &svg]);
    let (code, _, err) = hddas(&args);
    assert_eq!(code, 0, "{err}");
    let doc: Value = serde_json::from_str(&read(&json)).unwrap();
    assert_eq!(doc["speeds_rpm"], serde_json::json!([300.0, 600.0, 900.0]));
    let freqs: Vec<f64> = doc["frequency_hz"].as_array().unwrap().iter().map(|f| f.as_f64().unwrap()).collect();
    assert_eq!(freqs.len(), 501, "1 Hz bins to the 500 Hz Nyquist frequency of the 1 kHz output");
    let signals = doc["signals"].as_array().unwrap();
    let names: Vec<&str> = signals.iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["eccentricity_m", "ump_fy_n", "driving_force_n", "load_torque_nm"]);
    for s in signals {
        let by_speed = s["asd_by_speed"].as_array().unwrap();
        assert_eq!(by_speed.len(), 3);
        assert!(by_speed.iter().all(|row| row.as_array().unwrap().len() == freqs.len()));
    }
    // The torque ripple of a three-phase machine at 6p× the rotation frequency stands out in T_L:
    // at 900 rpm its bin is above the bins 3 Hz either side.
    let six_p = doc["rotor_orders_hz"][2][2]["frequency_hz"].as_f64().unwrap();
    let k = freqs.iter().position(|f| (f - six_p).abs() < 0.5).unwrap();
    let tl = &signals[3]["asd_by_speed"][2];
    let at = |k: usize| tl[k].as_f64().unwrap();
    assert!(
        at(k) > 3.0 * at(k - 3) && at(k) > 3.0 * at(k + 3),
        "6p× = {six_p} Hz: {} vs {}, {}",
        at(k),
        at(k - 3),
        at(k + 3)
    );

    let text = read(&csv);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "# study: campbell");
    assert_eq!(lines[1], format!("# query: {}", doc["query"].as_str().unwrap()));
    assert!(lines.contains(&"# seeds: 1;2") && lines.contains(&"# speeds_rpm: 300;600;900"));
    let header = lines.iter().position(|l| !l.starts_with('#')).unwrap();
    assert_eq!(lines[header], "signal,unit,speed_rpm,frequency_hz,asd_mean");
    assert_eq!(lines.len() - header - 1, 4 * 3 * freqs.len());

    // Four spectrograms, each with the four rotor orders and the three natural frequencies, and
    // the 12× order where the runs show it (the driving force and the load torque).
    assert_eq!(series_count(&read(&svg)), 4 * (4 + 3) + 2);
}

#[test]
fn campbell_shards_merged_are_byte_for_byte_the_unsharded_diagram() {
    let dir = scratch("study-outputs", "campbell-shards");
    let mut args = CAMPBELL.to_vec();
    args.push("2");
    args.extend(["--transient-s", "1"]);
    let (csv, json, svg) = (path(&dir, "w.csv"), path(&dir, "w.json"), path(&dir, "w.svg"));
    let mut whole = args.clone();
    whole.extend(["--csv", &csv, "--json-out", &json, "--svg", &svg]);
    let (code, _, err) = hddas(&whole);
    assert_eq!(code, 0, "{err}");
    let shards: Vec<String> = (1..=3).map(|k| path(&dir, &format!("c-{k}.json"))).collect();
    write_shards(&args, &shards);
    let (csv_m, json_m, svg_m) = (path(&dir, "m.csv"), path(&dir, "m.json"), path(&dir, "m.svg"));
    let (code, _, err) =
        hddas(&["merge", &shards[1], &shards[2], &shards[0], "--csv", &csv_m, "--json-out", &json_m, "--svg", &svg_m]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(read(&csv_m), read(&csv));
    assert_eq!(read(&json_m), read(&json));
    assert_eq!(read(&svg_m), read(&svg));
}
