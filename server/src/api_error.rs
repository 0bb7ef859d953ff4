//! Errors of the JSON endpoints, each with its status code and JSON body.

use axum::Json;
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use hddas_core::run_spec::BudgetError;
use hddas_core::{SimError, SpecError};
use serde_json::{Value, json};

use crate::limits::memory_budget::MemoryRefused;
use crate::limits::run_slots::{JobPanicked, RunRefused};

/// Why an HTTP request produced no result. Renders as `{"error": {...}}`.
#[derive(Debug, thiserror::Error)]
pub enum ApiError {
    /// The run spec (or query string) was refused: 400 with field, value, allowed, message.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// The spec is valid but costs more than this server's budget: 400 `over-budget` with the
    /// limit, the fields that make it costly, the cost and the budget.
    #[error(transparent)]
    Budget(#[from] BudgetError),
    /// The client has its share of runs (429 `too-many-runs`), the queue is full (503 `busy`),
    /// or the run's memory is refused (as [`ApiError::Memory`]: a run whose memory only finds
    /// the total taken waits in the queue instead).
    #[error(transparent)]
    Refused(#[from] RunRefused),
    /// Every websocket the server allows is open: 503 `too-many-sockets`.
    #[error(
        "the server has {limit} websockets open, the most it allows (hddas serve --max-sockets); try again shortly"
    )]
    TooManySockets { limit: usize },
    /// The client has its share of the websockets open: 429 `too-many-sockets` (with `per_client`).
    #[error(
        "this client has {limit} websockets open, the most one client may hold (hddas serve --max-client-sockets); \
         close one first"
    )]
    ClientSockets { limit: usize },
    /// The run did not finish within the server's whole-run deadline: 503 `deadline`.
    #[error(
        "the run did not finish within {seconds} s, the longest this server gives one request (hddas serve --run-deadline-s)"
    )]
    Deadline { seconds: f64 },
    /// A study or a contact map did not finish within the server's study deadline: 503 `deadline`.
    #[error(
        "the {what} did not finish within {seconds} s, the longest this server gives one study or contact map \
         (hddas serve --study-deadline-s); shorten it or try again when the server is less busy"
    )]
    StudyDeadline { what: &'static str, seconds: f64 },
    /// The server's memory budget refused the work: more than a client may ever hold (400
    /// `over-budget`, limit `memory`), the client's share taken (429 `memory-share`) or the whole
    /// budget taken (503 `busy`).
    #[error(transparent)]
    Memory(#[from] MemoryRefused),
    /// The run started but did not finish (contact, non-finite state): 422; cancelled by the
    /// server's shutdown: 503.
    #[error(transparent)]
    Sim(SimError),
    /// The solver panicked: 500.
    #[error(transparent)]
    Internal(#[from] JobPanicked),
}

impl From<SimError> for ApiError {
    fn from(err: SimError) -> Self {
        match err {
            SimError::Spec(spec) => Self::Spec(spec),
            other => Self::Sim(other),
        }
    }
}

impl ApiError {
    pub fn status(&self) -> StatusCode {
        match self {
            Self::Spec(_) | Self::Budget(_) => StatusCode::BAD_REQUEST,
            Self::Memory(e) | Self::Refused(RunRefused::Memory(e)) => match e {
                MemoryRefused::TooLarge { .. } => StatusCode::BAD_REQUEST,
                MemoryRefused::ClientShare { .. } => StatusCode::TOO_MANY_REQUESTS,
                MemoryRefused::Full { .. } => StatusCode::SERVICE_UNAVAILABLE,
            },
            Self::StudyDeadline { .. } => StatusCode::SERVICE_UNAVAILABLE,
            Self::Refused(RunRefused::ClientLimit { .. }) | Self::ClientSockets { .. } => StatusCode::TOO_MANY_REQUESTS,
            Self::Refused(RunRefused::QueueFull { .. }) | Self::Deadline { .. } | Self::TooManySockets { .. } => {
                StatusCode::SERVICE_UNAVAILABLE
            }
            // Only a shutting-down server cancels an HTTP run whose client is still there.
            Self::Sim(SimError::Cancelled { .. }) => StatusCode::SERVICE_UNAVAILABLE,
            Self::Sim(_) => StatusCode::UNPROCESSABLE_ENTITY,
            Self::Internal(_) => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }

    /// The body under `"error"`; always has `kind` and `message`.
    pub fn body(&self) -> Value {
        match self {
            Self::Spec(e) => spec_error_json(e),
            Self::Budget(e) => budget_error_json(e),
            Self::Refused(e) => refused_json(e),
            Self::TooManySockets { limit } => {
                json!({ "kind": "too-many-sockets", "limit": limit, "message": self.to_string() })
            }
            Self::ClientSockets { limit } => {
                json!({ "kind": "too-many-sockets", "limit": limit, "per_client": true, "message": self.to_string() })
            }
            Self::Deadline { seconds } => {
                json!({ "kind": "deadline", "seconds": seconds, "message": self.to_string() })
            }
            Self::StudyDeadline { seconds, .. } => {
                json!({ "kind": "deadline", "seconds": seconds, "message": self.to_string() })
            }
            Self::Memory(e) => memory_error_json(e),
            Self::Sim(e) => sim_error_json(e),
            Self::Internal(e) => json!({ "kind": "internal", "message": e.to_string() }),
        }
    }
}

/// A refused spec as JSON: `kind: "spec"` with `field`, `value`, `allowed` and `message`. The
/// one form both the HTTP endpoints and the websocket send.
pub fn spec_error_json(err: &SpecError) -> Value {
    sim_error_json(&SimError::Spec(err.clone()))
}

/// An over-budget spec as JSON: `kind: "over-budget"` with `limit` (`run-cost`,
/// `output-samples`, `duration`), `fields`, `cost`, `budget`, `unit` and `message`.
pub fn budget_error_json(err: &BudgetError) -> Value {
    let mut v = serde_json::to_value(err).unwrap_or_else(|_| json!({ "message": err.to_string() }));
    if let Value::Object(map) = &mut v {
        map.insert("kind".into(), "over-budget".into());
    }
    v
}

/// A memory refusal as JSON: `over-budget` (limit `memory`, `needed_mb`, `share_mb`),
/// `memory-share` (`needed_mb`, `held_mb`, `share_mb`) or `busy` (`total_mb`).
pub fn memory_error_json(err: &MemoryRefused) -> Value {
    let message = err.to_string();
    match *err {
        MemoryRefused::TooLarge { needed_mb, share_mb } => json!({
            "kind": "over-budget", "limit": "memory", "cost": needed_mb, "budget": share_mb, "unit": "MB",
            "message": message,
        }),
        MemoryRefused::ClientShare { needed_mb, held_mb, share_mb } => json!({
            "kind": "memory-share", "needed_mb": needed_mb, "held_mb": held_mb, "share_mb": share_mb, "message": message,
        }),
        MemoryRefused::Full { total_mb } => json!({ "kind": "busy", "total_mb": total_mb, "message": message }),
    }
}

/// A refused run as JSON: `kind: "too-many-runs"` with `limit`, `kind: "busy"` with `slots`
/// and `queue`, or its memory's refusal ([`memory_error_json`]).
pub fn refused_json(err: &RunRefused) -> Value {
    match err {
        RunRefused::Memory(e) => memory_error_json(e),
        RunRefused::ClientLimit { limit } => {
            json!({ "kind": "too-many-runs", "limit": limit, "message": err.to_string() })
        }
        RunRefused::QueueFull { slots, queue } => {
            json!({ "kind": "busy", "slots": slots, "queue": queue, "message": err.to_string() })
        }
    }
}

/// A [`SimError`] as JSON: its serde form (`kind` plus its fields) with a `message` added.
pub fn sim_error_json(err: &SimError) -> Value {
    let mut v = serde_json::to_value(err).unwrap_or_else(|_| json!({ "kind": "internal" }));
    if let Value::Object(map) = &mut v {
        map.entry("message").or_insert_with(|| Value::String(err.to_string()));
    }
    v
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let mut response = (self.status(), Json(json!({ "error": self.body() }))).into_response();
        if matches!(
            self,
            Self::Refused(RunRefused::ClientLimit { .. } | RunRefused::QueueFull { .. })
                | Self::Refused(RunRefused::Memory(MemoryRefused::ClientShare { .. } | MemoryRefused::Full { .. }))
                | Self::Deadline { .. }
                | Self::TooManySockets { .. }
                | Self::ClientSockets { .. }
                | Self::Memory(MemoryRefused::ClientShare { .. } | MemoryRefused::Full { .. })
        ) {
            response.headers_mut().insert(header::RETRY_AFTER, header::HeaderValue::from_static("1"));
        }
        response
    }
}
