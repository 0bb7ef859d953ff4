//! `GET /ws`: the websocket over which the page runs specs and receives them streamed.

pub mod chunk_frame;
pub mod frame_queue;
pub mod messages;
pub mod run_job;
pub mod session;

use axum::Extension;
use axum::extract::State;
use axum::extract::ws::WebSocketUpgrade;
use axum::response::{IntoResponse, Response};

use crate::api_error::ApiError;
use crate::http::connections::Connection;
use crate::state::AppState;

/// Largest client message the protocol accepts (bytes); longer ones get a protocol error.
pub const MAX_CLIENT_MESSAGE_BYTES: usize = hddas_core::run_spec::MAX_SPEC_BYTES;

/// Messages longer than this are not even buffered: the connection is closed. Kept well
/// above [`MAX_CLIENT_MESSAGE_BYTES`] so that a slightly oversized message is answered with
/// an error rather than a closed socket.
pub const MAX_BUFFERED_MESSAGE_BYTES: usize = 1 << 20;

/// Upgrades the connection and runs a [`session::Session`] on it, tracked in
/// `state.sessions` so that shutdown can wait for it to close. Over `limits.max_sockets` open
/// sockets the upgrade is answered 503 `too-many-sockets`, over its client's share
/// (`limits.client_sockets()`) 429 `too-many-sockets` with `per_client`. The socket keeps its connection
/// counted under the connection caps while it lives.
pub async fn upgrade(
    ws: WebSocketUpgrade,
    State(state): State<AppState>,
    connection: Option<Extension<Connection>>,
) -> Response {
    let Ok(socket_permit) = state.sockets.clone().try_acquire_owned() else {
        return ApiError::TooManySockets { limit: state.limits.max_sockets }.into_response();
    };
    let client = connection.as_ref().map(|c| c.client());
    let own = match client.map(|c| state.client_sockets.try_take(c)) {
        Some(None) => return ApiError::ClientSockets { limit: state.client_sockets.limit() }.into_response(),
        Some(Some(own)) => Some(own),
        None => None,
    };
    let held = connection.map(|c| c.hold());
    let sessions = state.sessions.clone();
    ws.max_message_size(MAX_BUFFERED_MESSAGE_BYTES).max_frame_size(MAX_BUFFERED_MESSAGE_BYTES).on_upgrade(
        move |socket| {
            sessions.track_future(async move {
                session::run_session(socket, state, client).await;
                drop((socket_permit, own, held));
            })
        },
    )
}
