//! Downloads stream as they are produced, compressed on the run's thread inside its slot, with
//! back-pressure and a whole-response deadline: a client that stops reading holds its slot only
//! until the deadline, and is then cut off.

use crate::common;

use std::io::Read;
use std::net::SocketAddr;
use std::time::{Duration, Instant};

use common::*;
use hddas_core::{RunSpec, simulate};
use hddas_server::AppState;
use hddas_server::limits::ServerLimits;
use tokio::io::{AsyncReadExt, AsyncWriteExt};

async fn server(limits: ServerLimits) -> (SocketAddr, AppState) {
    let mut kept = None;
    let addr = start_server_with_state(|addr| {
        let state = AppState::new(addr, 2).with_limits(limits);
        kept = Some(state.clone());
        state
    })
    .await;
    (addr, kept.unwrap())
}

/// 250 000 samples of 22 signals: about 100 MB of CSV, far more than the socket buffers hold.
const BIG_CSV: &str = "/api/run.csv?duration_s=50&output_rate_hz=5000";

async fn wait_until(what: &str, limit: Duration, mut ok: impl FnMut() -> bool) {
    let started = Instant::now();
    while !ok() {
        assert!(started.elapsed() < limit, "{what} not within {limit:?}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_gzip_csv_streams_and_is_the_runs_csv() {
    let (addr, _) = server(ServerLimits::default()).await;
    let query = "duration_s=3&transient_s=0.5&output_rate_hz=2500";
    let res = http_get(addr, &format!("/api/run.csv?{query}"), &[("Accept-Encoding", "gzip")]).await;
    assert_eq!(res.status, 200);
    assert_eq!(res.header("content-encoding"), Some("gzip"));
    assert_eq!(res.header("transfer-encoding"), Some("chunked"), "streamed, not sized up front");
    assert_eq!(res.header("cache-control"), Some("no-store"));
    assert_eq!(res.header("content-type"), Some("text/csv; charset=utf-8"));
    let mut csv = Vec::new();
    flate2::read::GzDecoder::new(res.body.as_slice()).read_to_end(&mut csv).unwrap();
    let spec = RunSpec::from_link_pairs(query.split('&').filter_map(|p| p.split_once('='))).unwrap();
    // The run's `#` lines and the signal header, then the rows of the histories' own CSV.
    let mut expected = Vec::new();
    hddas_server::http::downloads::csv_header(&spec, &mut expected).unwrap();
    let mut histories = Vec::new();
    simulate(&spec, &mut ()).unwrap().histories.write_csv(&mut histories).unwrap();
    let rows_from = histories.iter().position(|&b| b == b'\n').unwrap() + 1;
    expected.extend_from_slice(&histories[rows_from..]);
    assert!(expected.starts_with(b"# HDD-AS Lab run"));
    assert_eq!(csv, expected);
    // Without Accept-Encoding: the same bytes, uncompressed.
    let plain = http_get(addr, &format!("/api/run.csv?{query}"), &[]).await;
    assert_eq!(plain.header("content-encoding"), None);
    assert_eq!(plain.body, expected);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_client_that_stops_reading_holds_its_run_only_until_the_deadline() {
    let (addr, state) = server(ServerLimits { run_deadline_s: 3.0, ..ServerLimits::default() }).await;
    let mut stream = tokio::net::TcpStream::connect(addr).await.unwrap();
    let request = format!("GET {BIG_CSV} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n");
    stream.write_all(request.as_bytes()).await.unwrap();
    let mut head = [0u8; 16];
    stream.read_exact(&mut head).await.unwrap();
    assert_eq!(&head[..12], b"HTTP/1.1 200");
    let started = Instant::now();
    // The client reads no more: the run waits on the full channel; it lends its CPU slot
    // meanwhile, but still holds its memory (and its count) until the deadline.
    tokio::time::sleep(Duration::from_millis(1000)).await;
    assert_eq!(state.run_slots.running(), 0, "a download waiting for its reader lends its slot");
    assert!(state.memory.used() > 0, "the stalled download still holds its memory");
    wait_until("the run ended", Duration::from_secs(6), || state.memory.used() == 0).await;
    assert!(started.elapsed() < Duration::from_secs(5), "{:?}", started.elapsed());
    // The connection was cut off: what the socket still held, then the end, short of the body.
    let mut rest = Vec::new();
    let read = tokio::time::timeout(Duration::from_secs(10), stream.read_to_end(&mut rest)).await;
    assert!(read.is_ok(), "the connection was not closed");
    assert!(rest.len() < 60_000_000, "{} bytes: the whole body was buffered", rest.len());
    assert!(!rest.ends_with(b"0\r\n\r\n"), "a cut-off body must not look complete");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_client_that_goes_away_frees_its_slot_at_once() {
    let (addr, state) = server(ServerLimits::default()).await;
    let mut stream = tokio::net::TcpStream::connect(addr).await.unwrap();
    let request = format!("GET {BIG_CSV} HTTP/1.1\r\nHost: {addr}\r\n\r\n");
    stream.write_all(request.as_bytes()).await.unwrap();
    let mut head = [0u8; 12];
    stream.read_exact(&mut head).await.unwrap();
    assert_eq!(state.run_slots.running(), 1);
    drop(stream);
    wait_until("the slot freed", Duration::from_secs(3), || state.run_slots.running() == 0).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_run_error_is_a_status_before_the_first_bytes_and_a_cut_off_body_after() {
    let addr = start_server().await;
    let path = "/api/run.csv?road_class=H&speed_rpm=700&eccentricity_mm=0.5";
    let mut stream = tokio::net::TcpStream::connect(addr).await.unwrap();
    let request = format!("GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n");
    stream.write_all(request.as_bytes()).await.unwrap();
    let mut raw = Vec::new();
    let _ = tokio::time::timeout(FRAME_WAIT, stream.read_to_end(&mut raw)).await.expect("no answer");
    let head = String::from_utf8_lossy(&raw[..raw.len().min(12)]).into_owned();
    if head == "HTTP/1.1 422" {
        assert_eq!(parse_http(&raw).json()["error"]["kind"], "rotor-stator-contact");
    } else {
        assert_eq!(head, "HTTP/1.1 200");
        assert!(!raw.ends_with(b"0\r\n\r\n"), "a failed run's body must not look complete");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_json_run_past_the_deadline_answers_503() {
    let limits = ServerLimits { run_deadline_s: 0.5, max_run_cost: 1_000_000_000, ..ServerLimits::default() };
    let (addr, state) = server(limits).await;
    let res = http_get(addr, "/api/run?duration_s=60&time_step_s=0.000001", &[]).await;
    assert_eq!(res.status, 503, "{}", res.text());
    assert_eq!(res.json()["error"]["kind"], "deadline");
    wait_until("the slot freed", Duration::from_secs(3), || state.run_slots.running() == 0).await;
}
