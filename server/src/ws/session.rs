//! One websocket connection: reads client messages, starts and cancels runs, and writes the
//! replies and the frames of the run in flight.
//!
//! Two tasks share the socket. The session reads (client messages, the keep-alive ticks,
//! shutdown); the writer writes, taking control messages (the replies, pings, the close frame)
//! ahead of the run's queued frames, so a ping waits behind at most the frame being written
//! (and what the kernel holds, see [`UNSENT_BYTES`]). The run's frames are
//! queued in a [`FrameQueue`] bounded in bytes, and written one at a time, each at most
//! [`MAX_FRAME_BYTES`] (a result message may be larger).
//!
//! **Progress, not one write.** A socket is stalled when it takes less than
//! [`MAX_FRAME_BYTES`] in a whole `--stall-timeout-s` window: each write has the window, one
//! more per 64 KiB of a larger message. So a reader at 6.4 KB/s (64 KiB per 10 s) is served;
//! a slower one is closed with `1008` and a reason. A peer is silent when for two
//! `--ping-interval-s` it has sent nothing (not even the answering pong) *and* taken no frame
//! of a run: a slow reader whose pongs come late because its buffers are full of frames is
//! still reading.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use axum::extract::ws::{CloseFrame, Message, WebSocket, close_code};
use futures_util::stream::{SplitSink, SplitStream};
use futures_util::{SinkExt, StreamExt};
use hddas_core::RunSpec;
use tokio::sync::{mpsc, oneshot};
use tokio::time::Instant;

use super::chunk_frame::MAX_FRAME_BYTES;
pub use super::frame_queue::SOCKET_QUEUE_BYTES;
use super::frame_queue::{Frame, FrameQueue, LiveRun, Next};
use super::messages::{ClientMessage, ProtocolError, ServerMessage, run_spec_of};
use super::run_job::{RunJob, run_job};
use crate::api_error::ApiError;
use crate::limits::client_key::ClientKey;
use crate::limits::run_slots::{Admission, CancelFlag, Withdrawal};
use crate::state::AppState;

/// Control messages (replies to the client's messages, pings) waiting for the writer. When
/// they are this many, the session stops reading the client until the writer has taken one:
/// a client that floods messages and reads nothing holds 16 small replies, not a heap of them.
const CONTROL_QUEUE: usize = 16;

/// Reason sent with the 1001 (going away) close frame when the server shuts down.
pub const SHUTDOWN_REASON: &str = "server shutting down";

/// How long a closing socket waits for the peer's answering close frame.
const CLOSE_WAIT: Duration = Duration::from_secs(1);

/// Close code for a socket closed by the server's policy (stalled, silent): 1008.
pub const POLICY_CLOSE: u16 = close_code::POLICY;

/// Reason sent with the 1009 (message too big) close frame when a client message is longer
/// than the server buffers ([`super::MAX_BUFFERED_MESSAGE_BYTES`]).
pub const TOO_BIG_REASON: &str = "message too big: over 1 MiB, the most the server reads";

/// The reason of the close frame of a stalled socket (at most 123 bytes, as a close frame's
/// reason must be).
pub fn stalled_reason(stall: Duration) -> String {
    format!(
        "stalled: took under {} KiB in {} s (hddas serve --stall-timeout-s)",
        MAX_FRAME_BYTES / 1024,
        seconds(stall)
    )
}

/// The reason of the close frame of a silent socket.
pub fn silent_reason(ping_interval: Duration) -> String {
    format!("silent: no answer to pings for {} s (hddas serve --ping-interval-s)", seconds(2 * ping_interval))
}

fn seconds(d: Duration) -> String {
    let s = d.as_secs_f64();
    if s.fract() == 0.0 { format!("{s:.0}") } else { format!("{s}") }
}

/// Bytes of a connection's output its kernel send buffer may hold unsent (`TCP_NOTSENT_LOWAT`,
/// Linux): 64 KiB. Without it, Linux grows a send buffer to 4 MB (`net.ipv4.tcp_wmem`), and
/// a ping written after that much waits a minute for a reader at 64 KB/s — past the two ping
/// intervals in which it must answer. Throughput is unchanged (what is sent and not yet
/// acknowledged is not limited): 64 KiB is 0.5 ms of a gigabit link, which the server refills
/// long before it drains. Measured (tests/ws_backpressure.rs, loopback, a 16 KiB receive
/// buffer): without it a 1.3 MB run went into the kernel at once, the pings behind it reached
/// a 64 KB/s reader after its `result` 20 s later, and the old ping rule had closed the socket
/// at 3 s; with it every ping arrived within 2.5 s of being sent.
pub const UNSENT_BYTES: u32 = 64 * 1024;

/// Limits what the kernel holds unsent for `stream` to [`UNSENT_BYTES`] (where the system has
/// the option; elsewhere the stall and ping rules still hold, with pings that may come late).
pub fn limit_unsent(stream: &tokio::net::TcpStream) {
    #[cfg(any(target_os = "linux", target_os = "android"))]
    if let Err(e) = socket2::SockRef::from(stream).set_tcp_notsent_lowat(UNSENT_BYTES) {
        tracing::debug!(error = %e, "TCP_NOTSENT_LOWAT not set");
    }
    #[cfg(not(any(target_os = "linux", target_os = "android")))]
    let _ = stream;
}

/// The run in flight on a socket.
struct InFlight {
    id: u32,
    generation: u64,
    cancel: CancelFlag,
    /// Takes the run out of the queue and its client's share the moment it is cancelled.
    withdrawal: Withdrawal,
}

impl InFlight {
    fn cancel(&self) {
        self.cancel.cancel();
        self.withdrawal.withdraw();
    }
}

/// A token bucket: `rate` messages per second, bursts of up to twice that.
struct MessageRate {
    rate: f64,
    tokens: f64,
    last: Instant,
}

impl MessageRate {
    fn new(rate: f64) -> Self {
        Self { rate, tokens: 2.0 * rate, last: Instant::now() }
    }

    /// Whether one more message is within the rate (and counts it).
    fn take(&mut self) -> bool {
        let now = Instant::now();
        self.tokens = (self.tokens + self.rate * (now - self.last).as_secs_f64()).min(2.0 * self.rate);
        self.last = now;
        if self.tokens >= 1.0 {
            self.tokens -= 1.0;
            true
        } else {
            false
        }
    }
}

/// The state of one connection.
pub struct Session {
    state: AppState,
    frames: Arc<FrameQueue>,
    current: Option<InFlight>,
    next_generation: u64,
    /// The client its runs are counted for (none without the accept loop, e.g. in unit tests).
    client: Option<ClientKey>,
    rate: MessageRate,
}

impl Session {
    fn new(state: AppState, frames: Arc<FrameQueue>, client: Option<ClientKey>) -> Self {
        let rate = MessageRate::new(state.limits.max_messages_per_s);
        Self { state, frames, current: None, next_generation: 0, client, rate }
    }

    /// Cancels the run in flight, returning its `cancelled` message; nothing if the run is over
    /// (its last frame has been taken for writing: a cancel that crosses it is normal).
    fn cancel_current(&mut self) -> Option<Message> {
        let run = self.current.take()?;
        self.frames.cancel(run.generation)?;
        run.cancel();
        Some(Message::text(ServerMessage::Cancelled { id: run.id }.to_json()))
    }

    /// Handles one text message; returns the replies to send now.
    fn on_text(&mut self, text: &str) -> Vec<Message> {
        if !self.rate.take() {
            let id = ClientMessage::parse(text).ok().map(|m| m.id());
            return vec![Message::text(ServerMessage::rate_limited(id, self.rate.rate).to_json())];
        }
        match ClientMessage::parse(text) {
            Err(err) => vec![Message::text(ServerMessage::protocol_error(&err).to_json())],
            Ok(ClientMessage::Cancel { id }) => match &self.current {
                Some(run) if run.id == id => self.cancel_current().into_iter().collect(),
                // A cancel that crosses the run's last frame on the wire is normal: ignore it.
                _ => Vec::new(),
            },
            Ok(ClientMessage::Run { id, v, spec }) => {
                // A new request supersedes the old one even if its spec turns out invalid:
                // the page has moved on.
                let mut replies: Vec<Message> = self.cancel_current().into_iter().collect();
                match run_spec_of(v.as_ref(), spec.as_ref()) {
                    Err(err) => replies.push(Message::text(ServerMessage::spec_error(id, &err).to_json())),
                    Ok(spec) => match self.admit(&spec) {
                        Err(err) => replies.push(Message::text(ServerMessage::api_error(id, &err).to_json())),
                        Ok(admission) => self.start(id, spec, admission),
                    },
                }
                replies
            }
        }
    }

    /// Checks `spec` against the server's budget and admits its run for this socket's client.
    /// The run's frames may hold up to [`SOCKET_QUEUE_BYTES`] of the socket's queue until its
    /// last frame is written, which the run's admission holds.
    fn admit(&self, spec: &RunSpec) -> Result<Admission, ApiError> {
        self.state.admit_run(spec, self.client, SOCKET_QUEUE_BYTES as u64)
    }

    fn start(&mut self, id: u32, spec: RunSpec, admission: Admission) {
        let generation = self.next_generation;
        self.next_generation += 1;
        let cancel = self.state.run_slots.cancel_flag();
        let withdrawal = admission.withdrawal();
        self.current = Some(InFlight { id, generation, cancel: cancel.clone(), withdrawal });
        let limits = &self.state.limits;
        let deadline = Instant::now() + limits.run_deadline();
        let deadline_s = limits.run_deadline_s;
        self.frames.start(LiveRun { generation, id, cancel: cancel.clone(), deadline, deadline_s });
        let job = RunJob { id, generation, spec, cancel, events: self.frames.clone(), admission, deadline, deadline_s };
        tokio::spawn(run_job(job));
    }
}

impl Drop for Session {
    /// A closed socket cancels its run and drops its queued frames.
    fn drop(&mut self) {
        if let Some(run) = self.current.take() {
            run.cancel();
        }
        if let Some(run) = self.frames.close() {
            run.cancel.cancel();
        }
    }
}

/// The last time the peer took a frame of a run (the writer wrote one to the socket).
#[derive(Clone)]
struct Progress(Arc<Mutex<Instant>>);

impl Progress {
    fn new() -> Self {
        Self(Arc::new(Mutex::new(Instant::now())))
    }
    fn mark(&self) {
        *self.0.lock().unwrap_or_else(|e| e.into_inner()) = Instant::now();
    }
    fn elapsed(&self) -> Duration {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).elapsed()
    }
}

/// How the session ends the writer.
enum Ending {
    /// Write this close frame (after the frame being written, if any), trying for this long.
    Close(CloseFrame, Duration),
    /// The client closed: write what the websocket library has queued (the answering close).
    Flush,
}

/// Why the writer stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum WriterEnd {
    /// As the session asked.
    Ended,
    /// The socket stalled; the writer has tried to send the close frame.
    Stalled,
    /// The socket failed (the peer is gone).
    Gone,
}

/// The writing half of a socket.
struct Writer {
    sink: SplitSink<WebSocket, Message>,
    control: mpsc::Receiver<Message>,
    frames: Arc<FrameQueue>,
    end: oneshot::Receiver<Ending>,
    stall: Duration,
    progress: Progress,
}

/// Writes control messages first, then the live run's frames, until the session ends it or the
/// socket stalls or fails.
async fn write_loop(mut w: Writer) -> WriterEnd {
    loop {
        let (message, event) = tokio::select! {
            biased;
            end = &mut w.end => return finish(&mut w.sink, end.ok()).await,
            Some(message) = w.control.recv() => (message, None),
            next = w.frames.next() => match next {
                Next::Frame(mut event) => (message_of(&mut event.frame), Some(event)),
                Next::Expired(run) => {
                    run.cancel.cancel();
                    let error = ApiError::Deadline { seconds: run.deadline_s };
                    (Message::text(ServerMessage::api_error(run.id, &error).to_json()), None)
                }
            },
        };
        let limit = write_limit(w.stall, &message);
        tokio::select! {
            biased;
            end = &mut w.end => return finish(&mut w.sink, end.ok()).await,
            written = tokio::time::timeout(limit, w.sink.send(message)) => match written {
                Ok(Ok(())) => {
                    if event.is_some() {
                        w.progress.mark();
                    }
                    // A last frame's permit (slot, count, memory) is released here, written.
                    drop(event);
                }
                Ok(Err(_)) => return WriterEnd::Gone,
                Err(_) => {
                    tracing::debug!(stall_s = w.stall.as_secs_f64(), "websocket stalled: closed");
                    drop(event);
                    if let Some(run) = w.frames.close() {
                        run.cancel.cancel();
                    }
                    let frame = CloseFrame { code: POLICY_CLOSE, reason: stalled_reason(w.stall).into() };
                    finish(&mut w.sink, Some(Ending::Close(frame, w.stall))).await;
                    return WriterEnd::Stalled;
                }
            },
        }
    }
}

/// The time one write may take: the stall window per [`MAX_FRAME_BYTES`] of the message (one
/// window for any frame of a run, a few for a large result).
fn write_limit(stall: Duration, message: &Message) -> Duration {
    let len = match message {
        Message::Text(text) => text.len(),
        Message::Binary(bytes) => bytes.len(),
        _ => 0,
    };
    stall.saturating_mul(len.div_ceil(MAX_FRAME_BYTES).max(1) as u32)
}

/// The message of a queued frame, moved out of it (the event keeps its place in the queue's
/// byte count, and a last frame its permit, until it is dropped once written).
fn message_of(frame: &mut Frame) -> Message {
    match std::mem::replace(frame, Frame::Text(String::new())) {
        Frame::Text(text) => Message::text(text),
        Frame::Binary(bytes) => Message::binary(bytes),
    }
}

/// Ends the writing half as asked: a close frame after whatever the socket was writing, or
/// the answering close the library has queued. A part-written frame stays in the library's
/// buffer, so the close frame follows it whole.
async fn finish(sink: &mut SplitSink<WebSocket, Message>, ending: Option<Ending>) -> WriterEnd {
    match ending {
        Some(Ending::Close(frame, wait)) => {
            let _ = tokio::time::timeout(wait, sink.send(Message::Close(Some(frame)))).await;
        }
        Some(Ending::Flush) => {
            let _ = tokio::time::timeout(CLOSE_WAIT, sink.flush()).await;
        }
        None => return WriterEnd::Gone,
    }
    WriterEnd::Ended
}

/// Serves one connection until the client closes it, stops reading, or the server shuts down.
/// A client's close frame is answered with one (the close handshake); at shutdown the
/// server sends `1001 server shutting down` and waits briefly for the answer.
///
/// Every `limits.ping_interval` the server pings; a peer that for two intervals has sent
/// nothing (not even the answering pong) and taken no frame is closed with `1008` and the
/// reason; so is a socket that stalls (see the module's notes).
pub async fn run_session(socket: WebSocket, state: AppState, client: Option<ClientKey>) {
    let (sink, mut stream) = socket.split();
    let shutdown = state.shutdown.clone();
    let ping_interval = state.limits.ping_interval();
    let stall = state.limits.stall_timeout();
    let frames = FrameQueue::new(SOCKET_QUEUE_BYTES);
    let (control, control_rx) = mpsc::channel(CONTROL_QUEUE);
    let (end, end_rx) = oneshot::channel();
    let progress = Progress::new();
    let hello = Message::text(state.hello_json.to_string());
    let _ = control.try_send(hello);
    let writer =
        Writer { sink, control: control_rx, frames: frames.clone(), end: end_rx, stall, progress: progress.clone() };
    let mut writer = tokio::spawn(write_loop(writer));
    let mut session = Session::new(state, frames, client);
    // Replies not yet handed to the writer: while there are any, the client is not read.
    let mut pending: std::collections::VecDeque<Message> = std::collections::VecDeque::new();
    let mut last_heard = Instant::now();
    let mut ping = tokio::time::interval_at(last_heard + ping_interval, ping_interval);
    let close = loop {
        tokio::select! {
            incoming = stream.next(), if pending.is_empty() => {
                last_heard = Instant::now();
                match incoming {
                    Some(Ok(Message::Text(text))) => pending.extend(session.on_text(text.as_str())),
                    Some(Ok(Message::Binary(_))) => pending.push_back(Message::text(
                        ServerMessage::protocol_error(&ProtocolError::binary_not_expected()).to_json(),
                    )),
                    Some(Ok(Message::Ping(_) | Message::Pong(_))) => {}
                    Some(Ok(Message::Close(_))) => {
                        // The websocket library has queued the answering close frame (same
                        // code); the writer flushes it, and dropping the socket then ends the
                        // connection.
                        drop(session);
                        let _ = end.send(Ending::Flush);
                        let _ = tokio::time::timeout(2 * CLOSE_WAIT, &mut writer).await;
                        return;
                    }
                    // A message past what the server buffers: say so (the websocket library
                    // reports "Message too long"); any other read error ends the connection.
                    Some(Err(e)) if e.to_string().contains("Message too long") => {
                        break (CloseFrame { code: close_code::SIZE, reason: TOO_BIG_REASON.into() }, CLOSE_WAIT);
                    }
                    Some(Err(_)) | None => return,
                }
            }
            permit = control.reserve(), if !pending.is_empty() => match (permit, pending.pop_front()) {
                (Ok(permit), Some(message)) => permit.send(message),
                _ => return,
            },
            _ = ping.tick() => {
                if last_heard.elapsed() >= 2 * ping_interval && progress.elapsed() >= 2 * ping_interval {
                    tracing::debug!("websocket peer silent for two ping intervals: closed");
                    break (CloseFrame { code: POLICY_CLOSE, reason: silent_reason(ping_interval).into() }, stall);
                }
                // Skipped when replies fill the queue: the writer is busy with them anyway.
                let _ = control.try_send(Message::Ping(Vec::new().into()));
            }
            ended = &mut writer => {
                drop(session);
                if matches!(ended, Ok(WriterEnd::Stalled)) {
                    // The writer sent the close frame (or tried); take the answering one.
                    await_peer_close(&mut stream).await;
                }
                return;
            }
            () = shutdown.cancelled() => {
                break (CloseFrame { code: close_code::AWAY, reason: SHUTDOWN_REASON.into() }, stall.min(CLOSE_WAIT));
            }
        }
    };
    // Closing on the server's side: the run stops and its frames are dropped at once, the
    // close frame follows the frame being written, then the peer has a moment to answer.
    drop(session);
    let (frame, wait) = close;
    if end.send(Ending::Close(frame, wait)).is_ok() && matches!(writer.await, Ok(WriterEnd::Ended)) {
        await_peer_close(&mut stream).await;
    }
}

/// Waits up to [`CLOSE_WAIT`] for the peer's close frame.
async fn await_peer_close(stream: &mut SplitStream<WebSocket>) {
    let _ = tokio::time::timeout(CLOSE_WAIT, async {
        while let Some(Ok(message)) = stream.next().await {
            if matches!(message, Message::Close(_)) {
                break;
            }
        }
    })
    .await;
}
