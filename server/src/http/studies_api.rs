//! `GET /api/studies` (the studies and their parameters) and `GET /api/study` (one study, its
//! cells streamed as NDJSON lines as they finish), both from the one study definition in
//! `hddas_core::analysis::study`.
//!
//! A study is checked whole before the first line: its parameters, its base spec, every cell as a
//! spec and against the server's budget, the cell cap. Then the `plan` line, one `cell` line per
//! finished cell, and `done` (or `error`); a `queued` line whenever a cell waits for a slot and
//! each time it moves up. Each cell is admitted like any run (budget, the client's share, the
//! queue) and computes in a run slot, in as many lanes as the client's share
//! of slots, so that other clients keep the rest. The route is mounted outside the compression
//! layer (which would buffer the lines). When the client drops the response, the stream's
//! receiver is dropped: the study stops, its cell in flight is cancelled (dropping its
//! `run_in_slot` sets the run's cancel flag) and no more cells start.
//!
//! A study is bounded before it starts: its cells' compute together (`--max-study-cost`), and
//! the memory it keeps for its summary (each cell's kept part, typed, and the summary at the
//! end, [`StudyPlan::retained_bytes`]) with its cells in flight, within its client's memory
//! share; the kept part is reserved from the server's memory budget for the study's lifetime.
//! While it runs it has a deadline (`--study-deadline-s`, an `error` line of kind `deadline`),
//! and a client that takes no byte for the stall timeout while bytes wait for it is cut off
//! ([`socket_progress`](crate::http::socket_progress), measured on its TCP socket, not on the line
//! channel, which a small-lined study never fills).

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use axum::Extension;
use axum::Json;
use axum::body::Body;
use axum::extract::{Query, State};
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};
use bytes::Bytes;
use hddas_core::analysis::study::{KeptCell, StudyPlan, StudyRequest, studies_json};
use hddas_core::{RunSpec, SimError, SpecError};
use serde_json::{Value, json};
use tokio::sync::mpsc;

use crate::api_error::ApiError;
use crate::http::api::admit;
use crate::http::connections::Connection;
use crate::http::socket_progress::{SocketProgress, stalled};
use crate::limits::memory_budget::{Reservation, run_bytes};
use crate::limits::run_slots::{CancelObserver, run_in_slot_telling};
use crate::payload::share_query::{percent_encode, share_query};
use crate::state::AppState;

/// Lines that may wait between the study and the socket (a client that reads slowly slows its
/// study down; one that reads nothing for the stall timeout is cut off).
pub const LINES_IN_FLIGHT: usize = 8;

/// `GET /api/studies`: every study with its title, figure, description and parameters.
pub async fn studies() -> Json<Value> {
    Json(studies_json())
}

/// The canonical query of a plan: `study`, its parameters (lists comma-separated), then the base
/// spec's share pairs with its version.
pub fn study_query(plan: &StudyPlan) -> String {
    let params = plan.param_pairs().into_iter().map(|(k, v)| {
        format!("{}={}", percent_encode(&k), v.split(',').map(percent_encode).collect::<Vec<_>>().join(","))
    });
    params.chain(std::iter::once(share_query(&plan.base))).collect::<Vec<_>>().join("&")
}

/// Reads and checks a study query: the request, the base spec from the remaining pairs, the plan.
pub fn plan_of_pairs(pairs: &[(String, String)]) -> Result<StudyPlan, ApiError> {
    let refs: Vec<(&str, &str)> = pairs.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
    let (request, rest) = StudyRequest::from_pairs(&refs)?;
    let spec = RunSpec::from_link_pairs(rest)?;
    Ok(request.plan(&spec)?)
}

/// The `plan` line's object.
pub fn plan_line(plan: &StudyPlan) -> Value {
    let mut line = json!({
        "type": "plan",
        "study": plan.study.name(),
        "params": plan.params.to_json(),
        "spec": plan.base,
        "query": study_query(plan),
        "cells": plan.cells.len(),
    });
    if let Value::Object(map) = &mut line {
        map.extend(plan.static_data());
    }
    line
}

fn ndjson(value: &Value) -> Bytes {
    let mut text = serde_json::to_string(value).expect("a line serialises");
    text.push('\n');
    Bytes::from(text)
}

/// `GET /api/study?study=NAME&<params>&<pairs>`: see `docs/protocol.md`.
pub async fn study(
    State(state): State<AppState>,
    connection: Option<Extension<Connection>>,
    query: Result<Query<Vec<(String, String)>>, axum::extract::rejection::QueryRejection>,
) -> Result<Response, ApiError> {
    let Query(pairs) = query.map_err(|e| SpecError::invalid("(query)", "", "name=value pairs", e.body_text()))?;
    let plan = plan_of_pairs(&pairs)?;
    let budget = state.limits.budget();
    for cell in &plan.cells {
        budget.check(cell)?;
    }
    let connection = connection.map(|Extension(c)| c);
    let kept = reserve_memory(&state, connection.as_ref(), &plan)?;
    plan.check_cost(state.limits.max_study_cost)?;
    // Taken while this request is served, when the connection's socket is surely open.
    let progress = connection.as_ref().and_then(SocketProgress::of);
    let (tx, rx) = mpsc::channel::<Bytes>(LINES_IN_FLIGHT);
    tx.try_send(ndjson(&plan_line(&plan))).expect("the channel starts empty");
    tokio::spawn(async move {
        drive(state, connection, Arc::new(plan), tx, progress).await;
        // The study's memory goes back to the budget; the server's trimmer hands the freed
        // pages back to the system (`memory_budget::spawn_trimmer`).
        drop(kept);
    });
    let stream = futures_util::stream::unfold(rx, |mut rx| async move {
        rx.recv().await.map(|line| (Ok::<_, std::convert::Infallible>(line), rx))
    });
    let mut response = Body::from_stream(stream).into_response();
    let h = response.headers_mut();
    h.insert(header::CONTENT_TYPE, HeaderValue::from_static("application/x-ndjson"));
    h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    Ok(response)
}

/// Refuses a study whose kept results and cells in flight would pass its client's memory share
/// (`over-budget`, limit `study-memory`, naming the fields that make it large), and reserves its
/// kept results for its lifetime (each cell's run reserves its own memory when admitted).
#[allow(clippy::result_large_err)] // the handlers' own error, as every handler returns it
fn reserve_memory(
    state: &AppState,
    connection: Option<&Connection>,
    plan: &StudyPlan,
) -> Result<Reservation, ApiError> {
    let lanes = state.limits.client_slots().min(plan.cells.len()).max(1) as u64;
    let running = lanes.saturating_mul(plan.cells.iter().map(run_bytes).max().unwrap_or(0));
    let kept = plan.retained_bytes();
    let share = state.memory.share();
    if kept.saturating_add(running) > share {
        return Err(plan.memory_refusal(kept.saturating_add(running), running, share).into());
    }
    let client = connection.map(Connection::client);
    Ok(state.memory.try_reserve(client, kept)?)
}

/// Why a study stopped before its end.
enum Stop {
    /// The client went away or stopped reading: nothing more is sent.
    Gone,
    /// The study failed: an `error` line is sent.
    Failed(ApiError),
}

impl From<ApiError> for Stop {
    fn from(e: ApiError) -> Self {
        Self::Failed(e)
    }
}

/// Runs the study's cells, sending each line; then `done` or `error`. Returns as soon as the
/// client is gone (dropping the lanes cancels their cells).
async fn drive(
    state: AppState,
    connection: Option<Connection>,
    plan: Arc<StudyPlan>,
    tx: mpsc::Sender<Bytes>,
    progress: Option<SocketProgress>,
) {
    let started = Instant::now();
    let stall = state.limits.stall_timeout();
    let send = {
        let tx = tx.clone();
        move |line: Bytes| {
            let tx = tx.clone();
            async move {
                match tokio::time::timeout(stall, tx.send(line)).await {
                    Ok(Ok(())) => Ok(()),
                    _ => Err(Stop::Gone),
                }
            }
        }
    };
    let seconds = state.limits.study_deadline_s;
    let work =
        tokio::time::timeout(state.limits.study_deadline(), run_cells(&state, connection.as_ref(), &plan, &send));
    let stalled = stalled(progress, stall);
    let outcome = tokio::select! {
        () = tx.closed() => Err(Stop::Gone),
        () = stalled => Err(Stop::Gone),
        outcome = work => outcome.unwrap_or(Err(Stop::Failed(ApiError::StudyDeadline { what: "study", seconds }))),
    };
    let last = match outcome {
        Ok(cells) => match plan.summary_of_kept(cells) {
            Ok(summary) => {
                json!({ "type": "done", "wall_time_s": started.elapsed().as_secs_f64(), "summary": summary })
            }
            Err(message) => json!({ "type": "error", "error": { "kind": "internal", "message": message } }),
        },
        Err(Stop::Failed(e)) => json!({ "type": "error", "error": e.body() }),
        Err(Stop::Gone) => {
            tracing::debug!(study = plan.study.name(), "study client gone; study stopped");
            if let Some(c) = &connection {
                // A client that stopped reading: hyper, blocked writing to it, would not notice.
                c.abort();
            }
            return;
        }
    };
    tracing::debug!(
        study = plan.study.name(),
        cells = plan.cells.len(),
        wall_time_s = started.elapsed().as_secs_f64(),
        "study"
    );
    let last = ndjson(&last);
    if send(last).await.is_err()
        && let Some(c) = &connection
    {
        c.abort();
    }
}

/// Every cell in lanes; each finished cell's line is sent at once, and only its kept part is
/// held. Kept parts in grid order.
async fn run_cells<F, Fut>(
    state: &AppState,
    connection: Option<&Connection>,
    plan: &Arc<StudyPlan>,
    send: &F,
) -> Result<Vec<KeptCell>, Stop>
where
    F: Fn(Bytes) -> Fut,
    Fut: Future<Output = Result<(), Stop>>,
{
    let total = plan.cells.len();
    let lanes = state.limits.client_slots().min(total).max(1);
    let next = AtomicUsize::new(0);
    // Cells finished so far; held while a line is sent, so `done` counts up line by line.
    let done = tokio::sync::Mutex::new(0usize);
    let lane = || async {
        let mut out: Vec<(usize, KeptCell)> = Vec::new();
        loop {
            let k = next.fetch_add(1, Ordering::Relaxed);
            if k >= total {
                break;
            }
            let admission = admit(state, &plan.cells[k], connection)?;
            let cell_plan = plan.clone();
            // The cell's place while it waits for a slot, told as the websocket tells a run's.
            let (places, mut placed) = mpsc::unbounded_channel::<usize>();
            let job = run_in_slot_telling(
                &state.run_slots,
                admission,
                move |position| {
                    let _ = places.send(position);
                },
                move |cancel| cell_plan.run_cell_kept(k, &mut CancelObserver(cancel)),
            );
            let mut job = std::pin::pin!(job);
            let cell = loop {
                tokio::select! {
                    biased;
                    Some(position) = placed.recv() => {
                        send(ndjson(&json!({ "type": "queued", "index": k, "position": position }))).await?;
                    }
                    cell = &mut job => break cell.map_err(ApiError::from)?,
                }
            };
            if let Some(time_s) = cell.cancelled_at_s {
                // Only the server's shutdown cancels a cell whose client is still there.
                return Err(Stop::Failed(ApiError::Sim(SimError::Cancelled { time_s })));
            }
            let mut finished = done.lock().await;
            *finished += 1;
            send(cell_line(k, *finished, total, &cell.json)).await?;
            drop(finished);
            out.push((k, cell.kept));
        }
        Ok::<_, Stop>(out)
    };
    let results = futures_util::future::try_join_all((0..lanes).map(|_| lane())).await?;
    let mut cells: Vec<(usize, KeptCell)> = results.into_iter().flatten().collect();
    cells.sort_by_key(|(k, _)| *k);
    Ok(cells.into_iter().map(|(_, v)| v).collect())
}

/// A `cell` line: `type`, `index`, `done`, `cells`, then the cell's own fields, written from
/// the cell's JSON text (the same text a merged `Value` would give, without building one).
fn cell_line(index: usize, done: usize, cells: usize, cell_json: &str) -> Bytes {
    let fields = cell_json.strip_prefix('{').unwrap_or(cell_json);
    let sep = if fields.starts_with('}') { "" } else { "," };
    Bytes::from(format!("{{\"type\":\"cell\",\"index\":{index},\"done\":{done},\"cells\":{cells}{sep}{fields}\n"))
}
