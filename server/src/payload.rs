//! What the CLI, the HTTP endpoints and the websocket send, built once for all three: the run
//! report and its panels, the spectra, the linear model's frequency responses, the stiffnesses,
//! the share query of a run and the spec read from a query; and, with the `rerun` feature, the
//! Rerun recording of a run. Nothing here does I/O.
//!
//! - [`report`], [`panels`], [`spectra`], [`linear_frf`], [`stiffnesses`]: the payloads (modes
//!   come straight from `LinearModel::for_spec`);
//! - [`share_query`], [`spec_query`]: a run as a share link's query, and a spec read from one;
//! - `recording`: Rerun recordings of runs (only with the `rerun` feature).

pub mod linear_frf;
pub mod panels;
/// Rerun recordings of runs (only with the `rerun` feature).
#[cfg(feature = "rerun")]
pub mod recording;
pub mod report;
pub mod share_query;
pub mod spec_query;
pub mod spectra;
pub mod stiffnesses;
