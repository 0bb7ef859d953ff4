//! Sockets that read slowly or not at all, against a real `hddas serve` process: frames are not
//! hoarded (a socket's queue is bounded in bytes and its run keeps its client's count until the
//! last frame is written), a slow reader is served to the end, and a stalled or silent socket
//! is closed with a close frame that says why.

use crate::common;

use std::net::SocketAddr;
use std::time::{Duration, Instant};

use common::*;
use futures_util::{SinkExt, StreamExt};
use serde_json::{Value, json};
use tokio::net::TcpStream;
use tokio_tungstenite::WebSocketStream;
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::tungstenite::protocol::frame::coding::CloseCode;

type RawWs = WebSocketStream<TcpStream>;

/// The largest chunk frame the server sends (`hddas_server::ws::chunk_frame::MAX_FRAME_BYTES`).
const MAX_FRAME_BYTES: usize = 64 * 1024;

/// 4 s at 20 kHz: 80 000 samples of 22 signals, 14 MB of frames (16 chunks of 880 KB).
fn hoarding_spec() -> Value {
    json!({ "duration_s": 4, "output_rate_hz": 20000 })
}

/// A websocket from `127.0.0.<n>` whose kernel receive buffer is `rcvbuf` bytes (the kernel
/// doubles it), with the `hello` message read.
async fn socket_from(addr: SocketAddr, n: u8, rcvbuf: Option<u32>) -> RawWs {
    let socket = tokio::net::TcpSocket::new_v4().unwrap();
    if let Some(size) = rcvbuf {
        socket.set_recv_buffer_size(size).unwrap();
    }
    socket.bind(SocketAddr::from(([127, 0, 0, n], 0))).unwrap();
    let stream = socket.connect(addr).await.unwrap();
    let (mut ws, _) = tokio_tungstenite::client_async(format!("ws://{addr}/ws"), stream).await.unwrap();
    let hello = next_json(&mut ws).await.expect("hello");
    assert_eq!(hello["type"], "hello");
    ws
}

async fn send_run(ws: &mut RawWs, id: u32, spec: Value) {
    ws.send(Message::text(json!({ "type": "run", "id": id, "spec": spec }).to_string())).await.unwrap();
}

fn mb(kb: u64) -> f64 {
    kb as f64 / 1024.0
}

/// From one address, sockets each start a 4 s / 20 kHz run and read nothing after its first
/// answer. The server holds at most one socket queue's worth of each (not 14 MB), and the
/// runs keep their client's count while their frames wait: the client's further runs wait or
/// are refused, another client is still served, and closing the sockets gives the count back.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn frames_that_nobody_reads_are_not_hoarded_and_keep_their_runs_counted() {
    const SOCKETS: usize = 24;
    const CLIENT_RUNS: usize = 4;
    let server = ServeProcess::start(&[
        "--max-runs",
        "2",
        "--max-client-runs",
        "4",
        "--stall-timeout-s",
        "60",
        "--ping-interval-s",
        "60",
    ]);
    let (addr, pid) = (server.addr, server.child.id());
    let idle_kb = proc_status_kb(pid, "VmRSS");
    let started = Instant::now();
    let mut held = Vec::new();
    let (mut accepted, mut queued, mut refused) = (0, 0, 0);
    for _ in 0..SOCKETS {
        let mut ws = socket_from(addr, 9, None).await;
        send_run(&mut ws, 1, hoarding_spec()).await;
        // Read until the run starts, is refused, or has waited 3 s in the queue; then never again.
        let mut waited = None;
        loop {
            let wait =
                waited.map_or(FRAME_WAIT, |since: Instant| Duration::from_secs(3).saturating_sub(since.elapsed()));
            let Ok(message) = tokio::time::timeout(wait, next_json(&mut ws)).await else {
                queued += 1;
                break;
            };
            let message = message.expect("the socket stays open");
            match message["type"].as_str() {
                Some("accepted") => {
                    accepted += 1;
                    break;
                }
                Some("queued") => waited = waited.or(Some(Instant::now())),
                Some("error") => {
                    // Its share of runs, or of memory (each run holds ≈ 30 MB while admitted).
                    assert!(matches!(message["kind"].as_str(), Some("too-many-runs" | "memory-share")), "{message}");
                    refused += 1;
                    break;
                }
                _ => {}
            }
        }
        held.push(ws);
    }
    tokio::time::sleep(Duration::from_secs(2)).await;
    let peak_kb = proc_status_kb(pid, "VmHWM");
    let held_kb = proc_status_kb(pid, "VmRSS");
    eprintln!(
        "{SOCKETS} non-reading sockets from one address in {:.1} s: {accepted} accepted, {queued} queued, \
         {refused} refused; server RSS idle {:.1} MB, peak {:.1} MB, now {:.1} MB",
        started.elapsed().as_secs_f64(),
        mb(idle_kb),
        mb(peak_kb),
        mb(held_kb)
    );
    // Each run whose frames were hoarded would hold 14 MB (24 of them: 340 MB); the one that
    // computed holds at most its socket's queue of 1 MB and the kernel's buffers.
    assert!(
        peak_kb < idle_kb + 100 * 1024,
        "the server's RSS peaked at {:.1} MB, {:.1} MB over its idle {:.1} MB (bound: 100 MB over idle)",
        mb(peak_kb),
        mb(peak_kb - idle_kb),
        mb(idle_kb)
    );
    assert!(
        accepted + queued <= CLIENT_RUNS,
        "{accepted} runs accepted and {queued} waiting for one client whose {CLIENT_RUNS}-run share \
         should still be held by unread frames ({refused} refused)"
    );
    // The client's count is held while its frames wait: one more run is refused.
    // (Another such run: past the client's share of runs, or of memory, which its held runs fill.)
    let mut probe = socket_from(addr, 9, None).await;
    send_run(&mut probe, 2, hoarding_spec()).await;
    let answer = next_json(&mut probe).await.unwrap();
    assert_eq!(answer["type"], "error", "{answer}");
    assert!(matches!(answer["kind"].as_str(), Some("too-many-runs" | "memory-share")), "{answer}");
    // Another client is served meanwhile.
    let mut other = socket_from(addr, 10, None).await;
    send_run(&mut other, 3, json!({ "duration_s": 1.5, "transient_s": 0.5 })).await;
    loop {
        let m = next_json(&mut other).await.expect("the other client's socket stays open");
        if m["type"] == "result" {
            break;
        }
        assert_ne!(m["type"], "error", "{m}");
    }
    // The client leaves: its count comes back.
    drop(held);
    let left = Instant::now();
    loop {
        send_run(&mut probe, 4, json!({ "duration_s": 1.5, "transient_s": 0.5 })).await;
        let answer = next_json(&mut probe).await.unwrap();
        if answer["type"] != "error" {
            break;
        }
        assert!(left.elapsed() < Duration::from_secs(10), "the client's runs are still counted: {answer}");
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
    tokio::time::sleep(Duration::from_secs(1)).await;
    eprintln!(
        "after the sockets closed: count back in {:.2} s, server RSS {:.1} MB",
        left.elapsed().as_secs_f64(),
        mb(proc_status_kb(pid, "VmRSS"))
    );
}

/// A socket read at 64 KB/s (sleeping between messages, a small receive buffer) for 16 s, eight
/// stall windows of `--stall-timeout-s 2`, while its 14 MB run waits on the full queue, then at
/// full speed, takes the run to its `result`. The pings keep coming about once a second
/// meanwhile, not behind the data.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_slow_reader_is_served_to_the_end() {
    const RATE: f64 = 64.0 * 1024.0;
    const SLOW: Duration = Duration::from_secs(16);
    let server = ServeProcess::start(&["--stall-timeout-s", "2", "--ping-interval-s", "1"]);
    let mut ws = socket_from(server.addr, 11, Some(16 * 1024)).await;
    let opened = Instant::now();
    send_run(&mut ws, 1, hoarding_spec()).await;
    let started = Instant::now();
    let (mut bytes, mut samples, mut largest) = (0usize, 0u64, 0usize);
    let mut slow_bytes = 0;
    let mut total = None;
    let mut pings = Vec::new();
    let result = loop {
        let message = match tokio::time::timeout(FRAME_WAIT, ws.next()).await.expect("server went silent") {
            Some(Ok(message)) => message,
            other => panic!(
                "the socket ended after {:.1} s and {:.0} KB, {samples} samples: {other:?}",
                started.elapsed().as_secs_f64(),
                bytes as f64 / 1024.0
            ),
        };
        let len = message.len();
        bytes += len;
        match message {
            Message::Binary(frame) => {
                let chunk = decode_chunk(&frame);
                assert_eq!(u64::from(chunk.first_sample), samples, "chunks out of order");
                samples += u64::from(chunk.n_samples);
                largest = largest.max(len);
            }
            Message::Text(text) => {
                let m: Value = serde_json::from_str(text.as_str()).unwrap();
                match m["type"].as_str() {
                    Some("accepted") => total = m["total_samples"].as_u64(),
                    Some("result") => break m,
                    Some("error") => panic!("{m}"),
                    _ => {}
                }
            }
            Message::Ping(_) => pings.push(opened.elapsed().as_secs_f64()),
            Message::Close(frame) => panic!("closed after {:.1} s: {frame:?}", started.elapsed().as_secs_f64()),
            _ => {}
        }
        if started.elapsed() < SLOW {
            // 64 KB/s on average: sleep until this many bytes are due.
            slow_bytes = bytes;
            tokio::time::sleep_until((started + Duration::from_secs_f64(bytes as f64 / RATE)).into()).await;
        }
    };
    let elapsed = started.elapsed().as_secs_f64();
    assert_eq!(result["id"], 1);
    assert_eq!(Some(samples), total, "every sample arrived");
    assert!(largest <= MAX_FRAME_BYTES, "a chunk frame of {largest} bytes");
    // Ping k (k = 1, 2, …) was sent k s after the socket opened: how late did each arrive?
    let slow_pings: Vec<f64> = pings.iter().copied().filter(|&at| at < SLOW.as_secs_f64()).collect();
    let late = slow_pings.iter().enumerate().map(|(k, at)| at - (k + 1) as f64).fold(0.0, f64::max);
    eprintln!(
        "slow reader: {:.0} KB in the first {} s ({:.1} KB/s), {} pings then, the latest {late:.2} s after \
         it was due; all {:.1} MB in {elapsed:.1} s, frames of at most {largest} bytes",
        slow_bytes as f64 / 1024.0,
        SLOW.as_secs(),
        slow_bytes as f64 / 1024.0 / SLOW.as_secs_f64(),
        slow_pings.len(),
        bytes as f64 / (1024.0 * 1024.0)
    );
    assert!(slow_bytes as f64 <= 1.25 * RATE * SLOW.as_secs_f64(), "the reader was not slow: {slow_bytes} bytes");
    assert!(slow_pings.len() >= 8, "{} pings in {} s: {pings:?}", slow_pings.len(), SLOW.as_secs());
}

/// A socket that stops reading mid-run is closed once it has taken nothing for the stall window
/// (its run stopped); when it reads again it finds the data that was on its way, then a 1008
/// close frame that says it stalled, and the end of the stream.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_stalled_reader_finds_a_close_frame_with_the_reason_after_the_data() {
    let server = ServeProcess::start(&["--stall-timeout-s", "3", "--ping-interval-s", "30"]);
    let mut ws = socket_from(server.addr, 12, Some(32 * 1024)).await;
    send_run(&mut ws, 1, hoarding_spec()).await;
    // Wait until the kernel's receive buffer is full: what it holds stops growing.
    let mut peek = vec![0u8; 1 << 20];
    let (mut seen, mut still) = (0usize, Instant::now());
    let full = loop {
        let available = match tokio::time::timeout(Duration::from_millis(100), ws.get_ref().peek(&mut peek)).await {
            Ok(read) => read.unwrap(),
            Err(_) => seen,
        };
        if available > seen {
            (seen, still) = (available, Instant::now());
        } else if seen > 0 && still.elapsed() > Duration::from_millis(300) {
            break still;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    // The server stalls about 3 s later and then gives the close frame another 3 s: read again
    // in the middle of that.
    tokio::time::sleep_until((full + Duration::from_millis(4500)).into()).await;
    let (mut samples, mut texts) = (0u64, Vec::new());
    let close = loop {
        match tokio::time::timeout(FRAME_WAIT, ws.next()).await.expect("server went silent") {
            Some(Ok(Message::Binary(frame))) => samples += u64::from(decode_chunk(&frame).n_samples),
            Some(Ok(Message::Text(text))) => texts.push(text.as_str().to_string()),
            Some(Ok(Message::Close(frame))) => break frame,
            Some(Ok(_)) => {}
            other => panic!("the socket ended without a close frame after {samples} samples: {other:?}"),
        }
    };
    let frame = close.expect("the close frame has a code");
    eprintln!("stalled reader: {samples} samples, then close {} {:?}", u16::from(frame.code), frame.reason.as_str());
    assert_eq!(frame.code, CloseCode::Policy, "{frame:?}");
    assert!(frame.reason.as_str().starts_with("stalled: "), "{frame:?}");
    assert!(frame.reason.as_str().contains("--stall-timeout-s"), "{frame:?}");
    assert!(samples < 80_000, "the run was stopped: {samples} samples arrived");
    assert!(!texts.iter().any(|t| t.contains("\"result\"")), "no result after a stall: {texts:?}");
    assert!(matches!(tokio::time::timeout(Duration::from_secs(5), ws.next()).await, Ok(None | Some(Err(_)))));
}

/// A socket that answers no ping (it reads nothing) is closed after two ping intervals with a
/// 1008 close frame that says so.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_socket_that_answers_no_ping_is_closed_with_its_reason() {
    let server = ServeProcess::start(&["--stall-timeout-s", "2", "--ping-interval-s", "1"]);
    let mut ws = socket_from(server.addr, 13, None).await;
    tokio::time::sleep(Duration::from_secs(4)).await;
    let mut pings = 0;
    let close = loop {
        match tokio::time::timeout(FRAME_WAIT, ws.next()).await.expect("server went silent") {
            Some(Ok(Message::Ping(_))) => pings += 1,
            Some(Ok(Message::Close(frame))) => break frame,
            other => panic!("expected pings then a close frame, got {other:?} after {pings} pings"),
        }
    };
    let frame = close.expect("the close frame has a code");
    assert_eq!(frame.code, CloseCode::Policy, "{frame:?}");
    assert_eq!(frame.reason.as_str(), "silent: no answer to pings for 2 s (hddas serve --ping-interval-s)");
    assert!((1..=2).contains(&pings), "{pings} pings before the close");
}

/// A reader too slow for the run deadline: a run of 880 KB, computed at once into its socket's
/// queue, is stopped at `--run-deadline-s` while its frames are still queued: they are dropped,
/// the `deadline` error follows what was on its way, and the socket's next run is accepted.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_run_whose_frames_are_still_queued_at_its_deadline_gets_the_deadline_error() {
    const RATE: f64 = 64.0 * 1024.0;
    let server = ServeProcess::start(&["--run-deadline-s", "3", "--max-client-runs", "1"]);
    let mut ws = socket_from(server.addr, 14, Some(16 * 1024)).await;
    send_run(&mut ws, 1, json!({ "duration_s": 1, "transient_s": 0.5, "output_rate_hz": 5000 })).await;
    let started = Instant::now();
    let (mut bytes, mut samples) = (0usize, 0u64);
    let last = loop {
        let message = tokio::time::timeout(FRAME_WAIT, ws.next()).await.expect("server went silent");
        let message = message.expect("the socket stays open").unwrap();
        bytes += message.len();
        match message {
            Message::Binary(frame) => samples += u64::from(decode_chunk(&frame).n_samples),
            Message::Text(text) => {
                let m: Value = serde_json::from_str(text.as_str()).unwrap();
                if matches!(m["type"].as_str(), Some("result" | "error")) {
                    break m;
                }
            }
            _ => {}
        }
        tokio::time::sleep_until((started + Duration::from_secs_f64(bytes as f64 / RATE)).into()).await;
    };
    let elapsed = started.elapsed().as_secs_f64();
    let (kind, id) = (last["kind"].as_str().or(last["type"].as_str()), last["id"].as_u64());
    eprintln!("deadline: {samples} samples in {elapsed:.1} s, then {kind:?} of run {id:?}");
    assert_eq!((kind, id), (Some("deadline"), Some(1)), "after {elapsed:.1} s");
    assert!(samples < 5000 && elapsed < 10.0, "{samples} samples in {elapsed:.1} s");
    // The run's place in its client's single run is free again.
    send_run(&mut ws, 2, json!({ "duration_s": 1.5, "transient_s": 0.5 })).await;
    let answer = loop {
        let m = next_json(&mut ws).await.unwrap();
        if m["id"] == 2 && m["type"] != "queued" {
            break m;
        }
    };
    assert_eq!(answer["type"], "accepted", "{answer}");
}
