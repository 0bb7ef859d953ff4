//! One websocket run: waits for a run slot, runs the solver on a blocking thread and
//! streams `accepted`, chunk frames, `progress` and the final message to the session.

use std::ops::ControlFlow;

use hddas_core::analysis::indices::Indices;
use hddas_core::analysis::linear_model::LinearModel;
use hddas_core::solver::{SimOptions, simulate_with};
use hddas_core::{RunObserver, RunSpec, Signal, SignalChunk, SimError};
use tokio::sync::mpsc;

use super::chunk_frame::encode_chunk;
use super::messages::ServerMessage;
use crate::run_slots::{CancelFlag, RunSlots};
use crate::spectra::run_spectra;
use crate::transmissibility::linear_transmissibility;

/// Progress messages are sent each time another this much of the run is done, so a run
/// sends at most 1 / PROGRESS_STEP of them.
pub const PROGRESS_STEP: f64 = 0.05;

/// Simulated time covered by one chunk frame (s): a quarter second keeps the page's plots
/// moving smoothly without flooding it with small frames.
pub const CHUNK_SPAN_S: f64 = 0.25;

/// A frame for the socket.
#[derive(Debug)]
pub enum Frame {
    Text(String),
    Binary(Vec<u8>),
}

/// A frame of one run, tagged with the session's generation number of that run so that the
/// session can drop frames of a run it has already cancelled (client ids may repeat).
#[derive(Debug)]
pub struct RunEvent {
    pub generation: u64,
    pub frame: Frame,
    /// The run's last frame (`result` or `error`).
    pub last: bool,
}

/// Everything a run needs.
pub struct RunJob {
    pub id: u32,
    pub generation: u64,
    pub spec: RunSpec,
    pub cancel: CancelFlag,
    pub events: mpsc::Sender<RunEvent>,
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

/// Runs `job` to its end. Sends nothing if the run was cancelled (the session has already
/// said so) or the session is gone.
pub async fn run_job(slots: RunSlots, job: RunJob) {
    let events = job.events.clone();
    let (id, generation) = (job.id, job.generation);
    let permit = tokio::select! {
        permit = slots.acquire() => permit,
        _ = events.closed() => return,
    };
    if job.cancel.is_cancelled() {
        return;
    }
    let handle = tokio::task::spawn_blocking(move || {
        let _permit = permit;
        stream_run(job)
    });
    let last = match handle.await {
        Ok(Some(text)) => text,
        Ok(None) => return,
        Err(_) => ServerMessage::internal_error(id, "the run stopped unexpectedly (solver panic)").to_json(),
    };
    let _ = events.send(RunEvent { generation, frame: Frame::Text(last), last: true }).await;
}

/// The blocking part: `accepted`, the run with its chunks, then the final message (returned).
fn stream_run(job: RunJob) -> Option<String> {
    let RunJob { id, generation, spec, cancel, events } = job;
    // One linear model serves the modes sent with `accepted` and the result's transmissibility.
    let linear = LinearModel::for_spec(&spec);
    let modes = linear.modes();
    let accepted = ServerMessage::accepted(id, &spec, expected_total_samples(&spec), &modes);
    events.blocking_send(RunEvent { generation, frame: Frame::Text(accepted), last: false }).ok()?;
    let mut observer =
        StreamObserver { id, generation, cancel: &cancel, events: &events, next_progress: PROGRESS_STEP };
    let options = SimOptions { chunk_samples: chunk_samples(&spec) };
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
        Err(SimError::Cancelled { .. }) => None,
        Err(err) => {
            tracing::debug!(id, error = %err, "websocket run failed");
            Some(ServerMessage::sim_error(id, &err).to_json())
        }
    }
}

/// Forwards chunks and throttled progress; stops the run when cancelled or when the
/// session has gone away (its receiver dropped).
struct StreamObserver<'a> {
    id: u32,
    generation: u64,
    cancel: &'a CancelFlag,
    events: &'a mpsc::Sender<RunEvent>,
    next_progress: f64,
}

impl StreamObserver<'_> {
    fn send(&self, frame: Frame) -> ControlFlow<()> {
        // Blocking on a full queue is the back-pressure that keeps a slow client from
        // making the server buffer a whole run.
        match self.events.blocking_send(RunEvent { generation: self.generation, frame, last: false }) {
            Ok(()) => ControlFlow::Continue(()),
            Err(_) => ControlFlow::Break(()),
        }
    }
}

impl RunObserver for StreamObserver<'_> {
    fn on_chunk(&mut self, chunk: &SignalChunk, fraction_done: f64) -> ControlFlow<()> {
        if self.cancel.is_cancelled() {
            return ControlFlow::Break(());
        }
        self.send(Frame::Binary(encode_chunk(self.id, chunk)))?;
        if fraction_done >= self.next_progress && fraction_done < 1.0 {
            self.next_progress = ((fraction_done / PROGRESS_STEP).floor() + 1.0) * PROGRESS_STEP;
            let sim_time_s = chunk.column(Signal::Time).last().copied().unwrap_or(0.0);
            let progress = ServerMessage::Progress { id: self.id, fraction: fraction_done, sim_time_s };
            self.send(Frame::Text(progress.to_json()))?;
        }
        ControlFlow::Continue(())
    }
}
