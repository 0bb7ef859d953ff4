//! The server-wide limit on concurrent runs, and the bridge from async handlers to the
//! CPU-bound solver on blocking threads.
//!
//! The solver never yields, so each run holds a blocking thread for its whole length. A
//! semaphore sized to the cores keeps a flood of requests from queueing more CPU work than
//! the machine can do while the async workers keep answering everyone else.

use std::ops::ControlFlow;
use std::sync::Arc;

use hddas_core::{RunObserver, SignalChunk};
use tokio::sync::{OwnedSemaphorePermit, Semaphore};
use tokio_util::sync::CancellationToken;

/// Counted permission to run the solver.
#[derive(Clone)]
pub struct RunSlots {
    semaphore: Arc<Semaphore>,
    size: usize,
    /// Cancelled when the server shuts down; every run's [`CancelFlag`] descends from it.
    shutdown: CancellationToken,
}

impl RunSlots {
    /// `size` slots (at least one); runs are cancelled when `shutdown` is.
    pub fn new(size: usize, shutdown: CancellationToken) -> Self {
        let size = size.max(1);
        Self { semaphore: Arc::new(Semaphore::new(size)), size, shutdown }
    }

    /// A fresh cancel flag for one run, also set when the server shuts down.
    pub fn cancel_flag(&self) -> CancelFlag {
        CancelFlag(self.shutdown.child_token())
    }

    /// One slot per available core.
    pub fn default_size() -> usize {
        std::thread::available_parallelism().map_or(2, |n| n.get())
    }

    pub fn size(&self) -> usize {
        self.size
    }

    /// Waits for a free slot.
    pub async fn acquire(&self) -> OwnedSemaphorePermit {
        // The semaphore is never closed, so acquiring cannot fail.
        self.semaphore.clone().acquire_owned().await.expect("run semaphore is never closed")
    }
}

/// A cancel flag shared by the party that may cancel and the solver's observer. Flags made
/// by [`RunSlots::cancel_flag`] are also set by the server's shutdown; a default one only by
/// [`CancelFlag::cancel`].
#[derive(Clone, Default, Debug)]
pub struct CancelFlag(CancellationToken);

impl CancelFlag {
    pub fn cancel(&self) {
        self.0.cancel();
    }
    pub fn is_cancelled(&self) -> bool {
        self.0.is_cancelled()
    }
}

/// Sets the flag when dropped: an HTTP handler whose client went away is dropped by hyper,
/// and this stops the run it started.
pub struct CancelOnDrop(pub CancelFlag);

impl Drop for CancelOnDrop {
    fn drop(&mut self) {
        self.0.cancel();
    }
}

/// Observer that only watches a cancel flag.
pub struct CancelObserver(pub CancelFlag);

impl RunObserver for CancelObserver {
    fn on_chunk(&mut self, _chunk: &SignalChunk, _fraction_done: f64) -> ControlFlow<()> {
        if self.0.is_cancelled() { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
    }
}

/// The blocking job panicked (a solver bug, never an input error).
#[derive(Debug, thiserror::Error)]
#[error("internal error: the run stopped unexpectedly")]
pub struct JobPanicked;

/// Runs `job` on a blocking thread once a slot is free. The job gets a cancel flag that is
/// set if the returned future is dropped before it finishes.
pub async fn run_in_slot<T, F>(slots: &RunSlots, job: F) -> Result<T, JobPanicked>
where
    T: Send + 'static,
    F: FnOnce(CancelFlag) -> T + Send + 'static,
{
    let flag = slots.cancel_flag();
    let _guard = CancelOnDrop(flag.clone());
    let permit = slots.acquire().await;
    let handle = tokio::task::spawn_blocking(move || {
        let _permit = permit;
        job(flag)
    });
    handle.await.map_err(|_| JobPanicked)
}
