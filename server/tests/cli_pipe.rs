//! The `hddas` binary in real shell pipes: standard output carries only the data asked for,
//! `-` is standard input or output, `--json` failures are a JSON object on every command, the
//! progress line is for terminals only, and `--link` runs a page's link as the server runs it.
//!
//! The CSV test reads the binary's output with pandas (python3 + pandas, installed by
//! scripts/setup.sh); it fails, saying so, when they are missing.

use crate::common;

use std::io::{Read, Write};
use std::process::{Command, Output, Stdio};

use common::ServeProcess;
use hddas_core::analysis::indices::Indices;
use hddas_core::{RunSpec, simulate};
use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_hddas");

/// `sh -c SCRIPT` with `$HDDAS` set to the binary: a real pipe between real processes.
fn shell(script: &str) -> Output {
    Command::new("sh").arg("-c").arg(script).env("HDDAS", BIN).output().expect("sh runs")
}

fn hddas(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("hddas runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn a_csv_on_stdout_reads_in_pandas_as_exactly_the_samples() {
    // pandas reads standard input: every row a sample, no summary line among them.
    let script = r##"set -o pipefail 2>/dev/null; "$HDDAS" simulate --duration-s 3 --csv - 2>summary.txt | python3 -c '
import json, sys
import pandas as pd
df = pd.read_csv(sys.stdin, comment="#")
print(json.dumps({"rows": len(df), "nan": int(df.isna().sum().sum()), "columns": list(df.columns),
                  "first": {c: float(df[c].iloc[0]) for c in df.columns}, "dtypes": sorted(set(map(str, df.dtypes)))}))
'"##;
    let dir = std::env::temp_dir().join(format!("hddas-pipe-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = Command::new("bash").arg("-c").arg(script).current_dir(&dir).env("HDDAS", BIN).output().unwrap();
    assert!(
        out.status.success(),
        "the pipe into python3 + pandas failed (scripts/setup.sh installs pandas): {}",
        text(&out.stderr)
    );
    let read: Value = serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {}", text(&out.stdout)));
    let spec = RunSpec { duration_s: 3.0, ..RunSpec::default() };
    // duration × output rate samples, all numbers.
    assert_eq!(read["rows"], (spec.duration_s * spec.output_rate_hz).round() as u64, "{read}");
    assert_eq!(read["nan"], 0, "{read}");
    assert_eq!(read["dtypes"], serde_json::json!(["float64"]), "{read}");
    let first = &read["first"];
    // The first row is the initial state: t = 0, e = e₀ (the column is in metres), the rotor at
    // the commanded speed, in the header's units.
    assert_eq!(first["time_s"], 0.0);
    assert_eq!(first["eccentricity_m"].as_f64().unwrap(), spec.eccentricity_mm * 1e-3, "{first}");
    let direct = simulate(&spec, &mut ()).unwrap();
    let columns = read["columns"].as_array().unwrap();
    for (k, name) in columns.iter().enumerate() {
        let want = direct.histories.columns[k][0];
        assert_eq!(first[name.as_str().unwrap()].as_f64().unwrap(), want, "{name}: pandas reads the value written");
    }
    // The summary went to standard error, in full.
    let summary = std::fs::read_to_string(dir.join("summary.txt")).unwrap();
    assert!(summary.contains("indices over [2 s, 3 s]") && summary.contains("link: http"), "{summary}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn the_csv_opens_with_the_lines_of_the_server_s_csv_and_json_goes_to_stderr() {
    let out = hddas(&["simulate", "--duration-s", "3", "--seed", "4", "--csv", "-", "--json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let spec = RunSpec { duration_s: 3.0, seed: 4, ..RunSpec::default() };
    let mut head = Vec::new();
    hddas_server::http::downloads::csv_header(&spec, &mut head).unwrap();
    let csv = text(&out.stdout);
    assert!(csv.starts_with(&text(&head)), "{}", &csv[..300]);
    assert_eq!(csv.lines().count(), 3 + 1 + 3000);
    // `# spec:` is the spec that ran, `# query:` opens it in the page.
    let spec_line = csv.lines().nth(2).unwrap().strip_prefix("# spec: ").unwrap();
    assert_eq!(serde_json::from_str::<RunSpec>(spec_line).unwrap(), spec);
    let report: Value = serde_json::from_slice(&out.stderr).unwrap_or_else(|e| panic!("{e}: {}", text(&out.stderr)));
    assert_eq!(report["samples"], 3000);
    assert_eq!(csv.lines().nth(1).unwrap(), format!("# query: {}", report["query"].as_str().unwrap()));
}

#[test]
fn a_spec_from_stdin_runs_as_the_same_spec_from_flags() {
    let out = shell(r#"echo '{"speed_rpm":700}' | "$HDDAS" simulate --spec - --json"#);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    let spec = RunSpec { speed_rpm: 700.0, ..RunSpec::default() };
    assert_eq!(report["spec"], serde_json::to_value(&spec).unwrap());
    let direct = simulate(&spec, &mut ()).unwrap();
    for (name, value) in Indices::of_run(&direct).entries() {
        assert_eq!(report["indices"][name].as_f64().unwrap().to_bits(), value.to_bits(), "{name}");
    }
}

#[test]
fn a_malformed_spec_names_its_line_and_column() {
    let path = std::env::temp_dir().join(format!("hddas-bad-spec-{}.json", std::process::id()));
    std::fs::write(&path, "{\n  \"speed_rpm\": 700,\n  \"seed\": x\n}\n").unwrap();
    let out = hddas(&["simulate", "--json", "--spec", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let error = &serde_json::from_slice::<Value>(&out.stdout).unwrap()["error"];
    assert_eq!(error["field"], "seed", "{error}");
    assert_eq!(error["value"], "\"seed\": x", "{error}");
    assert!(error["message"].as_str().unwrap().contains("line 3, column 11"), "{error}");
    // A value of the wrong type: the field's own range, and where it is.
    std::fs::write(&path, "{\"vehicle\": {\n \"sprung_mass_kg\": \"heavy\"}}").unwrap();
    let out = hddas(&["modes", "--json", "--spec", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let error = &serde_json::from_slice::<Value>(&out.stdout).unwrap()["error"];
    assert_eq!(error["field"], "vehicle.sprung_mass_kg", "{error}");
    assert!(error["message"].as_str().unwrap().contains("line 2, column"), "{error}");
    assert!(error["allowed"].as_str().unwrap().contains("50 to 2000"), "{error}");
    // The same from standard input.
    let out = shell(r#"printf '{"speed_rpm": 7' | "$HDDAS" simulate --spec -"#);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("standard input, line 1, column 15"), "{}", text(&out.stderr));
    let _ = std::fs::remove_file(path);
}

#[test]
fn every_command_prints_the_json_error_object_with_its_exit_code() {
    for command in ["simulate", "modes", "sweep", "compare", "transmissibility", "bench", "campbell"] {
        // A refused spec: 2, the HTTP endpoints' spec error.
        let out = hddas(&[command, "--speed-rpm", "5000", "--json"]);
        assert_eq!(out.status.code(), Some(2), "{command}: {}", text(&out.stderr));
        let error = &serde_json::from_slice::<Value>(&out.stdout)
            .unwrap_or_else(|e| panic!("{command}: {e}: {}", text(&out.stdout)))["error"];
        assert_eq!(error["kind"], "spec", "{command}");
        assert_eq!(error["field"], "speed_rpm", "{command}");
        assert_eq!(error["value"], "5000", "{command}");
        assert_eq!(error["allowed"], "50 to 1000 rpm", "{command}");
        // A usage error clap finds: 2, kind `usage`.
        let out = hddas(&[command, "--no-such-flag", "--json"]);
        assert_eq!(out.status.code(), Some(2), "{command}");
        let error = &serde_json::from_slice::<Value>(&out.stdout).unwrap()["error"];
        assert_eq!(error["kind"], "usage", "{command}");
        assert!(error["message"].as_str().unwrap().contains("--no-such-flag"), "{command}: {error}");
        // A file that cannot be read: 1, kind `io`.
        let out = hddas(&[command, "--spec", "/nonexistent-hddas/spec.json", "--json"]);
        assert_eq!(out.status.code(), Some(1), "{command}");
        assert_eq!(serde_json::from_slice::<Value>(&out.stdout).unwrap()["error"]["kind"], "io", "{command}");
    }
    let out = hddas(&["merge", "/nonexistent-hddas/s1.json", "--json"]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(serde_json::from_slice::<Value>(&out.stdout).unwrap()["error"]["kind"], "io");
    // A study whose run stops: 1, the run's error.
    let contact = ["--road-class", "H", "--speed-rpm", "700", "--eccentricity-mm", "0.5", "--json"];
    let out = hddas(&[&["compare"][..], &contact].concat());
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let error = &serde_json::from_slice::<Value>(&out.stdout).unwrap()["error"];
    assert_eq!(error["kind"], "rotor-stator-contact", "{error}");
    // Without --json, stdout stays empty on failure.
    let out = hddas(&["sweep", "--speed-rpm", "5000"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
}

#[test]
fn a_study_s_csv_on_stdout_is_alone_there() {
    let args =
        ["sweep", "--speeds-rpm", "300", "--dampings-ns-per-m", "2300", "--duration-s", "3", "--transient-s", "1"];
    let out = hddas(&[&args[..], &["--csv", "-"]].concat());
    assert!(out.status.success(), "{}", text(&out.stderr));
    let csv = text(&out.stdout);
    assert!(csv.starts_with("# study: sweep\n"), "{csv}");
    let rows: Vec<&str> = csv.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(rows.len(), 2, "header and one cell: {csv}");
    // The table went to stderr.
    assert!(text(&out.stderr).contains("f_d RMS mm"), "{}", text(&out.stderr));
    // `--json-out -`: the document `--json` prints, alone on stdout; `--svg -`: the figure alone.
    let json_out = hddas(&[&args[..], &["--json-out", "-"]].concat());
    assert!(json_out.status.success(), "{}", text(&json_out.stderr));
    let printed = hddas(&[&args[..], &["--json"]].concat());
    assert_eq!(
        serde_json::from_slice::<Value>(&json_out.stdout).unwrap(),
        serde_json::from_slice::<Value>(&printed.stdout).unwrap()
    );
    let svg = hddas(&[&args[..], &["--svg", "-"]].concat());
    assert!(svg.status.success(), "{}", text(&svg.stderr));
    let svg = text(&svg.stdout);
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"), "{}", &svg[..200.min(svg.len())]);
    // Two outputs on stdout are refused before any run.
    let out = hddas(&[&args[..], &["--csv", "-", "--svg", "-", "--json"]].concat());
    assert_eq!(out.status.code(), Some(2));
    let error = &serde_json::from_slice::<Value>(&out.stdout).unwrap()["error"];
    assert!(error["message"].as_str().unwrap().contains("--csv - and --svg -"), "{error}");
}

#[test]
fn progress_is_shown_on_a_terminal_only_and_never_with_quiet() {
    // stderr a pipe: nothing, however long the run (it used to print every 10 % from 30 s on).
    let out = hddas(&["simulate", "--duration-s", "30"]);
    assert!(out.status.success());
    assert!(!text(&out.stderr).contains("simulating"), "{}", text(&out.stderr));
    // On a terminal (script(1) gives the command a pseudo-terminal): the percentage; with
    // --quiet: none.
    let on_tty = |extra: &str| {
        let out = Command::new("script")
            .args(["-qec", &format!("'{BIN}' simulate --duration-s 10 {extra} >/dev/null"), "/dev/null"])
            .stdin(Stdio::null())
            .output()
            .expect("script(1) runs (util-linux)");
        assert!(out.status.success(), "{}", text(&out.stderr));
        text(&out.stdout)
    };
    assert!(on_tty("").contains("simulating…"), "the terminal shows the progress");
    assert!(!on_tty("--quiet").contains("simulating"), "--quiet silences it");
}

/// `GET path` on a real server, its body as JSON (or NDJSON lines).
fn get(server: &ServeProcess, path: &str) -> Vec<u8> {
    let mut stream = std::net::TcpStream::connect(server.addr).unwrap();
    write!(stream, "GET {path} HTTP/1.1\r\nHost: {}\r\nConnection: close\r\n\r\n", server.addr).unwrap();
    let mut raw = Vec::new();
    stream.read_to_end(&mut raw).unwrap();
    let response = common::parse_http(&raw);
    assert_eq!(response.status, 200, "{path}: {}", response.text());
    response.body
}

#[test]
fn a_page_link_runs_bit_for_bit_as_the_server_runs_it() {
    let server = ServeProcess::start(&[]);
    // A link as the page writes it: an older version, its pairs, a pinned run A and a lesson.
    let query = "v=2&speed_rpm=700&damping_ns_per_m=1200&seed=3&duration_s=3&transient_s=1";
    let link = format!("http://{}/?{query}&pinned=damping_ns_per_m%3D3600&lesson=ump&step=2", server.addr);
    let out = hddas(&["simulate", "--link", &link, "--json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("pins a run A"), "{}", text(&out.stderr));
    let cli: Value = serde_json::from_slice(&out.stdout).unwrap();
    let api: Value = serde_json::from_slice(&get(&server, &format!("/api/run?{query}"))).unwrap();
    assert_eq!(cli["spec"], api["spec"]);
    for (name, value) in api["indices"].as_object().unwrap() {
        assert_eq!(cli["indices"][name].as_f64().unwrap().to_bits(), value.as_f64().unwrap().to_bits(), "{name}");
    }
    // Version 2's defaults, not today's: the link runs what it ran when it was made.
    let old = RunSpec::from_link_pairs(query.split('&').filter_map(|p| p.split_once('='))).unwrap();
    assert_eq!(cli["spec"], serde_json::to_value(&old).unwrap());
    assert_ne!(old.time_step_s, RunSpec::default().time_step_s, "the test needs a version whose defaults changed");

    // A Studies-view link: the study's own parameters and its base spec, as `GET /api/study`
    // runs them.
    let study = "study=sweep&speeds_rpm=300,600&dampings_ns_per_m=1200,3600&v=2&duration_s=3&transient_s=1";
    let out = hddas(&["sweep", "--link", &format!("http://{}/?view=studies&{study}", server.addr), "--json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let cli: Value = serde_json::from_slice(&out.stdout).unwrap();
    let body = get(&server, &format!("/api/study?{study}"));
    let cells: Vec<Value> = text(&body)
        .lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap())
        .filter(|l| l["type"] == "cell")
        .collect();
    let points = cli["points"].as_array().unwrap();
    assert_eq!(points.len(), 4);
    assert_eq!(cells.len(), 4);
    for cell in &cells {
        let k = cell["index"].as_u64().unwrap() as usize;
        let point = &points[k];
        assert_eq!(
            (point["speed_rpm"].clone(), point["damping_ns_per_m"].clone()),
            (cell["speed_rpm"].clone(), cell["damping_ns_per_m"].clone())
        );
        for (name, value) in cell["indices"].as_object().unwrap() {
            let mine = point["indices"]["Ok"][name].as_f64().unwrap();
            assert_eq!(mine.to_bits(), value.as_f64().unwrap().to_bits(), "cell {k} {name}");
        }
    }
    // `modes` reads the same link: the linear model of the link's spec.
    let out = hddas(&["modes", "--link", &link, "--json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(serde_json::from_slice::<Value>(&out.stdout).unwrap()["spec"], serde_json::to_value(&old).unwrap());

    // A study link is its study's: `simulate` and another study refuse it, naming the command.
    let out = hddas(&["simulate", "--link", &format!("?view=studies&{study}")]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("hddas sweep --link"), "{}", text(&out.stderr));
    let out = hddas(&["sweep", "--link", &format!("?view=studies&{study}"), "--speeds-rpm", "100"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("--speeds-rpm is given twice"), "{}", text(&out.stderr));
}
