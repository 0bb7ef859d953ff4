//! The frames queued between a socket's runs and the task that writes them to the socket,
//! bounded in bytes ([`SOCKET_QUEUE_BYTES`]).
//!
//! A run hands its frames over as it computes and waits when the queue is full, so a slow
//! reader slows its own run down instead of making the server buffer it. The queue knows the
//! socket's live run: frames of a run that was cancelled (a new `run`, a `cancel`, a closed
//! socket) are dropped at once, and no frame of it is written after that. A run's last frame
//! carries the run's [`RunPermit`] (its slot, its client's count and, with them, its memory),
//! which is released only once that frame has been written to the socket: a run whose output
//! is still queued still counts.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex, MutexGuard};

use tokio::sync::{Notify, OwnedSemaphorePermit, Semaphore};
use tokio::time::Instant;

use crate::limits::run_slots::{CancelFlag, RunPermit};

/// Bytes of frames one socket may have queued (256 KiB: four frames of 64 KiB). A run's memory
/// reservation includes it, so it is kept small: a default run's histories are 1.8 MB, and
/// every run waiting for a slot holds its reservation. The fastest output the budget allows
/// (a quarter second at 20 kHz: 880 KB, 14 frames) then fills the queue about four times per
/// chunk; while it waits for room the run lends its CPU slot, and a reader at full speed keeps
/// it busy (the earlier 32-frame queue held 28 MB at 20 kHz). The kernel's socket buffers and
/// one frame in the websocket library's write buffer come on top (the connection's).
pub const SOCKET_QUEUE_BYTES: usize = 256 * 1024;

/// A frame for the socket.
#[derive(Debug)]
pub enum Frame {
    Text(String),
    Binary(Vec<u8>),
}

impl Frame {
    pub fn len(&self) -> usize {
        match self {
            Self::Text(text) => text.len(),
            Self::Binary(bytes) => bytes.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A queued frame of one run, tagged with the session's generation number of that run (client
/// ids may repeat).
pub struct RunEvent {
    pub generation: u64,
    pub frame: Frame,
    /// The run's last frame (`result` or `error`).
    pub last: bool,
    /// What the run holds until its last frame is written (on the last frame only).
    pub hold: Option<RunPermit>,
    /// The frame's bytes in the queue, given back when the frame is dropped (written).
    _bytes: OwnedSemaphorePermit,
}

/// The socket's run in flight, as the queue and its writer see it.
#[derive(Debug, Clone)]
pub struct LiveRun {
    pub generation: u64,
    pub id: u32,
    pub cancel: CancelFlag,
    /// The run ends by then, its last frame written (`--run-deadline-s`).
    pub deadline: Instant,
    pub deadline_s: f64,
}

/// What the writer takes next.
pub enum Next {
    /// A frame of the live run.
    Frame(RunEvent),
    /// The live run passed its deadline with frames still to write: its frames are dropped, its
    /// flag is set, and the writer sends the deadline error in their place.
    Expired(LiveRun),
}

/// The frame was not queued: its run is no longer the socket's live run, or the socket is
/// closing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NotLive;

/// The queue of one socket; shared by the session, its runs and its writer.
pub struct FrameQueue {
    bytes: Arc<Semaphore>,
    capacity: usize,
    state: Mutex<State>,
    ready: Notify,
}

#[derive(Default)]
struct State {
    frames: VecDeque<RunEvent>,
    live: Option<LiveRun>,
}

impl FrameQueue {
    /// A queue of at most `capacity` bytes (a larger frame takes the whole queue).
    pub fn new(capacity: usize) -> Arc<Self> {
        let capacity = capacity.clamp(1, Semaphore::MAX_PERMITS.min(u32::MAX as usize));
        Arc::new(Self {
            bytes: Arc::new(Semaphore::new(capacity)),
            capacity,
            state: Mutex::default(),
            ready: Notify::new(),
        })
    }

    fn state(&self) -> MutexGuard<'_, State> {
        // Only ever left consistent.
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Bytes queued now (and set aside for a push waiting for room).
    pub fn queued_bytes(&self) -> usize {
        self.capacity - self.bytes.available_permits()
    }

    /// Makes `run` the live run: from now on only its frames are queued and written.
    pub fn start(&self, run: LiveRun) {
        let mut state = self.state();
        state.frames.clear();
        state.live = Some(run);
    }

    /// Ends run `generation` if it is still live, dropping its queued frames (and with its last
    /// frame what it held); returns it. `None` if it is over: its last frame has been taken for
    /// writing (or it was cancelled already).
    pub fn cancel(&self, generation: u64) -> Option<LiveRun> {
        let mut state = self.state();
        if state.live.as_ref().is_none_or(|run| run.generation != generation) {
            return None;
        }
        let frames = std::mem::take(&mut state.frames);
        let run = state.live.take();
        drop(state);
        drop(frames);
        run
    }

    /// The socket is closing: the live run (returned, for its flag) ends, every queued frame is
    /// dropped, and nothing more is queued; a run waiting for room stops waiting.
    pub fn close(&self) -> Option<LiveRun> {
        self.bytes.close();
        let mut state = self.state();
        let frames = std::mem::take(&mut state.frames);
        let run = state.live.take();
        drop(state);
        drop(frames);
        run
    }

    /// Queues `frame` of run `generation`, waiting for room.
    pub async fn push(
        &self,
        generation: u64,
        frame: Frame,
        last: bool,
        hold: Option<RunPermit>,
    ) -> Result<(), NotLive> {
        let bytes = self.bytes.clone().acquire_many_owned(self.permits(&frame)).await.map_err(|_| NotLive)?;
        self.put(RunEvent { generation, frame, last, hold, _bytes: bytes })
    }

    /// Whether `frame` fits in the queue now (a push would not wait).
    pub fn has_room(&self, frame: &Frame) -> bool {
        self.bytes.available_permits() >= self.permits(frame) as usize
    }

    /// Queues `frame` of run `generation` if there is room now (advisory messages).
    pub fn try_push(&self, generation: u64, frame: Frame) -> Result<(), NotLive> {
        let bytes = self.bytes.clone().try_acquire_many_owned(self.permits(&frame)).map_err(|_| NotLive)?;
        self.put(RunEvent { generation, frame, last: false, hold: None, _bytes: bytes })
    }

    fn permits(&self, frame: &Frame) -> u32 {
        // `capacity` fits a u32 (see `new`).
        frame.len().clamp(1, self.capacity) as u32
    }

    fn put(&self, event: RunEvent) -> Result<(), NotLive> {
        let mut state = self.state();
        if state.live.as_ref().is_none_or(|run| run.generation != event.generation) {
            drop(state);
            return Err(NotLive);
        }
        state.frames.push_back(event);
        drop(state);
        self.ready.notify_one();
        Ok(())
    }

    /// The next frame to write, waiting until there is one. Taking a run's last frame ends the
    /// run as far as the session is concerned (a `cancel` that crosses it is ignored).
    pub async fn next(&self) -> Next {
        loop {
            let ready = self.ready.notified();
            let mut ready = std::pin::pin!(ready);
            ready.as_mut().enable();
            if let Some(next) = self.take() {
                return next;
            }
            ready.await;
        }
    }

    fn take(&self) -> Option<Next> {
        let mut state = self.state();
        while let Some(event) = state.frames.pop_front() {
            let Some(run) = &state.live else { continue };
            if run.generation != event.generation {
                continue;
            }
            if Instant::now() >= run.deadline {
                let run = state.live.take();
                let frames = std::mem::take(&mut state.frames);
                drop(state);
                drop((event, frames));
                return run.map(Next::Expired);
            }
            if event.last {
                state.live = None;
            }
            return Some(Next::Frame(event));
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use super::*;

    fn live(generation: u64) -> LiveRun {
        LiveRun {
            generation,
            id: generation as u32,
            cancel: CancelFlag::default(),
            deadline: Instant::now() + Duration::from_secs(60),
            deadline_s: 60.0,
        }
    }

    fn text(n: usize) -> Frame {
        Frame::Text("x".repeat(n))
    }

    #[tokio::test]
    async fn the_queue_is_bounded_in_bytes() {
        let queue = FrameQueue::new(100);
        queue.start(live(1));
        queue.push(1, text(60), false, None).await.unwrap();
        assert!(queue.try_push(1, text(60)).is_err(), "no room for 60 more bytes");
        let waiting = tokio::spawn({
            let queue = queue.clone();
            async move { queue.push(1, text(60), false, None).await }
        });
        tokio::time::sleep(Duration::from_millis(20)).await;
        assert!(!waiting.is_finished(), "a push waits for room");
        let Next::Frame(first) = queue.next().await else { panic!("expired") };
        drop(first);
        waiting.await.unwrap().unwrap();
        assert_eq!(queue.queued_bytes(), 60);
        // A frame larger than the queue takes all of it.
        let Next::Frame(second) = queue.next().await else { panic!("expired") };
        drop(second);
        queue.push(1, text(500), false, None).await.unwrap();
        assert_eq!(queue.queued_bytes(), 100);
    }

    #[tokio::test]
    async fn a_cancelled_run_s_frames_are_dropped_at_once_and_it_queues_nothing_more() {
        let queue = FrameQueue::new(100);
        queue.start(live(1));
        queue.push(1, text(50), false, None).await.unwrap();
        assert!(queue.cancel(1).is_some());
        assert_eq!(queue.queued_bytes(), 0, "dropped at once");
        assert_eq!(queue.push(1, text(10), false, None).await, Err(NotLive));
        assert!(queue.cancel(1).is_none(), "once");
        queue.start(live(2));
        queue.push(2, text(10), true, None).await.unwrap();
        let Next::Frame(last) = queue.next().await else { panic!("expired") };
        assert!(last.last);
        assert!(queue.cancel(2).is_none(), "a run whose last frame is taken is over");
    }

    #[tokio::test]
    async fn a_run_past_its_deadline_is_expired_in_place_of_its_next_frame() {
        let queue = FrameQueue::new(100);
        queue.start(LiveRun { deadline: Instant::now(), ..live(1) });
        queue.push(1, text(10), false, None).await.unwrap();
        queue.push(1, text(10), true, None).await.unwrap();
        assert!(matches!(queue.next().await, Next::Expired(LiveRun { generation: 1, .. })));
        assert_eq!(queue.queued_bytes(), 0);
    }

    #[tokio::test]
    async fn closing_stops_a_waiting_push() {
        let queue = FrameQueue::new(10);
        queue.start(live(1));
        queue.push(1, text(10), false, None).await.unwrap();
        let waiting = tokio::spawn({
            let queue = queue.clone();
            async move { queue.push(1, text(10), false, None).await }
        });
        tokio::time::sleep(Duration::from_millis(20)).await;
        queue.close();
        assert_eq!(waiting.await.unwrap(), Err(NotLive));
        assert_eq!(queue.queued_bytes(), 0);
    }
}
