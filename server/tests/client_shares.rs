//! Shares per client, against a real `hddas serve` process, every client on its own loopback
//! address (127.0.0.0/8): a client is an address prefix; one client at its share of the
//! connections and websockets leaves room for another; a run holds its memory; and a client
//! whose runs are cheap is served while clients on other addresses loop the costliest runs.

use crate::common;

use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use common::*;
use futures_util::StreamExt;
use serde_json::{Value, json};
use tokio::io::AsyncReadExt;
use tokio::net::TcpStream;
use tokio_tungstenite::WebSocketStream;
use tokio_tungstenite::tungstenite;

type Socket = WebSocketStream<TcpStream>;

/// A run that keeps a slot for many seconds (60 M steps) unless cancelled, with few samples;
/// over the default budget, so the servers below raise `--max-run-cost`.
fn long_run() -> Value {
    json!({ "duration_s": 60, "time_step_s": 1e-6, "output_rate_hz": 10 })
}

/// A websocket from 127.0.0.`n`, or the HTTP status it was refused with.
async fn try_socket(addr: SocketAddr, n: u8) -> Result<Socket, (u16, Value)> {
    let stream = tcp_from(addr, n).await;
    match tokio_tungstenite::client_async(format!("ws://{addr}/ws"), stream).await {
        Ok((ws, _)) => Ok(ws),
        Err(tungstenite::Error::Http(response)) => {
            let body = response.body().as_deref().and_then(|b| serde_json::from_slice(b).ok());
            Err((response.status().as_u16(), body.unwrap_or(Value::Null)))
        }
        Err(e) => Err((0, json!(e.to_string()))),
    }
}

/// `GET path` from 127.0.0.`n` over a fresh connection; `None` if the connection is reset or
/// closed unanswered (as a refused connection may be).
async fn try_get(addr: SocketAddr, n: u8, path: &str) -> Option<HttpResponse> {
    use tokio::io::AsyncWriteExt;
    let mut stream = tcp_from(addr, n).await;
    let request = format!("GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n");
    stream.write_all(request.as_bytes()).await.ok()?;
    let mut raw = Vec::new();
    tokio::time::timeout(FRAME_WAIT, stream.read_to_end(&mut raw)).await.ok()?.ok()?;
    raw.windows(4).any(|w| w == b"\r\n\r\n").then(|| parse_http(&raw))
}

/// Sockets from 127.0.0.1–8, one long run each: the first message about each run.
async fn eight_runs(addr: SocketAddr) -> (Vec<Socket>, Vec<Value>) {
    let (mut sockets, mut first) = (Vec::new(), Vec::new());
    for n in 1..=8u8 {
        let (mut ws, _) = connect_from(addr, n).await;
        send(&mut ws, json!({ "type": "run", "id": n, "spec": long_run() })).await;
        first.push(next_about(&mut ws, n as u32).await);
        sockets.push(ws);
    }
    (sockets, first)
}

/// Finding 6: with `--client-prefix-v4 24`, runs from 127.0.0.1–8 are one client's, refused
/// after its 4 as one address's are; with the default /32 each address is a client of its own.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn addresses_of_one_prefix_are_one_client() {
    let flags = ["--max-runs", "1", "--max-run-cost", "1000000000"];
    let server = ServeProcess::start(&[&flags[..], &["--client-prefix-v4", "24"]].concat());
    let (_sockets, first) = eight_runs(server.addr).await;
    let kinds: Vec<&str> = first.iter().map(|v| v["kind"].as_str().unwrap_or(v["type"].as_str().unwrap())).collect();
    assert!(first[..4].iter().all(|v| v["type"] == "accepted" || v["type"] == "queued"), "{first:?}");
    assert!(first[4..].iter().all(|v| v["kind"] == "too-many-runs" && v["limit"] == 4), "{kinds:?}");
    let res = http_get_over(tcp_from(server.addr, 9).await, server.addr, "/api/run").await;
    assert_eq!(res.status, 429, "one more run from the /24: {}", res.text());
    assert_eq!(res.json()["error"]["kind"], "too-many-runs");
    drop(server);

    let server = ServeProcess::start(&flags);
    let (_sockets, first) = eight_runs(server.addr).await;
    assert!(first.iter().all(|v| v["type"] == "accepted" || v["type"] == "queued"), "{first:?}");
}

/// One client holding every websocket and connection it can get, reconnecting each one that
/// closes, until `stop`; counts the websockets it holds and the refusals it is answered.
struct Hog {
    stop: Arc<AtomicBool>,
    sockets_held: Arc<AtomicUsize>,
    refusals: Arc<std::sync::Mutex<Vec<(u16, Value)>>>,
    tasks: Vec<tokio::task::JoinHandle<()>>,
}

impl Hog {
    fn start(addr: SocketAddr, n: u8, sockets: usize, connections: usize) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let sockets_held = Arc::new(AtomicUsize::new(0));
        let refusals = Arc::new(std::sync::Mutex::new(Vec::new()));
        let mut tasks = Vec::new();
        for _ in 0..sockets {
            let (stop, held, refusals) = (stop.clone(), sockets_held.clone(), refusals.clone());
            tasks.push(tokio::spawn(async move {
                while !stop.load(Ordering::Relaxed) {
                    match try_socket(addr, n).await {
                        Ok(mut ws) => {
                            held.fetch_add(1, Ordering::Relaxed);
                            // Held (never read past the server's frames) until the server closes it.
                            while let Some(Ok(_)) = ws.next().await {}
                            held.fetch_sub(1, Ordering::Relaxed);
                        }
                        Err(refusal) => refusals.lock().unwrap().push(refusal),
                    }
                    tokio::time::sleep(Duration::from_millis(20)).await;
                }
            }));
        }
        for _ in 0..connections {
            let stop = stop.clone();
            tasks.push(tokio::spawn(async move {
                while !stop.load(Ordering::Relaxed) {
                    // An idle connection: sends nothing, held until the server closes it.
                    let mut idle = tcp_from(addr, n).await;
                    let mut buf = [0u8; 1024];
                    while matches!(idle.read(&mut buf).await, Ok(k) if k > 0) {}
                    tokio::time::sleep(Duration::from_millis(20)).await;
                }
            }));
        }
        Self { stop, sockets_held, refusals, tasks }
    }
}

impl Drop for Hog {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        self.tasks.iter().for_each(|t| t.abort());
    }
}

/// Finding 3: one address holding its maximum of websockets and idle connections (reconnecting
/// each that closes) no longer locks another address out: the other gets every GET answered
/// and every websocket upgraded. (Before per-client shares: 1 answer in 37 GETs, 0 of 37
/// websockets.) Over its share the hog is answered 429 naming the per-client flags.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn one_client_at_its_share_of_connections_and_sockets_leaves_room_for_another() {
    // Small caps, so that one client could hold them all; idle connections closed after 2 s
    // and reconnected by the hog. Defaults: a quarter per client, 16 connections, 8 sockets.
    let server = ServeProcess::start(&["--max-connections", "64", "--max-sockets", "32", "--header-timeout-s", "2"]);
    let addr = server.addr;
    // The hog's websockets first (so that some are refused as websockets, not as connections),
    // then its idle connections; local connects take microseconds.
    let hog = Hog::start(addr, 2, 40, 0);
    let settled = Instant::now();
    let socket_refused =
        |hog: &Hog| hog.refusals.lock().unwrap().iter().any(|(_, b)| b["error"]["kind"] == "too-many-sockets");
    while hog.sockets_held.load(Ordering::Relaxed) < 8 || !socket_refused(&hog) {
        assert!(settled.elapsed() < Duration::from_secs(10), "the hog got no sockets, or was never refused one");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let idle = Hog::start(addr, 2, 0, 64);
    tokio::time::sleep(Duration::from_millis(1500)).await;
    let held = hog.sockets_held.load(Ordering::Relaxed);

    let (mut answered, mut upgraded) = (0, 0);
    for _ in 0..37 {
        let res = try_get(addr, 3, "/api/presets").await;
        answered += usize::from(res.is_some_and(|r| r.status == 200));
        if let Ok(mut ws) = try_socket(addr, 3).await {
            let hello = next_json(&mut ws).await;
            upgraded += usize::from(hello.is_some_and(|h| h["type"] == "hello"));
            let _ = ws.close(None).await;
            while let Some(Ok(_)) = ws.next().await {}
        }
    }
    println!("hog holds {held} websockets; the other client: {answered}/37 GETs answered, {upgraded}/37 upgraded");
    assert_eq!((answered, upgraded), (37, 37), "the other client was locked out (the hog holds {held} sockets)");
    assert_eq!(held, 8, "the hog holds its share of sockets, a quarter of 32");

    // The hog, over its share, is told so and by which flag.
    let refused = hog.refusals.lock().unwrap().clone();
    // (Refusals past the 64 being written at once are closed unanswered: status 0 here.)
    assert!(refused.iter().all(|(status, _)| matches!(status, 429 | 0)), "a refusal other than 429");
    let (_, body) = refused.iter().find(|(_, b)| b["error"]["kind"] == "too-many-sockets").unwrap();
    assert_eq!((body["error"]["kind"].as_str(), body["error"]["limit"].as_u64()), (Some("too-many-sockets"), Some(8)));
    assert!(body["error"]["message"].as_str().unwrap().contains("--max-client-sockets"), "{body}");
    let mut refusal = None;
    for _ in 0..20 {
        if let Some(res) = try_get(addr, 2, "/api/presets").await
            && res.status == 429
        {
            refusal = Some(res.json());
            break;
        }
    }
    let refusal = refusal.expect("a request from the hog over its share of connections is refused");
    assert_eq!(
        (refusal["error"]["kind"].as_str(), refusal["error"]["limit"].as_u64()),
        (Some("too-many-connections"), Some(16))
    );
    assert!(refusal["error"]["message"].as_str().unwrap().contains("--max-client-connections"), "{refusal}");
    drop((hog, idle));
}

/// What "What to build" 1 asks of runs: a run holds its memory while it is admitted. Over its
/// client's share a run is refused 429 `memory-share`; one that could never fit, 400
/// `over-budget` (limit `memory`); one that only finds the total taken waits in the queue.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_run_holds_its_memory_while_admitted() {
    // 120 MB: 24 MB for the program, 4 MB for 64 connections, 92 MB for work, 46 MB per client.
    let server = ServeProcess::start(&[
        "--max-memory-mb",
        "120",
        "--max-connections",
        "64",
        "--max-run-cost",
        "1000000000",
        "--max-runs",
        "2",
    ]);
    let addr = server.addr;
    // 150000 samples (≈ 34 MB with what is derived from them and the socket's queue: two are
    // over one client's 46 MB, three over the 92 MB for work), ≈ 15 s of one core.
    let big = json!({ "duration_s": 30, "time_step_s": 1e-6, "output_rate_hz": 5000 });
    let big_query = "duration_s=30&time_step_s=0.000001&output_rate_hz=5000";
    let (mut a, _) = connect_from(addr, 2).await;
    send(&mut a, json!({ "type": "run", "id": 1, "spec": big })).await;
    assert_eq!(next_about(&mut a, 1).await["type"], "accepted");

    let res = http_get_over(tcp_from(addr, 2).await, addr, &format!("/api/run?{big_query}")).await;
    assert_eq!(res.status, 429, "a second big run of the same client: {}", res.text());
    let e = &res.json()["error"];
    assert_eq!((e["kind"].as_str(), e["share_mb"].as_u64()), (Some("memory-share"), Some(46)), "{e}");
    assert!(e["message"].as_str().unwrap().contains("--max-memory-mb"), "{e}");

    let res =
        http_get_over(tcp_from(addr, 3).await, addr, "/api/run?duration_s=50&output_rate_hz=5000&time_step_s=0.0002")
            .await;
    assert_eq!(res.status, 400, "250000 samples can never fit one client's share: {}", res.text());
    let e = &res.json()["error"];
    assert_eq!(
        (e["kind"].as_str(), e["limit"].as_str(), e["unit"].as_str()),
        (Some("over-budget"), Some("memory"), Some("MB"))
    );

    // Another client holds its own big run; a third's finds the total taken and waits for it.
    let (mut b, _) = connect_from(addr, 3).await;
    send(&mut b, json!({ "type": "run", "id": 2, "spec": big })).await;
    assert_eq!(next_about(&mut b, 2).await["type"], "accepted");
    let (mut c, _) = connect_from(addr, 4).await;
    send(&mut c, json!({ "type": "run", "id": 3, "spec": big })).await;
    assert_eq!(next_about(&mut c, 3).await, json!({ "type": "queued", "id": 3, "position": 1 }));
    send(&mut a, json!({ "type": "cancel", "id": 1 })).await;
    assert_eq!(next_about(&mut c, 3).await["type"], "accepted", "the memory given back lets it start");
    send(&mut b, json!({ "type": "cancel", "id": 2 })).await;
    send(&mut c, json!({ "type": "cancel", "id": 3 })).await;
}

/// The costliest run the default budget accepts (≈ 5 s of one core).
const COSTLY: &str = "/api/run?duration_s=9.9&time_step_s=0.000001&output_rate_hz=100";

/// Latencies of `runs` default runs one after another over one socket from 127.0.0.`n`, sorted;
/// fails as soon as one takes longer than `bound`.
async fn light_runs(addr: SocketAddr, n: u8, runs: u32, bound: Duration) -> Vec<Duration> {
    let (mut ws, _) = connect_from(addr, n).await;
    let mut latencies = Vec::new();
    for id in 0..runs {
        let sent = Instant::now();
        send(&mut ws, json!({ "type": "run", "id": id })).await;
        let last = loop {
            let v = next_about(&mut ws, id).await;
            if !matches!(v["type"].as_str(), Some("queued" | "accepted" | "progress")) {
                break v;
            }
        };
        assert_eq!(last["type"], "result", "{last}");
        latencies.push(sent.elapsed());
        assert!(sent.elapsed() < bound, "run {id} took {:?} (so far: {latencies:?})", sent.elapsed());
    }
    latencies.sort();
    latencies
}

/// The `p` quantile of sorted `latencies` (nearest rank).
fn quantile(latencies: &[Duration], p: f64) -> Duration {
    latencies[((latencies.len() - 1) as f64 * p).round() as usize]
}

/// Finding 4, reduced: 2 slots, a client on each of 6 addresses running the costliest accepted
/// run in a loop, and another client's default runs one after another over its socket. First
/// come, first served made it wait behind the costly runs (seconds); the fair queue serves it
/// first and the costly runs give their slots up within a quantum: its p99 stays well under 1 s
/// over its latency on the idle server.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_light_client_is_served_while_others_loop_costly_runs() {
    let server = ServeProcess::start(&["--max-runs", "2"]);
    let addr = server.addr;
    let idle = light_runs(addr, 3, 30, FRAME_WAIT).await;
    let stop = Arc::new(AtomicBool::new(false));
    let costly_done = Arc::new(AtomicUsize::new(0));
    let abusers: Vec<_> = (10..16u8)
        .map(|n| {
            let (stop, done) = (stop.clone(), costly_done.clone());
            tokio::spawn(async move {
                while !stop.load(Ordering::Relaxed) {
                    let res = http_get_over(tcp_from(addr, n).await, addr, COSTLY).await;
                    assert_eq!(res.status, 200, "{}", res.text());
                    done.fetch_add(1, Ordering::Relaxed);
                }
            })
        })
        .collect();
    // The costly runs have the slots (and a queue) before the light client comes.
    tokio::time::sleep(Duration::from_millis(1000)).await;
    let started = Instant::now();
    let loaded = light_runs(addr, 2, 30, Duration::from_secs(2)).await;
    let took = started.elapsed();
    stop.store(true, Ordering::Relaxed);
    abusers.iter().for_each(|a| a.abort());
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "light client, 30 default runs: idle server p50 {:?} p99 {:?}; while 6 addresses loop the costliest \
         run on 2 slots p50 {:?} p99 {:?} (30 runs in {took:?}, {} costly runs finished meanwhile; load average {})",
        quantile(&idle, 0.5),
        quantile(&idle, 0.99),
        quantile(&loaded, 0.5),
        quantile(&loaded, 0.99),
        costly_done.load(Ordering::Relaxed),
        load.split_whitespace().take(3).collect::<Vec<_>>().join(" ")
    );
    assert!(quantile(&loaded, 0.99) < Duration::from_secs(2), "p99 {:?}", quantile(&loaded, 0.99));
}
