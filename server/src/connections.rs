//! The accept loop: HTTP/1.1 connections with a cap on how many are open, a header-read
//! timeout that also ends idle keep-alive connections, graceful shutdown, and a
//! [`Connection`] handle in every request's extensions (client address, the cap's permit that
//! a websocket keeps while it lives, and a way to cut the connection off).
//!
//! `axum::serve` sets neither a timer nor a header-read timeout, and has no connection cap,
//! so the server drives hyper's HTTP/1 connection itself (as `axum::serve` does inside).

use std::future::Future;
use std::io;
use std::net::{IpAddr, SocketAddr};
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

/// One accepted connection, in the extensions of each of its requests.
#[derive(Clone)]
pub struct Connection {
    /// The peer's address.
    pub remote: SocketAddr,
    abort: CancellationToken,
    /// The connection's place under the cap; a websocket keeps a clone for its lifetime.
    permit: Arc<OwnedSemaphorePermit>,
}

impl Connection {
    /// The client a run is counted for (its IP address).
    pub fn client(&self) -> IpAddr {
        self.remote.ip()
    }

    /// Cuts the connection off at once (a download past its deadline).
    pub fn abort(&self) {
        self.abort.cancel();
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

/// Serves `router` on `listener` with at most `max_connections` open connections and the
/// given header-read timeout, until `shutdown` completes; then stops accepting, lets each
/// connection finish its request in flight, and returns once they have closed.
pub async fn serve_connections(
    listener: TcpListener,
    router: Router,
    max_connections: usize,
    header_timeout: Duration,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> io::Result<()> {
    let cap = Arc::new(Semaphore::new(max_connections.max(1)));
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
        let Ok(permit) = cap.clone().try_acquire_owned() else {
            tracing::debug!(%remote, "connection refused: too many open");
            if let Ok(refusing) = refusals.clone().try_acquire_owned() {
                connections.spawn(async move {
                    refuse(stream, max_connections).await;
                    drop(refusing);
                });
            }
            continue;
        };
        let connection = Connection { remote, abort: CancellationToken::new(), permit: Arc::new(permit) };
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

/// Answers a connection over the cap with `503` and a JSON error, then closes it.
async fn refuse(mut stream: TcpStream, max_connections: usize) {
    let body = json!({ "error": {
        "kind": "too-many-connections",
        "message": format!(
            "the server has {max_connections} connections open, the most it allows (hddas serve --max-connections); \
             try again shortly"
        ),
    }})
    .to_string();
    let response = format!(
        "HTTP/1.1 503 Service Unavailable\r\ncontent-type: application/json\r\ncontent-length: {}\r\n\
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
