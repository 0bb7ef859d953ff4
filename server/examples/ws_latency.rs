//! Measures, over loopback, the time from sending a `run` to its `accepted` message, its
//! first chunk frame and its `result`, for the default spec (10 s simulated).
//!
//! `cargo run --release -p hddas --example ws_latency [-- RUNS]`

use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use hddas_server::AppState;
use tokio::net::TcpListener;
use tokio_tungstenite::tungstenite::Message;

#[tokio::main]
async fn main() {
    let runs: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(5);
    let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    let state = AppState::with_default_slots(addr);
    tokio::spawn(async move { hddas_server::serve(listener, state).await.unwrap() });
    let (mut ws, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/ws")).await.unwrap();
    let _hello = ws.next().await.unwrap().unwrap();

    let mut rows: Vec<[Duration; 3]> = Vec::new();
    for id in 0..runs {
        let started = Instant::now();
        ws.send(Message::text(format!(r#"{{"type":"run","id":{id},"spec":{{}}}}"#))).await.unwrap();
        let (mut accepted, mut first_chunk, mut bytes, mut chunks) = (None, None, 0usize, 0usize);
        let result = loop {
            match ws.next().await.unwrap().unwrap() {
                Message::Binary(b) => {
                    first_chunk.get_or_insert(started.elapsed());
                    bytes += b.len();
                    chunks += 1;
                }
                Message::Text(t) => {
                    let v: serde_json::Value = serde_json::from_str(t.as_str()).unwrap();
                    match v["type"].as_str() {
                        Some("accepted") => accepted = Some(started.elapsed()),
                        Some("result") => {
                            let solver_s = v["wall_time_s"].as_f64().unwrap();
                            println!(
                                "run {id}: accepted {:7.2} ms, first chunk {:7.2} ms, result {:8.2} ms \
                                 (solver {:.2} ms, {chunks} chunks, {:.2} MB binary, result message {:.1} kB)",
                                ms(accepted.unwrap()),
                                ms(first_chunk.unwrap()),
                                ms(started.elapsed()),
                                solver_s * 1e3,
                                bytes as f64 / 1e6,
                                t.len() as f64 / 1e3
                            );
                            break started.elapsed();
                        }
                        Some("progress") => {}
                        _ => panic!("unexpected {v}"),
                    }
                }
                _ => {}
            }
        };
        rows.push([accepted.unwrap(), first_chunk.unwrap(), result]);
    }
    let median = |k: usize| {
        let mut v: Vec<Duration> = rows.iter().map(|r| r[k]).collect();
        v.sort();
        ms(v[v.len() / 2])
    };
    println!(
        "median over {runs}: accepted {:.2} ms, first chunk {:.2} ms, result {:.2} ms",
        median(0),
        median(1),
        median(2)
    );
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}
