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
        crate::recording::viewer_url(address)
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
    use axum::Json;
    use axum::extract::{Query, State};
    use axum::http::{StatusCode, header};
    use axum::response::{IntoResponse, Response};
    use hddas_core::{RunResult, RunSpec, SimError, simulate};
    use serde_json::{Value, json};

    use super::specs_from_pairs;
    use crate::api_error::ApiError;
    use crate::recording::{self, RecordingError, RunToRecord};
    use crate::run_slots::{CancelFlag, CancelObserver, run_in_slot};
    use crate::state::AppState;

    /// Why a Rerun request failed: the run's own errors, or the recording's.
    pub enum RerunApiError {
        Run(ApiError),
        /// The server was started without `--rerun-viewer`: 404.
        NoViewer,
        /// Writing or sending the recording failed: 502 for an unreachable viewer, else 500.
        Recording(RecordingError),
    }

    macro_rules! from_run_error {
        ($($t:ty),+) => { $(impl From<$t> for RerunApiError {
            fn from(e: $t) -> Self {
                Self::Run(e.into())
            }
        })+ };
    }
    from_run_error!(hddas_core::SpecError, SimError, crate::run_slots::JobPanicked);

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

    fn run_all(specs: &[RunSpec], cancel: &CancelFlag) -> Result<Vec<RunResult>, SimError> {
        specs.iter().map(|s| simulate(s, &mut CancelObserver(cancel.clone()))).collect()
    }

    fn labelled(results: &[RunResult]) -> Vec<RunToRecord<'_>> {
        match results {
            [a, b] => vec![RunToRecord::labelled(a, "A"), RunToRecord::labelled(b, "B")],
            _ => results.iter().map(RunToRecord::new).collect(),
        }
    }

    /// Runs the spec(s) in one slot, then hands the results to `record` on the same thread
    /// (writing a recording is CPU work too, and must not block the async runtime).
    async fn run_and_record<T, F>(state: &AppState, pairs: &[(String, String)], record: F) -> Result<T, RerunApiError>
    where
        T: Send + 'static,
        F: FnOnce(&[RunToRecord<'_>]) -> Result<T, RecordingError> + Send + 'static,
    {
        let (a, b) = specs_from_pairs(pairs)?;
        let specs: Vec<RunSpec> = std::iter::once(a).chain(b).collect();
        run_in_slot(&state.run_slots, move |cancel| {
            let results = run_all(&specs, &cancel).map_err(RerunApiError::from)?;
            record(&labelled(&results)).map_err(RerunApiError::Recording)
        })
        .await?
    }

    /// `GET /api/run.rrd?<query A>[&vs=<query B>]`: the recording as an `.rrd` download.
    pub async fn run_rrd(
        State(state): State<AppState>,
        Query(pairs): Query<Vec<(String, String)>>,
    ) -> Result<Response, RerunApiError> {
        let (bytes, filename) =
            run_and_record(&state, &pairs, |runs| Ok((recording::rrd_bytes(runs)?, recording::rrd_filename(runs))))
                .await?;
        Ok((
            [
                (header::CONTENT_TYPE, "application/octet-stream".to_string()),
                (header::CONTENT_DISPOSITION, format!("attachment; filename=\"{filename}\"")),
            ],
            bytes,
        )
            .into_response())
    }

    /// `POST /api/rerun/send?<query A>[&vs=<query B>]`: streams the recording to the viewer
    /// given with `--rerun-viewer`; answers `{"sent": true, "viewer", "recording"}`.
    pub async fn send_to_viewer(
        State(state): State<AppState>,
        Query(pairs): Query<Vec<(String, String)>>,
    ) -> Result<Json<Value>, RerunApiError> {
        let Some(url) = state.rerun_viewer.clone() else {
            return Err(RerunApiError::NoViewer);
        };
        let target = url.clone();
        let name = run_and_record(&state, &pairs, move |runs| {
            recording::send_to_viewer(runs, &target)?;
            Ok(recording::recording_name(runs))
        })
        .await?;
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
