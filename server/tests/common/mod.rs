//! Test harness: the real server on a loopback port, a websocket client and a minimal
//! HTTP/1.1 client over a raw TCP stream.

#![allow(dead_code)]

mod serve_process;
pub mod study_cli;
#[allow(unused_imports)]
pub use serve_process::ServeProcess;

use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

use futures_util::{SinkExt, StreamExt};
use hddas_server::AppState;
use serde_json::Value;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::{TcpListener, TcpStream};
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::{MaybeTlsStream, WebSocketStream};

pub type Ws = WebSocketStream<MaybeTlsStream<TcpStream>>;

/// No single frame of a short test run should take longer than this to arrive; it only
/// turns a hang into a failure, it asserts nothing about speed.
pub const FRAME_WAIT: Duration = Duration::from_secs(120);

/// A small front end in a fresh directory, so the static routes can be tested without
/// the real page.
pub fn static_fixture() -> PathBuf {
    static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("hddas-static-{}-{n}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("index.html"), "<!doctype html><title>HDD-AS Lab</title>").unwrap();
    std::fs::write(dir.join("app.js"), "export const answer = 42;\n".repeat(200)).unwrap();
    dir
}

/// Starts the server on 127.0.0.1 with an OS-chosen port.
pub async fn start_server() -> SocketAddr {
    start_server_with_slots(2).await
}

pub async fn start_server_with_slots(slots: usize) -> SocketAddr {
    start_server_with_state(|addr| AppState::new(addr, slots).with_static_dir(static_fixture())).await
}

/// Starts the server with the front end built into the binary (no `--static-dir`).
pub async fn start_server_embedded() -> SocketAddr {
    start_server_with_state(|addr| AppState::new(addr, 2)).await
}

/// Binds 127.0.0.1 on an OS-chosen port, then serves the state `make` builds for that
/// address (the allowed `Host` names come from it), as `hddas serve` does.
pub async fn start_server_with_state(make: impl FnOnce(SocketAddr) -> AppState) -> SocketAddr {
    let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    let state = make(addr);
    tokio::spawn(async move { hddas_server::serve(listener, state).await.unwrap() });
    addr
}

/// Connects to `/ws` and returns the socket with the `hello` message already read.
pub async fn connect(addr: SocketAddr) -> (Ws, Value) {
    let (mut ws, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/ws")).await.unwrap();
    let hello = next_text(&mut ws).await;
    assert_eq!(hello["type"], "hello");
    (ws, hello)
}

pub async fn send_json(ws: &mut Ws, v: &Value) {
    ws.send(Message::text(v.to_string())).await.unwrap();
}

pub async fn send_text(ws: &mut Ws, text: &str) {
    ws.send(Message::text(text.to_string())).await.unwrap();
}

/// A server frame: JSON text (with its raw text) or a decoded chunk.
#[derive(Debug)]
pub enum Frame {
    Text(Value, String),
    Chunk(Chunk),
}

/// A decoded `HDC1` chunk frame.
#[derive(Debug)]
pub struct Chunk {
    pub id: u32,
    pub first_sample: u32,
    pub n_samples: u32,
    pub columns: Vec<Vec<f64>>,
}

/// Decodes a chunk frame independently of the server's encoder.
pub fn decode_chunk(bytes: &[u8]) -> Chunk {
    assert!(bytes.len() >= 20, "chunk frame of {} bytes", bytes.len());
    assert_eq!(&bytes[..4], b"HDC1");
    let word = |k: usize| u32::from_le_bytes(bytes[4 + 4 * k..8 + 4 * k].try_into().unwrap());
    let (id, first_sample, n_samples, n_signals) = (word(0), word(1), word(2), word(3));
    let (n, m) = (n_samples as usize, n_signals as usize);
    assert_eq!(bytes.len(), 20 + 8 * n * m, "frame length vs header");
    let columns = (0..m)
        .map(|j| {
            (0..n)
                .map(|k| {
                    let at = 20 + 8 * (j * n + k);
                    f64::from_le_bytes(bytes[at..at + 8].try_into().unwrap())
                })
                .collect()
        })
        .collect();
    Chunk { id, first_sample, n_samples, columns }
}

pub async fn next_frame(ws: &mut Ws) -> Frame {
    loop {
        let msg = tokio::time::timeout(FRAME_WAIT, ws.next())
            .await
            .expect("server went silent")
            .expect("socket closed")
            .unwrap();
        match msg {
            Message::Text(t) => {
                let raw = t.as_str().to_string();
                return Frame::Text(serde_json::from_str(&raw).unwrap(), raw);
            }
            Message::Binary(b) => return Frame::Chunk(decode_chunk(&b)),
            Message::Ping(_) | Message::Pong(_) => continue,
            other => panic!("unexpected frame {other:?}"),
        }
    }
}

pub async fn next_text(ws: &mut Ws) -> Value {
    match next_frame(ws).await {
        Frame::Text(v, _) => v,
        Frame::Chunk(c) => panic!("expected text, got a chunk of run {}", c.id),
    }
}

/// Everything the server sent for one run, up to and including its last message.
#[derive(Debug, Default)]
pub struct RunFrames {
    pub accepted: Option<Value>,
    /// `queued` messages (the run waited for a slot), all before `accepted`.
    pub queued: Vec<Value>,
    pub chunks: Vec<Chunk>,
    pub progress: Vec<Value>,
    pub last: Option<Value>,
    pub last_raw: String,
}

/// Reads frames until run `id` ends (`result`, `error` or `cancelled`); frames of other
/// runs are returned separately in arrival order.
pub async fn collect_run(ws: &mut Ws, id: u32) -> (RunFrames, Vec<Frame>) {
    collect_run_from(ws, id, RunFrames::default()).await
}

/// [`collect_run`] for a run whose `accepted` message the caller has already read.
pub async fn collect_run_after_accepted(ws: &mut Ws, id: u32, accepted: Value) -> (RunFrames, Vec<Frame>) {
    collect_run_from(ws, id, RunFrames { accepted: Some(accepted), ..RunFrames::default() }).await
}

async fn collect_run_from(ws: &mut Ws, id: u32, mut run: RunFrames) -> (RunFrames, Vec<Frame>) {
    let mut others = Vec::new();
    loop {
        match next_frame(ws).await {
            Frame::Chunk(c) if c.id == id => {
                assert!(run.accepted.is_some(), "chunk of run {id} before its accepted message");
                run.chunks.push(c)
            }
            Frame::Text(v, raw) if v["id"] == id => match v["type"].as_str().unwrap() {
                "accepted" => run.accepted = Some(v),
                "queued" => {
                    assert!(run.accepted.is_none(), "run {id} queued after its accepted message");
                    run.queued.push(v)
                }
                "progress" => {
                    assert!(run.accepted.is_some(), "progress of run {id} before its accepted message");
                    run.progress.push(v)
                }
                "result" | "error" | "cancelled" => {
                    run.last = Some(v);
                    run.last_raw = raw;
                    return (run, others);
                }
                other => panic!("unexpected message type {other}"),
            },
            other => others.push(other),
        }
    }
}

/// The number that follows `"key":` in raw JSON text, parsed with the standard library's
/// correctly rounded parser, so that bit-identity is checked on the digits the server sent.
pub fn raw_number(raw: &str, key: &str) -> f64 {
    let pattern = format!("\"{key}\":");
    let start = raw.find(&pattern).unwrap_or_else(|| panic!("{key} missing in {raw}")) + pattern.len();
    let rest = &raw[start..];
    let end = rest.find([',', '}']).unwrap();
    rest[..end].trim().parse().unwrap()
}

/// An HTTP response, body decoded from chunked transfer encoding if needed.
#[derive(Debug)]
pub struct HttpResponse {
    pub status: u16,
    pub headers: Vec<(String, String)>,
    pub body: Vec<u8>,
}

impl HttpResponse {
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers.iter().find(|(k, _)| k.eq_ignore_ascii_case(name)).map(|(_, v)| v.as_str())
    }
    pub fn json(&self) -> Value {
        serde_json::from_slice(&self.body).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&self.body)))
    }
    pub fn text(&self) -> String {
        String::from_utf8(self.body.clone()).unwrap()
    }
}

/// `GET path` with extra request headers, over one connection that the server closes.
pub async fn http_get(addr: SocketAddr, path: &str, extra_headers: &[(&str, &str)]) -> HttpResponse {
    http_request(addr, "GET", path, &addr.to_string(), extra_headers).await
}

/// `method path` with `Host: host` and extra request headers (no body), over one connection
/// that the server closes.
pub async fn http_request(
    addr: SocketAddr,
    method: &str,
    path: &str,
    host: &str,
    extra_headers: &[(&str, &str)],
) -> HttpResponse {
    let mut stream = TcpStream::connect(addr).await.unwrap();
    let mut request = format!("{method} {path} HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n");
    if method == "POST" {
        request.push_str("Content-Length: 0\r\n");
    }
    for (k, v) in extra_headers {
        request.push_str(&format!("{k}: {v}\r\n"));
    }
    request.push_str("\r\n");
    stream.write_all(request.as_bytes()).await.unwrap();
    let mut raw = Vec::new();
    tokio::time::timeout(FRAME_WAIT, stream.read_to_end(&mut raw)).await.expect("no HTTP response").unwrap();
    parse_http(&raw)
}

fn dechunk(mut data: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    loop {
        let line_end = data.windows(2).position(|w| w == b"\r\n").unwrap();
        let size_text = std::str::from_utf8(&data[..line_end]).unwrap();
        let size = usize::from_str_radix(size_text.split(';').next().unwrap().trim(), 16).unwrap();
        data = &data[line_end + 2..];
        if size == 0 {
            return out;
        }
        out.extend_from_slice(&data[..size]);
        data = &data[size + 2..];
    }
}

/// A TCP connection to `addr` from the loopback address `127.0.0.<n>`, so that a test can play
/// several clients (the server counts runs per client IP address).
pub async fn tcp_from(addr: SocketAddr, n: u8) -> TcpStream {
    let socket = tokio::net::TcpSocket::new_v4().unwrap();
    socket.bind(SocketAddr::from(([127, 0, 0, n], 0))).unwrap();
    socket.connect(addr).await.unwrap()
}

/// A TCP connection to `addr` from the loopback address `ip` (any of 127.0.0.0/8).
pub async fn tcp_from_ip(addr: SocketAddr, ip: std::net::Ipv4Addr) -> std::io::Result<TcpStream> {
    let socket = tokio::net::TcpSocket::new_v4()?;
    socket.bind(SocketAddr::from((ip, 0)))?;
    socket.connect(addr).await
}

/// [`connect`] from `127.0.0.<n>`.
pub async fn connect_from(addr: SocketAddr, n: u8) -> (WebSocketStream<TcpStream>, Value) {
    let stream = tcp_from(addr, n).await;
    let (mut ws, _) = tokio_tungstenite::client_async(format!("ws://{addr}/ws"), stream).await.unwrap();
    let hello = loop {
        match tokio::time::timeout(FRAME_WAIT, ws.next()).await.expect("no hello").expect("closed").unwrap() {
            Message::Text(t) => break serde_json::from_str::<Value>(t.as_str()).unwrap(),
            _ => continue,
        }
    };
    assert_eq!(hello["type"], "hello");
    (ws, hello)
}

/// Sends `v` as a text message over a client socket from [`tcp_from`] / [`connect_from`].
pub async fn send(ws: &mut WebSocketStream<TcpStream>, v: Value) {
    ws.send(Message::text(v.to_string())).await.unwrap();
}

/// The next JSON message about run `id` (others skipped); panics if the socket ends.
pub async fn next_about(ws: &mut WebSocketStream<TcpStream>, id: u32) -> Value {
    loop {
        let v = next_json(ws).await.expect("socket ended");
        if v["id"] == id {
            return v;
        }
    }
}

/// The next JSON text message (skipping chunks and pings), or `None` when the socket ends.
pub async fn next_json<S>(ws: &mut WebSocketStream<S>) -> Option<Value>
where
    S: tokio::io::AsyncRead + tokio::io::AsyncWrite + Unpin,
{
    loop {
        match tokio::time::timeout(FRAME_WAIT, ws.next()).await.expect("server went silent")? {
            Ok(Message::Text(t)) => return Some(serde_json::from_str(t.as_str()).unwrap()),
            Ok(Message::Close(_)) | Err(_) => return None,
            Ok(_) => continue,
        }
    }
}

/// `GET path` over `stream` (with `Host: addr`), read to the end.
pub async fn http_get_over(mut stream: TcpStream, addr: SocketAddr, path: &str) -> HttpResponse {
    let request = format!("GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n");
    stream.write_all(request.as_bytes()).await.unwrap();
    let mut raw = Vec::new();
    tokio::time::timeout(FRAME_WAIT, stream.read_to_end(&mut raw)).await.expect("no HTTP response").unwrap();
    parse_http(&raw)
}

/// Parses a whole HTTP/1.1 response (body de-chunked).
pub fn parse_http(raw: &[u8]) -> HttpResponse {
    let split = raw.windows(4).position(|w| w == b"\r\n\r\n").expect("no header end");
    let head = String::from_utf8(raw[..split].to_vec()).unwrap();
    let mut lines = head.split("\r\n");
    let status = lines.next().unwrap().split(' ').nth(1).unwrap().parse().unwrap();
    let headers: Vec<(String, String)> =
        lines.filter_map(|l| l.split_once(':')).map(|(k, v)| (k.trim().to_string(), v.trim().to_string())).collect();
    let mut body = raw[split + 4..].to_vec();
    let chunked = headers.iter().any(|(k, v)| k.eq_ignore_ascii_case("transfer-encoding") && v.contains("chunked"));
    if chunked {
        body = dechunk(&body);
    }
    HttpResponse { status, headers, body }
}

/// A memory figure of process `pid` in kB from `/proc/<pid>/status`: `VmRSS` (now) or `VmHWM`
/// (peak).
pub fn proc_status_kb(pid: u32, key: &str) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix(key)?.strip_prefix(':'))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap_or(0)
}
