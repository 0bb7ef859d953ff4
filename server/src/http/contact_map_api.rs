//! `GET /api/contact-map?<a run's share query>`: which speed × road class combinations touch
//! the stator at the run's other settings (`hddas_core::analysis::contact_map`).
//!
//! The map depends on the spec without its speed and road class, so it is cached under that
//! key: moving the speed or the road class (the map's own axes) is answered from the cache. A
//! sweep runs its cells one after another in at most half of the server's run slots (at least
//! one), each cell taking a slot like any run, so that the runs of the page that asked keep
//! the other slots and wait at most one cell for theirs. Concurrent requests for one key share
//! one sweep; a client that goes away cancels the cell in flight. A map whose cells together
//! cost more than `--max-study-cost` is refused before it starts (`over-budget`, limit
//! `study-cost`); one still computing at `--study-deadline-s` is answered 503 `deadline` (its
//! cell in flight cancelled). The cache holds at most [`CACHED_MAPS`](crate::state::contact_map_cache::CACHED_MAPS) maps (least recently
//! asked for out first), each ≈ 7 KB as JSON text (the default map, measured), a few times that
//! as the `Value` it is held in: ≈ 1 MB at most.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use axum::Extension;
use axum::Json;
use axum::extract::State;
use hddas_core::RunSpec;
use hddas_core::analysis::contact_map::{
    ContactCell, assemble, check_contact_map_cost, contact_map_base, contact_map_specs, run_cell,
};
use serde_json::{Value, json};

use crate::api_error::ApiError;
use crate::http::api::admit;
use crate::http::connections::Connection;
use crate::limits::run_slots::{CancelObserver, run_in_slot};
use crate::payload::share_query::share_query;
use crate::payload::spec_query::SpecQuery;
use crate::state::AppState;

/// `GET /api/contact-map?<pairs>`: the map of the run the pairs name, as JSON: `speeds_rpm`,
/// `road_classes`, `cells` (each with `speed_rpm`, `road_class`, `contact_time_s` or null,
/// `error`), `duration_s` of each cell, `held_fixed` (the spec and its share `query`), `runs`,
/// `wall_time_s` of the sweep and whether this answer came from the cache (`cached`).
pub async fn contact_map(
    State(state): State<AppState>,
    connection: Option<Extension<Connection>>,
    SpecQuery(spec): SpecQuery,
) -> Result<Json<Value>, ApiError> {
    let base = contact_map_base(&spec);
    base.validate()?;
    let key = serde_json::to_string(&base).expect("spec serialises");
    let slot = state.contact_maps.slot(&key);
    let mut computed = false;
    let seconds = state.limits.study_deadline_s;
    let deadline = state.limits.study_deadline();
    let limits = state.limits.clone();
    let map = tokio::time::timeout(
        deadline,
        slot.get_or_try_init(|| {
            computed = true;
            async move {
                check_contact_map_cost(&base, limits.max_study_cost)?;
                sweep(state.clone(), connection.map(|Extension(c)| c), base).await
            }
        }),
    )
    .await
    .map_err(|_| ApiError::StudyDeadline { what: "contact map", seconds })??;
    let mut out = (**map).clone();
    out["cached"] = Value::Bool(!computed);
    Ok(Json(out))
}

/// Every cell is admitted like any run (the server's budget, the client's share, the queue).
async fn sweep(state: AppState, connection: Option<Connection>, base: RunSpec) -> Result<Arc<Value>, ApiError> {
    let slots = state.run_slots.clone();
    let started = Instant::now();
    let specs = Arc::new(contact_map_specs(&base));
    let lanes = (slots.size() / 2).max(1);
    let next = Arc::new(AtomicUsize::new(0));
    let lane = |state: AppState, connection: Option<Connection>, specs: Arc<Vec<RunSpec>>, next: Arc<AtomicUsize>| async move {
        let mut done: Vec<(usize, ContactCell)> = Vec::new();
        loop {
            let k = next.fetch_add(1, Ordering::Relaxed);
            let Some(spec) = specs.get(k).cloned() else { break };
            let admission = admit(&state, &spec, connection.as_ref())?;
            let cell =
                run_in_slot(&state.run_slots, admission, move |cancel| run_cell(&spec, &mut CancelObserver(cancel)))
                    .await??;
            done.push((k, cell));
        }
        Ok::<_, ApiError>(done)
    };
    let results = futures_util::future::join_all(
        (0..lanes).map(|_| lane(state.clone(), connection.clone(), specs.clone(), next.clone())),
    )
    .await;
    let mut cells: Vec<(usize, ContactCell)> = Vec::with_capacity(specs.len());
    for r in results {
        cells.extend(r?);
    }
    cells.sort_by_key(|(k, _)| *k);
    let map = assemble(&base, cells.into_iter().map(|(_, c)| c).collect());
    let mut value = serde_json::to_value(&map).expect("map serialises");
    value["held_fixed"] =
        json!({ "spec": map.held_fixed, "query": share_query(&map.held_fixed), "varied": ["speed_rpm", "road_class"] });
    value["runs"] = json!(specs.len());
    value["wall_time_s"] = json!(started.elapsed().as_secs_f64());
    tracing::debug!(runs = specs.len(), wall_time_s = started.elapsed().as_secs_f64(), "contact map");
    Ok(Arc::new(value))
}
