//! The HTTP side of the server: the router and its handlers, the checks in front of them, the
//! accept loop, and the bodies streamed from a run's thread.
//!
//! - [`app`]: the axum router (static front end, JSON endpoints, websocket) and `serve`;
//! - [`api`], [`contact_map_api`], [`frf_api`], [`studies_api`], [`recording_api`]: the
//!   handlers, small, over the payloads of [`crate::payload`];
//! - [`same_origin`]: the `Host`, `Origin` and `Sec-Fetch-Site` checks in front of every route;
//! - [`static_files`]: the page, embedded in the binary (or `--static-dir` in front of it);
//! - [`connections`]: the accept loop (connection caps, header-read timeout, graceful stop);
//! - [`downloads`]: bodies streamed from the run's thread with back-pressure and a deadline;
//! - [`socket_progress`]: whether a streamed answer's client takes its bytes (its TCP socket).

pub mod api;
pub mod app;
pub mod connections;
pub mod contact_map_api;
pub mod downloads;
pub mod frf_api;
pub mod recording_api;
pub mod same_origin;
pub mod socket_progress;
pub mod static_files;
/// `GET /api/studies` and the streamed `GET /api/study`.
pub mod studies_api;
