//! # hddas_server
//!
//! The `hddas` command line and the dashboard server over [`hddas_core`].
//!
//! - [`cli`]: `hddas serve | simulate | modes`;
//! - [`app`]: the axum router (static front end, JSON endpoints, websocket) and [`serve`];
//! - [`ws`]: the websocket session that streams a run chunk by chunk;
//! - [`same_origin`]: the `Host`, `Origin` and `Sec-Fetch-Site` checks in front of every route;
//! - [`limits`]: every limit of the server (`hddas serve` flags) and its cost budget;
//! - [`run_slots`]: the run accounting (slots, the fair queue with places and time slicing,
//!   per-client shares, each run's memory) and the blocking-thread bridge;
//! - [`client_counts`]: one client's share of the connection and socket caps;
//! - [`client_key`]: who a client is (an address prefix), for every per-client share;
//! - [`memory_budget`]: the bytes work may hold, all clients together and per client;
//! - [`socket_progress`]: whether a streamed answer's client takes its bytes (its TCP socket);
//! - [`connections`]: the accept loop (connection cap, header-read timeout, graceful stop);
//! - [`downloads`]: bodies streamed from the run's thread with back-pressure and a deadline;
//! - [`report`], [`spectra`], [`transmissibility`], [`share_query`]: the payloads shared by the CLI, the
//!   HTTP endpoints and the websocket (modes come straight from `LinearModel::for_spec`).
//!
//! The wire protocol is written out in `docs/protocol.md`.

pub mod api;
pub mod api_error;
pub mod app;
pub mod cli;
pub mod client_counts;
pub mod client_key;
pub mod connections;
pub mod contact_map_api;
pub mod contact_map_cache;
pub mod downloads;
pub mod frf_api;
pub mod limits;
pub mod memory_budget;
pub mod panels;
/// Rerun recordings of runs (only with the `rerun` feature).
#[cfg(feature = "rerun")]
pub mod recording;
pub mod recording_api;
pub mod report;
pub mod run_slots;
pub mod same_origin;
pub mod share_query;
pub mod socket_progress;
pub mod spec_query;
pub mod spectra;
pub mod state;
pub mod static_files;
pub mod stiffnesses;
/// `GET /api/studies` and the streamed `GET /api/study`.
pub mod studies_api;
pub mod transmissibility;
pub mod ws;

pub use app::{router, serve, serve_with_shutdown};
pub use state::AppState;

/// Version of the dashboard protocol this server speaks (`docs/protocol.md`).
pub const PROTOCOL_VERSION: u32 = 3;
