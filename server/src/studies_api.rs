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
use hddas_core::analysis::study::{StudyPlan, StudyRequest, studies_json};
use hddas_core::{RunSpec, SimError, SpecError};
use serde_json::{Value, json};
use tokio::sync::mpsc;

use crate::api::admit;
use crate::api_error::ApiError;
use crate::connections::Connection;
use crate::run_slots::{CancelObserver, run_in_slot_telling};
use crate::share_query::{percent_encode, share_query};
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
    let (tx, rx) = mpsc::channel::<Bytes>(LINES_IN_FLIGHT);
    tx.try_send(ndjson(&plan_line(&plan))).expect("the channel starts empty");
    let connection = connection.map(|Extension(c)| c);
    tokio::spawn(drive(state, connection, Arc::new(plan), tx));
    let stream = futures_util::stream::unfold(rx, |mut rx| async move {
        rx.recv().await.map(|line| (Ok::<_, std::convert::Infallible>(line), rx))
    });
    let mut response = Body::from_stream(stream).into_response();
    let h = response.headers_mut();
    h.insert(header::CONTENT_TYPE, HeaderValue::from_static("application/x-ndjson"));
    h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-store"));
    Ok(response)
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
async fn drive(state: AppState, connection: Option<Connection>, plan: Arc<StudyPlan>, tx: mpsc::Sender<Bytes>) {
    let started = Instant::now();
    let stall = state.limits.stall_timeout();
    let send = {
        let tx = tx.clone();
        move |line: Value| {
            let tx = tx.clone();
            async move {
                match tokio::time::timeout(stall, tx.send(ndjson(&line))).await {
                    Ok(Ok(())) => Ok(()),
                    _ => Err(Stop::Gone),
                }
            }
        }
    };
    let work = run_cells(&state, connection.as_ref(), &plan, &send);
    let outcome = tokio::select! {
        () = tx.closed() => Err(Stop::Gone),
        outcome = work => outcome,
    };
    let last = match outcome {
        Ok(cells) => match plan.summary(&cells) {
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
    if send(last).await.is_err()
        && let Some(c) = &connection
    {
        c.abort();
    }
}

/// Every cell in lanes; each finished cell's line is sent at once. Results in grid order.
async fn run_cells<F, Fut>(
    state: &AppState,
    connection: Option<&Connection>,
    plan: &Arc<StudyPlan>,
    send: &F,
) -> Result<Vec<Value>, Stop>
where
    F: Fn(Value) -> Fut,
    Fut: Future<Output = Result<(), Stop>>,
{
    let total = plan.cells.len();
    let lanes = state.limits.client_slots().min(total).max(1);
    let next = AtomicUsize::new(0);
    // Cells finished so far; held while a line is sent, so `done` counts up line by line.
    let done = tokio::sync::Mutex::new(0usize);
    let lane = || async {
        let mut out: Vec<(usize, Value)> = Vec::new();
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
                move |cancel| cell_plan.run_cell(k, &mut CancelObserver(cancel)),
            );
            let mut job = std::pin::pin!(job);
            let value = loop {
                tokio::select! {
                    biased;
                    Some(position) = placed.recv() => {
                        send(json!({ "type": "queued", "index": k, "position": position })).await?;
                    }
                    value = &mut job => break value.map_err(ApiError::from)?,
                }
            };
            if value["error"]["kind"] == "cancelled" {
                // Only the server's shutdown cancels a cell whose client is still there.
                let time_s = value["error"]["time_s"].as_f64().unwrap_or(0.0);
                return Err(Stop::Failed(ApiError::Sim(SimError::Cancelled { time_s })));
            }
            let mut finished = done.lock().await;
            *finished += 1;
            let mut line = json!({ "type": "cell", "index": k, "done": *finished, "cells": total });
            if let (Value::Object(map), Value::Object(cell)) = (&mut line, value.clone()) {
                map.extend(cell);
            }
            send(line).await?;
            drop(finished);
            out.push((k, value));
        }
        Ok::<_, Stop>(out)
    };
    let results = futures_util::future::try_join_all((0..lanes).map(|_| lane())).await?;
    let mut cells: Vec<(usize, Value)> = results.into_iter().flatten().collect();
    cells.sort_by_key(|(k, _)| *k);
    Ok(cells.into_iter().map(|(_, v)| v).collect())
}
