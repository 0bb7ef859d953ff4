//! One websocket run: waits for a run slot, runs the solver on a blocking thread and
//! streams `accepted`, chunk frames, `progress` and the final message to the session.

use std::ops::ControlFlow;

use hddas_core::analysis::indices::Indices;
use hddas_core::analysis::linear_model::LinearModel;
use hddas_core::solver::{SimOptions, simulate_with};
use hddas_core::{RunObserver, RunSpec, Signal, SignalChunk, SimError};
use std::sync::Arc;

use tokio::runtime::Handle;
use tokio::time::Instant;

use super::chunk_frame::encode_chunk_frames;
pub use super::frame_queue::Frame;
use super::frame_queue::{FrameQueue, NotLive};
use super::messages::ServerMessage;
use crate::api_error::ApiError;
use crate::limits::run_slots::{Admission, CancelFlag, SlotTurn, sim_options};
use crate::payload::linear_frf::linear_transmissibility;
use crate::payload::spectra::run_spectra;

/// Progress messages are sent each time another this much of the run is done, so a run
/// sends at most 1 / PROGRESS_STEP of them.
pub const PROGRESS_STEP: f64 = 0.05;

/// Simulated time covered by one solver chunk (s): a quarter second keeps the page's plots
/// moving smoothly without flooding it with small frames. A chunk is sent as one frame, or
/// as several of at most [`super::chunk_frame::MAX_FRAME_BYTES`] at high output rates.
pub const CHUNK_SPAN_S: f64 = 0.25;

/// Everything a run needs.
pub struct RunJob {
    pub id: u32,
    pub generation: u64,
    pub spec: RunSpec,
    pub cancel: CancelFlag,
    /// The socket's queue, where the session has made this run the live one.
    pub events: Arc<FrameQueue>,
    /// The run's place in the server's accounting, admitted by the session.
    pub admission: Admission,
    /// The whole run, from its request to its last frame, ends by then (`--run-deadline-s`).
    pub deadline: Instant,
    /// The deadline's length, for the error that reports it.
    pub deadline_s: f64,
}

/// Recorded samples the solver hands out for `spec`: one at the start of every
/// `steps_per_output`-th step, t = 0 included and t = duration_s excluded.
pub fn expected_total_samples(spec: &RunSpec) -> usize {
    spec.total_samples()
}

/// Samples per chunk frame for `spec` (see [`CHUNK_SPAN_S`]).
pub fn chunk_samples(spec: &RunSpec) -> usize {
    ((spec.output_rate_hz * CHUNK_SPAN_S).round() as usize).max(1)
}

/// Runs `job` to its end: waits for its slot (telling the page its place in the queue), then
/// computes it on a blocking thread, and hands its last frame to the socket's queue with the
/// run's permit, which the socket's writer drops once it has written that frame. Sends nothing
/// more once the run is cancelled (the session has already said so; a cancelled run leaves the
/// queue at once) or the socket is closing.
pub async fn run_job(job: RunJob) {
    let RunJob { id, generation, spec, cancel, events, admission, deadline, deadline_s } = job;
    let tell_place = |position| {
        // Advisory: a full queue of frames just skips an update.
        let text = ServerMessage::Queued { id, position }.to_json();
        let _ = events.try_push(generation, Frame::Text(text));
    };
    let permit = tokio::select! {
        permit = admission.slot(tell_place) => permit,
        () = cancel.cancelled() => return,
        () = tokio::time::sleep_until(deadline) => {
            let text = ServerMessage::api_error(id, &ApiError::Deadline { seconds: deadline_s }).to_json();
            tokio::select! {
                _ = events.push(generation, Frame::Text(text), true, None) => {}
                () = cancel.cancelled() => {}
            }
            return;
        }
    };
    if cancel.is_cancelled() {
        return;
    }
    tracing::trace!(id, "websocket run has its slot");
    let stream =
        RunStream { id, generation, spec, cancel: cancel.clone(), events: events.clone(), deadline, deadline_s };
    let runtime = Handle::current();
    // The permit comes back with the last message: the run keeps its client's count and its
    // memory until that message, its last frame, has been written to the socket (its CPU slot
    // it lends as soon as computing is over, below).
    let turn = permit.turn();
    let lend = turn.clone();
    let handle = tokio::task::spawn_blocking(move || (stream_run(stream, &runtime, &turn), permit));
    let (last, permit) = match handle.await {
        Ok((Some(text), permit)) => (text, Some(permit)),
        // Cancelled: the permit is released here, at once.
        Ok((None, _)) => return,
        // The permit was dropped when the thread unwound.
        Err(_) => (ServerMessage::internal_error(id, "the run stopped unexpectedly (solver panic)").to_json(), None),
    };
    // Computing is over: the CPU slot goes to the next run now; the count and the memory stay
    // with the permit until the last frame is written.
    lend.lend();
    tokio::select! {
        _ = events.push(generation, Frame::Text(last), true, permit) => {}
        () = cancel.cancelled() => {}
    }
}

/// What the blocking part of a run needs.
struct RunStream {
    id: u32,
    generation: u64,
    spec: RunSpec,
    cancel: CancelFlag,
    events: Arc<FrameQueue>,
    deadline: Instant,
    deadline_s: f64,
}

/// The blocking part: `accepted`, the run with its chunks, then the final message (returned).
fn stream_run(job: RunStream, runtime: &Handle, turn: &SlotTurn) -> Option<String> {
    let RunStream { id, generation, spec, cancel, events, deadline, deadline_s } = job;
    let mut observer = StreamObserver {
        id,
        generation,
        cancel: &cancel,
        turn,
        events: &events,
        next_progress: PROGRESS_STEP,
        deadline,
        runtime,
        timed_out: false,
    };
    // One linear model serves the modes sent with `accepted` and the result's transmissibility.
    let linear = LinearModel::for_spec(&spec);
    let modes = linear.modes();
    let stiffnesses = crate::payload::stiffnesses::Stiffnesses::of(&spec, &linear);
    let accepted = ServerMessage::accepted(id, &spec, expected_total_samples(&spec), &modes, stiffnesses);
    observer.send(Frame::Text(accepted)).continue_value()?;
    // Chunks of at most a quarter second, and of at most a few ms of compute (`sim_options`),
    // so that the run gives its slot up to a lighter client within a quantum and a chunk.
    let options = SimOptions {
        chunk_samples: chunk_samples(&spec).min(sim_options(&spec).chunk_samples),
        ..SimOptions::default()
    };
    match simulate_with(&spec, options, &mut observer) {
        Ok(result) => {
            tracing::debug!(id, wall_time_s = result.wall_time_s, "websocket run finished");
            let spectra = run_spectra(&result.histories, spec.transient_s);
            let transmissibility = linear_transmissibility(&linear);
            Some(
                ServerMessage::Result {
                    id,
                    indices: &Indices::of_run(&result),
                    outcome: &result.outcome,
                    wall_time_s: result.wall_time_s,
                    modes: &modes,
                    spectra: &spectra,
                    transmissibility: &transmissibility,
                }
                .to_json(),
            )
        }
        Err(SimError::Cancelled { .. }) if observer.timed_out => {
            tracing::debug!(id, "websocket run stopped at its deadline");
            Some(ServerMessage::api_error(id, &ApiError::Deadline { seconds: deadline_s }).to_json())
        }
        Err(SimError::Cancelled { .. }) => None,
        Err(err) => {
            tracing::debug!(id, error = %err, "websocket run failed");
            Some(ServerMessage::sim_error(id, &err).to_json())
        }
    }
}

/// Forwards chunks and throttled progress; stops the run when cancelled or when the
/// socket is closing (its queue closed).
struct StreamObserver<'a> {
    id: u32,
    generation: u64,
    cancel: &'a CancelFlag,
    /// The run's turn in its slot, given up at chunk boundaries while lighter clients wait.
    turn: &'a SlotTurn,
    events: &'a FrameQueue,
    next_progress: f64,
    deadline: Instant,
    runtime: &'a Handle,
    /// The run was stopped at its deadline (a slow reader or a slow run).
    timed_out: bool,
}

impl StreamObserver<'_> {
    fn send(&mut self, frame: Frame) -> ControlFlow<()> {
        // Waiting on a full queue is the back-pressure that keeps a slow client from making
        // the server buffer a whole run; it ends at the run's deadline, when the run is
        // cancelled or when the socket closes.
        // A run that has to wait for its reader lends its CPU slot meanwhile (its count and
        // memory stay), so a socket that reads slowly or not at all never holds a slot idle.
        let waits = !self.events.has_room(&frame);
        if waits {
            self.turn.lend();
        }
        let push = async {
            tokio::select! {
                pushed = self.events.push(self.generation, frame, false, None) => pushed,
                () = self.cancel.cancelled() => Err(NotLive),
            }
        };
        let sent = self.runtime.block_on(tokio::time::timeout_at(self.deadline, push));
        match sent {
            Ok(Ok(())) if waits => self.turn.take_back(self.cancel),
            Ok(Ok(())) => ControlFlow::Continue(()),
            Ok(Err(_)) => ControlFlow::Break(()),
            Err(_) => {
                self.timed_out = true;
                ControlFlow::Break(())
            }
        }
    }
}

impl RunObserver for StreamObserver<'_> {
    fn on_chunk(&mut self, chunk: &SignalChunk, fraction_done: f64) -> ControlFlow<()> {
        if self.cancel.is_cancelled() {
            return ControlFlow::Break(());
        }
        if Instant::now() >= self.deadline {
            self.timed_out = true;
            return ControlFlow::Break(());
        }
        for frame in encode_chunk_frames(self.id, chunk) {
            self.send(Frame::Binary(frame))?;
        }
        if fraction_done >= self.next_progress && fraction_done < 1.0 {
            self.next_progress = ((fraction_done / PROGRESS_STEP).floor() + 1.0) * PROGRESS_STEP;
            let sim_time_s = chunk.column(Signal::Time).last().copied().unwrap_or(0.0);
            let progress = ServerMessage::Progress { id: self.id, fraction: fraction_done, sim_time_s };
            self.send(Frame::Text(progress.to_json()))?;
        }
        self.turn.yield_if_others_wait(self.cancel)
    }
}
