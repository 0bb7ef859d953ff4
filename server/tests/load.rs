//! Load and abuse, on loopback, against a real `hddas serve` process, all at once: 50 clients
//! dragging a slider (a run every 50 ms), 200 idle sockets that never answer a ping, two
//! downloaders that never read, two maximal specs, two of the costliest specs the budget
//! accepts, and a cross-origin socket. Every well-behaved client gets its results (latency
//! p50/p99 printed), the server's memory stays under [`RSS_BOUND_KB`], and the abusers are
//! refused or cut off. It ends by itself (every wait is bounded) and leaves no process behind.

mod common;

use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use common::*;
use futures_util::{SinkExt, StreamExt};
use serde_json::{Value, json};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;

/// The bound on the server's peak resident memory under this load (kB).
const RSS_BOUND_KB: u64 = 200 * 1024;

const DRAGGERS: usize = 50;
const IDLE_SOCKETS: usize = 200;
/// Runs each dragger sends, one every [`DRAG_PERIOD`], before it waits for its last result.
const DRAG_RUNS: u32 = 100;
const DRAG_PERIOD: Duration = Duration::from_millis(50);
/// Runs each dragger then makes one after the other, each waited for.
const SETTLED_RUNS: u32 = 2;

/// A websocket handshake over a raw stream that then never reads nor answers a ping.
async fn idle_socket(addr: SocketAddr, n: usize) -> TcpStream {
    let mut stream = tcp_from(addr, 10 + (n % 200) as u8).await;
    let upgrade = format!(
        "GET /ws HTTP/1.1\r\nHost: {addr}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n\
         Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n"
    );
    stream.write_all(upgrade.as_bytes()).await.unwrap();
    let mut head = [0u8; 12];
    stream.read_exact(&mut head).await.unwrap();
    assert_eq!(&head, b"HTTP/1.1 101", "idle socket {n} was not upgraded");
    stream
}

/// Whether the server has closed `stream` (reading what it still holds), within `limit`.
async fn closed_by_server(stream: &mut TcpStream, limit: Duration) -> bool {
    let mut buf = vec![0u8; 64 * 1024];
    tokio::time::timeout(limit, async {
        loop {
            match stream.read(&mut buf).await {
                Ok(0) | Err(_) => return,
                Ok(_) => {}
            }
        }
    })
    .await
    .is_ok()
}

/// One dragging client: a run every 50 ms, then its last run's result, then settled runs.
/// Returns the latencies (s) from a run's request to its result.
async fn dragger(addr: SocketAddr, n: usize) -> Vec<f64> {
    let stream = tcp_from(addr, 1 + n as u8).await;
    let ws = tokio_tungstenite::client_async(format!("ws://{addr}/ws"), stream).await.unwrap().0;
    let (mut tx, mut rx) = ws.split();
    let (done_tx, mut done_rx) = tokio::sync::mpsc::unbounded_channel::<Value>();
    let reader = tokio::spawn(async move {
        while let Some(Ok(message)) = rx.next().await {
            if let Message::Text(text) = message {
                let v: Value = serde_json::from_str(text.as_str()).unwrap();
                if matches!(v["type"].as_str(), Some("result" | "error")) {
                    let _ = done_tx.send(v);
                }
            }
        }
    });
    let run = |id: u32| {
        let damping = 1000.0 + 50.0 * f64::from(id % 100);
        Message::text(json!({ "type": "run", "id": id, "spec": { "damping_ns_per_m": damping } }).to_string())
    };
    let mut ticks = tokio::time::interval(DRAG_PERIOD);
    for id in 1..=DRAG_RUNS {
        ticks.tick().await;
        tx.send(run(id)).await.unwrap();
    }
    let mut latencies = Vec::new();
    latencies.push(wait_for(&mut done_rx, n, DRAG_RUNS, Instant::now() - DRAG_PERIOD).await);
    for k in 1..=SETTLED_RUNS {
        let id = DRAG_RUNS + k;
        let sent = Instant::now();
        tx.send(run(id)).await.unwrap();
        latencies.push(wait_for(&mut done_rx, n, id, sent).await);
    }
    let _ = tx.close().await;
    reader.abort();
    latencies
}

/// Waits for the last message of run `id` (a `result`, asserted), the latency since `sent`.
async fn wait_for(done: &mut tokio::sync::mpsc::UnboundedReceiver<Value>, n: usize, id: u32, sent: Instant) -> f64 {
    loop {
        let v = tokio::time::timeout(Duration::from_secs(60), done.recv())
            .await
            .unwrap_or_else(|_| panic!("dragger {n}: no result for run {id}"))
            .unwrap();
        if v["id"] == id {
            assert_eq!(v["type"], "result", "dragger {n}, run {id}: {v}");
            return sent.elapsed().as_secs_f64();
        }
    }
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    let rank = ((p / 100.0) * sorted.len() as f64).ceil().max(1.0) as usize;
    sorted[rank.min(sorted.len()) - 1]
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn well_behaved_clients_get_their_results_while_abusers_are_refused_or_cut_off() {
    let server = ServeProcess::start(&["--max-runs", "2", "--ping-interval-s", "1", "--stall-timeout-s", "5"]);
    let addr = server.addr;
    let pid = server.child.id();
    let started = Instant::now();

    // The server's memory, sampled every 50 ms while the test runs.
    let sampling = Arc::new(AtomicBool::new(true));
    let peak_kb = Arc::new(AtomicU64::new(0));
    let sampler = {
        let (sampling, peak_kb) = (sampling.clone(), peak_kb.clone());
        tokio::spawn(async move {
            while sampling.load(Ordering::Relaxed) {
                peak_kb.fetch_max(proc_status_kb(pid, "VmRSS"), Ordering::Relaxed);
                tokio::time::sleep(Duration::from_millis(50)).await;
            }
        })
    };

    // 200 idle sockets that never answer the keep-alive ping.
    let mut idle = Vec::new();
    for n in 0..IDLE_SOCKETS {
        idle.push(idle_socket(addr, n).await);
    }

    // Two downloaders that read the status line of a 100 MB CSV and nothing more.
    let mut stalled = Vec::new();
    for n in 0..2 {
        let mut stream = tcp_from(addr, 230 + n).await;
        let request = format!("GET /api/run.csv?duration_s=50&output_rate_hz=5000 HTTP/1.1\r\nHost: {addr}\r\n\r\n");
        stream.write_all(request.as_bytes()).await.unwrap();
        let mut head = [0u8; 12];
        stream.read_exact(&mut head).await.unwrap();
        assert_eq!(&head, b"HTTP/1.1 200");
        stalled.push(stream);
    }

    // A cross-origin socket: refused.
    let mut request = format!("ws://{addr}/ws").into_client_request().unwrap();
    request.headers_mut().insert("Origin", "http://evil.example".parse().unwrap());
    match tokio_tungstenite::connect_async(request).await {
        Err(tokio_tungstenite::tungstenite::Error::Http(response)) => assert_eq!(response.status(), 403),
        other => panic!("a cross-origin socket was not refused: {:?}", other.map(|_| ())),
    }

    // Two maximal specs (refused by the budget) and two of the costliest it accepts, from one client.
    let maximal = "/api/run?duration_s=120&time_step_s=0.000001&output_rate_hz=20000\
                   &motor.pole_pairs=32&motor.slots=192&motor.field_harmonics=201";
    for _ in 0..2 {
        let res = http_get_over(tcp_from(addr, 240).await, addr, maximal).await;
        assert_eq!(res.status, 400, "{}", res.text());
        assert_eq!(res.json()["error"]["kind"], "over-budget");
    }
    let costly: Vec<_> = (0..2)
        .map(|_| {
            tokio::spawn(async move {
                let path = "/api/run?duration_s=9.9&time_step_s=0.000001&output_rate_hz=100";
                http_get_over(tcp_from(addr, 241).await, addr, path).await.status
            })
        })
        .collect();

    // 50 dragging clients.
    let draggers: Vec<_> = (0..DRAGGERS).map(|n| tokio::spawn(dragger(addr, n))).collect();
    let mut latencies = Vec::new();
    for d in draggers {
        latencies.extend(d.await.unwrap());
    }
    for c in costly {
        assert_eq!(c.await.unwrap(), 200, "a costly run within the budget still runs");
    }

    // The abusers were cut off: idle sockets by the ping, stalled downloads by the stall timeout.
    for (n, socket) in idle.iter_mut().enumerate() {
        assert!(closed_by_server(socket, Duration::from_secs(5)).await, "idle socket {n} still open");
    }
    for (n, stream) in stalled.iter_mut().enumerate() {
        assert!(closed_by_server(stream, Duration::from_secs(5)).await, "stalled download {n} still open");
    }
    // And the server still answers at once.
    let probe = Instant::now();
    assert_eq!(http_get(addr, "/api/schema", &[]).await.status, 200);
    let probe_ms = probe.elapsed().as_secs_f64() * 1e3;

    sampling.store(false, Ordering::Relaxed);
    sampler.await.unwrap();
    let peak_kb = peak_kb.load(Ordering::Relaxed).max(proc_status_kb(pid, "VmHWM"));
    latencies.sort_by(f64::total_cmp);
    let (p50, p99, max) = (percentile(&latencies, 50.0), percentile(&latencies, 99.0), latencies[latencies.len() - 1]);
    eprintln!(
        "load: {} results to {DRAGGERS} dragging clients, latency p50 {:.3} s, p99 {:.3} s, max {:.3} s; \
         server peak RSS {} MB; schema probe after the load {probe_ms:.1} ms; test took {:.1} s",
        latencies.len(),
        p50,
        p99,
        max,
        peak_kb / 1024,
        started.elapsed().as_secs_f64()
    );
    assert_eq!(latencies.len(), DRAGGERS * (1 + SETTLED_RUNS as usize));
    assert!(
        peak_kb < RSS_BOUND_KB,
        "server peak RSS {} MB over the bound of {} MB",
        peak_kb / 1024,
        RSS_BOUND_KB / 1024
    );
}
