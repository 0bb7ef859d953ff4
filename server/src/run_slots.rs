//! The server-wide accounting of runs: how many compute at once (the slots), how many may wait
//! for one (the queue, in arrival order, each waiter knowing its place), and how many one
//! client may have computing or waiting; and the bridge from async handlers to the CPU-bound
//! solver on blocking threads.
//!
//! The solver never yields, so each run holds a blocking thread for its whole length. A
//! semaphore sized to the cores keeps a flood of requests from queueing more CPU work than
//! the machine can do while the async workers keep answering everyone else. Everything a run
//! does on the CPU — the solver, writing and compressing its download, encoding its recording —
//! happens on that thread, while it holds its slot.

use std::collections::{BTreeSet, HashMap};
use std::net::IpAddr;
use std::ops::ControlFlow;
use std::sync::{Arc, Mutex, MutexGuard};

use hddas_core::{RunObserver, SignalChunk};
use tokio::sync::{OwnedSemaphorePermit, Semaphore, watch};
use tokio_util::sync::CancellationToken;

/// The run accounting of one server; cheap to clone (all clones share it).
#[derive(Clone)]
pub struct RunSlots {
    inner: Arc<Inner>,
    /// Cancelled when the server shuts down; every run's [`CancelFlag`] descends from it.
    shutdown: CancellationToken,
}

struct Inner {
    semaphore: Arc<Semaphore>,
    size: usize,
    max_queue: usize,
    max_client_runs: usize,
    book: Mutex<Book>,
    /// Bumped whenever a waiting run leaves the queue, so the others can tell their new place.
    moved: watch::Sender<u64>,
}

#[derive(Default)]
struct Book {
    next_ticket: u64,
    /// Tickets of the runs waiting for a slot, in arrival order.
    waiting: BTreeSet<u64>,
    /// Runs computing or waiting, per client.
    per_client: HashMap<IpAddr, usize>,
}

/// Why a run was refused before it waited for anything.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RunRefused {
    /// The client already has its share of runs computing or waiting: HTTP 429.
    #[error(
        "this client already has {limit} runs computing or waiting, the most this server allows \
         (hddas serve --max-client-runs); wait for one to finish"
    )]
    ClientLimit { limit: usize },
    /// Every slot is busy and the queue is full: HTTP 503.
    #[error(
        "the server is busy: all {slots} run slots are taken and {queue} runs are already waiting \
         (hddas serve --max-queue); try again shortly"
    )]
    QueueFull { slots: usize, queue: usize },
}

impl RunSlots {
    /// `size` slots (at least one), no queue bound and no per-client bound; runs are cancelled
    /// when `shutdown` is.
    pub fn new(size: usize, shutdown: CancellationToken) -> Self {
        Self::with_limits(size, usize::MAX, usize::MAX, shutdown)
    }

    /// `size` slots, at most `max_queue` runs waiting and `max_client_runs` per client.
    pub fn with_limits(size: usize, max_queue: usize, max_client_runs: usize, shutdown: CancellationToken) -> Self {
        let size = size.max(1);
        let inner = Inner {
            semaphore: Arc::new(Semaphore::new(size)),
            size,
            max_queue,
            max_client_runs: max_client_runs.max(1),
            book: Mutex::new(Book::default()),
            moved: watch::Sender::new(0),
        };
        Self { inner: Arc::new(inner), shutdown }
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
        self.inner.size
    }

    /// Runs waiting for a slot now.
    pub fn waiting(&self) -> usize {
        self.book().waiting.len()
    }

    /// Runs computing now.
    pub fn running(&self) -> usize {
        self.inner.size - self.inner.semaphore.available_permits()
    }

    fn book(&self) -> MutexGuard<'_, Book> {
        // The book is only ever left consistent; a panic elsewhere cannot poison it mid-update.
        self.inner.book.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Admits one run of `client` (none: not counted per client): it gets a slot at once, or a
    /// place in the queue, or is refused.
    pub fn admit(&self, client: Option<IpAddr>) -> Result<Admission, RunRefused> {
        let mut book = self.book();
        if let Some(ip) = client {
            let n = book.per_client.get(&ip).copied().unwrap_or(0);
            if n >= self.inner.max_client_runs {
                return Err(RunRefused::ClientLimit { limit: self.inner.max_client_runs });
            }
        }
        // `try_acquire` fails while others wait: a free slot goes to the queue first.
        let (permit, ticket) = match self.inner.semaphore.clone().try_acquire_owned() {
            Ok(permit) => (Some(permit), None),
            Err(_) if book.waiting.len() >= self.inner.max_queue => {
                return Err(RunRefused::QueueFull { slots: self.inner.size, queue: book.waiting.len() });
            }
            Err(_) => {
                let ticket = book.next_ticket;
                book.next_ticket += 1;
                book.waiting.insert(ticket);
                (None, Some(ticket))
            }
        };
        if let Some(ip) = client {
            *book.per_client.entry(ip).or_insert(0) += 1;
        }
        Ok(Admission { slots: self.clone(), client, ticket, permit })
    }

    /// Waits for a free slot, not counted per client and never refused (tests, tools).
    pub async fn acquire(&self) -> RunPermit {
        let admission = Admission { slots: self.clone(), client: None, ticket: None, permit: None };
        admission.slot(|_| {}).await
    }
}

/// A run admitted to the accounting: counted for its client until dropped, and waiting in the
/// queue until [`Admission::slot`] returns.
pub struct Admission {
    slots: RunSlots,
    client: Option<IpAddr>,
    ticket: Option<u64>,
    permit: Option<OwnedSemaphorePermit>,
}

impl Admission {
    /// The run's place in the queue (1 = next), or `None` if it does not wait.
    pub fn place(&self) -> Option<usize> {
        let ticket = self.ticket?;
        Some(self.slots.book().waiting.range(..ticket).count() + 1)
    }

    /// Waits for the slot, calling `on_place` with the run's place in the queue when it starts
    /// waiting and each time it moves up. Dropping the future leaves the queue.
    pub async fn slot(mut self, mut on_place: impl FnMut(usize)) -> RunPermit {
        if let Some(permit) = self.permit.take() {
            return RunPermit { _permit: permit, _admission: self };
        }
        let mut moved = self.slots.inner.moved.subscribe();
        let acquire = self.slots.inner.semaphore.clone().acquire_owned();
        let mut acquire = std::pin::pin!(acquire);
        let mut told = None;
        loop {
            if let Some(place) = self.place()
                && told != Some(place)
            {
                told = Some(place);
                on_place(place);
            }
            tokio::select! {
                permit = &mut acquire => {
                    // The semaphore is never closed.
                    let permit = permit.expect("run semaphore is never closed");
                    self.leave_queue();
                    return RunPermit { _permit: permit, _admission: self };
                }
                changed = moved.changed() => if changed.is_err() { std::future::pending::<()>().await },
            }
        }
    }

    fn leave_queue(&mut self) {
        if let Some(ticket) = self.ticket.take() {
            self.slots.book().waiting.remove(&ticket);
            self.slots.inner.moved.send_modify(|n| *n = n.wrapping_add(1));
        }
    }
}

impl Drop for Admission {
    fn drop(&mut self) {
        self.leave_queue();
        if let Some(ip) = self.client {
            let mut book = self.slots.book();
            if let Some(n) = book.per_client.get_mut(&ip) {
                *n -= 1;
                if *n == 0 {
                    book.per_client.remove(&ip);
                }
            }
        }
    }
}

/// A run's slot: held by the thread that computes the run, released when dropped.
pub struct RunPermit {
    _permit: OwnedSemaphorePermit,
    _admission: Admission,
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
    /// Completes when the flag is set.
    pub async fn cancelled(&self) {
        self.0.cancelled().await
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

/// Runs `job` on a blocking thread once `admission` has its slot, which the job holds until
/// it returns. The job gets a cancel flag that is set if the returned future is dropped
/// before it finishes (the client went away) or the server shuts down.
pub async fn run_in_slot<T, F>(slots: &RunSlots, admission: Admission, job: F) -> Result<T, JobPanicked>
where
    T: Send + 'static,
    F: FnOnce(CancelFlag) -> T + Send + 'static,
{
    let flag = slots.cancel_flag();
    let _guard = CancelOnDrop(flag.clone());
    let permit = admission.slot(|_| {}).await;
    let handle = tokio::task::spawn_blocking(move || {
        let _permit = permit;
        job(flag)
    });
    handle.await.map_err(|_| JobPanicked)
}

#[cfg(test)]
mod tests {
    use std::net::Ipv4Addr;

    use super::*;

    fn ip(n: u8) -> Option<IpAddr> {
        Some(IpAddr::V4(Ipv4Addr::new(127, 0, 0, n)))
    }

    #[tokio::test]
    async fn the_queue_is_bounded_and_tells_each_waiter_its_place() {
        let slots = RunSlots::with_limits(1, 2, 10, CancellationToken::new());
        let running = slots.admit(ip(1)).unwrap();
        assert_eq!(running.place(), None, "a free slot is taken at once");
        let first = slots.admit(ip(2)).unwrap();
        let second = slots.admit(ip(3)).unwrap();
        assert_eq!((first.place(), second.place()), (Some(1), Some(2)));
        assert_eq!(slots.admit(ip(4)).err(), Some(RunRefused::QueueFull { slots: 1, queue: 2 }));
        let permit = running.slot(|_| {}).await;
        let (tx, mut rx) = tokio::sync::mpsc::unbounded_channel();
        let waiter = tokio::spawn(second.slot(move |place| tx.send(place).unwrap()));
        assert_eq!(rx.recv().await, Some(2));
        drop(first);
        assert_eq!(rx.recv().await, Some(1), "told when it moves up");
        drop(permit);
        let _second = waiter.await.unwrap();
        assert_eq!((slots.waiting(), slots.running()), (0, 1));
    }

    #[tokio::test]
    async fn a_client_has_at_most_its_share() {
        let slots = RunSlots::with_limits(4, 10, 2, CancellationToken::new());
        let a = slots.admit(ip(1)).unwrap();
        let _b = slots.admit(ip(1)).unwrap();
        assert_eq!(slots.admit(ip(1)).err(), Some(RunRefused::ClientLimit { limit: 2 }));
        assert!(slots.admit(ip(2)).is_ok(), "another client is not affected");
        drop(a);
        assert!(slots.admit(ip(1)).is_ok(), "a finished run frees the client's share");
        assert!(slots.admit(None).is_ok());
    }

    #[tokio::test]
    async fn a_waiter_that_gives_up_leaves_the_queue() {
        let slots = RunSlots::with_limits(1, 1, 10, CancellationToken::new());
        let _running = slots.admit(None).unwrap().slot(|_| {}).await;
        let waiting = slots.admit(None).unwrap();
        let wait = tokio::spawn(waiting.slot(|_| {}));
        tokio::task::yield_now().await;
        wait.abort();
        let _ = wait.await;
        assert_eq!(slots.waiting(), 0);
        assert!(slots.admit(None).is_ok(), "its place is free again");
    }
}
