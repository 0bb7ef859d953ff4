//! The one state every handler shares.

use std::path::PathBuf;
use std::sync::Arc;

use crate::run_slots::RunSlots;
use crate::ws::messages::{RerunCapabilities, hello_message};

/// Shared by all handlers and sessions; cheap to clone.
#[derive(Clone)]
pub struct AppState {
    /// Directory whose files are served in front of the embedded front end (`--static-dir`).
    pub static_dir: Option<PathBuf>,
    /// Server-wide limit on runs computing at the same time.
    pub run_slots: RunSlots,
    /// The `hello` message, identical for every connection, serialised once.
    pub hello_json: Arc<str>,
    /// Address of the Rerun viewer that `POST /api/rerun/send` streams to (`--rerun-viewer`).
    pub rerun_viewer: Option<Arc<str>>,
}

impl AppState {
    /// State serving the embedded front end with at most `max_concurrent_runs` runs at a time.
    pub fn new(max_concurrent_runs: usize) -> Self {
        Self {
            static_dir: None,
            run_slots: RunSlots::new(max_concurrent_runs),
            hello_json: hello_message(RerunCapabilities::new(false)).into(),
            rerun_viewer: None,
        }
    }

    /// Enables `POST /api/rerun/send` to the viewer at `address` and says so in `hello`.
    pub fn with_rerun_viewer(mut self, address: impl Into<Arc<str>>) -> Self {
        let address = address.into();
        self.hello_json = hello_message(RerunCapabilities::new(true)).into();
        self.rerun_viewer = Some(address);
        self
    }

    /// Serves the files of `dir` in front of the embedded front end.
    pub fn with_static_dir(mut self, dir: impl Into<PathBuf>) -> Self {
        self.static_dir = Some(dir.into());
        self
    }

    /// [`AppState::new`] with one run slot per available core.
    pub fn with_default_slots() -> Self {
        Self::new(RunSlots::default_size())
    }
}
