//! Errors of the JSON endpoints, each with its status code and JSON body.

use axum::Json;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use hddas_core::{SimError, SpecError};
use serde_json::{Value, json};

use crate::run_slots::JobPanicked;

/// Why an HTTP request produced no result. Renders as `{"error": {...}}`.
#[derive(Debug, thiserror::Error)]
pub enum ApiError {
    /// The run spec (or query string) was refused: 400 with field, value, allowed, message.
    #[error(transparent)]
    Spec(#[from] SpecError),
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
    fn status(&self) -> StatusCode {
        match self {
            Self::Spec(_) => StatusCode::BAD_REQUEST,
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
        (self.status(), Json(json!({ "error": self.body() }))).into_response()
    }
}
