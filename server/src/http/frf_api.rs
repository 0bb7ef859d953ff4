//! `GET /api/frf?<a run's share query>`: the run's transmissibility in full, each reading named
//! (`docs/model.md` §11): the linearised model's frequency response with its phase, and the
//! run's own H1 estimate S_uy/S_uu with its coherence (Bendat & Piersol, *Random Data*, 4th ed.
//! 2010, §9.2), for the road and the UMP as inputs and the four outputs of the page's
//! transmissibility panels. The run is computed like `/api/run` (the same budget and slots).

use axum::Extension;
use axum::Json;
use axum::extract::State;
use hddas_core::analysis::linear_model::{FrfInput, LinearModel, log_frequencies_hz};
use hddas_core::analysis::spectrum::to_db;
use hddas_core::analysis::transfer_estimate::{Estimator, Excitation, run_transmissibility};
use hddas_core::{RunResult, simulate};
use serde_json::{Map, Value, json};

use crate::api_error::ApiError;
use crate::http::api::admit;
use crate::http::connections::Connection;
use crate::limits::run_slots::{CancelObserver, run_in_slot};
use crate::payload::linear_frf::{
    TRANSMISSIBILITY_MAX_HZ, TRANSMISSIBILITY_MIN_HZ, TRANSMISSIBILITY_OUTPUTS, TRANSMISSIBILITY_POINTS,
};
use crate::payload::share_query::share_query;
use crate::payload::spec_query::SpecQuery;
use crate::state::AppState;

/// Welch segment of the H1 estimate (s), as `hddas transmissibility` takes by default; shorter
/// when the window after the transient is shorter.
pub const FRF_SEGMENT_S: f64 = 4.0;

/// `GET /api/frf?<pairs>`: `{query, model, linear: {frequency_hz, road|ump: {signal: {db,
/// phase_deg}}}, measured: {segment_s, segments, road|ump: {signal: {frequency_hz, db,
/// phase_deg, coherence}}}}`. dB re 1 (output unit) per m of road or per N of UMP; a zero
/// response is −∞ dB, sent as `null`.
pub async fn frf(
    State(state): State<AppState>,
    connection: Option<Extension<Connection>>,
    SpecQuery(spec): SpecQuery,
) -> Result<Json<Value>, ApiError> {
    let admission = admit(&state, &spec, connection.as_deref())?;
    let seconds = state.limits.run_deadline_s;
    let job = run_in_slot(&state.run_slots, admission, move |cancel| {
        simulate(&spec, &mut CancelObserver(cancel)).map(|result| frf_report(&result))
    });
    let report = tokio::time::timeout(state.limits.run_deadline(), job)
        .await
        .map_err(|_| ApiError::Deadline { seconds })???;
    Ok(Json(report))
}

/// dB of a magnitude, `null` for −∞ or NaN.
fn db(m: f64) -> Value {
    let v = to_db(m);
    if v.is_finite() { json!(v) } else { Value::Null }
}

/// The report of a finished run (see [`frf`]).
pub fn frf_report(run: &RunResult) -> Value {
    let spec = &run.spec;
    let linear = LinearModel::for_spec(spec);
    let f = log_frequencies_hz(TRANSMISSIBILITY_MIN_HZ, TRANSMISSIBILITY_MAX_HZ, TRANSMISSIBILITY_POINTS);
    let window_s = spec.duration_s - spec.transient_s;
    let segment_s = FRF_SEGMENT_S.min(window_s);
    let fs = run.histories.sample_rate_hz;
    let segment = (segment_s * fs) as usize;
    let n = (window_s * fs) as usize;
    // Welch with 50 % overlap: K = ⌊(N − L)/(L/2)⌋ + 1 segments.
    let segments = if segment > 0 && n >= segment { (n - segment) / (segment / 2).max(1) + 1 } else { 0 };
    let mut lin = Map::new();
    let mut measured = Map::new();
    for (input, excitation, key) in
        [(FrfInput::Road, Excitation::Road, "road"), (FrfInput::Ump, Excitation::Ump, "ump")]
    {
        let mut l = Map::new();
        let mut m = Map::new();
        for &(output, signal, _) in TRANSMISSIBILITY_OUTPUTS.iter() {
            let h = linear.frequency_response(input, output, &f);
            l.insert(
                signal.name().into(),
                json!({
                    "db": h.iter().map(|c| db(c.norm())).collect::<Vec<_>>(),
                    "phase_deg": h.iter().map(|c| c.arg().to_degrees()).collect::<Vec<_>>(),
                }),
            );
            let est = run_transmissibility(run, excitation, signal, Estimator::H1, segment_s);
            let keep: Vec<usize> = (0..est.frequency_hz.len())
                .filter(|&k| est.frequency_hz[k] > 0.0 && est.frequency_hz[k] <= TRANSMISSIBILITY_MAX_HZ)
                .collect();
            m.insert(
                signal.name().into(),
                json!({
                    "frequency_hz": keep.iter().map(|&k| est.frequency_hz[k]).collect::<Vec<_>>(),
                    "db": keep.iter().map(|&k| db(est.magnitude[k])).collect::<Vec<_>>(),
                    "phase_deg": keep.iter().map(|&k| est.phase_rad[k].to_degrees()).collect::<Vec<_>>(),
                    "coherence": keep.iter().map(|&k| est.coherence[k]).collect::<Vec<_>>(),
                }),
            );
        }
        lin.insert(key.into(), Value::Object(l));
        measured.insert(key.into(), Value::Object(m));
    }
    let mut linear_out = Map::new();
    linear_out.insert("frequency_hz".into(), json!(f));
    linear_out.extend(lin);
    let mut measured_out = Map::new();
    measured_out.insert("segment_s".into(), json!(segment_s));
    measured_out.insert("segments".into(), json!(segments));
    measured_out.extend(measured);
    json!({
        "query": share_query(spec),
        "model": spec.model.name(),
        "linear": Value::Object(linear_out),
        "measured": Value::Object(measured_out),
    })
}
