//! The JSON and CSV endpoints under `/api`.

use axum::Json;
use axum::extract::State;
use axum::http::header;
use axum::response::IntoResponse;
use hddas_core::{Preset, RunResult, RunSpec, simulate};
use serde::Serialize;
use serde_json::Value;

use crate::api_error::ApiError;
use crate::report::RunReport;
use crate::run_slots::{CancelObserver, run_in_slot};
use crate::share_query::share_query;
use crate::spec_query::SpecQuery;
use crate::state::AppState;

/// `GET /api/schema`: the JSON Schema (draft 2020-12) of the run spec, derived from the
/// fields' declarations: ranges as `minimum`/`maximum`, choices as `oneOf`/`enum`, defaults,
/// doc comments as `description`, and the extension keywords `x-unit`, `x-label`,
/// `x-control`, `x-suggestions` and (at the top) `x-version`.
pub async fn schema() -> Json<&'static Value> {
    Json(hddas_core::spec::field_table::json_schema())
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

/// Runs a spec to the end in a run slot; dropping the future (client gone) cancels it.
async fn run_to_end(state: &AppState, spec: RunSpec) -> Result<RunResult, ApiError> {
    let result = run_in_slot(&state.run_slots, move |cancel| simulate(&spec, &mut CancelObserver(cancel))).await??;
    Ok(result)
}

/// `GET /api/run?<pairs>`: runs the spec and answers its [`RunReport`].
pub async fn run(State(state): State<AppState>, SpecQuery(spec): SpecQuery) -> Result<Json<RunReport>, ApiError> {
    let result = run_to_end(&state, spec).await?;
    Ok(Json(RunReport::new(&result)))
}

/// `GET /api/run.csv?<pairs>`: runs the spec and answers its time histories as CSV, one
/// column per signal (names with units), one row per recorded sample.
pub async fn run_csv(State(state): State<AppState>, SpecQuery(spec): SpecQuery) -> Result<impl IntoResponse, ApiError> {
    let result = run_to_end(&state, spec).await?;
    let mut body = Vec::new();
    // Writing into a Vec cannot fail.
    let _ = result.histories.write_csv(&mut body);
    Ok((
        [
            (header::CONTENT_TYPE, "text/csv; charset=utf-8"),
            (header::CONTENT_DISPOSITION, "attachment; filename=\"hddas-run.csv\""),
        ],
        body,
    ))
}
