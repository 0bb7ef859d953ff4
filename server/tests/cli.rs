//! The `hddas` binary: spec options, reports, exit codes.

use std::process::{Command, Output};

use hddas_core::analysis::indices::Indices;
use hddas_core::analysis::linear_model::LinearModel;
use hddas_core::{Preset, RunSpec, simulate};
use serde_json::Value;

fn hddas(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hddas")).args(args).output().expect("hddas runs")
}

fn stdout_json(out: &Output) -> Value {
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn simulate_json_report_matches_a_direct_run() {
    let out = hddas(&[
        "simulate",
        "--duration-s",
        "1.5",
        "--set",
        "transient_s=0.5",
        "--seed",
        "2",
        "--model",
        "traditional-3dof",
        "--json",
    ]);
    let report = stdout_json(&out);
    let spec = RunSpec::from_pairs([
        ("duration_s", "1.5"),
        ("transient_s", "0.5"),
        ("seed", "2"),
        ("model", "traditional-3dof"),
    ])
    .unwrap();
    let direct = simulate(&spec, &mut ()).unwrap();
    assert_eq!(report["spec"], serde_json::to_value(&spec).unwrap());
    for (name, value) in Indices::of_run(&direct).entries() {
        assert_eq!(report["indices"][name].as_f64().unwrap().to_bits(), value.to_bits(), "{name}");
    }
    assert_eq!(
        report["natural_frequencies"].as_array().unwrap().len(),
        LinearModel::for_spec(&direct.spec).modes().len()
    );
    assert_eq!(report["outcome"]["steps"], direct.outcome.steps);
    assert!(report["wall_time_s"].as_f64().unwrap() >= 0.0);
    // The link opens the same run on the dashboard.
    let link = report["link"].as_str().unwrap();
    let query = link.strip_prefix("http://127.0.0.1:8080/?").unwrap_or_else(|| panic!("{link}"));
    assert_eq!(query, report["query"].as_str().unwrap());
    let pairs: Vec<(&str, &str)> = query.split('&').filter_map(|p| p.split_once('=')).collect();
    assert_eq!(pairs[0], ("v", hddas_core::run_spec::SPEC_VERSION.to_string().as_str()));
    assert_eq!(RunSpec::from_link_pairs(pairs).unwrap(), spec);
}

#[test]
fn spec_file_then_preset_then_flags() {
    let path = std::env::temp_dir().join(format!("hddas-cli-spec-{}.json", std::process::id()));
    std::fs::write(&path, r#"{"eccentricity_mm": 0.2, "speed_rpm": 300}"#).unwrap();
    let out = hddas(&[
        "modes",
        "--json",
        "--spec",
        path.to_str().unwrap(),
        "--preset",
        "fig11-high-speed-low-damping",
        "--damping-ns-per-m",
        "1700",
    ]);
    let report = stdout_json(&out);
    // File: e₀; preset overrides the speed and damping; the flag overrides the damping again.
    assert_eq!(report["spec"]["eccentricity_mm"], 0.2);
    assert_eq!(report["spec"]["speed_rpm"], 700.0);
    assert_eq!(report["spec"]["damping_ns_per_m"], 1700.0);
    let _ = std::fs::remove_file(path);
}

#[test]
fn modes_json_is_the_linear_model_of_the_preset() {
    let report = stdout_json(&hddas(&["modes", "--preset", "bench", "--json"]));
    let expected = serde_json::to_value(LinearModel::for_spec(&Preset::Rig.spec()).modes()).unwrap();
    assert_eq!(report["modes"], expected);
    assert_eq!(report["spec"], serde_json::to_value(Preset::Rig.spec()).unwrap());
}

#[test]
fn refused_input_exits_2_naming_the_field() {
    for (args, field, allowed) in [
        (&["simulate", "--damping-ns-per-m", "99999"][..], "damping_ns_per_m", "200 to 10000"),
        (&["simulate", "--speed-rpm", "abc"][..], "speed_rpm", "a number"),
        (&["modes", "--set", "vehicle.sprung_mass_kg=1e9"][..], "vehicle.sprung_mass_kg", "50 to 2000"),
    ] {
        let out = hddas(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(&format!("field:   {field}")), "{args:?}: {err}");
        assert!(err.contains(allowed), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let out = hddas(&["simulate", "--preset", "nope"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("fig15"));
}

#[test]
fn csv_file_has_a_row_per_sample() {
    let path = std::env::temp_dir().join(format!("hddas-cli-{}.csv", std::process::id()));
    let out = hddas(&["simulate", "--duration-s", "1", "--set", "transient_s=0.25", "--csv", path.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&path).unwrap();
    // The `#` lines of `/api/run.csv`, then the header and the rows.
    let spec = RunSpec::from_pairs([("duration_s", "1"), ("transient_s", "0.25")]).unwrap();
    let mut head = Vec::new();
    hddas_server::http::downloads::csv_header(&spec, &mut head).unwrap();
    assert!(text.starts_with(std::str::from_utf8(&head).unwrap()), "{}", &text[..400]);
    assert!(text.lines().nth(3).unwrap().starts_with("time_s,road_height_m,"));
    assert_eq!(text.lines().count(), 3 + 1 + 1000, "3 # lines, header, 1 s at 1 kHz");
    assert!(String::from_utf8_lossy(&out.stdout).contains("sprung_accel_rms_mps2"));
    let _ = std::fs::remove_file(path);
}

#[test]
fn serve_refuses_a_missing_static_dir() {
    let out = hddas(&["serve", "--port", "0", "--static-dir", "/nonexistent/hddas-static"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--static-dir"));
}

#[test]
fn rust_log_turns_on_the_request_log() {
    use std::io::{BufRead, BufReader, Read, Write};
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_hddas"))
        .args(["serve", "--port", "0"])
        .env("RUST_LOG", "tower_http=debug")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("hddas starts");
    let mut first = String::new();
    // Kept open until the server is gone: a closed pipe would fail its next `println!`.
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    stdout.read_line(&mut first).unwrap();
    let addr = first.trim().rsplit("http://").next().unwrap().trim_end_matches('/').to_string();
    let mut stream = std::net::TcpStream::connect(&addr).unwrap();
    write!(stream, "GET /api/presets HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n").unwrap();
    let mut response = String::new();
    stream.read_to_string(&mut response).unwrap();
    assert!(response.starts_with("HTTP/1.1 200"), "{response}");
    child.kill().unwrap();
    let _ = child.wait();
    drop(stdout);
    let mut log = String::new();
    child.stderr.take().unwrap().read_to_string(&mut log).unwrap();
    assert!(log.contains("/api/presets"), "the request's span names its path: {log}");
    assert!(log.contains("finished processing request"), "a line per response: {log}");
}

/// A spec whose run takes tens of seconds: a refusal that comes fast came before the run.
const COSTLY: [&str; 4] = ["--duration-s", "60", "--time-step-s", "0.000001"];

#[test]
fn spec_from_an_endless_file_is_refused_after_a_bounded_read() {
    let started = std::time::Instant::now();
    let out = hddas(&["simulate", "--spec", "/dev/zero"]);
    assert!(started.elapsed() < std::time::Duration::from_secs(10), "took {:?}", started.elapsed());
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("too large") && err.contains("at most 65536 bytes"), "{err}");
}

#[test]
fn unwritable_csv_path_is_refused_before_the_run() {
    let dir = std::env::temp_dir();
    for path in ["/nonexistent-hddas-dir/run.csv", dir.to_str().unwrap()] {
        let started = std::time::Instant::now();
        let mut args = vec!["simulate", "--csv", path];
        args.extend(COSTLY);
        let out = hddas(&args);
        assert!(started.elapsed() < std::time::Duration::from_secs(10), "{path}: the run was started");
        assert_eq!(out.status.code(), Some(1), "{path}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--csv") && err.contains(path), "{err}");
    }
    // The check leaves no file behind when the run then fails.
    let path = dir.join(format!("hddas-cli-failed-{}.csv", std::process::id()));
    let contact = ["simulate", "--road-class", "H", "--speed-rpm", "700", "--eccentricity-mm", "0.5"];
    let out = hddas(&[&contact[..], &["--csv", path.to_str().unwrap()]].concat());
    assert_eq!(out.status.code(), Some(1));
    assert!(!path.exists(), "{} left behind", path.display());
}

#[test]
fn failed_simulate_json_prints_a_json_error_with_the_exit_code_kept() {
    // A refused spec: 2, with the HTTP endpoints' spec error body.
    let out = hddas(&["simulate", "--json", "--damping-ns-per-m", "99999"]);
    assert_eq!(out.status.code(), Some(2));
    let error = &serde_json::from_slice::<Value>(&out.stdout).unwrap()["error"];
    assert_eq!(error["kind"], "spec");
    assert_eq!(error["field"], "damping_ns_per_m");
    assert_eq!(error["value"], "99999");
    assert!(error["allowed"].as_str().unwrap().contains("10000"));
    assert!(error["message"].is_string());
    // A failed run: 1, with the run's error.
    let out = hddas(&["simulate", "--json", "--road-class", "H", "--speed-rpm", "700", "--eccentricity-mm", "0.5"]);
    assert_eq!(out.status.code(), Some(1));
    let error = &serde_json::from_slice::<Value>(&out.stdout).unwrap()["error"];
    assert_eq!(error["kind"], "rotor-stator-contact");
    assert!(error["time_s"].is_number() && error["message"].as_str().unwrap().contains("air gap"));
    // The CLI's own errors too: a path that cannot be written, an unknown preset.
    let out = hddas(&["simulate", "--json", "--csv", "/nonexistent-hddas-dir/run.csv"]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(serde_json::from_slice::<Value>(&out.stdout).unwrap()["error"]["kind"], "io");
    let out = hddas(&["simulate", "--json", "--preset", "nope"]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(serde_json::from_slice::<Value>(&out.stdout).unwrap()["error"]["kind"], "usage");
}
