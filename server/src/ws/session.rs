//! One websocket connection: reads client messages, starts and cancels runs, forwards the
//! frames of the run in flight.

use std::net::IpAddr;
use std::time::Duration;

use axum::extract::ws::{CloseFrame, Message, WebSocket, close_code};
use futures_util::SinkExt;
use hddas_core::RunSpec;
use tokio::sync::mpsc;
use tokio::time::Instant;

use super::messages::{ClientMessage, ProtocolError, ServerMessage, run_spec_of};
use super::run_job::{Frame, RunEvent, RunJob, run_job};
use crate::api_error::ApiError;
use crate::run_slots::{Admission, CancelFlag, Withdrawal};
use crate::state::AppState;

/// Frames queued between a run's thread and the socket.
const EVENT_QUEUE: usize = 32;

/// Reason sent with the 1001 (going away) close frame when the server shuts down.
pub const SHUTDOWN_REASON: &str = "server shutting down";

/// How long a closing socket waits for the peer's answering close frame.
const CLOSE_WAIT: Duration = Duration::from_secs(1);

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
    events: mpsc::Sender<RunEvent>,
    current: Option<InFlight>,
    next_generation: u64,
    /// The client its runs are counted for (none without the accept loop, e.g. in unit tests).
    client: Option<IpAddr>,
    rate: MessageRate,
}

impl Session {
    fn new(state: AppState, events: mpsc::Sender<RunEvent>, client: Option<IpAddr>) -> Self {
        let rate = MessageRate::new(state.limits.max_messages_per_s);
        Self { state, events, current: None, next_generation: 0, client, rate }
    }

    /// Cancels the run in flight, returning its `cancelled` message.
    fn cancel_current(&mut self) -> Option<Message> {
        let run = self.current.take()?;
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
    fn admit(&self, spec: &RunSpec) -> Result<Admission, ApiError> {
        self.state.limits.budget().check(spec)?;
        Ok(self.state.run_slots.admit(self.client)?)
    }

    fn start(&mut self, id: u32, spec: RunSpec, admission: Admission) {
        let generation = self.next_generation;
        self.next_generation += 1;
        let cancel = self.state.run_slots.cancel_flag();
        let withdrawal = admission.withdrawal();
        self.current = Some(InFlight { id, generation, cancel: cancel.clone(), withdrawal });
        let limits = &self.state.limits;
        let job = RunJob {
            id,
            generation,
            spec,
            cancel,
            events: self.events.clone(),
            admission,
            deadline: Instant::now() + limits.run_deadline(),
            deadline_s: limits.run_deadline_s,
        };
        tokio::spawn(run_job(job));
    }

    /// A frame from a run: forwarded only if that run is still the one in flight.
    fn on_event(&mut self, event: RunEvent) -> Option<Message> {
        let current = self.current.as_ref()?;
        if current.generation != event.generation {
            return None;
        }
        if event.last {
            self.current = None;
        }
        Some(match event.frame {
            Frame::Text(text) => Message::text(text),
            Frame::Binary(bytes) => Message::binary(bytes),
        })
    }
}

impl Drop for Session {
    /// A closed socket cancels its run.
    fn drop(&mut self) {
        if let Some(run) = self.current.take() {
            run.cancel();
        }
    }
}

/// Serves one connection until the client closes it, stops reading, or the server shuts down.
/// A client's close frame is answered with one (the close handshake); at shutdown the
/// server sends `1001 server shutting down` and waits briefly for the answer.
///
/// Every `limits.ping_interval` the server pings; a peer that has sent nothing (not even the
/// answering pong) for two intervals is dead and its socket is dropped.
pub async fn run_session(mut socket: WebSocket, state: AppState, client: Option<IpAddr>) {
    let (events_tx, mut events_rx) = mpsc::channel(EVENT_QUEUE);
    let hello = Message::text(state.hello_json.to_string());
    let shutdown = state.shutdown.clone();
    let ping_interval = state.limits.ping_interval();
    let stall = state.limits.stall_timeout();
    let mut session = Session::new(state, events_tx, client);
    if !send(&mut socket, hello, stall).await {
        return;
    }
    let mut ping = tokio::time::interval_at(Instant::now() + ping_interval, ping_interval);
    let mut last_heard = Instant::now();
    loop {
        let replies = tokio::select! {
            incoming = socket.recv() => {
                last_heard = Instant::now();
                match incoming {
                Some(Ok(Message::Text(text))) => session.on_text(text.as_str()),
                Some(Ok(Message::Binary(_))) => {
                    vec![Message::text(ServerMessage::protocol_error(&ProtocolError::binary_not_expected()).to_json())]
                }
                Some(Ok(Message::Ping(_) | Message::Pong(_))) => Vec::new(),
                Some(Ok(Message::Close(_))) => {
                    // The websocket library has queued the answering close frame (same code);
                    // flushing writes it, and dropping the socket then ends the connection.
                    let _ = tokio::time::timeout(CLOSE_WAIT, socket.flush()).await;
                    return;
                }
                Some(Err(_)) | None => return,
            }},
            Some(event) = events_rx.recv() => session.on_event(event).into_iter().collect(),
            _ = ping.tick() => {
                if last_heard.elapsed() >= 2 * ping_interval {
                    tracing::debug!("websocket peer silent for two ping intervals: dropped");
                    return;
                }
                vec![Message::Ping(Vec::new().into())]
            }
            () = shutdown.cancelled() => {
                drop(session);
                close_going_away(&mut socket, stall).await;
                return;
            }
        };
        for reply in replies {
            if !send(&mut socket, reply, stall).await {
                return;
            }
        }
    }
}

/// Sends `1001 server shutting down` and waits up to [`CLOSE_WAIT`] for the peer's close.
async fn close_going_away(socket: &mut WebSocket, stall: Duration) {
    let frame = CloseFrame { code: close_code::AWAY, reason: SHUTDOWN_REASON.into() };
    if !send(socket, Message::Close(Some(frame)), stall.min(CLOSE_WAIT)).await {
        return;
    }
    let _ = tokio::time::timeout(CLOSE_WAIT, async {
        while let Some(Ok(message)) = socket.recv().await {
            if matches!(message, Message::Close(_)) {
                break;
            }
        }
    })
    .await;
}

/// Sends one message; false if the socket is gone or has accepted nothing for `stall`
/// (`--stall-timeout-s`): the session then ends, which cancels its run and frees its slot.
async fn send(socket: &mut WebSocket, message: Message, stall: Duration) -> bool {
    matches!(tokio::time::timeout(stall, socket.send(message)).await, Ok(Ok(())))
}
