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
use std::sync::atomic::{AtomicBool, Ordering};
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
    /// Runs one client may compute at once, so that one client never takes every slot.
    max_client_slots: usize,
    book: Mutex<Book>,
    /// Bumped whenever a waiting run leaves the queue, so the others can tell their new place.
    moved: watch::Sender<u64>,
}

#[derive(Default)]
struct Book {
    next_ticket: u64,
    /// Tickets of the runs waiting for a slot, in arrival order.
    waiting: BTreeSet<u64>,
    /// Runs computing or waiting, per client, and the client's share of the slots.
    per_client: HashMap<IpAddr, (usize, Arc<Semaphore>)>,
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
        Self::with_limits(size, usize::MAX, usize::MAX, size, shutdown)
    }

    /// `size` slots, at most `max_queue` runs waiting, `max_client_runs` per client computing or
    /// waiting, of which at most `max_client_slots` computing.
    pub fn with_limits(
        size: usize,
        max_queue: usize,
        max_client_runs: usize,
        max_client_slots: usize,
        shutdown: CancellationToken,
    ) -> Self {
        let size = size.max(1);
        let inner = Inner {
            semaphore: Arc::new(Semaphore::new(size)),
            size,
            max_queue,
            max_client_runs: max_client_runs.max(1),
            max_client_slots: max_client_slots.clamp(1, size),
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
            let n = book.per_client.get(&ip).map_or(0, |(n, _)| *n);
            if n >= self.inner.max_client_runs {
                return Err(RunRefused::ClientLimit { limit: self.inner.max_client_runs });
            }
        }
        let client_slots = client.map(|ip| {
            let share = self.inner.max_client_slots;
            book.per_client.entry(ip).or_insert_with(|| (0, Arc::new(Semaphore::new(share)))).1.clone()
        });
        // `try_acquire` fails while others wait: a free slot goes to the queue first.
        let own = match &client_slots {
            Some(share) => share.clone().try_acquire_owned().ok().map(Some),
            None => Some(None),
        };
        let slot = own.and_then(|own| Some((own, self.inner.semaphore.clone().try_acquire_owned().ok()?)));
        let (permit, ticket) = match slot {
            Some(permit) => (Some(permit), None),
            None if book.waiting.len() >= self.inner.max_queue => {
                if let Some(ip) = client
                    && book.per_client.get(&ip).is_some_and(|(n, _)| *n == 0)
                {
                    book.per_client.remove(&ip);
                }
                return Err(RunRefused::QueueFull { slots: self.inner.size, queue: book.waiting.len() });
            }
            None => {
                let ticket = book.next_ticket;
                book.next_ticket += 1;
                book.waiting.insert(ticket);
                (None, Some(ticket))
            }
        };
        if let Some(ip) = client
            && let Some((n, _)) = book.per_client.get_mut(&ip)
        {
            *n += 1;
        }
        Ok(Admission { seat: self.seat(client, client_slots, ticket), permit })
    }

    fn seat(&self, client: Option<IpAddr>, client_slots: Option<Arc<Semaphore>>, ticket: Option<u64>) -> Arc<Seat> {
        let ticket = Mutex::new(ticket);
        Arc::new(Seat { slots: self.clone(), client, client_slots, ticket, counted: AtomicBool::new(true) })
    }

    /// Waits for a free slot, not counted per client and never refused (tests, tools).
    pub async fn acquire(&self) -> RunPermit {
        let admission = Admission { seat: self.seat(None, None, None), permit: None };
        admission.slot(|_| {}).await
    }
}

/// A run's place in the accounting, shared by its [`Admission`] and its [`Withdrawal`].
struct Seat {
    slots: RunSlots,
    client: Option<IpAddr>,
    /// The client's share of the slots (`max_client_slots` permits).
    client_slots: Option<Arc<Semaphore>>,
    /// The run's ticket while it waits for a slot.
    ticket: Mutex<Option<u64>>,
    /// Whether the run still counts in its client's share.
    counted: AtomicBool,
}

impl Seat {
    fn ticket(&self) -> MutexGuard<'_, Option<u64>> {
        self.ticket.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn leave_queue(&self) {
        if let Some(ticket) = self.ticket().take() {
            self.slots.book().waiting.remove(&ticket);
            self.slots.inner.moved.send_modify(|n| *n = n.wrapping_add(1));
        }
    }

    /// Leaves the queue and the client's share (once; later calls do nothing).
    fn release(&self) {
        self.leave_queue();
        if let Some(ip) = self.client
            && self.counted.swap(false, Ordering::AcqRel)
        {
            let mut book = self.slots.book();
            if let Some((n, _)) = book.per_client.get_mut(&ip) {
                *n -= 1;
                if *n == 0 {
                    book.per_client.remove(&ip);
                }
            }
        }
    }
}

/// Takes a run out of the accounting at once, from outside the task that waits or computes it:
/// a superseded websocket run leaves the queue and its client's share the moment it is
/// cancelled, not when its task next runs (its thread, if it computes, stops within a chunk).
pub struct Withdrawal(Arc<Seat>);

impl Withdrawal {
    pub fn withdraw(&self) {
        self.0.release();
    }
}

/// A run admitted to the accounting: counted for its client until dropped, and waiting in the
/// queue until [`Admission::slot`] returns.
pub struct Admission {
    seat: Arc<Seat>,
    /// The client's share and the slot, when they were free at once.
    permit: Option<(Option<OwnedSemaphorePermit>, OwnedSemaphorePermit)>,
}

impl Admission {
    /// The run's place in the queue (1 = next), or `None` if it does not wait.
    pub fn place(&self) -> Option<usize> {
        let ticket = (*self.seat.ticket())?;
        Some(self.seat.slots.book().waiting.range(..ticket).count() + 1)
    }

    /// A handle that takes this run out of the accounting from elsewhere.
    pub fn withdrawal(&self) -> Withdrawal {
        Withdrawal(self.seat.clone())
    }

    /// Waits for the slot, calling `on_place` with the run's place in the queue when it starts
    /// waiting and each time it moves up. Dropping the future leaves the queue.
    pub async fn slot(mut self, mut on_place: impl FnMut(usize)) -> RunPermit {
        if let Some((own, permit)) = self.permit.take() {
            return RunPermit { _own: own, _permit: permit, _admission: self };
        }
        let mut moved = self.seat.slots.inner.moved.subscribe();
        let mut told = None;
        let mut tell = |admission: &Admission| {
            if let Some(place) = admission.place()
                && told != Some(place)
            {
                told = Some(place);
                on_place(place);
            }
        };
        // First the client's share (a client computing its share already lets others pass)…
        let own = match self.seat.client_slots.clone() {
            None => None,
            Some(share) => {
                let acquire = share.acquire_owned();
                let mut acquire = std::pin::pin!(acquire);
                loop {
                    tell(&self);
                    tokio::select! {
                        permit = &mut acquire => break Some(permit.expect("a client's share is never closed")),
                        changed = moved.changed() => if changed.is_err() { std::future::pending::<()>().await },
                    }
                }
            }
        };
        // …then a slot, in arrival order.
        let acquire = self.seat.slots.inner.semaphore.clone().acquire_owned();
        let mut acquire = std::pin::pin!(acquire);
        loop {
            tell(&self);
            tokio::select! {
                permit = &mut acquire => {
                    // The semaphore is never closed.
                    let permit = permit.expect("run semaphore is never closed");
                    self.seat.leave_queue();
                    return RunPermit { _own: own, _permit: permit, _admission: self };
                }
                changed = moved.changed() => if changed.is_err() { std::future::pending::<()>().await },
            }
        }
    }
}

impl Drop for Admission {
    fn drop(&mut self) {
        self.seat.release();
    }
}

/// A run's slot: held by the thread that computes the run, released when dropped.
pub struct RunPermit {
    _own: Option<OwnedSemaphorePermit>,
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
    run_in_slot_telling(slots, admission, |_| {}, job).await
}

/// [`run_in_slot`], calling `on_place` with the run's place in the queue while it waits for its
/// slot (as [`Admission::slot`]).
pub async fn run_in_slot_telling<T, F>(
    slots: &RunSlots,
    admission: Admission,
    on_place: impl FnMut(usize),
    job: F,
) -> Result<T, JobPanicked>
where
    T: Send + 'static,
    F: FnOnce(CancelFlag) -> T + Send + 'static,
{
    let flag = slots.cancel_flag();
    let _guard = CancelOnDrop(flag.clone());
    let permit = admission.slot(on_place).await;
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
        let slots = RunSlots::with_limits(1, 2, 10, 1, CancellationToken::new());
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
        let slots = RunSlots::with_limits(4, 10, 2, 2, CancellationToken::new());
        let a = slots.admit(ip(1)).unwrap();
        let _b = slots.admit(ip(1)).unwrap();
        assert_eq!(slots.admit(ip(1)).err(), Some(RunRefused::ClientLimit { limit: 2 }));
        assert!(slots.admit(ip(2)).is_ok(), "another client is not affected");
        drop(a);
        assert!(slots.admit(ip(1)).is_ok(), "a finished run frees the client's share");
        assert!(slots.admit(None).is_ok());
    }

    #[tokio::test]
    async fn a_client_computing_its_share_lets_others_pass() {
        let slots = RunSlots::with_limits(2, 10, 10, 1, CancellationToken::new());
        let _first = slots.admit(ip(1)).unwrap().slot(|_| {}).await;
        let second = slots.admit(ip(1)).unwrap();
        assert_eq!(second.place(), Some(1), "a client's second run waits although a slot is free");
        let other = slots.admit(ip(2)).unwrap();
        assert_eq!(other.place(), None, "another client takes the free slot at once");
        let _other = other.slot(|_| {}).await;
        assert_eq!(slots.running(), 2);
    }

    #[tokio::test]
    async fn a_waiter_that_gives_up_leaves_the_queue() {
        let slots = RunSlots::with_limits(1, 1, 10, 1, CancellationToken::new());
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
