//! The server-wide accounting of runs: how many compute at once (the slots), how many may wait
//! for one (the queue, each waiter knowing its place), how many one client may have computing or
//! waiting, the memory each run holds; and the bridge from async handlers to the CPU-bound
//! solver on blocking threads.
//!
//! The solver never yields, so each run holds a blocking thread for its whole length. The slots,
//! sized to the cores, keep a flood of requests from queueing more CPU work than the machine can
//! do while the async workers keep answering everyone else. Everything a run does on the CPU —
//! the solver, writing and compressing its download, encoding its recording — happens on that
//! thread, while it holds its slot.
//!
//! Who gets a slot, and when a run gives its slot up to another client's, is the fair queue's
//! rule ([`fair_queue`]): the least recent slot time first, and cooperative time slicing at the
//! run's chunk boundaries ([`SlotTurn::yield_if_others_wait`], called by every run's observer).
//! A run gives its slot up at most once per [`QUANTUM`]; a preempted run keeps its thread, its
//! memory and its place in its client's share, and its cancel flag still stops it at once.
//! A run that waits for its reader (a full socket queue, a download nobody takes) lends its
//! slot meanwhile ([`SlotTurn::lend`]), keeping the same.

pub mod fair_queue;

use std::collections::HashMap;
use std::ops::{ControlFlow, Deref};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};

use hddas_core::solver::SimOptions;
use hddas_core::{RunObserver, RunSpec, SignalChunk};
use tokio::runtime::Handle;
use tokio::sync::{Notify, watch};
use tokio_util::sync::CancellationToken;

use crate::limits::client_key::ClientKey;
use crate::limits::memory_budget::{MemoryBudget, MemoryRefused, Reservation};
use fair_queue::{FairQueue, State};
pub use fair_queue::{Limits as SlotLimits, Who};

/// How long a run keeps its slot while a lighter client's run waits (`--run-quantum-ms`). The
/// default run's solver takes ≈ 15–30 ms (10000 steps: 32 ms measured with `hddas simulate` on
/// the shared 2-core test machine at load 4), so it ends within one quantum and is not sliced; a
/// chunk is at most a few ms ([`STEPS_PER_CHUNK`]), so a lighter client's run gets a slot within
/// a quantum and a chunk; and a switch (one lock, one wake-up, ≈ 10–50 µs) costs well under
/// 1 % of a quantum.
pub const QUANTUM: Duration = Duration::from_millis(50);

/// Solver steps per chunk the server's runs are delivered in (at 0.5 µs a step, ≈ 2 ms): the
/// granularity of cancelling a run and of giving its slot up. See [`sim_options`].
pub const STEPS_PER_CHUNK: usize = 4096;

/// Delivery options of a server run: chunks of about [`STEPS_PER_CHUNK`] steps (1 to 250
/// recorded samples). Chunking changes how a run is handed out, never what it computes (a test
/// holds the indices and histories bit for bit).
pub fn sim_options(spec: &RunSpec) -> SimOptions {
    SimOptions {
        chunk_samples: (STEPS_PER_CHUNK / spec.steps_per_output().max(1)).clamp(1, 250),
        ..SimOptions::default()
    }
}

/// The run accounting of one server; cheap to clone (all clones share it).
#[derive(Clone)]
pub struct RunSlots {
    inner: Arc<Inner>,
    /// Cancelled when the server shuts down; every run's [`CancelFlag`] descends from it.
    shutdown: CancellationToken,
}

struct Inner {
    book: Mutex<Book>,
    /// The memory each admitted run reserves (`AppState::memory`).
    memory: Arc<MemoryBudget>,
    /// Bumped whenever the waiting runs change, so that each can tell its new place.
    moved: watch::Sender<u64>,
}

struct Book {
    queue: FairQueue,
    /// Wakes the run of each ticket when it gets a slot.
    wakers: HashMap<u64, Arc<Notify>>,
    /// Memory per client still held by withdrawn runs whose threads are stopping (within a
    /// chunk): a superseding run of that client waits for it instead of being refused.
    lingering: HashMap<Who, u64>,
}

impl Book {
    fn wake(&self, granted: &[u64]) {
        for ticket in granted {
            if let Some(w) = self.wakers.get(ticket) {
                w.notify_one();
            }
        }
    }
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
    /// The run's memory can never fit (HTTP 400 `over-budget`) or its client holds its share of
    /// the memory (HTTP 429). (A run that only finds the total taken waits in the queue.)
    #[error(transparent)]
    Memory(MemoryRefused),
}

impl RunSlots {
    /// `size` slots (at least one), no queue bound, no per-client bound, no memory bound, time
    /// slicing at [`QUANTUM`]; runs are cancelled when `shutdown` is.
    pub fn new(size: usize, shutdown: CancellationToken) -> Self {
        let limits = SlotLimits {
            size,
            max_queue: usize::MAX,
            max_client_runs: usize::MAX,
            max_client_slots: size,
            quantum: Some(QUANTUM),
        };
        Self::with_limits(limits, MemoryBudget::unbounded(), shutdown)
    }

    /// Slots, queue and shares as `limits` say; each run reserves its bytes in `memory`.
    pub fn with_limits(limits: SlotLimits, memory: Arc<MemoryBudget>, shutdown: CancellationToken) -> Self {
        let book = Book { queue: FairQueue::new(limits), wakers: HashMap::new(), lingering: HashMap::new() };
        let inner = Inner { book: Mutex::new(book), memory, moved: watch::Sender::new(0) };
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
        self.book().queue.limits().size
    }

    /// Runs waiting for a slot now (for memory, for their first slot, or to resume).
    pub fn waiting(&self) -> usize {
        self.book().queue.waiting()
    }

    /// Runs computing now.
    pub fn running(&self) -> usize {
        self.book().queue.running()
    }

    /// The memory budget runs reserve in.
    pub fn memory(&self) -> &Arc<MemoryBudget> {
        &self.inner.memory
    }

    fn book(&self) -> MutexGuard<'_, Book> {
        // The book is only ever left consistent; a panic elsewhere cannot poison it mid-update.
        self.inner.book.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn moved(&self) {
        self.inner.moved.send_modify(|n| *n = n.wrapping_add(1));
    }

    /// Admits one run of `client` (none: not counted per client) that holds `bytes` of memory
    /// while it is admitted (reserved now, or in the queue if only the total is short): it gets
    /// a slot at once, or a place in the queue, or is refused.
    pub fn admit(&self, client: Option<ClientKey>, bytes: u64) -> Result<Admission, RunRefused> {
        // The memory is reserved when the run gets its slot, not while it waits for one (a
        // waiting run has allocated nothing yet): here only what can never fit, or what the
        // client's computing runs leave no room for, is refused.
        let memory = &self.inner.memory;
        match memory.check(client, bytes) {
            Ok(()) | Err(MemoryRefused::Full { .. }) => {}
            // Over the share only while withdrawn runs give their memory back: wait for it.
            Err(MemoryRefused::ClientShare { .. })
                if client.is_some_and(|c| {
                    let lingering = self.book().lingering.get(&client).copied().unwrap_or(0);
                    memory.held_by(c).saturating_sub(lingering).saturating_add(bytes) <= memory.share()
                }) => {}
            Err(refused) => return Err(RunRefused::Memory(refused)),
        }
        let reservation: Option<Reservation> = None;
        let notify = Arc::new(Notify::new());
        let ticket = {
            let mut book = self.book();
            let (ticket, granted) = book.queue.admit(client, true, Instant::now())?;
            book.wakers.insert(ticket, notify.clone());
            book.wake(&granted);
            ticket
        };
        self.moved();
        let seat = Seat {
            slots: self.clone(),
            who: client,
            ticket,
            notify,
            bytes,
            counted: AtomicBool::new(true),
            lingering: AtomicBool::new(false),
            lent: AtomicBool::new(false),
            reservation: Mutex::new(reservation),
        };
        Ok(Admission { seat: Arc::new(seat) })
    }
}

/// A run's place in the accounting, shared by its [`Admission`], its [`Withdrawal`] and its
/// [`SlotTurn`].
struct Seat {
    slots: RunSlots,
    who: Who,
    ticket: u64,
    /// Notified when the run gets a slot.
    notify: Arc<Notify>,
    /// The memory it holds while admitted.
    bytes: u64,
    /// Whether the run still counts in its client's share of runs.
    counted: AtomicBool,
    /// Withdrawn while computing: its memory counts in `Book::lingering` until released.
    lingering: AtomicBool,
    /// Its memory, once reserved.
    reservation: Mutex<Option<Reservation>>,
    /// Computing, but its slot lent while it waits for its reader ([`SlotTurn::lend`]).
    lent: AtomicBool,
}

impl Seat {
    fn state(&self) -> State {
        self.slots.book().queue.state(self.ticket)
    }

    fn reservation(&self) -> MutexGuard<'_, Option<Reservation>> {
        self.reservation.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn uncount(&self, book: &mut Book) {
        if self.counted.swap(false, Ordering::AcqRel) {
            book.queue.uncount(self.who);
        }
    }

    /// Leaves the queue (if it waits) and its client's share of runs; a computing run keeps its
    /// slot until its permit is dropped.
    /// A waiting run also gives its memory back at once; a computing one's is counted as
    /// lingering until its thread stops.
    fn withdraw(&self) {
        let waited = {
            let mut book = self.slots.book();
            let state = book.queue.state(self.ticket);
            let lent = self.lent.load(Ordering::Acquire);
            let waited = match state {
                State::Waiting if lent => {
                    // Its thread still holds what it computed: leave the queue, keep the memory
                    // counted as lingering until the thread stops.
                    let granted = book.queue.release(self.ticket, Instant::now());
                    book.wake(&granted);
                    if self.reservation().is_some() && !self.lingering.swap(true, Ordering::AcqRel) {
                        *book.lingering.entry(self.who).or_default() += self.bytes;
                    }
                    false
                }
                State::Waiting => {
                    let granted = book.queue.release(self.ticket, Instant::now());
                    book.wake(&granted);
                    true
                }
                State::Computing => {
                    if self.reservation().is_some() && !self.lingering.swap(true, Ordering::AcqRel) {
                        *book.lingering.entry(self.who).or_default() += self.bytes;
                    }
                    false
                }
                State::Gone => false,
            };
            self.uncount(&mut book);
            waited
        };
        if waited {
            drop(self.reservation().take());
        }
        self.slots.moved();
    }

    /// Leaves the accounting: the queue or the slot, the client's share, the memory.
    fn release(&self) {
        {
            let mut book = self.slots.book();
            let granted = book.queue.release(self.ticket, Instant::now());
            self.uncount(&mut book);
            book.wakers.remove(&self.ticket);
            book.wake(&granted);
            if self.lingering.swap(false, Ordering::AcqRel)
                && let Some(held) = book.lingering.get_mut(&self.who)
            {
                *held = held.saturating_sub(self.bytes);
                if *held == 0 {
                    book.lingering.remove(&self.who);
                }
            }
        }
        drop(self.reservation().take());
        self.slots.moved();
    }
}

/// Takes a run out of the accounting at once, from outside the task that waits or computes it:
/// a superseded websocket run leaves the queue and its client's share the moment it is
/// cancelled, not when its task next runs (its thread, if it computes, stops within a chunk and
/// then gives back its slot and memory).
pub struct Withdrawal(Arc<Seat>);

impl Withdrawal {
    pub fn withdraw(&self) {
        self.0.withdraw();
    }
}

/// A run admitted to the accounting: counted for its client and holding its memory until
/// dropped, and waiting in the queue until [`Admission::slot`] returns.
pub struct Admission {
    seat: Arc<Seat>,
}

impl Admission {
    /// The run's place in the queue (1 = next), or `None` if it does not wait.
    pub fn place(&self) -> Option<usize> {
        self.seat.slots.book().queue.place(self.seat.ticket, Instant::now())
    }

    /// A handle that takes this run out of the accounting from elsewhere.
    pub fn withdrawal(&self) -> Withdrawal {
        Withdrawal(self.seat.clone())
    }

    /// Waits for the run's slot and then its memory (a run that finds the memory taken when it
    /// gets its slot gives the slot back while it waits for memory),
    /// calling `on_place` with the run's place in the queue when it starts waiting and each time
    /// its place changes. Dropping the future leaves the queue. A withdrawn run never gets its
    /// slot (its owner stops waiting when it cancels it).
    pub async fn slot(self, mut on_place: impl FnMut(usize)) -> RunPermit {
        let seat = self.seat.clone();
        let mut moved = seat.slots.inner.moved.subscribe();
        let mut told = None;
        let mut tell = |admission: &Admission| {
            if let Some(place) = admission.place()
                && told != Some(place)
            {
                told = Some(place);
                on_place(place);
            }
        };
        loop {
            // First a slot, in the fair queue's order…
            loop {
                let notified = seat.notify.notified();
                let mut notified = std::pin::pin!(notified);
                notified.as_mut().enable();
                match seat.state() {
                    State::Computing => break,
                    State::Gone => std::future::pending::<()>().await,
                    State::Waiting => tell(&self),
                }
                tokio::select! {
                    () = notified => {}
                    changed = moved.changed() => if changed.is_err() { std::future::pending::<()>().await },
                }
            }
            if seat.reservation().is_some() || seat.bytes == 0 {
                return RunPermit { admission: self, runtime: Handle::current() };
            }
            // …then its memory: at once, or the slot goes back to the queue while the run
            // waits for memory (it holds neither meanwhile), and it queues for a slot again.
            let memory = seat.slots.inner.memory.clone();
            if let Ok(r) = memory.try_reserve(seat.who, seat.bytes) {
                *seat.reservation() = Some(r);
                return RunPermit { admission: self, runtime: Handle::current() };
            }
            {
                let mut book = seat.slots.book();
                if let Some(granted) = book.queue.park(seat.ticket, Instant::now()) {
                    book.wake(&granted);
                }
            }
            seat.slots.moved();
            let reserve = memory.reserve_queued(seat.who, seat.bytes);
            let mut reserve = std::pin::pin!(reserve);
            loop {
                tell(&self);
                tokio::select! {
                    reserved = &mut reserve => {
                        // Only `TooLarge`, which `admit` has already ruled out, is refused here.
                        if let Ok(r) = reserved {
                            *seat.reservation() = Some(r);
                        }
                        break;
                    }
                    changed = moved.changed() => if changed.is_err() { std::future::pending::<()>().await },
                }
            }
            {
                let mut book = seat.slots.book();
                let granted = book.queue.set_ready(seat.ticket, Instant::now());
                book.wake(&granted);
            }
            seat.slots.moved();
        }
    }
}

impl Drop for Admission {
    fn drop(&mut self) {
        self.seat.release();
    }
}

/// A run's slot: held by the thread that computes the run, released (with the run's memory and
/// its place in its client's share) when dropped.
pub struct RunPermit {
    admission: Admission,
    runtime: Handle,
}

impl RunPermit {
    /// The handle with which the run's thread gives its slot up at a chunk boundary.
    pub fn turn(&self) -> SlotTurn {
        SlotTurn { seat: self.admission.seat.clone(), runtime: self.runtime.clone() }
    }
}

/// Gives a computing run's slot up to a lighter client's run and waits for it again; used from
/// the run's own (blocking) thread. See [`fair_queue`] for the rule.
#[derive(Clone)]
pub struct SlotTurn {
    seat: Arc<Seat>,
    runtime: Handle,
}

impl SlotTurn {
    /// Call at each chunk boundary, on the run's thread (never from async code: it blocks). If
    /// the run has held its slot for more than [`QUANTUM`] while a run of a client with less
    /// recent slot time waits, gives the slot to it and blocks until this run's turn comes
    /// again. `Break` if `cancel` is set (before or while waiting): stop the run.
    pub fn yield_if_others_wait(&self, cancel: &CancelFlag) -> ControlFlow<()> {
        if cancel.is_cancelled() {
            return ControlFlow::Break(());
        }
        let yielded = {
            let mut book = self.seat.slots.book();
            match book.queue.yield_turn(self.seat.ticket, Instant::now()) {
                None => false,
                Some(granted) => {
                    book.wake(&granted);
                    true
                }
            }
        };
        if !yielded {
            return ControlFlow::Continue(());
        }
        self.seat.slots.moved();
        tracing::trace!(ticket = self.seat.ticket, "run gave its slot up");
        self.wait_for_slot(cancel)
    }

    /// Call on the run's thread before it blocks on its reader (a full socket queue, a full
    /// download body): the run lends its slot, so that a client that reads nothing holds its
    /// run's count and memory but never a CPU slot while its run waits for it. Undo with
    /// [`SlotTurn::take_back`] before computing again.
    pub fn lend(&self) {
        let lent = {
            let mut book = self.seat.slots.book();
            match book.queue.park(self.seat.ticket, Instant::now()) {
                None => false,
                Some(granted) => {
                    self.seat.lent.store(true, Ordering::Release);
                    book.wake(&granted);
                    true
                }
            }
        };
        if lent {
            self.seat.slots.moved();
            tracing::trace!(ticket = self.seat.ticket, "run lent its slot while it waits for its reader");
        }
    }

    /// After [`SlotTurn::lend`]: waits until the run has a slot again. `Break` if `cancel` is
    /// set (before or while waiting).
    pub fn take_back(&self, cancel: &CancelFlag) -> ControlFlow<()> {
        if cancel.is_cancelled() {
            return ControlFlow::Break(());
        }
        {
            let mut book = self.seat.slots.book();
            match book.queue.state(self.seat.ticket) {
                State::Computing => return ControlFlow::Continue(()),
                State::Gone => return ControlFlow::Break(()),
                State::Waiting => {}
            }
            self.seat.lent.store(false, Ordering::Release);
            let granted = book.queue.set_ready(self.seat.ticket, Instant::now());
            book.wake(&granted);
        }
        self.seat.slots.moved();
        self.wait_for_slot(cancel)
    }

    /// Blocks the run's thread until the run computes again.
    fn wait_for_slot(&self, cancel: &CancelFlag) -> ControlFlow<()> {
        let seat = &self.seat;
        self.runtime.block_on(async {
            loop {
                let notified = seat.notify.notified();
                let mut notified = std::pin::pin!(notified);
                notified.as_mut().enable();
                match seat.state() {
                    State::Computing => return ControlFlow::Continue(()),
                    State::Gone => return ControlFlow::Break(()),
                    State::Waiting => {}
                }
                tokio::select! {
                    () = notified => {}
                    () = cancel.cancelled() => return ControlFlow::Break(()),
                }
            }
        })
    }
}

/// What a job run by [`run_in_slot`] gets: its cancel flag (it derefs to it) and its turn in
/// the slot. Its observer calls [`RunContext::yield_if_others_wait`] at each chunk.
pub struct RunContext {
    cancel: CancelFlag,
    turn: SlotTurn,
}

impl RunContext {
    /// The run's turn in its slot (to lend it while the run waits for its reader).
    pub fn turn(&self) -> &SlotTurn {
        &self.turn
    }

    /// The run's cancel flag.
    pub fn flag(&self) -> &CancelFlag {
        &self.cancel
    }

    /// [`SlotTurn::yield_if_others_wait`] with the job's cancel flag.
    pub fn yield_if_others_wait(&self) -> ControlFlow<()> {
        self.turn.yield_if_others_wait(&self.cancel)
    }
}

impl Deref for RunContext {
    type Target = CancelFlag;
    fn deref(&self) -> &CancelFlag {
        &self.cancel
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

/// Observer that only watches a job's cancel flag and gives its slot up in turn.
pub struct CancelObserver(pub RunContext);

impl RunObserver for CancelObserver {
    fn on_chunk(&mut self, _chunk: &SignalChunk, _fraction_done: f64) -> ControlFlow<()> {
        self.0.yield_if_others_wait()
    }
}

/// The blocking job panicked (a solver bug, never an input error).
#[derive(Debug, thiserror::Error)]
#[error("internal error: the run stopped unexpectedly")]
pub struct JobPanicked;

/// Runs `job` on a blocking thread once `admission` has its slot, which the job holds until
/// it returns. The job gets its [`RunContext`]: a cancel flag that is set if the returned
/// future is dropped before it finishes (the client went away) or the server shuts down, and
/// its turn in the slot, which its observer gives up at chunk boundaries ([`CancelObserver`]).
pub async fn run_in_slot<T, F>(slots: &RunSlots, admission: Admission, job: F) -> Result<T, JobPanicked>
where
    T: Send + 'static,
    F: FnOnce(RunContext) -> T + Send + 'static,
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
    F: FnOnce(RunContext) -> T + Send + 'static,
{
    let flag = slots.cancel_flag();
    let _guard = CancelOnDrop(flag.clone());
    let permit = admission.slot(on_place).await;
    let context = RunContext { cancel: flag, turn: permit.turn() };
    let handle = tokio::task::spawn_blocking(move || {
        let _permit = permit;
        job(context)
    });
    handle.await.map_err(|_| JobPanicked)
}

#[cfg(test)]
mod tests {
    use std::net::{IpAddr, Ipv4Addr};
    use std::sync::mpsc as std_mpsc;

    use super::*;
    use crate::limits::client_key::ClientPrefixes;
    use crate::limits::memory_budget::MB;

    fn ip(n: u8) -> Option<ClientKey> {
        Some(ClientKey::exact(IpAddr::V4(Ipv4Addr::new(127, 0, 0, n))))
    }

    fn slots(size: usize, max_queue: usize, max_client_runs: usize, max_client_slots: usize) -> RunSlots {
        slots_with(size, max_queue, max_client_runs, max_client_slots, MemoryBudget::unbounded(), Some(QUANTUM))
    }

    fn slots_with(
        size: usize,
        max_queue: usize,
        max_client_runs: usize,
        max_client_slots: usize,
        memory: Arc<MemoryBudget>,
        quantum: Option<Duration>,
    ) -> RunSlots {
        let limits = SlotLimits { size, max_queue, max_client_runs, max_client_slots, quantum };
        RunSlots::with_limits(limits, memory, CancellationToken::new())
    }

    #[tokio::test]
    async fn the_queue_is_bounded_and_tells_each_waiter_its_place() {
        let slots = slots(1, 2, 10, 1);
        let running = slots.admit(ip(1), 0).unwrap();
        assert_eq!(running.place(), None, "a free slot is taken at once");
        let first = slots.admit(ip(2), 0).unwrap();
        let second = slots.admit(ip(3), 0).unwrap();
        assert_eq!((first.place(), second.place()), (Some(1), Some(2)));
        assert_eq!(slots.admit(ip(4), 0).err(), Some(RunRefused::QueueFull { slots: 1, queue: 2 }));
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
        let slots = slots(4, 10, 2, 2);
        let a = slots.admit(ip(1), 0).unwrap();
        let _b = slots.admit(ip(1), 0).unwrap();
        assert_eq!(slots.admit(ip(1), 0).err(), Some(RunRefused::ClientLimit { limit: 2 }));
        assert!(slots.admit(ip(2), 0).is_ok(), "another client is not affected");
        drop(a);
        assert!(slots.admit(ip(1), 0).is_ok(), "a finished run frees the client's share");
        assert!(slots.admit(None, 0).is_ok());
    }

    /// The accounting of an IPv6 /64 as one client. (The integration tests cannot play IPv6
    /// clients: a test host has only `::1`, no second address of another /64 to bind, so the
    /// grouping is tested here, on the keys the accept loop makes with `ClientPrefixes`.)
    #[tokio::test]
    async fn an_ipv6_slash_64_is_one_client_of_the_run_accounting() {
        let prefixes = ClientPrefixes::default();
        let key = |s: &str| Some(prefixes.client_of(s.parse().unwrap()));
        let slots = slots(4, 10, 2, 2);
        let _a = slots.admit(key("2001:db8:1:2::1"), 0).unwrap();
        let _b = slots.admit(key("2001:db8:1:2:aaaa::7"), 0).unwrap();
        assert_eq!(
            slots.admit(key("2001:db8:1:2:ffff:ffff:ffff:ffff"), 0).err(),
            Some(RunRefused::ClientLimit { limit: 2 }),
            "a third address of the same /64 is the same client"
        );
        assert!(slots.admit(key("2001:db8:1:3::1"), 0).is_ok(), "the next /64 is another client");
        let memory = MemoryBudget::new(100 * MB, 50 * MB);
        let held = memory.try_reserve(key("2001:db8:1:2::1"), 40 * MB).unwrap();
        assert_eq!(memory.held_by(key("2001:db8:1:2::99").unwrap()), 40 * MB, "its memory share too");
        drop(held);
    }

    #[tokio::test]
    async fn a_client_computing_its_share_lets_others_pass() {
        let slots = slots(2, 10, 10, 1);
        let _first = slots.admit(ip(1), 0).unwrap().slot(|_| {}).await;
        let second = slots.admit(ip(1), 0).unwrap();
        assert_eq!(second.place(), Some(1), "a client's second run waits although a slot is free");
        let other = slots.admit(ip(2), 0).unwrap();
        assert_eq!(other.place(), None, "another client takes the free slot at once");
        let _other = other.slot(|_| {}).await;
        assert_eq!(slots.running(), 2);
    }

    #[tokio::test]
    async fn a_waiter_that_gives_up_leaves_the_queue() {
        let slots = slots(1, 1, 10, 1);
        let _running = slots.admit(None, 0).unwrap().slot(|_| {}).await;
        let waiting = slots.admit(None, 0).unwrap();
        let wait = tokio::spawn(waiting.slot(|_| {}));
        tokio::task::yield_now().await;
        wait.abort();
        let _ = wait.await;
        assert_eq!(slots.waiting(), 0);
        assert!(slots.admit(None, 0).is_ok(), "its place is free again");
    }

    #[tokio::test]
    async fn a_run_holds_its_memory_from_its_slot_on_and_waits_in_the_queue_for_the_total() {
        let memory = MemoryBudget::new(100 * MB, 60 * MB);
        let slots = slots_with(2, 10, 10, 2, memory.clone(), Some(QUANTUM));
        let waiting = slots.admit(ip(1), 50 * MB).unwrap();
        assert_eq!(memory.used(), 0, "a waiting run has allocated nothing: it holds no memory yet");
        let a = waiting.slot(|_| {}).await;
        assert_eq!(memory.held_by(ip(1).unwrap()), 50 * MB, "reserved with its slot");
        assert!(matches!(
            slots.admit(ip(1), 20 * MB).err(),
            Some(RunRefused::Memory(MemoryRefused::ClientShare { share_mb: 60, .. }))
        ));
        assert!(matches!(slots.admit(ip(2), 70 * MB).err(), Some(RunRefused::Memory(MemoryRefused::TooLarge { .. }))));
        // Only the total is short: the run gets the free slot, gives it back and waits in the
        // queue until its memory fits.
        let b = slots.admit(ip(2), 60 * MB).unwrap();
        let b = tokio::spawn(b.slot(|_| {}));
        tokio::time::sleep(std::time::Duration::from_millis(20)).await;
        assert_eq!((slots.waiting(), slots.running()), (1, 1), "waits for memory without a slot");
        drop(a);
        let b = b.await.unwrap();
        assert_eq!((memory.held_by(ip(2).unwrap()), memory.used()), (60 * MB, 60 * MB));
        drop(b);
        assert_eq!(memory.used(), 0, "given back with the permit");
    }

    type Events = tokio::sync::mpsc::UnboundedSender<&'static str>;

    #[tokio::test]
    async fn a_withdrawn_run_gives_its_memory_back_and_a_superseding_run_waits_for_a_stopping_one() {
        let memory = MemoryBudget::new(100 * MB, 50 * MB);
        let slots = slots_with(1, 10, 10, 1, memory.clone(), Some(QUANTUM));
        let computing = slots.admit(ip(1), 30 * MB).unwrap().slot(|_| {}).await;
        let waiting = slots.admit(ip(2), 30 * MB).unwrap();
        waiting.withdrawal().withdraw();
        assert_eq!(memory.held_by(ip(2).unwrap()), 0, "a withdrawn waiting run holds nothing");
        // Client 1's run is superseded: it still holds its memory until its thread stops, and
        // the superseding run waits for that memory instead of being refused.
        computing.admission.withdrawal().withdraw();
        let next = slots.admit(ip(1), 30 * MB).unwrap();
        assert_eq!(next.place(), Some(1));
        let next = tokio::spawn(next.slot(|_| {}));
        drop(computing);
        let _next = next.await.unwrap();
        assert_eq!(memory.held_by(ip(1).unwrap()), 30 * MB);
    }

    /// A job on a blocking thread that calls its turn every millisecond until told to stop;
    /// reports when it starts and how it ends.
    fn yielding_job(stop: Arc<AtomicBool>, events: Events) -> impl FnOnce(RunContext) + Send {
        move |context| {
            let _ = events.send("started");
            loop {
                if context.yield_if_others_wait().is_break() {
                    let _ = events.send("broke");
                    return;
                }
                if stop.load(Ordering::Acquire) {
                    let _ = events.send("finished");
                    return;
                }
                std::thread::sleep(Duration::from_millis(1));
            }
        }
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn a_long_run_gives_its_slot_to_another_client_and_resumes_after() {
        // Quantum zero: the run yields at its first chunk once another, lighter, client waits.
        let slots = slots_with(1, 10, 10, 1, MemoryBudget::unbounded(), Some(Duration::ZERO));
        let (stop, (events, mut ended)) = (Arc::new(AtomicBool::new(false)), tokio::sync::mpsc::unbounded_channel());
        let long = tokio::spawn({
            let (slots, admission) = (slots.clone(), slots.admit(ip(1), 0).unwrap());
            let job = yielding_job(stop.clone(), events);
            async move { run_in_slot(&slots, admission, job).await }
        });
        assert_eq!(ended.recv().await, Some("started"));
        // Another client's short run gets the slot while the long run has not ended.
        let short = run_in_slot(&slots, slots.admit(ip(2), 0).unwrap(), |_| "short done").await.unwrap();
        assert_eq!(short, "short done");
        assert!(ended.try_recv().is_err(), "the long run is only paused");
        stop.store(true, Ordering::Release);
        long.await.unwrap().unwrap();
        assert_eq!(ended.recv().await, Some("finished"), "it resumed and ran to its end");
        assert_eq!((slots.running(), slots.waiting()), (0, 0));
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn a_paused_run_is_still_cancelled_at_once() {
        let slots = slots_with(1, 10, 10, 1, MemoryBudget::unbounded(), Some(Duration::ZERO));
        let (stop, (events, mut ended)) = (Arc::new(AtomicBool::new(false)), tokio::sync::mpsc::unbounded_channel());
        let long = tokio::spawn({
            let (slots, admission) = (slots.clone(), slots.admit(ip(1), 0).unwrap());
            let job = yielding_job(stop, events);
            async move { run_in_slot(&slots, admission, job).await }
        });
        assert_eq!(ended.recv().await, Some("started"));
        // A second client's run takes the slot and keeps it.
        let (release_tx, release_rx) = std_mpsc::channel::<()>();
        let (holding_tx, mut holding) = tokio::sync::mpsc::unbounded_channel();
        let holder = tokio::spawn({
            let (slots, admission) = (slots.clone(), slots.admit(ip(2), 0).unwrap());
            async move {
                run_in_slot(&slots, admission, move |_| {
                    let _ = holding_tx.send(());
                    release_rx.recv()
                })
                .await
            }
        });
        holding.recv().await.unwrap();
        assert_eq!(slots.waiting(), 1, "the long run waits for its turn");
        // The paused run's client goes away: its thread stops without waiting for the slot.
        long.abort();
        assert_eq!(ended.recv().await, Some("broke"));
        assert_eq!(slots.running(), 1, "the other client keeps its slot");
        release_tx.send(()).unwrap();
        holder.await.unwrap().unwrap().unwrap();
    }

    #[test]
    fn chunking_does_not_change_a_run() {
        // The costly accepted spec's shape, shortened: 1 sample per chunk against 250.
        let spec = RunSpec {
            duration_s: 0.6,
            transient_s: 0.1,
            time_step_s: 1e-6,
            output_rate_hz: 100.0,
            ..RunSpec::default()
        };
        assert_eq!(sim_options(&spec).chunk_samples, 1);
        assert_eq!(sim_options(&RunSpec::default()).chunk_samples, 250, "the default run as before");
        let run = |chunk_samples| {
            hddas_core::solver::simulate_with(&spec, SimOptions { chunk_samples, ..SimOptions::default() }, &mut ())
                .unwrap()
        };
        let (fine, coarse) = (run(1), run(250));
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for (a, b) in fine.histories.columns.iter().zip(&coarse.histories.columns) {
            assert_eq!(bits(a), bits(b));
        }
        let indices = |r| serde_json::to_string(&hddas_core::analysis::indices::Indices::of_run(r)).unwrap();
        assert_eq!(indices(&fine), indices(&coarse));
        assert_eq!(format!("{:?}", fine.outcome), format!("{:?}", coarse.outcome));
    }
}
