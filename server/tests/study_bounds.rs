//! Studies and contact maps bounded in memory and time, over a real `hddas serve` process: a
//! study whose kept results would pass its client's memory share, or whose cells together cost
//! more than `--max-study-cost`, is refused before its first line, naming the fields that make
//! it large; so is a costly contact map; an abandoned study gives its memory back; a client that
//! reads nothing is cut off within the stall timeout and the server's CPU stops; a study past
//! `--study-deadline-s` ends with a `deadline` error line; a client that disconnects stops its
//! study at once.

use crate::common;

use std::net::SocketAddr;
use std::time::{Duration, Instant};

use common::*;
use serde_json::Value;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

/// The server's CPU time so far (s): utime + stime from `/proc/<pid>/stat`.
fn cpu_s(pid: u32) -> f64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap();
    // The fields after the command name, which is in parentheses.
    let rest = &stat[stat.rfind(')').unwrap() + 2..];
    let fields: Vec<&str> = rest.split(' ').collect();
    let ticks: f64 = fields[11].parse::<f64>().unwrap() + fields[12].parse::<f64>().unwrap();
    ticks / 100.0
}

fn rss_mb(pid: u32) -> f64 {
    proc_status_kb(pid, "VmRSS") as f64 / 1024.0
}

fn list(from: u32, to: u32) -> String {
    (from..=to).map(|k| k.to_string()).collect::<Vec<_>>().join(",")
}

/// `count` values evenly from `lo` to `hi`.
fn spaced(lo: f64, hi: f64, count: usize) -> String {
    (0..count).map(|k| format!("{}", lo + (hi - lo) * k as f64 / (count - 1) as f64)).collect::<Vec<_>>().join(",")
}

/// The issue's study: 20 dampings × 50 seeds of 120 s runs with 120 s Welch segments.
fn issue_study() -> String {
    format!(
        "/api/study?study=transmissibility&dampings_ns_per_m={}&segment_s=120&seeds={}&v=5&duration_s=120&transient_s=0",
        spaced(500.0, 5250.0, 20),
        list(1, 50)
    )
}

/// Sends `GET path` from `127.0.0.<n>` and returns the stream, nothing read.
async fn request_from(addr: SocketAddr, n: u8, path: &str) -> TcpStream {
    let mut stream = tcp_from(addr, n).await;
    let request = format!("GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n");
    stream.write_all(request.as_bytes()).await.unwrap();
    stream
}

/// The whole answer to `GET path`, within `limit`.
async fn get_within(addr: SocketAddr, n: u8, path: &str, limit: Duration) -> (HttpResponse, Duration) {
    let started = Instant::now();
    let mut stream = request_from(addr, n, path).await;
    let mut raw = Vec::new();
    tokio::time::timeout(limit, stream.read_to_end(&mut raw))
        .await
        .unwrap_or_else(|_| panic!("no whole answer to {} within {limit:?}", &path[..path.len().min(60)]))
        .unwrap();
    (parse_http(&raw), started.elapsed())
}

/// Reads the NDJSON body's complete lines as they come; `None` at the end of the stream.
struct LineReader {
    stream: TcpStream,
    buf: Vec<u8>,
    head_done: bool,
}

impl LineReader {
    fn new(stream: TcpStream) -> Self {
        Self { stream, buf: Vec::new(), head_done: false }
    }

    /// The next JSON line (chunk framing skipped: each chunk here holds whole lines).
    async fn next(&mut self, limit: Duration) -> Option<Value> {
        loop {
            if !self.head_done
                && let Some(at) = self.buf.windows(4).position(|w| w == b"\r\n\r\n")
            {
                let head = String::from_utf8_lossy(&self.buf[..at]).to_string();
                assert!(head.starts_with("HTTP/1.1 200"), "{head}");
                self.buf.drain(..at + 4);
                self.head_done = true;
            }
            if self.head_done
                && let Some(at) = self.buf.iter().position(|b| *b == b'\n')
            {
                let line: Vec<u8> = self.buf.drain(..=at).collect();
                let text = String::from_utf8_lossy(&line).trim().to_string();
                if text.starts_with('{') {
                    return Some(serde_json::from_str(&text).unwrap());
                }
                continue; // a chunk-size line or an empty one
            }
            let mut chunk = [0u8; 65536];
            let n = tokio::time::timeout(limit, self.stream.read(&mut chunk)).await.expect("no line in time").ok()?;
            if n == 0 {
                return None;
            }
            self.buf.extend_from_slice(&chunk[..n]);
        }
    }
}

#[tokio::test]
async fn the_issues_transmissibility_study_is_refused_at_once_naming_its_fields() {
    let server = ServeProcess::start(&[]);
    let before = rss_mb(server.child.id());
    let (answer, took) = get_within(server.addr, 2, &issue_study(), Duration::from_secs(20)).await;
    let after = rss_mb(server.child.id());
    println!("issue study: {} in {took:?}; RSS {before:.1} → {after:.1} MB", answer.status);
    assert_eq!(answer.status, 400, "{}", answer.text());
    let e = &answer.json()["error"];
    assert_eq!(e["kind"], "over-budget", "{e}");
    assert_eq!(e["limit"], "study-memory", "{e}");
    let fields: Vec<&str> = e["fields"].as_array().unwrap().iter().filter_map(Value::as_str).collect();
    assert_eq!(fields[..2], ["seeds", "dampings_ns_per_m"], "{e}");
    assert!(fields.contains(&"segment_s"), "{e}");
    assert!(e["cost"].as_f64().unwrap() > e["budget"].as_f64().unwrap(), "{e}");
    assert_eq!(e["unit"], "MB");
    let message = e["message"].as_str().unwrap();
    assert!(message.contains("1000 cells") && message.contains("--max-memory-mb"), "{message}");
    assert!(took < Duration::from_secs(5), "refused before it starts: {took:?}");
    assert!(after - before < 20.0, "nothing computed: RSS {before:.1} → {after:.1} MB");
}

#[tokio::test]
async fn an_abandoned_study_gives_its_memory_back() {
    let server = ServeProcess::start(&[]);
    let pid = server.child.id();
    // Warm the server up with a small study, so the baseline holds what any study leaves
    // (the runtime's threads, the solver's tables).
    let small = "/api/study?study=transmissibility&dampings_ns_per_m=1200&segment_s=4&v=5";
    let (warm, _) = get_within(server.addr, 3, small, Duration::from_secs(60)).await;
    assert_eq!(warm.status, 200);
    tokio::time::sleep(Duration::from_millis(500)).await;
    let baseline = rss_mb(pid);
    // 5 dampings × 10 seeds of 31 s runs, 30 s segments: ≈ 70 MB kept and running, accepted.
    let path = format!(
        "/api/study?study=transmissibility&dampings_ns_per_m={}&segment_s=30&seeds={}&v=5&duration_s=31&transient_s=1",
        spaced(1200.0, 3600.0, 5),
        list(1, 10)
    );
    let mut lines = LineReader::new(request_from(server.addr, 3, &path).await);
    let plan = lines.next(Duration::from_secs(30)).await.unwrap();
    assert_eq!(plan["type"], "plan", "{plan}");
    let mut peak = baseline;
    let mut cells = 0;
    while cells < 30 {
        let line = lines.next(Duration::from_secs(120)).await.expect("the study went on");
        if line["type"] == "cell" {
            cells += 1;
        }
        assert_ne!(line["type"], "error", "{line}");
        peak = peak.max(rss_mb(pid));
    }
    drop(lines);
    // The study stops, its cells are freed and the allocator trimmed.
    tokio::time::sleep(Duration::from_secs(3)).await;
    let after = rss_mb(pid);
    println!(
        "abandoned study after {cells} cells: RSS baseline {baseline:.1} MB, peak {peak:.1} MB, after {after:.1} MB"
    );
    assert!(
        after < baseline + 25.0,
        "RSS {after:.1} MB after the client left, baseline {baseline:.1} MB (peak {peak:.1})"
    );
}

#[tokio::test]
async fn a_2000_cell_sweep_of_the_costliest_accepted_spec_is_refused_by_the_work_budget() {
    let server = ServeProcess::start(&[]);
    // 120 s at a fixed 12.5 µs step: 9.6 M steps a run, under --max-run-cost; 100 × 20 runs.
    let path = format!(
        "/api/study?study=sweep&speeds_rpm={}&dampings_ns_per_m={}&v=5&duration_s=120&time_step_s=0.0000125&time_step_rule=fixed",
        spaced(50.0, 1000.0, 100),
        spaced(500.0, 5250.0, 20)
    );
    let (answer, took) = get_within(server.addr, 4, &path, Duration::from_secs(20)).await;
    println!("2000-cell sweep: {} in {took:?}: {}", answer.status, answer.text());
    assert_eq!(answer.status, 400, "{}", answer.text());
    let e = &answer.json()["error"];
    assert_eq!((e["kind"].as_str(), e["limit"].as_str()), (Some("over-budget"), Some("study-cost")), "{e}");
    let fields: Vec<&str> = e["fields"].as_array().unwrap().iter().filter_map(Value::as_str).collect();
    assert_eq!(fields, ["speeds_rpm", "dampings_ns_per_m", "duration_s", "time_step_s"], "{e}");
    assert_eq!(e["budget"], 240_000_000.0);
    assert!(e["cost"].as_f64().unwrap() >= 2000.0 * 9.6e6, "{e}");
    assert!(e["message"].as_str().unwrap().contains("--max-study-cost"), "{e}");
}

#[tokio::test]
async fn the_costly_contact_map_is_refused_before_it_starts() {
    let server = ServeProcess::start(&[]);
    let path = "/api/contact-map?v=5&time_step_s=0.00000125&time_step_rule=fixed";
    let (answer, took) = get_within(server.addr, 5, path, Duration::from_secs(20)).await;
    println!("costly contact map: {} in {took:?}", answer.status);
    assert_eq!(answer.status, 400, "{}", answer.text());
    let e = &answer.json()["error"];
    assert_eq!((e["kind"].as_str(), e["limit"].as_str()), (Some("over-budget"), Some("study-cost")), "{e}");
    assert_eq!(e["fields"][0], "time_step_s", "{e}");
    assert!(e["message"].as_str().unwrap().contains("--max-study-cost"), "{e}");
    // The default map still passes.
    let (fine, _) = get_within(server.addr, 5, "/api/contact-map?v=6", Duration::from_secs(120)).await;
    assert_eq!(fine.status, 200, "{}", fine.text());
}

/// A sweep of 2000 short cells (≈ 30 s of one core in the test build): its ≈ 0.6 KB lines
/// never fill the server's buffers.
fn long_sweep() -> String {
    format!(
        "/api/study?study=sweep&speeds_rpm={}&dampings_ns_per_m={}&v=6&duration_s=8",
        spaced(50.0, 1000.0, 100),
        spaced(500.0, 5250.0, 20)
    )
}

/// Waits until the server's CPU grows by less than `idle_s` over one second; gives the time taken.
async fn cpu_settles(pid: u32, idle_s: f64, limit: Duration) -> Option<Duration> {
    let started = Instant::now();
    let mut last = cpu_s(pid);
    while started.elapsed() < limit {
        tokio::time::sleep(Duration::from_secs(1)).await;
        let now = cpu_s(pid);
        if now - last < idle_s {
            return Some(started.elapsed());
        }
        last = now;
    }
    None
}

#[tokio::test]
async fn a_study_client_that_reads_nothing_is_cut_off_within_the_stall_timeout() {
    let server = ServeProcess::start(&["--stall-timeout-s", "2"]);
    let pid = server.child.id();
    // A small receive buffer, so that the client's TCP stops taking bytes after a few lines
    // whatever the machine's speed (with the default ≈ 50 KB it takes ≈ 90 lines first).
    let socket = tokio::net::TcpSocket::new_v4().unwrap();
    socket.set_recv_buffer_size(4096).unwrap();
    socket.bind(SocketAddr::from(([127, 0, 0, 6], 0))).unwrap();
    let mut stream = socket.connect(server.addr).await.unwrap();
    let request = format!("GET {} HTTP/1.1\r\nHost: {}\r\nConnection: close\r\n\r\n", long_sweep(), server.addr);
    stream.write_all(request.as_bytes()).await.unwrap();
    let cpu_at_start = cpu_s(pid);
    // Busy at first: the study computes while the client's receive buffer fills.
    tokio::time::sleep(Duration::from_secs(2)).await;
    let busy = cpu_s(pid) - cpu_at_start;
    let settled = cpu_settles(pid, 0.05, Duration::from_secs(20)).await;
    println!("non-reading client: {busy:.2} s of CPU in the first 2 s; CPU settled after {settled:?} more");
    assert!(busy > 0.2, "the study was computing ({busy:.2} s of CPU)");
    let settled = settled.expect("the server's CPU still grows 22 s after its client stopped reading");
    // The stall timeout (2 s) after the client's few kilobytes; the whole sweep takes ≈ 30 s.
    assert!(settled < Duration::from_secs(8), "{settled:?}");
    let quiet = cpu_s(pid);
    tokio::time::sleep(Duration::from_secs(3)).await;
    assert!(cpu_s(pid) - quiet < 0.1, "CPU grows again");
    // The server has closed the connection: reading gives what was buffered, then the end.
    let mut rest = Vec::new();
    let end = tokio::time::timeout(Duration::from_secs(5), stream.read_to_end(&mut rest)).await;
    assert!(end.is_ok(), "the connection is still open");
    let text = String::from_utf8_lossy(&rest);
    assert!(!text.contains("\"type\":\"done\""), "the study was cut off, not finished");
}

#[tokio::test]
async fn a_study_past_its_deadline_ends_with_a_deadline_error_line() {
    let server = ServeProcess::start(&["--study-deadline-s", "2"]);
    let started = Instant::now();
    let mut lines = LineReader::new(request_from(server.addr, 7, &long_sweep()).await);
    let mut last = Value::Null;
    while let Some(line) = lines.next(Duration::from_secs(30)).await {
        last = line;
    }
    let took = started.elapsed();
    println!("deadline: last line after {took:?}: {last}");
    assert_eq!(last["type"], "error", "{last}");
    assert_eq!(last["error"]["kind"], "deadline", "{last}");
    assert_eq!(last["error"]["seconds"], 2.0);
    assert!(last["error"]["message"].as_str().unwrap().contains("--study-deadline-s"), "{last}");
    assert!(took < Duration::from_secs(10), "{took:?}");
}

#[tokio::test]
async fn a_study_whose_client_disconnects_stops_at_once() {
    let server = ServeProcess::start(&[]);
    let pid = server.child.id();
    let mut lines = LineReader::new(request_from(server.addr, 8, &long_sweep()).await);
    for _ in 0..5 {
        lines.next(Duration::from_secs(30)).await.expect("lines");
    }
    drop(lines);
    let settled = cpu_settles(pid, 0.05, Duration::from_secs(10)).await;
    println!("disconnected client: CPU settled after {settled:?}");
    assert!(settled.expect("CPU still grows 10 s after the client left") < Duration::from_secs(4), "{settled:?}");
}

#[tokio::test]
async fn a_contact_map_past_the_study_deadline_is_answered_503_deadline() {
    let server = ServeProcess::start(&["--study-deadline-s", "1"]);
    let pid = server.child.id();
    // 56 runs of 10 s at a fixed 10 µs step: 56 M steps, within --max-study-cost, ≈ 30 s of a core.
    let path = "/api/contact-map?v=5&time_step_s=0.00001&time_step_rule=fixed";
    let (answer, took) = get_within(server.addr, 9, path, Duration::from_secs(20)).await;
    println!("contact map past its deadline: {} in {took:?}", answer.status);
    assert_eq!(answer.status, 503, "{}", answer.text());
    let e = &answer.json()["error"];
    assert_eq!(e["kind"], "deadline", "{e}");
    assert!(e["message"].as_str().unwrap().contains("contact map"), "{e}");
    assert!(took < Duration::from_secs(5), "{took:?}");
    // Its cell in flight is cancelled: the CPU stops.
    let settled = cpu_settles(pid, 0.05, Duration::from_secs(10)).await;
    assert!(settled.is_some(), "the map's runs go on");
}
