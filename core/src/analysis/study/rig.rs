//! The test rig's validation (the paper's bench, Figs. 9–10) as a study, named `bench` in queries
//! and on the command line: per road seed, a run of the bench preset
//! (30 s) or of the spec given, the rotor acceleration ASD over 1–70 Hz with its peaks, and the
//! phase current (`crate::analysis::rig`).

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value, json};

use super::spread::CurveSpread;
use super::{
    ParamDefault, ParamInfo, ParamKind, ParamRange, ParamValue, ParamValues, StudyDef, StudyInfo, error_json, nullable,
    seeds_param, segment_param, segment_within_window,
};
use crate::analysis::linear_model::LinearModel;
use crate::analysis::peaks::{Peak, find_peaks};
use crate::analysis::rig::{PEAK_MIN_PROMINENCE_DB, RIG_BAND_HZ, RIG_DEFAULT_DURATION_S, rig_report};
use crate::presets::Preset;
use crate::run_spec::{RunSpec, SpecError};
use crate::solver::{RunResult, SimError};

pub static INFO: StudyInfo = StudyInfo {
    study: super::Study::Rig,
    name: "bench",
    title: "Bench validation",
    figure: "Figs. 9–10",
    description: "The rotor (unsprung) acceleration spectrum over 1–70 Hz with its peaks against the modes, and the phase current.",
    params: &PARAMS,
};

static PARAMS: [ParamInfo; 3] = [
    ParamInfo {
        name: "base",
        label: "Run",
        unit: "",
        description: "bench-preset: the bench preset run for 30 s (the spec given is not used); spec: the spec given.",
        kind: ParamKind::Choice,
        default: ParamDefault::Choice("bench-preset"),
        range: ParamRange::None,
        integer: false,
        max_items: 0,
        choices: &["bench-preset", "spec"],
        own: None,
        default_reason: "`hddas bench` runs the bench preset for 30 s unless given a preset or spec file (docs/studies.md)",
    },
    segment_param(2.0, "0.5 Hz bins and ~27 averages in the bench's 28 s window"),
    seeds_param(&[], "the run spec's own seed: one road, as the paper's bench record"),
];

/// Length of phase current a cell carries, from the start of the index window (s): a few
/// electrical periods at bench speed (what the CLI's figure draws).
pub const CURRENT_SHOWN_S: f64 = 0.5;

#[derive(Debug, Clone, PartialEq)]
pub struct RigParams {
    pub segment_s: f64,
    pub seeds: Vec<u64>,
}

/// One cell: a seed's bench run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RigCell {
    pub seed: u64,
    pub frequency_hz: Vec<f64>,
    #[serde(deserialize_with = "nullable::vec")]
    pub accel_asd_mps2_per_sqrt_hz: Vec<f64>,
    pub peaks: Vec<PeakOf>,
    /// The first [`CURRENT_SHOWN_S`] of the index window (s).
    pub time_s: Vec<f64>,
    /// Phase-a current (A) at those times.
    pub current_a_a: Vec<f64>,
    pub error: Option<Value>,
}

/// A peak as a cell carries it (dB re 1 m/s²/√Hz).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PeakOf {
    pub x: f64,
    pub value: f64,
    pub prominence: f64,
}

impl From<&Peak> for PeakOf {
    fn from(p: &Peak) -> Self {
        Self { x: p.x, value: p.value, prominence: p.prominence }
    }
}

/// The bench preset's spec as `hddas bench` runs it.
pub fn rig_preset_spec() -> RunSpec {
    RunSpec { duration_s: RIG_DEFAULT_DURATION_S, ..Preset::Rig.spec() }
}

pub struct Rig;

impl StudyDef for Rig {
    type Params = RigParams;
    type Cell = RigCell;

    fn base(values: &mut ParamValues, spec: &RunSpec) -> RunSpec {
        if values.choice("base") == "spec" {
            return spec.clone();
        }
        values.set("base", ParamValue::Choice("spec".into()));
        rig_preset_spec()
    }

    fn params(values: &ParamValues, base: &RunSpec) -> Result<RigParams, SpecError> {
        let segment_s = segment_within_window(values, base)?;
        Ok(RigParams { segment_s, seeds: values.whole_list("seeds") })
    }

    fn cells(p: &RigParams, base: &RunSpec) -> Vec<RunSpec> {
        p.seeds.iter().map(|&seed| RunSpec { seed, ..base.clone() }).collect()
    }

    fn reduce(p: &RigParams, spec: &RunSpec, run: Result<RunResult, SimError>) -> RigCell {
        match run {
            Ok(r) => {
                let report = rig_report(&r, p.segment_s);
                let t0 = report.time_s.first().copied().unwrap_or(0.0);
                let shown = report.time_s.iter().take_while(|t| **t - t0 <= CURRENT_SHOWN_S).count();
                RigCell {
                    seed: spec.seed,
                    peaks: report.peaks.iter().map(PeakOf::from).collect(),
                    frequency_hz: report.frequency_hz,
                    accel_asd_mps2_per_sqrt_hz: report.accel_asd_mps2_per_sqrt_hz,
                    time_s: report.time_s[..shown].to_vec(),
                    current_a_a: report.current_a_a[..shown].to_vec(),
                    error: None,
                }
            }
            Err(e) => RigCell {
                seed: spec.seed,
                frequency_hz: Vec::new(),
                accel_asd_mps2_per_sqrt_hz: Vec::new(),
                peaks: Vec::new(),
                time_s: Vec::new(),
                current_a_a: Vec::new(),
                error: Some(error_json(&e)),
            },
        }
    }

    fn static_data(_p: &RigParams, base: &RunSpec) -> Map<String, Value> {
        let modes: Vec<Value> = LinearModel::for_spec(base)
            .modes()
            .iter()
            .map(|m| json!({ "name": m.name, "natural_frequency_hz": m.natural_frequency_hz, "damping_ratio": m.damping_ratio }))
            .collect();
        let mut m = Map::new();
        m.insert("band_hz".into(), json!([RIG_BAND_HZ.0, RIG_BAND_HZ.1]));
        m.insert("peak_min_prominence_db".into(), json!(PEAK_MIN_PROMINENCE_DB));
        m.insert("modes".into(), json!(modes));
        m
    }

    /// The ASD's spread over the finished seeds, bin by bin, and the peaks of the mean ASD.
    fn summary(p: &RigParams, _base: &RunSpec, cells: &[RigCell]) -> Value {
        let finished: Vec<&RigCell> = cells.iter().filter(|c| c.error.is_none()).collect();
        let curves: Vec<&[f64]> = finished.iter().map(|c| c.accel_asd_mps2_per_sqrt_hz.as_slice()).collect();
        let spread = CurveSpread::of(&curves);
        let frequency_hz = finished.first().map(|c| c.frequency_hz.clone()).unwrap_or_default();
        let db: Vec<f64> = spread.mean.iter().map(|a| 20.0 * a.max(1e-300).log10()).collect();
        let peaks: Vec<PeakOf> = find_peaks(&frequency_hz, &db, RIG_BAND_HZ.0, RIG_BAND_HZ.1, PEAK_MIN_PROMINENCE_DB)
            .iter()
            .map(PeakOf::from)
            .collect();
        let stopped: Vec<Value> =
            cells.iter().filter(|c| c.error.is_some()).map(|c| json!({ "seed": c.seed, "error": c.error })).collect();
        json!({
            "seeds": p.seeds,
            "finished": finished.len(),
            "frequency_hz": frequency_hz,
            "accel_asd_mps2_per_sqrt_hz": spread,
            "peaks_of_mean": peaks,
            "stopped": stopped,
        })
    }

    /// The summary reads the ASD, its bins, the seed and the error: the peaks and the current
    /// are not kept.
    fn keep(mut cell: RigCell) -> RigCell {
        cell.peaks = Vec::new();
        cell.time_s = Vec::new();
        cell.current_a_a = Vec::new();
        cell
    }

    /// The band's bins and the ASD on them.
    fn kept_values_per_cell(p: &RigParams, _base: &RunSpec) -> u64 {
        2 * super::bins_in_band(RIG_BAND_HZ, p.segment_s)
    }

    /// The bins, the ASD's spread (four curves) and the peaks of the mean (three numbers each,
    /// at most one per two bins).
    fn summary_values(p: &RigParams, _base: &RunSpec) -> u64 {
        7 * super::bins_in_band(RIG_BAND_HZ, p.segment_s) + 2 * p.seeds.len() as u64
    }

    const SIZE_FIELDS: &'static [&'static str] = &["segment_s"];
}

#[cfg(test)]
mod tests {
    use super::super::{Study, StudyRequest};
    use super::*;

    #[test]
    fn the_default_base_is_the_bench_preset_and_the_plan_says_so_as_a_spec() {
        let plan = StudyRequest::defaults(Study::Rig).plan(&RunSpec::default()).unwrap();
        assert_eq!(plan.base, rig_preset_spec());
        assert_eq!(plan.params.choice("base"), "spec");
        assert_eq!(plan.params.list("seeds"), &[rig_preset_spec().seed as f64]);
        let mut given = StudyRequest::defaults(Study::Rig);
        given.set("base", "spec").unwrap();
        let spec = RunSpec { duration_s: 4.0, ..RunSpec::default() };
        assert_eq!(given.plan(&spec).unwrap().base, spec);
    }

    #[test]
    fn a_cell_is_the_bench_report_of_its_run() {
        let spec = RunSpec { duration_s: 6.0, ..Preset::Rig.spec() };
        let mut req = StudyRequest::defaults(Study::Rig);
        req.set("base", "spec").unwrap();
        let plan = req.plan(&spec).unwrap();
        let cell: RigCell = serde_json::from_value(plan.run_cell(0, &mut ())).unwrap();
        let report = rig_report(&crate::solver::simulate(&spec, &mut ()).unwrap(), 2.0);
        assert_eq!(cell.accel_asd_mps2_per_sqrt_hz, report.accel_asd_mps2_per_sqrt_hz);
        assert_eq!(cell.peaks.len(), report.peaks.len());
        assert_eq!(cell.current_a_a[..], report.current_a_a[..cell.current_a_a.len()]);
        assert!(cell.time_s.last().unwrap() - cell.time_s[0] <= CURRENT_SHOWN_S);
    }
}
