//! # hddas_server
//!
//! The `hddas` command line and the dashboard server over [`hddas_core`].
//!
//! Grouped by what each part does:
//!
//! - [`cli`]: `hddas serve | simulate | modes | sweep | …`, over the server and the payloads;
//! - [`http`]: the axum router, its handlers and the checks in front of them, the accept loop,
//!   the streamed downloads and the progress of a client's socket;
//! - [`ws`]: the websocket session that streams a run chunk by chunk;
//! - [`state`]: the one `AppState` every handler and session shares, and the contact-map cache;
//! - [`limits`]: every limit of the server (`hddas serve` flags) and the accounting that keeps
//!   them (run slots, per-client shares, the memory budget);
//! - [`payload`]: what the CLI, the HTTP endpoints and the websocket send, built once;
//! - [`api_error`]: the typed errors, and the response, socket message and exit code each becomes.
//!
//! Imports run `cli` → `http`, `ws` → `state` → `payload` → `api_error` → `limits`, with two
//! exceptions left: `state` takes the allowed host names from `http::same_origin` and the
//! serialised hello from `ws::messages`, and `ws` takes the accepted connection's type from
//! `http::connections` while `http::app` mounts `ws`.
//!
//! The wire protocol is written out in `docs/protocol.md`.

pub mod api_error;
pub mod cli;
pub mod http;
pub mod limits;
pub mod payload;
pub mod state;
pub mod ws;

pub use http::app::{router, serve, serve_with_shutdown};
pub use state::AppState;

/// Version of the dashboard protocol this server speaks (`docs/protocol.md`).
pub const PROTOCOL_VERSION: u32 = 3;
