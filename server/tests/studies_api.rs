//! `GET /api/studies` and the streamed `GET /api/study` over a real loopback socket: each study's
//! plan, cells and summary equal the same study run in-process, bad parameters are 400 before any
//! line, lines arrive as cells finish, a cell waiting for a slot says its place, and a dropped
//! stream stops its study.

use crate::common;

use std::net::SocketAddr;
use std::time::{Duration, Instant};

use common::*;
use hddas_core::RunSpec;
use hddas_server::AppState;
use hddas_server::http::studies_api::plan_of_pairs;
use hddas_server::limits::ServerLimits;
use serde_json::Value;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

async fn server(slots: usize, limits: ServerLimits) -> (SocketAddr, AppState) {
    let mut kept = None;
    let addr = start_server_with_state(|addr| {
        let state = AppState::new(addr, slots).with_limits(ServerLimits { max_runs: Some(slots), ..limits });
        kept = Some(state.clone());
        state
    })
    .await;
    (addr, kept.unwrap())
}

async fn wait_until(what: &str, limit: Duration, mut ok: impl FnMut() -> bool) {
    let started = Instant::now();
    while !ok() {
        assert!(started.elapsed() < limit, "{what} not within {limit:?}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// A streamed response read line by line as its bytes arrive.
struct Lines {
    stream: TcpStream,
    status: u16,
    headers: Vec<(String, String)>,
    raw: Vec<u8>,
    body: Vec<u8>,
    chunked: bool,
    ended: bool,
}

impl Lines {
    async fn open(addr: SocketAddr, path: &str, extra: &str) -> Self {
        Self::open_over(TcpStream::connect(addr).await.unwrap(), addr, path, extra).await
    }

    /// As [`Lines::open`], over a connected socket (e.g. from another client address).
    async fn open_over(mut stream: TcpStream, addr: SocketAddr, path: &str, extra: &str) -> Self {
        let request = format!("GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n{extra}\r\n");
        stream.write_all(request.as_bytes()).await.unwrap();
        let mut raw = Vec::new();
        let split = loop {
            if let Some(p) = raw.windows(4).position(|w| w == b"\r\n\r\n") {
                break p;
            }
            let mut buf = [0u8; 4096];
            let n = tokio::time::timeout(FRAME_WAIT, stream.read(&mut buf)).await.expect("no headers").unwrap();
            assert!(n > 0, "closed before the headers");
            raw.extend_from_slice(&buf[..n]);
        };
        let head = String::from_utf8(raw[..split].to_vec()).unwrap();
        let mut lines = head.split("\r\n");
        let status = lines.next().unwrap().split(' ').nth(1).unwrap().parse().unwrap();
        let headers: Vec<(String, String)> = lines
            .filter_map(|l| l.split_once(':'))
            .map(|(k, v)| (k.trim().to_string(), v.trim().to_string()))
            .collect();
        let chunked = headers.iter().any(|(k, v)| k.eq_ignore_ascii_case("transfer-encoding") && v.contains("chunked"));
        let raw = raw[split + 4..].to_vec();
        Self { stream, status, headers, raw, body: Vec::new(), chunked, ended: false }
    }

    fn header(&self, name: &str) -> Option<&str> {
        self.headers.iter().find(|(k, _)| k.eq_ignore_ascii_case(name)).map(|(_, v)| v.as_str())
    }

    /// Moves whole chunks from `raw` to `body`.
    fn dechunk(&mut self) {
        if !self.chunked {
            self.body.append(&mut self.raw);
            return;
        }
        loop {
            let Some(end) = self.raw.windows(2).position(|w| w == b"\r\n") else { return };
            let size_text = std::str::from_utf8(&self.raw[..end]).unwrap();
            let size = usize::from_str_radix(size_text.split(';').next().unwrap().trim(), 16).unwrap();
            if size == 0 {
                self.ended = true;
                return;
            }
            if self.raw.len() < end + 2 + size + 2 {
                return;
            }
            self.body.extend_from_slice(&self.raw[end + 2..end + 2 + size]);
            self.raw.drain(..end + 2 + size + 2);
        }
    }

    /// The next whole line as JSON; None at the end of the body.
    async fn next(&mut self) -> Option<Value> {
        loop {
            self.dechunk();
            if let Some(p) = self.body.iter().position(|b| *b == b'\n') {
                let line: Vec<u8> = self.body.drain(..=p).collect();
                return Some(serde_json::from_slice(&line).unwrap());
            }
            if self.ended {
                return None;
            }
            let mut buf = [0u8; 16384];
            let n = tokio::time::timeout(FRAME_WAIT, self.stream.read(&mut buf)).await.expect("no line").unwrap();
            if n == 0 {
                return None;
            }
            self.raw.extend_from_slice(&buf[..n]);
        }
    }

    /// Every line to the end.
    async fn all(mut self) -> Vec<Value> {
        let mut out = Vec::new();
        while let Some(v) = self.next().await {
            out.push(v);
        }
        out
    }
}

fn pairs(query: &str) -> Vec<(String, String)> {
    form_urlencoded::parse(query.as_bytes()).into_owned().collect()
}

/// Runs `query`'s study in-process and checks the stream against it: the plan, each cell's
/// numbers (any order of completion), the summary. Returns the lines.
async fn stream_matches_in_process(addr: SocketAddr, query: &str) -> Vec<Value> {
    let lines = Lines::open(addr, &format!("/api/study?{query}"), "").await;
    assert_eq!(lines.status, 200);
    assert_eq!(lines.header("content-type"), Some("application/x-ndjson"));
    let lines = lines.all().await;
    let plan = plan_of_pairs(&pairs(query)).unwrap();
    let n = plan.cells.len();
    assert_eq!(lines.len(), n + 2, "plan, {n} cells, done: {:?}", lines.last());
    let head = &lines[0];
    assert_eq!(head["type"], "plan");
    assert_eq!(head["cells"], n);
    assert_eq!(head["params"], plan.params.to_json());
    assert_eq!(head["spec"], serde_json::to_value(&plan.base).unwrap());
    for (k, v) in plan.static_data() {
        assert_eq!(head[&k], v, "static {k}");
    }
    let mut cells: Vec<Option<Value>> = vec![None; n];
    for (d, line) in lines[1..=n].iter().enumerate() {
        assert_eq!(line["type"], "cell");
        assert_eq!(line["done"], d + 1);
        assert_eq!(line["cells"], n);
        let k = line["index"].as_u64().unwrap() as usize;
        let mut cell = line.clone();
        for key in ["type", "index", "done", "cells"] {
            cell.as_object_mut().unwrap().shift_remove(key);
        }
        assert_eq!(cell, plan.run_cell(k, &mut ()), "cell {k} as run in-process");
        assert!(cells[k].replace(cell).is_none(), "cell {k} twice");
    }
    let cells: Vec<Value> = cells.into_iter().map(Option::unwrap).collect();
    let done = &lines[n + 1];
    assert_eq!(done["type"], "done", "{done}");
    assert!(done["wall_time_s"].as_f64().unwrap() > 0.0);
    assert_eq!(done["summary"], plan.summary(&cells).unwrap());
    lines
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_studies_are_listed_with_their_parameters_from_the_one_definition() {
    let (addr, _) = server(2, ServerLimits::default()).await;
    let res = http_get(addr, "/api/studies", &[]).await;
    assert_eq!(res.status, 200);
    let body = res.json();
    assert_eq!(body, hddas_core::analysis::study::studies_json());
    let names: Vec<&str> = body["studies"].as_array().unwrap().iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["sweep", "compare", "transmissibility", "bench", "campbell"]);
    assert_eq!(body["max_cells"], 2000);
    let sweep = &body["studies"][0];
    assert_eq!(sweep["figure"], "Figs. 11–12");
    let speeds = &sweep["params"][0];
    assert_eq!(speeds["name"], "speeds_rpm");
    assert_eq!(speeds["kind"], "list");
    assert_eq!((speeds["min"].as_f64(), speeds["max"].as_f64()), (Some(50.0), Some(1000.0)), "the spec field's range");
    assert_eq!(speeds["default"], serde_json::json!([100.0, 200.0, 300.0, 400.0, 500.0, 600.0, 700.0]));
    for s in body["studies"].as_array().unwrap() {
        assert!(s["params"].as_array().unwrap().iter().any(|p| p["name"] == "seeds"), "{}", s["name"]);
    }
}

/// A short spec, so the cells run in a fraction of a second each.
const SHORT: &str = "v=2&duration_s=2&transient_s=1";

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_sweep_streams_its_cells_and_twice_or_by_its_canonical_query_gives_the_same_numbers() {
    let (addr, _) = server(2, ServerLimits { max_client_slots: Some(2), ..ServerLimits::default() }).await;
    let query = format!("study=sweep&speeds_rpm=200,900&dampings_ns_per_m=2300&seeds=3,4&eccentricity_mm=0.5&{SHORT}");
    let first = stream_matches_in_process(addr, &query).await;
    let head = &first[0];
    assert_eq!(head["cells"], 4);
    assert_eq!(head["indices"].as_array().unwrap().len(), 6);
    let canonical = head["query"].as_str().unwrap().to_string();
    assert!(
        // A version-2 base spec comes back in this build's version, with version 2's values
        // of the fields that changed since (e.g. the time step) written out.
        canonical.starts_with(&format!(
            "study=sweep&speeds_rpm=200,900&dampings_ns_per_m=2300&seeds=3,4&v={}&",
            hddas_core::run_spec::versions::SPEC_VERSION
        )),
        "{canonical}"
    );
    let points = first.last().unwrap()["summary"]["points"].as_array().unwrap().clone();
    assert_eq!(points.len(), 2);
    assert_eq!(points[0]["finished"], 2);
    assert_eq!(points[0]["indices"]["sprung_accel_rms_mps2"]["n"], 2);
    // Same query again, and the canonical query: the same plan, cells and summary.
    let numbers = |lines: &[Value]| {
        let mut cells: Vec<Value> = lines[1..lines.len() - 1].to_vec();
        for c in &mut cells {
            c.as_object_mut().unwrap().shift_remove("done");
        }
        cells.sort_by_key(|c| c["index"].as_u64());
        (lines[0].clone(), cells, lines.last().unwrap()["summary"].clone())
    };
    let again = stream_matches_in_process(addr, &query).await;
    assert_eq!(numbers(&again), numbers(&first));
    let rerun = stream_matches_in_process(addr, &canonical).await;
    assert_eq!(numbers(&rerun), numbers(&first));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn compare_transmissibility_bench_and_campbell_stream_the_in_process_numbers() {
    let (addr, _) = server(2, ServerLimits::default()).await;
    let compare = stream_matches_in_process(addr, &format!("study=compare&seeds=1,2&{SHORT}")).await;
    let ratios = &compare.last().unwrap()["summary"]["ratios"];
    assert_eq!(ratios.as_array().unwrap().len(), 6);
    assert_eq!(ratios[0]["traditional_2dof_over_hdd_as"]["n"], 2);

    let t = stream_matches_in_process(
        addr,
        "study=transmissibility&input=ump&dampings_ns_per_m=1200,3600&segment_s=2&v=2&duration_s=5&transient_s=1",
    )
    .await;
    let linear = t[0]["linear"].as_array().unwrap();
    assert_eq!(linear.len(), 2);
    assert!(!linear[0]["modes"].as_array().unwrap().is_empty());
    assert_eq!(t[0]["params"]["seeds"], serde_json::json!([RunSpec::default().seed]), "the spec's own seed, explicit");

    let bench = stream_matches_in_process(addr, "study=bench&base=spec&v=2&duration_s=4&transient_s=1").await;
    assert!(bench[1]["frequency_hz"].as_array().unwrap().len() > 100);
    assert_eq!(bench[0]["band_hz"], serde_json::json!([1.0, 70.0]));

    let campbell = stream_matches_in_process(
        addr,
        &format!("study=campbell&from_rpm=300&to_rpm=600&speed_count=2&seeds=1,2&{SHORT}"),
    )
    .await;
    assert_eq!(campbell[0]["rotor_orders_hz"].as_array().unwrap().len(), 2);
    assert_eq!(campbell.last().unwrap()["summary"]["finished_seeds"], serde_json::json!([2, 2]));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_study_queries_are_400_naming_the_field_before_any_line() {
    let (addr, _) = server(2, ServerLimits::default()).await;
    for (query, field, allowed) in [
        ("study=sweep&speeds_rpm=100,5000", "speeds_rpm", "50 to 1000 rpm"),
        ("study=sweep&seeds=-1", "seeds", "whole numbers"),
        ("study=nope", "study", "sweep, compare, transmissibility, bench, campbell"),
        ("speeds_rpm=100", "study", "sweep, compare"),
        ("study=transmissibility&estimator=h2", "estimator", "h1, spectrum-ratio"),
        ("study=transmissibility&segment_s=50", "segment_s", "duration_s − transient_s"),
        ("study=sweep&damping_ns_per_m=1", "damping_ns_per_m", "200 to 10000"),
        ("study=sweep&no_such_field=1", "no_such_field", ""),
    ] {
        let res = http_get(addr, &format!("/api/study?{query}"), &[]).await;
        assert_eq!(res.status, 400, "{query}: {}", res.text());
        let e = &res.json()["error"];
        assert_eq!(e["kind"], "spec", "{query}: {e}");
        assert_eq!(e["field"], field, "{query}: {e}");
        assert!(e["allowed"].as_str().unwrap().contains(allowed), "{query}: {e}");
    }
    let seeds = (0..50).map(|s| s.to_string()).collect::<Vec<_>>().join(",");
    let speeds = (0..50).map(|s| (100 + s).to_string()).collect::<Vec<_>>().join(",");
    let res = http_get(addr, &format!("/api/study?study=sweep&speeds_rpm={speeds}&seeds={seeds}"), &[]).await;
    assert_eq!(res.status, 400);
    assert_eq!(res.json()["error"]["field"], "cells");
    // A cell over the server's budget is refused before any runs.
    let res = http_get(addr, "/api/study?study=sweep&v=2&duration_s=100&time_step_s=1e-6", &[]).await;
    assert_eq!(res.status, 400);
    assert_eq!(res.json()["error"]["kind"], "over-budget");
}

/// Cells of about five seconds of one core each (6 M steps), far longer than a cancel takes.
const SLOW: &str = "v=2&duration_s=60&time_step_s=1e-5";

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn lines_arrive_as_cells_finish_and_a_dropped_stream_stops_its_study() {
    let (addr, state) = server(1, ServerLimits { max_run_cost: 100_000_000, ..ServerLimits::default() }).await;
    let path = format!("/api/study?study=sweep&speeds_rpm=300,400,500&dampings_ns_per_m=2300&{SLOW}");
    // Asked with gzip: the stream is not compressed (compression would hold the lines back).
    let mut lines = Lines::open(addr, &path, "Accept-Encoding: gzip\r\n").await;
    assert_eq!(lines.status, 200);
    assert_eq!(lines.header("content-encoding"), None);
    assert_eq!(lines.next().await.unwrap()["type"], "plan");
    let first = lines.next().await.unwrap();
    assert_eq!((first["type"].as_str(), first["done"].as_u64()), (Some("cell"), Some(1)), "{first}");
    // The first cell's line came while the next cell computes: it was not held back.
    wait_until("the second cell in flight", Duration::from_secs(2), || {
        state.run_slots.running() + state.run_slots.waiting() == 1
    })
    .await;
    drop(lines);
    // The cell in flight is cancelled (it would take seconds to finish)…
    wait_until("the study's slot freed", Duration::from_secs(2), || {
        state.run_slots.running() == 0 && state.run_slots.waiting() == 0
    })
    .await;
    // …and the third is never started: a run of another client takes the slot and leaves it idle.
    let res = http_get_over(tcp_from(addr, 7).await, addr, &format!("/api/run?{SHORT}")).await;
    assert_eq!(res.status, 200);
    assert_eq!((state.run_slots.running(), state.run_slots.waiting()), (0, 0), "no cell started after the drop");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_study_runs_in_its_clients_share_of_slots_and_leaves_the_rest_to_others() {
    let limits = ServerLimits { max_run_cost: 100_000_000, ..ServerLimits::default() };
    // Two slots, the default share of one per client: the study runs one lane.
    let (addr, state) = server(2, limits.clone()).await;
    let path = format!("/api/study?study=sweep&speeds_rpm=300,400,500&dampings_ns_per_m=2300&{SLOW}");
    let mut lines = Lines::open(addr, &path, "").await;
    assert_eq!(lines.next().await.unwrap()["type"], "plan");
    wait_until("the study's first cell computing", Duration::from_secs(5), || state.run_slots.running() == 1).await;
    // Another client's run takes the other slot at once, while the study goes on.
    let res = http_get_over(tcp_from(addr, 9).await, addr, &format!("/api/run?{SHORT}")).await;
    assert_eq!(res.status, 200);
    assert_eq!(state.run_slots.running(), 1, "the study still computes its one lane");
    drop(lines);

    // A share of two slots: two lanes.
    let (addr, state) = server(2, ServerLimits { max_client_slots: Some(2), ..limits }).await;
    let lines = Lines::open(addr, &path, "").await;
    wait_until("two cells computing", Duration::from_secs(5), || state.run_slots.running() == 2).await;
    drop(lines);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_streamed_sweep_has_the_numbers_of_hddas_sweep() {
    let (addr, _) = server(2, ServerLimits::default()).await;
    let lines = Lines::open(addr, &format!("/api/study?study=sweep&speeds_rpm=200,900&dampings_ns_per_m=1200,3600&eccentricity_mm=0.5&road_class=C&{SHORT}"), "").await.all().await;
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_hddas"))
        // The stream's spec is version 2's (SHORT): the CLI starts from version 2's frozen defaults.
        .args(["sweep", "--spec-version", "2"])
        .args(["--speeds-rpm", "200,900", "--dampings-ns-per-m", "1200,3600", "--eccentricity-mm", "0.5"])
        .args(["--road-class", "C", "--duration-s", "2", "--transient-s", "1", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let cli: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        cli["query"],
        lines[0]["query"].as_str().unwrap().split_once("&v=").map(|(_, q)| format!("v={q}")).unwrap()
    );
    for cell in &lines[1..lines.len() - 1] {
        let point = &cli["points"][cell["index"].as_u64().unwrap() as usize];
        assert_eq!(point["speed_rpm"], cell["speed_rpm"]);
        match &cell["indices"] {
            Value::Null => assert_eq!(point["indices"]["Err"]["kind"], cell["error"]["kind"]),
            ix => assert_eq!(&point["indices"]["Ok"], ix),
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_cell_waiting_for_a_slot_is_told_its_place_in_queued_lines() {
    let (addr, state) = server(1, ServerLimits { max_run_cost: 100_000_000, ..ServerLimits::default() }).await;
    // Client 1's slow study holds the one slot.
    let slow = format!("/api/study?study=sweep&speeds_rpm=300,400&dampings_ns_per_m=2300&{SLOW}");
    let mut holder = Lines::open(addr, &slow, "").await;
    assert_eq!(holder.next().await.unwrap()["type"], "plan");
    wait_until("the slow cell computing", Duration::from_secs(5), || state.run_slots.running() == 1).await;
    // Two other clients' one-cell studies wait: first in line, then second.
    let short = format!("/api/study?study=sweep&speeds_rpm=300&dampings_ns_per_m=2300&{SHORT}");
    let mut first = Lines::open_over(tcp_from(addr, 7).await, addr, &short, "").await;
    assert_eq!(first.next().await.unwrap()["type"], "plan");
    assert_eq!(first.next().await.unwrap(), serde_json::json!({"type": "queued", "index": 0, "position": 1}));
    let mut second = Lines::open_over(tcp_from(addr, 8).await, addr, &short, "").await;
    assert_eq!(second.next().await.unwrap()["type"], "plan");
    assert_eq!(second.next().await.unwrap(), serde_json::json!({"type": "queued", "index": 0, "position": 2}));
    // The slow study goes away: its slot goes to the first waiter, and the second moves up.
    drop(holder);
    let cell = first.next().await.unwrap();
    assert_eq!((cell["type"].as_str(), cell["done"].as_u64()), (Some("cell"), Some(1)), "{cell}");
    assert_eq!(first.next().await.unwrap()["type"], "done");
    assert_eq!(second.next().await.unwrap(), serde_json::json!({"type": "queued", "index": 0, "position": 1}));
    let rest = second.all().await;
    let kinds: Vec<&str> = rest.iter().map(|l| l["type"].as_str().unwrap()).collect();
    assert_eq!(kinds, ["cell", "done"], "{rest:?}");
    // A study that gets its slot at once has no queued line.
    let lines = Lines::open(addr, &short, "").await.all().await;
    let kinds: Vec<&str> = lines.iter().map(|l| l["type"].as_str().unwrap()).collect();
    assert_eq!(kinds, ["plan", "cell", "done"]);
}
