//! One websocket connection: reads client messages, starts and cancels runs, forwards the
//! frames of the run in flight.

use std::time::Duration;

use axum::extract::ws::{Message, WebSocket};
use hddas_core::RunSpec;
use serde_json::json;
use tokio::sync::mpsc;

use super::messages::{ClientMessage, ProtocolError, ServerMessage};
use super::run_job::{Frame, RunEvent, RunJob, run_job};
use crate::run_slots::CancelFlag;
use crate::state::AppState;

/// Frames queued between a run's thread and the socket.
const EVENT_QUEUE: usize = 32;

/// A client that takes longer than this to accept one frame is dropped, which cancels its
/// run and frees its run slot for others.
pub const SEND_TIMEOUT: Duration = Duration::from_secs(30);

/// The run in flight on a socket.
struct InFlight {
    id: u32,
    generation: u64,
    cancel: CancelFlag,
}

/// The state of one connection.
pub struct Session {
    state: AppState,
    events: mpsc::Sender<RunEvent>,
    current: Option<InFlight>,
    next_generation: u64,
}

impl Session {
    fn new(state: AppState, events: mpsc::Sender<RunEvent>) -> Self {
        Self { state, events, current: None, next_generation: 0 }
    }

    /// Cancels the run in flight, returning its `cancelled` message.
    fn cancel_current(&mut self) -> Option<Message> {
        let run = self.current.take()?;
        run.cancel.cancel();
        Some(Message::text(ServerMessage::Cancelled { id: run.id }.to_json()))
    }

    /// Handles one text message; returns the replies to send now.
    fn on_text(&mut self, text: &str) -> Vec<Message> {
        match ClientMessage::parse(text) {
            Err(err) => vec![Message::text(ServerMessage::protocol_error(&err).to_json())],
            Ok(ClientMessage::Cancel { id }) => match &self.current {
                Some(run) if run.id == id => self.cancel_current().into_iter().collect(),
                // A cancel that crosses the run's last frame on the wire is normal: ignore it.
                _ => Vec::new(),
            },
            Ok(ClientMessage::Run { id, spec }) => {
                // A new request supersedes the old one even if its spec turns out invalid:
                // the page has moved on.
                let mut replies: Vec<Message> = self.cancel_current().into_iter().collect();
                match RunSpec::from_json_value(spec.unwrap_or_else(|| json!({}))) {
                    Err(err) => replies.push(Message::text(ServerMessage::spec_error(id, &err).to_json())),
                    Ok(spec) => self.start(id, spec),
                }
                replies
            }
        }
    }

    fn start(&mut self, id: u32, spec: RunSpec) {
        let generation = self.next_generation;
        self.next_generation += 1;
        let cancel = CancelFlag::default();
        self.current = Some(InFlight { id, generation, cancel: cancel.clone() });
        let job = RunJob { id, generation, spec, cancel, events: self.events.clone() };
        tokio::spawn(run_job(self.state.run_slots.clone(), job));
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
            run.cancel.cancel();
        }
    }
}

/// Serves one connection until the client closes it or stops reading.
pub async fn run_session(mut socket: WebSocket, state: AppState) {
    let (events_tx, mut events_rx) = mpsc::channel(EVENT_QUEUE);
    let hello = Message::text(state.hello_json.to_string());
    let mut session = Session::new(state, events_tx);
    if !send(&mut socket, hello).await {
        return;
    }
    loop {
        let replies = tokio::select! {
            incoming = socket.recv() => match incoming {
                Some(Ok(Message::Text(text))) => session.on_text(text.as_str()),
                Some(Ok(Message::Binary(_))) => {
                    vec![Message::text(ServerMessage::protocol_error(&ProtocolError::binary_not_expected()).to_json())]
                }
                Some(Ok(Message::Ping(_) | Message::Pong(_))) => Vec::new(),
                Some(Ok(Message::Close(_))) | Some(Err(_)) | None => break,
            },
            Some(event) = events_rx.recv() => session.on_event(event).into_iter().collect(),
        };
        for reply in replies {
            if !send(&mut socket, reply).await {
                return;
            }
        }
    }
}

/// Sends one message; false if the socket is gone or too slow.
async fn send(socket: &mut WebSocket, message: Message) -> bool {
    matches!(tokio::time::timeout(SEND_TIMEOUT, socket.send(message)).await, Ok(Ok(())))
}
