//! The router: static front end, JSON endpoints, websocket; and the accept loop.

use std::future::Future;

use axum::Router;
use axum::http::{HeaderValue, header};
use axum::routing::get;
use tokio::net::TcpListener;
use tower_http::compression::CompressionLayer;
use tower_http::limit::RequestBodyLimitLayer;
use tower_http::set_header::SetResponseHeaderLayer;
use tower_http::trace::TraceLayer;

use axum::handler::HandlerWithoutStateExt;
use tower_http::services::ServeDir;

use crate::state::AppState;
use crate::static_files::{cache_control_for, embedded_asset};
use crate::{api, ws};

/// Largest request body accepted (bytes). No endpoint takes a body; the limit only keeps a
/// misbehaving client from making the server buffer one.
pub const MAX_REQUEST_BODY_BYTES: usize = 64 * 1024;

/// All routes of the dashboard server (see `docs/protocol.md`).
pub fn router(state: AppState) -> Router {
    let api = Router::new()
        .route("/api/schema", get(api::schema))
        .route("/api/presets", get(api::presets))
        .route("/api/run", get(api::run))
        .route("/api/run.csv", get(api::run_csv))
        .merge(rerun_routes())
        // Runs are cheap to repeat and their results are not worth caching by proxies.
        .layer(SetResponseHeaderLayer::if_not_present(header::CACHE_CONTROL, HeaderValue::from_static("no-store")));
    let page = Router::new().merge(api);
    // The front end: embedded in the binary, or a `--static-dir` in front of it.
    let page = match &state.static_dir {
        None => page.fallback(embedded_asset),
        Some(dir) => page.fallback_service(
            ServeDir::new(dir).append_index_html_on_directories(true).fallback(embedded_asset.into_service()),
        ),
    };
    page.layer(SetResponseHeaderLayer::if_not_present(header::CACHE_CONTROL, cache_control_for))
        // Compression wraps everything above; the websocket is added after it so that the
        // upgrade response is left alone.
        .layer(CompressionLayer::new().gzip(true))
        .route("/ws", get(ws::upgrade))
        .layer(RequestBodyLimitLayer::new(MAX_REQUEST_BODY_BYTES))
        // One span per request with method and path, and a line per response with status
        // and latency, at DEBUG: `RUST_LOG=tower_http=debug hddas serve` shows them.
        .layer(TraceLayer::new_for_http())
        .with_state(state)
}

/// `GET /api/run.rrd` and `POST /api/rerun/send` (which answers 404 unless the server has a
/// viewer address); without the `rerun` feature, none.
fn rerun_routes() -> Router<AppState> {
    #[cfg(feature = "rerun")]
    {
        Router::new()
            .route("/api/run.rrd", get(crate::recording_api::run_rrd))
            .route("/api/rerun/send", axum::routing::post(crate::recording_api::send_to_viewer))
    }
    #[cfg(not(feature = "rerun"))]
    Router::new()
}

/// Serves the dashboard on `listener` until the process ends.
pub async fn serve(listener: TcpListener, state: AppState) -> std::io::Result<()> {
    axum::serve(listener, router(state)).await
}

/// [`serve`] that stops accepting when `shutdown` completes and returns once open
/// connections have closed.
pub async fn serve_with_shutdown(
    listener: TcpListener,
    state: AppState,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> std::io::Result<()> {
    axum::serve(listener, router(state)).with_graceful_shutdown(shutdown).await
}
