//! The accept loop: HTTP/1.1 connections with a cap on how many are open, all clients together
//! and per client (`--max-connections`, `--max-client-connections`), a header-read timeout that
//! also ends idle keep-alive connections, graceful shutdown, and a [`Connection`] handle in every
//! request's extensions (the client, the cap's places that a websocket keeps while it lives,
//! and a way to cut the connection off).
//!
//! The per-client share is what keeps one client from locking the others out: one address that
//! held 384 websockets and 500 idle connections (reconnecting each one closed) left another 1
//! answer in 37 requests. A connection over its client's share is answered 429 and closed.
//!
//! `axum::serve` sets neither a timer nor a header-read timeout, and has no connection cap,
//! so the server drives hyper's HTTP/1 connection itself (as `axum::serve` does inside).

use std::future::Future;
use std::io;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use axum::Router;
use axum::body::Body;
use axum::http::Request;
use hyper::body::Incoming;
use hyper_util::rt::{TokioIo, TokioTimer};
use serde_json::json;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{OwnedSemaphorePermit, Semaphore};
use tokio_util::sync::CancellationToken;
use tokio_util::task::TaskTracker;
use tower::ServiceExt;

use crate::limits::ServerLimits;
use crate::limits::client_counts::{ClientCount, ClientCounts};
use crate::limits::client_key::{ClientKey, ClientPrefixes};

/// One accepted connection, in the extensions of each of its requests.
#[derive(Clone)]
pub struct Connection {
    /// The peer's address.
    pub remote: SocketAddr,
    /// The client the peer's address belongs to (its prefix, `--client-prefix-v4/-v6`).
    client: ClientKey,
    abort: CancellationToken,
    /// The connection's places under the caps (all clients', its client's); a websocket keeps
    /// a clone for its lifetime.
    permit: Arc<(OwnedSemaphorePermit, ClientCount)>,
    /// The socket's descriptor (open while one of the connection's requests is served), for
    /// [`SocketProgress`](crate::http::socket_progress::SocketProgress).
    #[cfg(unix)]
    fd: std::os::fd::RawFd,
}

impl Connection {
    /// The client every per-client share counts this connection's work for.
    pub fn client(&self) -> ClientKey {
        self.client
    }

    /// Cuts the connection off at once (a download past its deadline).
    pub fn abort(&self) {
        self.abort.cancel();
    }

    /// The socket's descriptor: valid only while one of this connection's requests is served.
    pub fn raw_fd(&self) -> Option<i32> {
        #[cfg(unix)]
        return Some(self.fd);
        #[cfg(not(unix))]
        None
    }

    /// Keeps the connection counted under the cap while the returned value lives.
    pub fn hold(&self) -> impl Send + Sync + 'static + use<> {
        self.permit.clone()
    }
}

/// How long a refused connection is given to send its request and read the refusal.
const REFUSAL_WAIT: Duration = Duration::from_secs(1);

/// Refusals being written at once; connections over the cap beyond these are closed unanswered.
const MAX_REFUSALS: usize = 64;

/// What the accept loop holds connections to.
#[derive(Debug, Clone, Copy)]
pub struct ConnectionLimits {
    /// Open connections, all clients together.
    pub max_connections: usize,
    /// Open connections of one client.
    pub max_client_connections: usize,
    pub header_timeout: Duration,
    /// What makes addresses one client.
    pub prefixes: ClientPrefixes,
}

impl ConnectionLimits {
    pub fn of(limits: &ServerLimits) -> Self {
        Self {
            max_connections: limits.max_connections,
            max_client_connections: limits.client_connections(),
            header_timeout: limits.header_timeout(),
            prefixes: limits.client_prefixes(),
        }
    }
}

/// Serves `router` on `listener` with at most `limits.max_connections` open connections, at
/// most `limits.max_client_connections` of one client, and the header-read timeout, until
/// `shutdown` completes; then stops accepting, lets each connection finish its request in
/// flight, and returns once they have closed.
pub async fn serve_connections(
    listener: TcpListener,
    router: Router,
    limits: ConnectionLimits,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> io::Result<()> {
    let ConnectionLimits { max_connections, max_client_connections, header_timeout, prefixes } = limits;
    let cap = Arc::new(Semaphore::new(max_connections.max(1)));
    let per_client = ClientCounts::new(max_client_connections);
    let refusals = Arc::new(Semaphore::new(MAX_REFUSALS));
    let connections = TaskTracker::new();
    let stopping = CancellationToken::new();
    let mut shutdown = std::pin::pin!(shutdown);
    loop {
        let (stream, remote) = tokio::select! {
            accepted = listener.accept() => match accepted {
                Ok(pair) => pair,
                Err(e) => {
                    // Out of file descriptors (EMFILE) and the like: wait instead of spinning.
                    tracing::warn!(error = %e, "accept failed");
                    tokio::time::sleep(Duration::from_millis(50)).await;
                    continue;
                }
            },
            () = &mut shutdown => break,
        };
        let _ = stream.set_nodelay(true);
        crate::ws::session::limit_unsent(&stream);
        let client = prefixes.client_of(remote.ip());
        // The cap of all clients first: when the server is full, that is the answer.
        let places = cap.clone().try_acquire_owned().map_err(|_| Refusal::All(max_connections)).and_then(|all| {
            let own = per_client.try_take(client).ok_or(Refusal::Client(per_client.limit()))?;
            Ok((all, own))
        });
        let places = match places {
            Ok(places) => places,
            Err(refusal) => {
                tracing::debug!(%remote, ?refusal, "connection refused");
                if let Ok(refusing) = refusals.clone().try_acquire_owned() {
                    connections.spawn(async move {
                        refuse(stream, refusal).await;
                        drop(refusing);
                    });
                }
                continue;
            }
        };
        let connection = Connection {
            remote,
            client,
            abort: CancellationToken::new(),
            permit: Arc::new(places),
            #[cfg(unix)]
            fd: std::os::fd::AsRawFd::as_raw_fd(&stream),
        };
        connections.spawn(serve_one(stream, connection, router.clone(), header_timeout, stopping.clone()));
    }
    drop(listener);
    stopping.cancel();
    connections.close();
    connections.wait().await;
    Ok(())
}

async fn serve_one(
    stream: TcpStream,
    connection: Connection,
    router: Router,
    header_timeout: Duration,
    stopping: CancellationToken,
) {
    let abort = connection.abort.clone();
    let service = hyper::service::service_fn(move |mut request: Request<Incoming>| {
        request.extensions_mut().insert(connection.clone());
        router.clone().oneshot(request.map(Body::new))
    });
    let mut builder = hyper::server::conn::http1::Builder::new();
    builder.timer(TokioTimer::new()).header_read_timeout(header_timeout).keep_alive(true);
    let served = builder.serve_connection(TokioIo::new(stream), service).with_upgrades();
    let mut served = std::pin::pin!(served);
    let mut asked_to_stop = false;
    loop {
        tokio::select! {
            result = served.as_mut() => {
                if let Err(e) = result {
                    tracing::trace!(error = %e, "connection ended");
                }
                return;
            }
            () = abort.cancelled() => return,
            () = stopping.cancelled(), if !asked_to_stop => {
                asked_to_stop = true;
                served.as_mut().graceful_shutdown();
            }
        }
    }
}

/// Why a connection is refused: the cap of all clients, or its client's share (the limit).
#[derive(Debug, Clone, Copy)]
enum Refusal {
    All(usize),
    Client(usize),
}

/// Answers a connection over a cap with a JSON error naming the flag, then closes it: `503`
/// over the cap of all clients, `429` over the client's own share.
async fn refuse(mut stream: TcpStream, refusal: Refusal) {
    let (status, body) = match refusal {
        Refusal::All(limit) => (
            "503 Service Unavailable",
            json!({ "error": {
                "kind": "too-many-connections",
                "limit": limit,
                "message": format!(
                    "the server has {limit} connections open, the most it allows (hddas serve --max-connections); \
                     try again shortly"
                ),
            }}),
        ),
        Refusal::Client(limit) => (
            "429 Too Many Requests",
            json!({ "error": {
                "kind": "too-many-connections",
                "limit": limit,
                "per_client": true,
                "message": format!(
                    "this client has {limit} connections open, the most one client may hold \
                     (hddas serve --max-client-connections); close one first"
                ),
            }}),
        ),
    };
    let body = body.to_string();
    let response = format!(
        "HTTP/1.1 {status}\r\ncontent-type: application/json\r\ncontent-length: {}\r\n\
         retry-after: 1\r\nconnection: close\r\n\r\n{body}",
        body.len()
    );
    let _ = tokio::time::timeout(REFUSAL_WAIT, async {
        // Read what the client sent first: closing with unread data would reset the connection
        // and could lose the answer.
        let mut buf = [0u8; 4096];
        let _ = tokio::time::timeout(Duration::from_millis(200), stream.read(&mut buf)).await;
        let _ = stream.write_all(response.as_bytes()).await;
        let _ = stream.shutdown().await;
    })
    .await;
}
