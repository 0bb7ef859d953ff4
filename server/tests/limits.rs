//! The server's limits over real sockets: the cost budget, the queue with its places, the
//! per-client share, the message rate, and superseded runs that never pile up.

use crate::common;

use std::net::SocketAddr;
use std::time::Duration;

use common::*;
use futures_util::SinkExt;
use hddas_server::AppState;
use hddas_server::limits::ServerLimits;
use serde_json::{Value, json};
use tokio_tungstenite::tungstenite::Message;

/// A run that keeps its slot for many seconds (60 M steps) unless cancelled, with few samples
/// (a socket that does not read it does not fill up); over the default budget, so the servers
/// below raise it.
fn long_run() -> Value {
    json!({ "duration_s": 60, "time_step_s": 1e-6, "output_rate_hz": 10 })
}

/// One slot, room for [`long_run`], and no time slicing: the long run keeps its slot to its end,
/// so that the runs of the other clients wait behind it (with slicing, the fair queue would
/// hand them the slot after a quantum; `client_shares.rs` tests that).
fn roomy(limits: ServerLimits) -> ServerLimits {
    ServerLimits { max_run_cost: 1_000_000_000, max_runs: Some(1), run_quantum_ms: 0, ..limits }
}

/// A server with `limits`, and its state (to look at the run accounting).
async fn server(limits: ServerLimits) -> (SocketAddr, AppState) {
    let mut kept = None;
    let addr = start_server_with_state(|addr| {
        let state = AppState::new(addr, 1).with_limits(limits);
        kept = Some(state.clone());
        state
    })
    .await;
    (addr, kept.unwrap())
}

#[tokio::test]
async fn a_spec_over_the_budget_is_refused_before_it_starts_naming_its_fields() {
    let addr = start_server().await;
    let res = http_get(addr, "/api/run?duration_s=120&time_step_s=0.000001", &[]).await;
    assert_eq!(res.status, 400, "{}", res.text());
    let e = &res.json()["error"];
    assert_eq!(e["kind"], "over-budget");
    assert_eq!(e["limit"], "run-cost");
    assert_eq!(e["fields"][0], "duration_s");
    assert_eq!(e["fields"][1], "time_step_s");
    assert_eq!(e["budget"], 10_000_000.0);
    assert_eq!(e["unit"], "solver steps");
    assert!(e["message"].as_str().unwrap().contains("10000000"), "{e}");

    let res = http_get(addr, "/api/run.csv?duration_s=60&time_step_s=0.0001&output_rate_hz=10000", &[]).await;
    assert_eq!(res.status, 400);
    let e = &res.json()["error"];
    assert_eq!((e["limit"].as_str(), e["cost"].as_f64()), (Some("output-samples"), Some(600_000.0)));
    assert_eq!(e["fields"], json!(["duration_s", "output_rate_hz"]));

    let (mut ws, _) = connect_from(addr, 9).await;
    send(&mut ws, json!({ "type": "run", "id": 4, "spec": { "duration_s": 120, "time_step_s": 1e-6 } })).await;
    let v = next_about(&mut ws, 4).await;
    assert_eq!((v["type"].as_str(), v["kind"].as_str()), (Some("error"), Some("over-budget")), "{v}");
    assert_eq!(v["fields"][1], "time_step_s");
    // Within the budget, the same socket runs.
    send(&mut ws, json!({ "type": "run", "id": 5, "spec": { "duration_s": 1, "transient_s": 0.25 } })).await;
    assert_eq!(next_about(&mut ws, 5).await["type"], "accepted");
}

#[tokio::test]
async fn the_duration_limit_is_a_flag() {
    let (addr, _) = server(ServerLimits { max_duration_s: 5.0, ..ServerLimits::default() }).await;
    let e = http_get(addr, "/api/run?duration_s=10", &[]).await.json()["error"].clone();
    assert_eq!((e["limit"].as_str(), e["budget"].as_f64()), (Some("duration"), Some(5.0)), "{e}");
    assert_eq!(http_get(addr, "/api/run?duration_s=2&transient_s=0.5", &[]).await.status, 200);
}

#[tokio::test]
async fn a_queued_run_is_told_its_place_and_moves_up() {
    let (addr, state) = server(roomy(ServerLimits::default())).await;
    let (mut a, _) = connect_from(addr, 2).await;
    send(&mut a, json!({ "type": "run", "id": 1, "spec": long_run() })).await;
    assert_eq!(next_about(&mut a, 1).await["type"], "accepted");
    let (mut b, _) = connect_from(addr, 3).await;
    send(&mut b, json!({ "type": "run", "id": 2, "spec": { "duration_s": 1, "transient_s": 0.25 } })).await;
    assert_eq!(next_about(&mut b, 2).await, json!({ "type": "queued", "id": 2, "position": 1 }));
    let (mut c, _) = connect_from(addr, 4).await;
    send(&mut c, json!({ "type": "run", "id": 3, "spec": { "duration_s": 1, "transient_s": 0.25 } })).await;
    assert_eq!(next_about(&mut c, 3).await, json!({ "type": "queued", "id": 3, "position": 2 }));
    assert_eq!(state.run_slots.waiting(), 2);
    // B gives up: C moves up.
    send(&mut b, json!({ "type": "cancel", "id": 2 })).await;
    assert_eq!(next_about(&mut b, 2).await["type"], "cancelled");
    assert_eq!(next_about(&mut c, 3).await, json!({ "type": "queued", "id": 3, "position": 1 }));
    // A's run ends: C gets the slot and runs to its result.
    send(&mut a, json!({ "type": "cancel", "id": 1 })).await;
    assert_eq!(next_about(&mut c, 3).await["type"], "accepted");
    while next_about(&mut c, 3).await["type"] == "progress" {}
}

#[tokio::test]
async fn a_full_queue_refuses_with_busy() {
    let (addr, _) = server(roomy(ServerLimits { max_queue: 1, ..ServerLimits::default() })).await;
    let (mut a, _) = connect_from(addr, 2).await;
    send(&mut a, json!({ "type": "run", "id": 1, "spec": long_run() })).await;
    assert_eq!(next_about(&mut a, 1).await["type"], "accepted");
    let (mut b, _) = connect_from(addr, 3).await;
    send(&mut b, json!({ "type": "run", "id": 2 })).await;
    assert_eq!(next_about(&mut b, 2).await["type"], "queued");
    let (mut c, _) = connect_from(addr, 4).await;
    send(&mut c, json!({ "type": "run", "id": 3 })).await;
    let v = next_about(&mut c, 3).await;
    assert_eq!((v["type"].as_str(), v["kind"].as_str(), v["queue"].as_u64()), (Some("error"), Some("busy"), Some(1)));
    let res = http_get_over(tcp_from(addr, 5).await, addr, "/api/run").await;
    assert_eq!(res.status, 503, "{}", res.text());
    assert_eq!(res.json()["error"]["kind"], "busy");
    assert_eq!(res.header("retry-after"), Some("1"));
    send(&mut a, json!({ "type": "cancel", "id": 1 })).await;
}

#[tokio::test]
async fn a_client_has_its_share_of_runs_over_all_its_sockets_and_downloads() {
    let (addr, _) = server(roomy(ServerLimits { max_client_runs: 2, ..ServerLimits::default() })).await;
    let (mut one, _) = connect_from(addr, 6).await;
    send(&mut one, json!({ "type": "run", "id": 1, "spec": long_run() })).await;
    assert_eq!(next_about(&mut one, 1).await["type"], "accepted");
    let (mut two, _) = connect_from(addr, 6).await;
    send(&mut two, json!({ "type": "run", "id": 2 })).await;
    assert_eq!(next_about(&mut two, 2).await["type"], "queued");
    let (mut three, _) = connect_from(addr, 6).await;
    send(&mut three, json!({ "type": "run", "id": 3 })).await;
    let v = next_about(&mut three, 3).await;
    assert_eq!((v["kind"].as_str(), v["limit"].as_u64()), (Some("too-many-runs"), Some(2)), "{v}");
    let res = http_get_over(tcp_from(addr, 6).await, addr, "/api/run").await;
    assert_eq!(res.status, 429, "{}", res.text());
    assert_eq!(res.json()["error"]["kind"], "too-many-runs");
    // Another client is not affected (it waits its turn).
    let (mut other, _) = connect_from(addr, 7).await;
    send(&mut other, json!({ "type": "run", "id": 9 })).await;
    assert_eq!(next_about(&mut other, 9).await["type"], "queued");
    // A finished (here: cancelled) run gives the client its share back at once.
    send(&mut one, json!({ "type": "cancel", "id": 1 })).await;
    assert_eq!(next_about(&mut one, 1).await["type"], "cancelled");
    send(&mut three, json!({ "type": "run", "id": 4 })).await;
    assert_ne!(next_about(&mut three, 4).await["kind"], "too-many-runs");
}

#[tokio::test]
async fn superseded_runs_never_pile_up_while_the_slots_are_busy() {
    let limits = roomy(ServerLimits { max_messages_per_s: 1.0e6, ..ServerLimits::default() });
    let (addr, state) = server(limits).await;
    let (mut busy, _) = connect_from(addr, 2).await;
    send(&mut busy, json!({ "type": "run", "id": 1, "spec": long_run() })).await;
    assert_eq!(next_about(&mut busy, 1).await["type"], "accepted");
    let (mut dragger, _) = connect_from(addr, 3).await;
    for id in 10..3010 {
        dragger.feed(Message::text(json!({ "type": "run", "id": id }).to_string())).await.unwrap();
    }
    dragger.flush().await.unwrap();
    // Every superseded run is answered `cancelled`; only the last one still waits.
    loop {
        let v = next_json(&mut dragger).await.unwrap();
        if v["id"] == 3009 && v["type"] == "queued" {
            break;
        }
    }
    // Each superseded run left the queue when it was cancelled, before the next was admitted.
    assert_eq!(state.run_slots.waiting(), 1, "one waiting run per socket");
    send(&mut busy, json!({ "type": "cancel", "id": 1 })).await;
    assert_eq!(next_about(&mut dragger, 3009).await["type"], "accepted");
}

#[tokio::test]
async fn messages_over_the_rate_are_answered_and_not_acted_on() {
    let (addr, _) = server(ServerLimits { max_messages_per_s: 5.0, ..ServerLimits::default() }).await;
    let (mut ws, _) = connect_from(addr, 2).await;
    // The burst allowance is twice the rate: 10 cancels pass silently, the rest are refused.
    for id in 0..30 {
        ws.feed(Message::text(json!({ "type": "cancel", "id": id }).to_string())).await.unwrap();
    }
    ws.flush().await.unwrap();
    let first = next_json(&mut ws).await.unwrap();
    assert_eq!((first["type"].as_str(), first["kind"].as_str()), (Some("error"), Some("rate-limited")), "{first}");
    assert_eq!(first["limit_per_s"], 5.0);
    let mut refused = 1;
    while refused < 15 {
        let v = next_json(&mut ws).await.unwrap();
        assert_eq!(v["kind"], "rate-limited");
        refused += 1;
    }
    // After a pause, the socket is served again.
    tokio::time::sleep(Duration::from_millis(1200)).await;
    send(&mut ws, json!({ "type": "run", "id": 77, "spec": { "duration_s": 1, "transient_s": 0.25 } })).await;
    assert_eq!(next_about(&mut ws, 77).await["type"], "accepted");
}

#[tokio::test]
async fn a_socket_run_past_the_whole_run_deadline_is_stopped_and_frees_its_slot() {
    let (addr, state) = server(roomy(ServerLimits { run_deadline_s: 1.0, ..ServerLimits::default() })).await;
    let (mut ws, _) = connect_from(addr, 2).await;
    send(&mut ws, json!({ "type": "run", "id": 1, "spec": long_run() })).await;
    assert_eq!(next_about(&mut ws, 1).await["type"], "accepted");
    let started = std::time::Instant::now();
    let last = loop {
        let v = next_about(&mut ws, 1).await;
        if v["type"] != "progress" {
            break v;
        }
    };
    assert_eq!((last["type"].as_str(), last["kind"].as_str()), (Some("error"), Some("deadline")), "{last}");
    assert_eq!(last["seconds"], 1.0);
    assert!(started.elapsed() < Duration::from_secs(3), "{:?}", started.elapsed());
    let freed = std::time::Instant::now();
    while state.run_slots.running() > 0 {
        assert!(freed.elapsed() < Duration::from_secs(2), "the slot was not freed");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    // The socket stays usable.
    send(&mut ws, json!({ "type": "run", "id": 2, "spec": { "duration_s": 1, "transient_s": 0.25 } })).await;
    assert_eq!(next_about(&mut ws, 2).await["type"], "accepted");
}
