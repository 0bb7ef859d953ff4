//! The router: static front end, JSON endpoints, websocket; and the accept loop.

use std::future::Future;
use std::sync::Arc;

use axum::Router;
use axum::http::{HeaderName, HeaderValue, header};
use axum::middleware;
use axum::routing::get;
use tokio::net::TcpListener;
use tower_http::compression::CompressionLayer;
use tower_http::limit::RequestBodyLimitLayer;
use tower_http::set_header::SetResponseHeaderLayer;
use tower_http::trace::TraceLayer;

use axum::handler::HandlerWithoutStateExt;
use tower_http::services::ServeDir;

use super::{api, same_origin};
use crate::http::static_files::{cache_control_for, confine_to_dir, embedded_asset};
use crate::state::AppState;
use crate::ws;

/// Largest request body accepted (bytes). No endpoint takes a body; the limit only keeps a
/// misbehaving client from making the server buffer one.
pub const MAX_REQUEST_BODY_BYTES: usize = 64 * 1024;

/// The page's Content-Security-Policy: scripts, styles, workers and connections (the websocket
/// included: `'self'` covers `ws:` to the same host) only from this server, no inline script
/// or style element, no plug-ins, and no framing by other pages (clickjacking).
pub const CONTENT_SECURITY_POLICY: &str = "default-src 'self'; script-src 'self'; style-src 'self'; \
     img-src 'self' data:; connect-src 'self'; worker-src 'self'; object-src 'none'; base-uri 'none'; \
     form-action 'self'; frame-ancestors 'none'";

/// Headers on every response, errors included: the CSP above, no MIME sniffing, no framing
/// (for browsers without `frame-ancestors`), and no `Referer` sent with the page's requests
/// (a share link's query is the user's run).
pub const SECURITY_HEADERS: [(HeaderName, &str); 4] = [
    (header::CONTENT_SECURITY_POLICY, CONTENT_SECURITY_POLICY),
    (header::X_CONTENT_TYPE_OPTIONS, "nosniff"),
    (header::X_FRAME_OPTIONS, "DENY"),
    (header::REFERRER_POLICY, "no-referrer"),
];

/// All routes of the dashboard server (see `docs/protocol.md`).
pub fn router(state: AppState) -> Router {
    let api = Router::new()
        .route("/api/schema", get(api::schema))
        .route("/api/presets", get(api::presets))
        .route("/api/run", get(api::run))
        .route("/api/contact-map", get(crate::http::contact_map_api::contact_map))
        .route("/api/studies", get(crate::http::studies_api::studies))
        .route("/api/frf", get(crate::http::frf_api::frf))
        // Runs are cheap to repeat and their results are not worth caching by proxies.
        .layer(SetResponseHeaderLayer::if_not_present(header::CACHE_CONTROL, HeaderValue::from_static("no-store")));
    let page = Router::new().merge(api);
    // The front end: embedded in the binary, or a `--static-dir` in front of it.
    let page = match &state.static_dir {
        None => page.fallback(embedded_asset),
        Some(dir) => {
            // ServeDir follows symlinks; `confine_to_dir` refuses those that lead out of `dir`.
            let root = Arc::new(dir.canonicalize().unwrap_or_else(|_| dir.clone()));
            let files = Router::new()
                .fallback_service(
                    ServeDir::new(dir).append_index_html_on_directories(true).fallback(embedded_asset.into_service()),
                )
                .layer(middleware::from_fn_with_state(root, confine_to_dir));
            page.fallback_service(files)
        }
    };
    let page = page
        .layer(SetResponseHeaderLayer::if_not_present(header::CACHE_CONTROL, cache_control_for))
        // Compression wraps everything above; the websocket is added after it so that the
        // upgrade response is left alone, and the downloads, which compress on their run's
        // thread (inside the run-slot accounting, see `downloads`), and set their own headers.
        .layer(CompressionLayer::new().gzip(true))
        .route("/api/run.csv", get(api::run_csv))
        // Study lines are flushed as each cell finishes; compression would buffer them.
        .route("/api/study", get(crate::http::studies_api::study))
        .merge(rerun_routes())
        .route("/ws", get(ws::upgrade))
        .layer(RequestBodyLimitLayer::new(MAX_REQUEST_BODY_BYTES))
        // In front of every route, the websocket included: the Host / Origin checks...
        .layer(middleware::from_fn_with_state(state.allowed_hosts.clone(), same_origin::guard));
    // ...and the security headers on every response, the refusals included.
    let page = SECURITY_HEADERS.into_iter().fold(page, |page, (name, value)| {
        page.layer(SetResponseHeaderLayer::overriding(name, HeaderValue::from_static(value)))
    });
    page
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
            .route("/api/run.rrd", get(crate::http::recording_api::run_rrd))
            .route("/api/rerun/send", axum::routing::post(crate::http::recording_api::send_to_viewer))
    }
    #[cfg(not(feature = "rerun"))]
    Router::new()
}

/// Serves the dashboard on `listener` until the process ends.
pub async fn serve(listener: TcpListener, state: AppState) -> std::io::Result<()> {
    serve_with_shutdown(listener, state, std::future::pending()).await
}

/// [`serve`] that stops accepting when `shutdown` completes and returns once open
/// connections have closed. Connections are capped and time out as `state.limits` says
/// (see [`crate::http::connections`]).
pub async fn serve_with_shutdown(
    listener: TcpListener,
    state: AppState,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> std::io::Result<()> {
    let limits = crate::http::connections::ConnectionLimits::of(&state.limits);
    let trimmer = crate::limits::memory_budget::spawn_trimmer(state.memory.clone());
    let served = crate::http::connections::serve_connections(listener, router(state), limits, shutdown).await;
    trimmer.abort();
    served
}
