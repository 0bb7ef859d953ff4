//! Connections: the header-read and idle timeouts, the caps on open connections and sockets
//! (a clear refusal over them), and the keep-alive ping that drops dead peers.

use crate::common;

use std::net::SocketAddr;
use std::time::{Duration, Instant};

use common::*;
use futures_util::StreamExt;
use hddas_server::AppState;
use hddas_server::limits::ServerLimits;
use serde_json::json;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;
use tokio_tungstenite::tungstenite::Message;

async fn server(limits: ServerLimits) -> SocketAddr {
    start_server_with_state(|addr| AppState::new(addr, 2).with_limits(limits)).await
}

/// Reads until the server closes the connection; the bytes read, or a failure after `limit`.
async fn read_until_closed(stream: &mut TcpStream, limit: Duration) -> Vec<u8> {
    let mut all = Vec::new();
    let closed = tokio::time::timeout(limit, async {
        let mut buf = [0u8; 4096];
        loop {
            match stream.read(&mut buf).await {
                Ok(0) | Err(_) => return,
                Ok(n) => all.extend_from_slice(&buf[..n]),
            }
        }
    })
    .await;
    assert!(closed.is_ok(), "still open after {limit:?}");
    all
}

#[tokio::test]
async fn half_sent_headers_are_dropped_after_the_header_timeout() {
    let addr = server(ServerLimits { header_timeout_s: 0.5, ..ServerLimits::default() }).await;
    let mut slow = TcpStream::connect(addr).await.unwrap();
    slow.write_all(format!("GET /api/schema HTTP/1.1\r\nHost: {addr}\r\nX-Slow: ").as_bytes()).await.unwrap();
    let started = Instant::now();
    read_until_closed(&mut slow, Duration::from_secs(3)).await;
    assert!(started.elapsed() >= Duration::from_millis(400), "{:?}", started.elapsed());
}

#[tokio::test]
async fn an_idle_keep_alive_connection_is_closed_after_the_header_timeout() {
    let addr = server(ServerLimits { header_timeout_s: 0.5, ..ServerLimits::default() }).await;
    let mut idle = TcpStream::connect(addr).await.unwrap();
    idle.write_all(format!("GET /api/presets HTTP/1.1\r\nHost: {addr}\r\n\r\n").as_bytes()).await.unwrap();
    let answer = read_until_closed(&mut idle, Duration::from_secs(3)).await;
    assert!(answer.starts_with(b"HTTP/1.1 200"), "{}", String::from_utf8_lossy(&answer));
}

#[tokio::test]
async fn over_the_connection_cap_a_connection_is_answered_503_and_closed() {
    // One client (127.0.0.1) may hold all three: this is the cap of all clients together.
    let limits = ServerLimits { max_connections: 3, max_client_connections: Some(3), ..ServerLimits::default() };
    let addr = server(limits).await;
    let mut open = Vec::new();
    for _ in 0..3 {
        open.push(TcpStream::connect(addr).await.unwrap());
    }
    // Connections are accepted in order: the fourth is over the cap.
    let res = http_get(addr, "/api/presets", &[]).await;
    assert_eq!(res.status, 503);
    assert_eq!(res.json()["error"]["kind"], "too-many-connections");
    assert!(res.json()["error"]["message"].as_str().unwrap().contains("--max-connections"));
    // A websocket counts as a connection for its whole life.
    open.pop();
    let ws = until_ok("a socket in the freed place", || async {
        tokio_tungstenite::connect_async(format!("ws://{addr}/ws")).await.ok().map(|(ws, _)| ws)
    })
    .await;
    assert_eq!(http_get(addr, "/api/presets", &[]).await.status, 503);
    drop(ws);
    drop(open);
    until_ok("a request once the connections closed", || async {
        (http_get(addr, "/api/presets", &[]).await.status == 200).then_some(())
    })
    .await;
}

/// Retries `attempt` every 20 ms until it gives a value, for at most 5 s.
async fn until_ok<T, F: std::future::Future<Output = Option<T>>>(what: &str, mut attempt: impl FnMut() -> F) -> T {
    let started = Instant::now();
    loop {
        if let Some(v) = attempt().await {
            return v;
        }
        assert!(started.elapsed() < Duration::from_secs(5), "{what}: not within 5 s");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

#[tokio::test]
async fn over_the_socket_cap_an_upgrade_is_answered_503() {
    let addr = server(ServerLimits { max_sockets: 2, max_client_sockets: Some(2), ..ServerLimits::default() }).await;
    let (_a, _) = connect(addr).await;
    let (_b, _) = connect(addr).await;
    match tokio_tungstenite::connect_async(format!("ws://{addr}/ws")).await {
        Err(tokio_tungstenite::tungstenite::Error::Http(response)) => {
            assert_eq!(response.status(), 503);
            let body: serde_json::Value = serde_json::from_slice(response.body().as_deref().unwrap()).unwrap();
            assert_eq!(body["error"]["kind"], "too-many-sockets");
        }
        other => panic!("expected a 503 refusal, got {:?}", other.map(|_| ())),
    }
    drop(_a);
    until_ok("a socket in the freed place", || async {
        tokio_tungstenite::connect_async(format!("ws://{addr}/ws")).await.ok().map(|(ws, _)| ws)
    })
    .await;
}

#[tokio::test]
async fn a_peer_that_never_answers_the_ping_is_dropped_and_a_live_one_kept() {
    let addr = server(ServerLimits { ping_interval_s: 0.3, ..ServerLimits::default() }).await;
    // A raw websocket peer that completes the handshake, then never sends a frame.
    let mut dead = TcpStream::connect(addr).await.unwrap();
    let upgrade = format!(
        "GET /ws HTTP/1.1\r\nHost: {addr}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n\
         Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n"
    );
    dead.write_all(upgrade.as_bytes()).await.unwrap();
    let started = Instant::now();
    let seen = read_until_closed(&mut dead, Duration::from_secs(4)).await;
    assert!(seen.starts_with(b"HTTP/1.1 101"));
    assert!(seen.windows(2).any(|w| w == [0x89, 0x00]), "the server pinged");
    assert!(started.elapsed() >= Duration::from_millis(500), "{:?}", started.elapsed());
    // A client that reads (and so answers pings) stays connected.
    let (mut live, _) = connect(addr).await;
    let until = tokio::time::Instant::now() + Duration::from_millis(1500);
    while let Ok(message) = tokio::time::timeout_at(until, live.next()).await {
        assert!(matches!(message, Some(Ok(Message::Ping(_)))), "the live socket got {message:?}");
    }
    send_json(&mut live, &json!({ "type": "run", "id": 1, "spec": { "duration_s": 1, "transient_s": 0.25 } })).await;
    assert_eq!(next_text(&mut live).await["type"], "accepted");
}
