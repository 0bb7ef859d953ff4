//! Closing: the websocket close handshake, and a real `hddas serve` process that shuts down
//! on SIGTERM / SIGINT with close frames to its sockets and exit status 0.

use crate::common;

use std::time::{Duration, Instant};

use common::*;
use futures_util::StreamExt;
use serde_json::json;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::tungstenite::protocol::frame::coding::CloseCode;

/// A run that is certainly still computing seconds after it starts (tens of millions of steps;
/// over the default run-cost budget, which [`ServeProcess`] raises).
fn costly_spec() -> serde_json::Value {
    json!({ "duration_s": 60, "time_step_s": 1e-6 })
}

/// The next frame that is not a run's data: the close frame, or what ended the stream.
async fn read_until_close(ws: &mut Ws) -> Option<Message> {
    loop {
        match tokio::time::timeout(Duration::from_secs(10), ws.next()).await.expect("no close frame within 10 s") {
            Some(Ok(Message::Close(frame))) => return Some(Message::Close(frame)),
            Some(Ok(_)) => continue,
            Some(Err(e)) => panic!("socket failed before a close frame: {e}"),
            None => return None,
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_client_close_is_answered_with_a_close() {
    let addr = start_server().await;
    let (mut ws, _) = connect(addr).await;
    send_json(&mut ws, &json!({ "type": "run", "id": 1, "spec": costly_spec() })).await;
    ws.close(None).await.unwrap();
    match read_until_close(&mut ws).await {
        Some(Message::Close(_)) => {}
        other => panic!("expected the server's close frame, got {other:?}"),
    }
    // The handshake is complete: the stream ends cleanly.
    assert!(ws.next().await.is_none());
}

/// Starts a websocket run and an HTTP run on `server` and waits until the websocket run streams.
async fn busy_client(server: &ServeProcess) -> (Ws, tokio::task::JoinHandle<Vec<u8>>) {
    let (mut ws, _) = connect(server.addr).await;
    send_json(&mut ws, &json!({ "type": "run", "id": 7, "spec": costly_spec() })).await;
    loop {
        if let Frame::Chunk(chunk) = next_frame(&mut ws).await {
            assert_eq!(chunk.id, 7);
            break;
        }
    }
    let addr = server.addr;
    let http = tokio::spawn(async move {
        let mut stream = tokio::net::TcpStream::connect(addr).await.unwrap();
        let request = format!("GET /api/run?duration_s=60&time_step_s=0.000001 HTTP/1.1\r\nHost: {addr}\r\n\r\n");
        stream.write_all(request.as_bytes()).await.unwrap();
        let mut answer = Vec::new();
        let _ = stream.read_to_end(&mut answer).await;
        answer
    });
    // Let the HTTP request reach its run slot.
    tokio::time::sleep(Duration::from_millis(300)).await;
    (ws, http)
}

async fn shuts_down_cleanly_on(signal: &str) {
    let mut server = ServeProcess::start(&["--max-run-cost", "1000000000"]);
    let (mut ws, http) = busy_client(&server).await;
    let sent = Instant::now();
    server.signal(signal);
    match read_until_close(&mut ws).await {
        Some(Message::Close(Some(frame))) => {
            assert_eq!(frame.code, CloseCode::Away, "{frame:?}");
            assert_eq!(frame.reason.as_str(), "server shutting down");
        }
        other => panic!("expected a 1001 close frame, got {other:?}"),
    }
    let status = tokio::task::spawn_blocking(move || {
        let status = server.wait_for(Duration::from_secs(5));
        drop(server);
        status
    })
    .await
    .unwrap();
    let status = status.unwrap_or_else(|| panic!("hddas still running 5 s after {signal}"));
    assert!(status.success(), "{signal}: {status:?}");
    assert!(sent.elapsed() < Duration::from_secs(5));
    // The HTTP run was cancelled and answered 503 (or its connection closed).
    let answer = String::from_utf8_lossy(&http.await.unwrap()).into_owned();
    assert!(answer.is_empty() || answer.starts_with("HTTP/1.1 503"), "{answer}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigterm_closes_sockets_with_1001_and_exits_0() {
    shuts_down_cleanly_on("TERM").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigint_closes_sockets_with_1001_and_exits_0() {
    shuts_down_cleanly_on("INT").await;
}
