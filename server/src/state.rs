//! The one state every handler shares.

pub mod contact_map_cache;

use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;

use tokio_util::sync::CancellationToken;
use tokio_util::task::TaskTracker;

use hddas_core::RunSpec;
use tokio::sync::Semaphore;

use crate::api_error::ApiError;
use crate::http::same_origin::AllowedHosts;
use crate::limits::ServerLimits;
use crate::limits::client_counts::ClientCounts;
use crate::limits::client_key::ClientKey;
use crate::limits::memory_budget::{MemoryBudget, run_bytes};
use crate::limits::run_slots::{Admission, RunSlots};
use crate::state::contact_map_cache::ContactMapCache;
use crate::ws::messages::{RerunCapabilities, hello_message};

/// Shared by all handlers and sessions; cheap to clone.
#[derive(Clone)]
pub struct AppState {
    /// Directory whose files are served in front of the embedded front end (`--static-dir`).
    pub static_dir: Option<PathBuf>,
    /// The run accounting: slots, queue and per-client shares (from `limits`).
    pub run_slots: RunSlots,
    /// Every limit the server holds its clients to (`hddas serve` flags).
    pub limits: Arc<ServerLimits>,
    /// The memory runs, studies and queued frames may hold (`limits.max_memory_mb`).
    pub memory: Arc<MemoryBudget>,
    /// Open websockets (`limits.max_sockets` permits).
    pub sockets: Arc<Semaphore>,
    /// Open websockets per client (`limits.client_sockets()` each).
    pub client_sockets: Arc<ClientCounts>,
    /// The `hello` message, identical for every connection, serialised once.
    pub hello_json: Arc<str>,
    /// Address of the Rerun viewer that `POST /api/rerun/send` streams to (`--rerun-viewer`).
    pub rerun_viewer: Option<Arc<str>>,
    /// The `Host` names requests may use (see [`crate::http::same_origin`]); from the bound address,
    /// so the state is built after the listener.
    pub allowed_hosts: Arc<AllowedHosts>,
    /// The address the listener is bound to.
    pub bound: SocketAddr,
    /// Cancelled when the server shuts down: runs stop, sockets are closed with 1001.
    pub shutdown: CancellationToken,
    /// The open websocket sessions, which shutdown waits for (their close frames included).
    pub sessions: TaskTracker,
    /// Contact maps computed so far (`GET /api/contact-map`).
    pub contact_maps: Arc<ContactMapCache>,
}

impl AppState {
    /// State of a server listening on `bound`, serving the embedded front end with at most
    /// `max_concurrent_runs` runs at a time, the other limits at their defaults, and answering
    /// to the loopback names and `bound`.
    pub fn new(bound: SocketAddr, max_concurrent_runs: usize) -> Self {
        let limits = ServerLimits { max_runs: Some(max_concurrent_runs), ..ServerLimits::default() };
        let shutdown = CancellationToken::new();
        let memory = limits.memory_budget();
        Self {
            static_dir: None,
            run_slots: RunSlots::with_limits(limits.slot_limits(), memory.clone(), shutdown.clone()),
            sockets: Arc::new(Semaphore::new(limits.max_sockets)),
            client_sockets: ClientCounts::new(limits.client_sockets()),
            memory,
            limits: Arc::new(limits),
            hello_json: hello_message(RerunCapabilities::new(false)).into(),
            rerun_viewer: None,
            allowed_hosts: Arc::new(AllowedHosts::for_bound(bound, &[])),
            bound,
            shutdown,
            sessions: TaskTracker::new(),
            contact_maps: Arc::default(),
        }
    }

    /// Holds clients to `limits` (its `max_runs` included) instead of the defaults.
    pub fn with_limits(mut self, limits: ServerLimits) -> Self {
        self.memory = limits.memory_budget();
        self.run_slots = RunSlots::with_limits(limits.slot_limits(), self.memory.clone(), self.shutdown.clone());
        self.sockets = Arc::new(Semaphore::new(limits.max_sockets));
        self.client_sockets = ClientCounts::new(limits.client_sockets());
        self.limits = Arc::new(limits);
        self
    }

    /// Also answers to each of `names` (`NAME` or `NAME:PORT`, from `--allow-host`).
    pub fn with_allowed_hosts(mut self, names: &[String]) -> Self {
        self.allowed_hosts = Arc::new(AllowedHosts::for_bound(self.bound, names));
        self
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

    /// Checks `spec` against the server's cost budget and admits its run for `client`: the one
    /// path of every run (HTTP, websocket, study and map cells). The run holds
    /// [`run_bytes`]`(spec)` plus `extra_bytes` (e.g. its socket's queue of frames) of the memory
    /// budget while it is admitted; it is refused over its client's share of runs or memory, or
    /// a full queue, and waits in the queue while only the total memory is short.
    pub fn admit_run(
        &self,
        spec: &RunSpec,
        client: Option<ClientKey>,
        extra_bytes: u64,
    ) -> Result<Admission, ApiError> {
        self.admit_holding(spec, client, run_bytes(spec).saturating_add(extra_bytes))
    }

    /// [`AppState::admit_run`] for a run that holds `bytes` of the memory budget instead of its
    /// histories (a CSV download, which keeps none).
    pub fn admit_holding(&self, spec: &RunSpec, client: Option<ClientKey>, bytes: u64) -> Result<Admission, ApiError> {
        self.limits.budget().check(spec)?;
        Ok(self.run_slots.admit(client, bytes)?)
    }

    /// [`AppState::new`] with one run slot per available core.
    pub fn with_default_slots(bound: SocketAddr) -> Self {
        Self::new(bound, RunSlots::default_size())
    }
}
