//! `GET /ws`: the websocket over which the page runs specs and receives them streamed.

pub mod chunk_frame;
pub mod messages;
pub mod run_job;
pub mod session;

use axum::extract::State;
use axum::extract::ws::WebSocketUpgrade;
use axum::response::Response;

use crate::state::AppState;

/// Largest client message the protocol accepts (bytes); longer ones get a protocol error.
pub const MAX_CLIENT_MESSAGE_BYTES: usize = hddas_core::spec::MAX_SPEC_BYTES;

/// Messages longer than this are not even buffered: the connection is closed. Kept well
/// above [`MAX_CLIENT_MESSAGE_BYTES`] so that a slightly oversized message is answered with
/// an error rather than a closed socket.
pub const MAX_BUFFERED_MESSAGE_BYTES: usize = 1 << 20;

/// Upgrades the connection and runs a [`session::Session`] on it, tracked in
/// `state.sessions` so that shutdown can wait for it to close.
pub async fn upgrade(ws: WebSocketUpgrade, State(state): State<AppState>) -> Response {
    let sessions = state.sessions.clone();
    ws.max_message_size(MAX_BUFFERED_MESSAGE_BYTES)
        .max_frame_size(MAX_BUFFERED_MESSAGE_BYTES)
        .on_upgrade(move |socket| sessions.track_future(session::run_session(socket, state)))
}
