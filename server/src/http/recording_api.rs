//! The Rerun endpoints: `GET /api/run.rrd` (download a recording) and, when the server was
//! started with `--rerun-viewer`, `POST /api/rerun/send` (stream it to that viewer).
//!
//! Both endpoints take a run's share query, optionally followed by `vs=<percent-encoded
//! share query of run B>` for an A/B pair, recorded under `/a` and `/b` in one recording.
//! Which of them exist is told to the page by `hello.rerun` ([`crate::ws::messages::RerunCapabilities`]).

use hddas_core::{RunSpec, SpecError};

/// Query parameter that carries run B of an A/B pair.
pub const VS_PARAM: &str = "vs";

/// The gRPC URL a viewer address stands for (the address itself without the feature).
pub fn viewer_display(address: &str) -> String {
    #[cfg(feature = "rerun")]
    {
        crate::payload::recording::viewer_url(address)
    }
    #[cfg(not(feature = "rerun"))]
    {
        address.to_string()
    }
}

/// The spec of run A and, if `vs` is present, of run B, from the request's query pairs; each
/// is read as a share link (its own `v`, see [`RunSpec::from_link_pairs`]). A refused field of
/// run B is reported as `vs.<field>`.
pub fn specs_from_pairs(pairs: &[(String, String)]) -> Result<(RunSpec, Option<RunSpec>), SpecError> {
    let a =
        RunSpec::from_link_pairs(pairs.iter().filter(|(k, _)| k != VS_PARAM).map(|(k, v)| (k.as_str(), v.as_str())))?;
    let b = match pairs.iter().rev().find(|(k, _)| k == VS_PARAM) {
        None => None,
        Some((_, query)) => {
            let inner: Vec<(String, String)> = form_urlencoded::parse(query.as_bytes()).into_owned().collect();
            let spec = RunSpec::from_link_pairs(inner.iter().map(|(k, v)| (k.as_str(), v.as_str())))
                .map_err(|e| SpecError { field: format!("{VS_PARAM}.{}", e.field), ..e })?;
            Some(spec)
        }
    };
    Ok((a, b))
}

#[cfg(feature = "rerun")]
pub use handlers::{run_rrd, send_to_viewer};

#[cfg(feature = "rerun")]
mod handlers {
    use std::ops::ControlFlow;

    use axum::extract::{Query, State};
    use axum::http::{HeaderValue, StatusCode, header};
    use axum::response::{IntoResponse, Response};
    use axum::{Extension, Json};
    use hddas_core::run_spec::RunCost;
    use hddas_core::{RunObserver, RunResult, RunSpec, SignalChunk, SimError, simulate};
    use serde_json::{Value, json};
    use tokio::time::Instant;

    use super::specs_from_pairs;
    use crate::api_error::ApiError;
    use crate::http::connections::Connection;
    use crate::http::downloads::{MaybeGzip, body_channel};
    use crate::limits::run_slots::{Admission, CancelFlag, run_in_slot};
    use crate::payload::recording::{self, RecordingError, RunToRecord};
    use crate::state::AppState;

    /// Why a Rerun request failed: the run's own errors, or the recording's.
    #[derive(Debug, thiserror::Error)]
    pub enum RerunApiError {
        #[error(transparent)]
        Run(ApiError),
        /// The server was started without `--rerun-viewer`: 404.
        #[error("this server was started without --rerun-viewer ADDR")]
        NoViewer,
        /// Writing or sending the recording failed: 502 for an unreachable viewer, else 500.
        #[error(transparent)]
        Recording(RecordingError),
    }

    macro_rules! from_run_error {
        ($($t:ty),+) => { $(impl From<$t> for RerunApiError {
            fn from(e: $t) -> Self {
                Self::Run(e.into())
            }
        })+ };
    }
    from_run_error!(
        hddas_core::SpecError,
        SimError,
        crate::limits::run_slots::JobPanicked,
        hddas_core::run_spec::BudgetError,
        crate::limits::run_slots::RunRefused
    );

    impl From<ApiError> for RerunApiError {
        fn from(e: ApiError) -> Self {
            Self::Run(e)
        }
    }

    impl IntoResponse for RerunApiError {
        fn into_response(self) -> Response {
            let (status, body) = match self {
                Self::Run(e) => return e.into_response(),
                Self::NoViewer => (
                    StatusCode::NOT_FOUND,
                    json!({ "kind": "rerun-unavailable",
                            "message": "this server was started without --rerun-viewer ADDR" }),
                ),
                Self::Recording(e @ RecordingError::Viewer { .. }) => {
                    (StatusCode::BAD_GATEWAY, json!({ "kind": "rerun-viewer", "message": e.to_string() }))
                }
                Self::Recording(e) => {
                    (StatusCode::INTERNAL_SERVER_ERROR, json!({ "kind": "rerun", "message": e.to_string() }))
                }
            };
            (status, Json(json!({ "error": body }))).into_response()
        }
    }

    /// Checks the request's runs together against the budget (their compute and samples add
    /// up) and admits them, as one run of the client's share.
    fn admit(state: &AppState, specs: &[RunSpec], connection: Option<&Connection>) -> Result<Admission, RerunApiError> {
        let cost = specs.iter().map(RunSpec::cost).reduce(RunCost::plus).expect("a request has run A");
        let costliest = specs.iter().max_by_key(|s| s.cost().compute_steps()).expect("a request has run A");
        state.limits.budget().check_cost(&cost, costliest)?;
        let bytes = specs.iter().map(crate::limits::memory_budget::run_bytes).sum();
        Ok(state.run_slots.admit(connection.map(Connection::client), bytes)?)
    }

    /// Stops a run when cancelled or past the deadline.
    struct DeadlineObserver<'a> {
        cancel: &'a CancelFlag,
        deadline: Instant,
        timed_out: bool,
    }

    impl RunObserver for DeadlineObserver<'_> {
        fn on_chunk(&mut self, _chunk: &SignalChunk, _fraction_done: f64) -> ControlFlow<()> {
            self.timed_out = Instant::now() >= self.deadline;
            if self.timed_out || self.cancel.is_cancelled() {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        }
    }

    fn run_all(
        specs: &[RunSpec],
        cancel: &CancelFlag,
        deadline: (Instant, f64),
    ) -> Result<Vec<RunResult>, RerunApiError> {
        specs
            .iter()
            .map(|s| {
                let mut observer = DeadlineObserver { cancel, deadline: deadline.0, timed_out: false };
                simulate(s, &mut observer).map_err(|e| -> RerunApiError {
                    match e {
                        SimError::Cancelled { .. } if observer.timed_out => {
                            ApiError::Deadline { seconds: deadline.1 }.into()
                        }
                        other => other.into(),
                    }
                })
            })
            .collect()
    }

    fn labelled(results: &[RunResult]) -> Vec<RunToRecord<'_>> {
        match results {
            [a, b] => vec![RunToRecord::labelled(a, "A"), RunToRecord::labelled(b, "B")],
            _ => results.iter().map(RunToRecord::new).collect(),
        }
    }

    /// The specs of the request: run A and, with `vs`, run B.
    fn request_specs(pairs: &[(String, String)]) -> Result<Vec<RunSpec>, RerunApiError> {
        let (a, b) = specs_from_pairs(pairs)?;
        Ok(std::iter::once(a).chain(b).collect())
    }

    /// `GET /api/run.rrd?<query A>[&vs=<query B>]`: the recording as an `.rrd` download,
    /// streamed as it is encoded on the run's thread (see [`recording::stream_rrd`] and
    /// [`crate::http::downloads`]).
    pub async fn run_rrd(
        State(state): State<AppState>,
        connection: Option<Extension<Connection>>,
        Query(pairs): Query<Vec<(String, String)>>,
    ) -> Result<Response, RerunApiError> {
        let specs = request_specs(&pairs)?;
        let admission = admit(&state, &specs, connection.as_deref())?;
        let filename = recording::rrd_filename_of_specs(&specs.iter().collect::<Vec<_>>());
        let seconds = state.limits.run_deadline_s;
        let deadline = Instant::now() + state.limits.run_deadline();
        let (writer, reader) = body_channel(deadline, state.limits.stall_timeout());
        let reader_gone = writer.reader_gone();
        crate::http::api::spawn_producer(&state, admission, reader_gone, move |cancel| {
            let mut out = MaybeGzip::new(writer, false);
            let results = match run_all(&specs, &cancel, (deadline, seconds)) {
                Ok(results) => results,
                Err(e) => return out.fail(e),
            };
            match recording::stream_rrd(&labelled(&results), &mut out) {
                Ok(()) => {
                    let _ = out.finish();
                }
                Err(e) => out.fail(RerunApiError::Recording(e)),
            }
        });
        let disposition = HeaderValue::from_str(&format!("attachment; filename=\"{filename}\""))
            .unwrap_or_else(|_| HeaderValue::from_static("attachment"));
        let headers = vec![
            (header::CONTENT_TYPE, HeaderValue::from_static("application/octet-stream")),
            (header::CONTENT_DISPOSITION, disposition),
        ];
        Ok(reader.into_response(headers, false, connection.map(|c| c.0), seconds).await)
    }

    /// `POST /api/rerun/send?<query A>[&vs=<query B>]`: streams the recording to the viewer
    /// given with `--rerun-viewer`; answers `{"sent": true, "viewer", "recording"}`. The
    /// viewer is reached before the run takes a slot (waiting on an unreachable viewer holds
    /// none); the request counts in its client's share meanwhile.
    pub async fn send_to_viewer(
        State(state): State<AppState>,
        connection: Option<Extension<Connection>>,
        Query(pairs): Query<Vec<(String, String)>>,
    ) -> Result<Json<Value>, RerunApiError> {
        let Some(url) = state.rerun_viewer.clone() else {
            return Err(RerunApiError::NoViewer);
        };
        let specs = request_specs(&pairs)?;
        let admission = admit(&state, &specs, connection.as_deref())?;
        let seconds = state.limits.run_deadline_s;
        let deadline = Instant::now() + state.limits.run_deadline();
        let address = url.clone();
        let viewer = tokio::task::spawn_blocking(move || recording::connect_viewer(&address))
            .await
            .map_err(|_| ApiError::Internal(crate::limits::run_slots::JobPanicked))?
            .map_err(RerunApiError::Recording)?;
        let job = run_in_slot(&state.run_slots, admission, move |cancel| {
            let results = run_all(&specs, &cancel, (deadline, seconds))?;
            let runs = labelled(&results);
            recording::send_to_connected(&runs, viewer).map_err(RerunApiError::Recording)?;
            Ok::<_, RerunApiError>(recording::recording_name(&runs))
        });
        let name = tokio::time::timeout_at(deadline, job).await.map_err(|_| ApiError::Deadline { seconds })???;
        Ok(Json(json!({ "sent": true, "viewer": recording::viewer_url(&url), "recording": name })))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pairs(q: &str) -> Vec<(String, String)> {
        form_urlencoded::parse(q.as_bytes()).into_owned().collect()
    }

    #[test]
    fn vs_names_run_b() {
        let (a, b) = specs_from_pairs(&pairs("seed=7&vs=damping_ns_per_m%3D3600%26seed%3D9")).unwrap();
        assert_eq!(a.seed, 7);
        let b = b.unwrap();
        assert_eq!((b.seed, b.damping_ns_per_m), (9, 3600.0));
        let (_, none) = specs_from_pairs(&pairs("seed=7")).unwrap();
        assert!(none.is_none());
    }

    #[test]
    fn refused_field_of_b_is_prefixed() {
        let err = specs_from_pairs(&pairs("vs=damping_ns_per_m%3D-1")).unwrap_err();
        assert_eq!(err.field, "vs.damping_ns_per_m");
    }
}
