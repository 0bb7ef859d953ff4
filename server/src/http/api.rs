//! The JSON and CSV endpoints under `/api`.

use std::ops::ControlFlow;

use axum::extract::State;
use axum::http::{HeaderMap, HeaderValue, header};
use axum::response::Response;
use axum::{Extension, Json};
use hddas_core::solver::simulate_with;
use hddas_core::{Preset, RunObserver, RunSpec, SignalChunk};
use serde::Serialize;
use serde_json::Value;
use tokio::time::Instant;

use crate::api_error::ApiError;
use crate::http::connections::Connection;
use crate::http::downloads::{MaybeGzip, accepts_gzip, body_channel, csv_header, csv_rows};
use crate::limits::run_slots::{Admission, CancelObserver, RunContext, run_in_slot, sim_options};
use crate::payload::report::RunReport;
use crate::payload::share_query::share_query;
use crate::payload::spec_query::SpecQuery;
use crate::state::AppState;

/// `GET /api/schema`: the JSON Schema (draft 2020-12) of the run spec, derived from the
/// fields' declarations: ranges as `minimum`/`maximum`, choices as `oneOf`/`enum`, defaults,
/// doc comments as `description`, and the extension keywords `x-unit`, `x-label`,
/// `x-control`, `x-suggestions` and (at the top) `x-version`.
pub async fn schema() -> Json<&'static Value> {
    Json(hddas_core::run_spec::field_table::json_schema())
}

/// One entry of `GET /api/presets`.
#[derive(Debug, Serialize)]
pub struct PresetEntry {
    pub name: &'static str,
    pub description: &'static str,
    /// Share query of the preset's spec (`/?<query>` opens it).
    pub query: String,
    pub spec: RunSpec,
}

impl PresetEntry {
    pub fn new(preset: Preset) -> Self {
        let spec = preset.spec();
        Self { name: preset.name(), description: preset.description(), query: share_query(&spec), spec }
    }
}

/// `GET /api/presets`: the paper's named cases.
pub async fn presets() -> Json<Vec<PresetEntry>> {
    Json(Preset::ALL.into_iter().map(PresetEntry::new).collect())
}

/// Checks `spec` against the server's budget and admits its run for `connection`'s client,
/// holding the run's memory ([`AppState::admit_run`]).
pub fn admit(state: &AppState, spec: &RunSpec, connection: Option<&Connection>) -> Result<Admission, ApiError> {
    state.admit_run(spec, connection.map(Connection::client), 0)
}

/// `GET /api/run?<pairs>`: runs the spec and answers its [`RunReport`] (built in the run's
/// slot). Answers 503 `deadline` if the run has not finished within the run deadline; a client
/// that goes away cancels it.
pub async fn run(
    State(state): State<AppState>,
    connection: Option<Extension<Connection>>,
    SpecQuery(spec): SpecQuery,
) -> Result<Json<RunReport>, ApiError> {
    let admission = admit(&state, &spec, connection.as_deref())?;
    let seconds = state.limits.run_deadline_s;
    let job = run_in_slot(&state.run_slots, admission, move |cancel| {
        simulate_with(&spec, sim_options(&spec), &mut CancelObserver(cancel)).map(|result| RunReport::new(&result))
    });
    let report = tokio::time::timeout(state.limits.run_deadline(), job)
        .await
        .map_err(|_| ApiError::Deadline { seconds })???;
    Ok(Json(report))
}

/// `GET /api/run.csv?<pairs>`: runs the spec and streams its time histories as CSV, one
/// column per signal (names with units), one row per recorded sample, written (and
/// gzip-compressed, when accepted) on the run's thread as the run goes (see [`crate::http::downloads`]).
pub async fn run_csv(
    State(state): State<AppState>,
    connection: Option<Extension<Connection>>,
    headers: HeaderMap,
    SpecQuery(spec): SpecQuery,
) -> Result<Response, ApiError> {
    // The download keeps no histories (each chunk is written as it comes): it holds a chunk,
    // the body's pieces in flight and the run's own state.
    let held = crate::limits::memory_budget::RUN_OVERHEAD_BYTES
        + (crate::http::downloads::PIECES_IN_FLIGHT * crate::http::downloads::PIECE_BYTES) as u64;
    let admission = state.admit_holding(&spec, connection.as_deref().map(Connection::client), held)?;
    let gzip = accepts_gzip(&headers);
    let deadline = Instant::now() + state.limits.run_deadline();
    let (writer, reader) = body_channel(deadline, state.limits.stall_timeout());
    let seconds = state.limits.run_deadline_s;
    let reader_gone = writer.reader_gone();
    spawn_producer(&state, admission, reader_gone, move |cancel| {
        let mut writer = writer;
        writer.lend_slot_while_waiting(cancel.turn().clone(), cancel.flag().clone());
        write_csv(&spec, &cancel, (deadline, seconds), MaybeGzip::new(writer, gzip))
    });
    let headers = vec![
        (header::CONTENT_TYPE, HeaderValue::from_static("text/csv; charset=utf-8")),
        (header::CONTENT_DISPOSITION, HeaderValue::from_static("attachment; filename=\"hddas-run.csv\"")),
    ];
    Ok(reader.into_response(headers, gzip, connection.map(|c| c.0), state.limits.run_deadline_s).await)
}

/// Runs `job` in a slot on its own task, so that it outlives the handler that answers with its
/// body; it leaves the queue (or is cancelled) as soon as the body's reader is gone.
/// (`reader_gone` is the body writer's [`crate::http::downloads::BodyWriter::reader_gone`].)
pub fn spawn_producer<F>(
    state: &AppState,
    admission: Admission,
    reader_gone: impl Future<Output = ()> + Send + 'static,
    job: F,
) where
    F: FnOnce(RunContext) + Send + 'static,
{
    let slots = state.run_slots.clone();
    tokio::spawn(async move {
        tokio::select! {
            _ = run_in_slot(&slots, admission, job) => {}
            () = reader_gone => {}
        }
    });
}

/// The CSV job, on the run's thread: header, rows as the chunks come, the end; a run error
/// before the first bytes becomes the error response, after them a cut-off body.
fn write_csv(spec: &RunSpec, cancel: &RunContext, deadline: (Instant, f64), mut out: MaybeGzip) {
    if csv_header(spec, &mut out).is_err() {
        return;
    }
    let mut observer = CsvObserver { out: &mut out, cancel, deadline, stopped: None };
    let options = hddas_core::solver::SimOptions { keep_histories: false, ..sim_options(spec) };
    let outcome = simulate_with(spec, options, &mut observer);
    let stopped = observer.stopped;
    tracing::trace!(ok = outcome.is_ok(), stopped = stopped.is_some(), "csv run ended");
    match (outcome, stopped) {
        (Ok(_), _) => {
            let _ = out.finish();
        }
        (Err(_), Some(why)) => out.fail(why),
        (Err(err), None) => out.fail(ApiError::from(err)),
    }
}

/// Writes each chunk's rows and gives its slot up in turn; stops the run when cancelled, past
/// the deadline or when the client stopped reading.
struct CsvObserver<'a> {
    out: &'a mut MaybeGzip,
    cancel: &'a RunContext,
    /// The deadline and its length in seconds (for the error).
    deadline: (Instant, f64),
    /// Why the observer stopped the run, if it did for a reason of its own.
    stopped: Option<ApiError>,
}

impl RunObserver for CsvObserver<'_> {
    fn on_chunk(&mut self, chunk: &SignalChunk, _fraction_done: f64) -> ControlFlow<()> {
        if self.cancel.is_cancelled() {
            return ControlFlow::Break(());
        }
        if Instant::now() >= self.deadline.0 || csv_rows(chunk, self.out).is_err() {
            self.stopped = Some(ApiError::Deadline { seconds: self.deadline.1 });
            return ControlFlow::Break(());
        }
        self.cancel.yield_if_others_wait()
    }
}
