//! Transmissibility to road and to UMP (paper Figs. 15–16): per damping and seed, a coupled run's
//! estimate for each response (H1 with coherence, or the spectrum ratio), beside the linearised
//! model's frequency response at that damping with its modes.

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value, json};

use super::spread::CurveSpread;
use super::{
    ParamDefault, ParamInfo, ParamKind, ParamRange, ParamValues, StudyDef, StudyInfo, error_json, nullable,
    seeds_param, segment_param, segment_within_window,
};
use crate::analysis::linear_model::{FrfInput, FrfOutput, LinearModel, log_frequencies_hz};
use crate::analysis::transfer_estimate::{Estimator, Excitation, run_transmissibility};
use crate::run_spec::{RunSpec, SpecError};
use crate::solver::{RunResult, Signal, SimError};

pub static INFO: StudyInfo = StudyInfo {
    study: super::Study::Transmissibility,
    name: "transmissibility",
    title: "Transmissibility to road and UMP",
    figure: "Figs. 15–16",
    description: "How road or UMP reaches each response: a coupled run's estimate beside the linearised model's frequency response.",
    params: &PARAMS,
};

static PARAMS: [ParamInfo; 5] = [
    ParamInfo {
        name: "input",
        label: "Excitation",
        unit: "",
        description: "Road height q (responses per m) or the vertical UMP (per N).",
        kind: ParamKind::Choice,
        default: ParamDefault::Choice("road"),
        range: ParamRange::None,
        integer: false,
        max_items: 0,
        choices: &["road", "ump"],
        own: None,
        default_reason: "Fig. 15 (road) comes first in the paper",
    },
    ParamInfo {
        name: "estimator",
        label: "Estimator",
        unit: "",
        description: "H1 transfer estimate with coherence, or the ratio of the response's amplitude spectrum to the excitation's.",
        kind: ParamKind::Choice,
        default: ParamDefault::Choice("h1"),
        range: ParamRange::None,
        integer: false,
        max_items: 0,
        choices: &["h1", "spectrum-ratio"],
        own: None,
        default_reason: "H1 is a transfer function even when the other excitation also acts; its coherence says how far to trust it (docs/model.md)",
    },
    ParamInfo {
        name: "dampings_ns_per_m",
        label: "Damping coefficients",
        unit: "N·s/m",
        description: "Damping coefficients to run; empty: the run spec's own.",
        kind: ParamKind::List,
        default: ParamDefault::List(&[]),
        range: ParamRange::OfField("damping_ns_per_m"),
        integer: false,
        max_items: 20,
        choices: &[],
        own: Some("damping_ns_per_m"),
        default_reason: "the run spec's own damping, as `hddas transmissibility` runs one spec",
    },
    segment_param(
        4.0,
        "0.25 Hz bins resolve the ≈ 1 Hz body mode; the default 8 s window averages 3 half-overlapping segments",
    ),
    seeds_param(&[], "the run spec's own seed: one road, as the paper's figures"),
];

/// Frequencies the study reports (Hz): body bounce to past the wheel-hop and rotor modes.
pub const TRANSMISSIBILITY_BAND_HZ: (f64, f64) = (0.5, 100.0);
/// Points of each linear FRF curve, log-spaced over the band.
pub const LINEAR_FRF_POINTS: usize = 300;

/// The responses, each with the linear model's output it corresponds to.
pub const RESPONSES: [(Signal, FrfOutput); 4] = [
    (Signal::SuspensionDeflection, FrfOutput::SuspensionDeflection),
    (Signal::TyreDynamicLoad, FrfOutput::TyreDynamicLoad),
    (Signal::SprungAccel, FrfOutput::SprungAccel),
    (Signal::Eccentricity, FrfOutput::Eccentricity),
];

#[derive(Debug, Clone, PartialEq)]
pub struct TransmissibilityParams {
    pub excitation: Excitation,
    pub estimator: Estimator,
    pub dampings_ns_per_m: Vec<f64>,
    pub segment_s: f64,
    pub seeds: Vec<u64>,
}

impl TransmissibilityParams {
    pub fn frf_input(&self) -> FrfInput {
        match self.excitation {
            Excitation::Road => FrfInput::Road,
            Excitation::Ump => FrfInput::Ump,
        }
    }
}

/// One response's estimate from a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResponseEstimate {
    /// The response's signal name.
    pub name: String,
    /// |H| (response unit per m of road or per N of UMP).
    #[serde(deserialize_with = "nullable::vec")]
    pub magnitude: Vec<f64>,
    /// arg H (rad); 0 for the spectrum ratio.
    #[serde(deserialize_with = "nullable::vec")]
    pub phase_rad: Vec<f64>,
    /// γ² (−) of the H1 estimate; `None` for the spectrum ratio.
    #[serde(default, deserialize_with = "nullable_opt")]
    pub coherence: Option<Vec<f64>>,
}

fn nullable_opt<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<Vec<f64>>, D::Error> {
    Ok(Option::<Vec<Option<f64>>>::deserialize(d)?.map(|v| v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect()))
}

/// One cell: a (damping, seed) run's estimates over the band.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransmissibilityCell {
    pub damping_ns_per_m: f64,
    pub seed: u64,
    /// The estimate's bins inside [`TRANSMISSIBILITY_BAND_HZ`] (Hz); empty if the run stopped.
    pub frequency_hz: Vec<f64>,
    pub responses: Vec<ResponseEstimate>,
    pub error: Option<Value>,
}

/// Every response's estimate of `run` over the band.
pub fn run_estimates(p: &TransmissibilityParams, run: &RunResult) -> (Vec<f64>, Vec<ResponseEstimate>) {
    let (lo, hi) = TRANSMISSIBILITY_BAND_HZ;
    let mut frequency_hz = Vec::new();
    let responses = RESPONSES
        .iter()
        .map(|&(signal, _)| {
            let est = run_transmissibility(run, p.excitation, signal, p.estimator, p.segment_s);
            let keep: Vec<usize> = (0..est.frequency_hz.len())
                .filter(|&k| est.frequency_hz[k] >= lo && est.frequency_hz[k] <= hi)
                .collect();
            frequency_hz = keep.iter().map(|&k| est.frequency_hz[k]).collect();
            ResponseEstimate {
                name: signal.name().to_string(),
                magnitude: keep.iter().map(|&k| est.magnitude[k]).collect(),
                phase_rad: keep.iter().map(|&k| est.phase_rad[k]).collect(),
                coherence: (p.estimator == Estimator::H1).then(|| keep.iter().map(|&k| est.coherence[k]).collect()),
            }
        })
        .collect();
    (frequency_hz, responses)
}

pub struct Transmissibility;

impl StudyDef for Transmissibility {
    type Params = TransmissibilityParams;
    type Cell = TransmissibilityCell;

    fn params(values: &ParamValues, base: &RunSpec) -> Result<TransmissibilityParams, SpecError> {
        let segment_s = segment_within_window(values, base)?;
        Ok(TransmissibilityParams {
            excitation: if values.choice("input") == "ump" { Excitation::Ump } else { Excitation::Road },
            estimator: if values.choice("estimator") == "h1" { Estimator::H1 } else { Estimator::SpectrumRatio },
            dampings_ns_per_m: values.list("dampings_ns_per_m").to_vec(),
            segment_s,
            seeds: values.whole_list("seeds"),
        })
    }

    fn cells(p: &TransmissibilityParams, base: &RunSpec) -> Vec<RunSpec> {
        p.dampings_ns_per_m
            .iter()
            .flat_map(|&damping_ns_per_m| {
                p.seeds.iter().map(move |&seed| RunSpec { damping_ns_per_m, seed, ..base.clone() })
            })
            .collect()
    }

    fn reduce(p: &TransmissibilityParams, spec: &RunSpec, run: Result<RunResult, SimError>) -> TransmissibilityCell {
        let (frequency_hz, responses, error) = match run {
            Ok(r) => {
                let (f, resp) = run_estimates(p, &r);
                (f, resp, None)
            }
            Err(e) => (Vec::new(), Vec::new(), Some(error_json(&e))),
        };
        TransmissibilityCell {
            damping_ns_per_m: spec.damping_ns_per_m,
            seed: spec.seed,
            frequency_hz,
            responses,
            error,
        }
    }

    fn static_data(p: &TransmissibilityParams, base: &RunSpec) -> Map<String, Value> {
        let (lo, hi) = TRANSMISSIBILITY_BAND_HZ;
        let grid = log_frequencies_hz(lo, hi, LINEAR_FRF_POINTS);
        let linear: Vec<Value> = p
            .dampings_ns_per_m
            .iter()
            .map(|&c| {
                let model = LinearModel::for_spec(&RunSpec { damping_ns_per_m: c, ..base.clone() });
                let responses: Vec<Value> = RESPONSES
                    .iter()
                    .map(|&(signal, output)| {
                        let h = model.frequency_response(p.frf_input(), output, &grid);
                        json!({
                            "name": signal.name(),
                            "magnitude": h.iter().map(|z| z.norm()).collect::<Vec<_>>(),
                            "phase_rad": h.iter().map(|z| z.arg()).collect::<Vec<_>>(),
                        })
                    })
                    .collect();
                let modes: Vec<Value> = model
                    .modes()
                    .iter()
                    .map(|m| json!({ "name": m.name, "natural_frequency_hz": m.natural_frequency_hz, "damping_ratio": m.damping_ratio }))
                    .collect();
                json!({ "damping_ns_per_m": c, "frequency_hz": grid, "responses": responses, "modes": modes })
            })
            .collect();
        let per = match p.excitation {
            Excitation::Road => "per m of road",
            Excitation::Ump => "per N of UMP",
        };
        let responses: Vec<Value> = RESPONSES
            .iter()
            .map(|(s, _)| json!({ "name": s.name(), "label": s.label(), "unit": format!("{} {per}", s.unit()) }))
            .collect();
        let mut m = Map::new();
        m.insert("band_hz".into(), json!([lo, hi]));
        m.insert("responses".into(), json!(responses));
        m.insert("linear".into(), json!(linear));
        m
    }

    /// Per damping: each response's |H| spread over the seeds that finished, bin by bin.
    fn summary(p: &TransmissibilityParams, _base: &RunSpec, cells: &[TransmissibilityCell]) -> Value {
        let per_damping: Vec<Value> = cells
            .chunks(p.seeds.len().max(1))
            .zip(&p.dampings_ns_per_m)
            .map(|(group, c)| {
                let finished: Vec<&TransmissibilityCell> = group.iter().filter(|c| c.error.is_none()).collect();
                let responses: Vec<Value> = RESPONSES
                    .iter()
                    .enumerate()
                    .map(|(k, (s, _))| {
                        let curves: Vec<&[f64]> =
                            finished.iter().map(|c| c.responses[k].magnitude.as_slice()).collect();
                        json!({ "name": s.name(), "magnitude": CurveSpread::of(&curves) })
                    })
                    .collect();
                let stopped: Vec<Value> = group
                    .iter()
                    .filter(|c| c.error.is_some())
                    .map(|c| json!({ "seed": c.seed, "error": c.error }))
                    .collect();
                json!({
                    "damping_ns_per_m": c,
                    "finished": finished.len(),
                    "frequency_hz": finished.first().map(|c| c.frequency_hz.clone()).unwrap_or_default(),
                    "responses": responses,
                    "stopped": stopped,
                })
            })
            .collect();
        json!({ "seeds": p.seeds, "dampings": per_damping })
    }

    /// The summary reads each response's magnitude, the bins, the seed and the error: the
    /// phase and the coherence (two thirds of an H1 cell) are not kept.
    fn keep(mut cell: TransmissibilityCell) -> TransmissibilityCell {
        for r in &mut cell.responses {
            r.phase_rad = Vec::new();
            r.coherence = None;
        }
        cell
    }

    /// The band's bins and one magnitude per response on them.
    fn kept_values_per_cell(p: &TransmissibilityParams, _base: &RunSpec) -> u64 {
        super::bins_in_band(TRANSMISSIBILITY_BAND_HZ, p.segment_s) * (1 + RESPONSES.len() as u64)
    }

    /// Per damping the bins and, per response, a curve spread (mean, std, min, max).
    fn summary_values(p: &TransmissibilityParams, _base: &RunSpec) -> u64 {
        let bins = super::bins_in_band(TRANSMISSIBILITY_BAND_HZ, p.segment_s);
        p.dampings_ns_per_m.len() as u64 * (bins * (1 + 4 * RESPONSES.len() as u64) + 16) + p.seeds.len() as u64
    }

    const SIZE_FIELDS: &'static [&'static str] = &["segment_s"];
}

#[cfg(test)]
mod tests {
    use super::super::{Study, StudyRequest};
    use super::*;

    #[test]
    fn a_segment_longer_than_the_window_is_refused() {
        let mut req = StudyRequest::defaults(Study::Transmissibility);
        req.set("segment_s", "9").unwrap();
        let err = req.plan(&RunSpec::default()).unwrap_err();
        assert_eq!(err.field, "segment_s");
        assert!(err.allowed.contains("duration_s − transient_s"), "{err:?}");
    }

    #[test]
    fn the_cells_estimates_are_the_runs_and_the_plan_has_the_frf_per_damping() {
        let base = RunSpec { duration_s: 6.0, transient_s: 1.0, ..RunSpec::default() };
        let mut req = StudyRequest::defaults(Study::Transmissibility);
        req.set("dampings_ns_per_m", "1200,3600").unwrap();
        req.set("segment_s", "2").unwrap();
        let plan = req.plan(&base).unwrap();
        assert_eq!(plan.params.list("seeds"), &[base.seed as f64]);
        assert_eq!(plan.cells.len(), 2);
        let cell = plan.run_cell(1, &mut ());
        let run = crate::solver::simulate(&plan.cells[1], &mut ()).unwrap();
        let est = run_transmissibility(&run, Excitation::Road, Signal::SprungAccel, Estimator::H1, 2.0);
        let k = est.frequency_hz.iter().position(|f| *f >= 0.5).unwrap();
        assert_eq!(cell["responses"][2]["magnitude"][0].as_f64().unwrap(), est.magnitude[k]);
        assert_eq!(cell["damping_ns_per_m"], 3600.0);
        let data = plan.static_data();
        let linear = data["linear"].as_array().unwrap();
        assert_eq!(linear.len(), 2);
        // The FRF at the body mode grows as damping falls.
        let peak = |l: &Value| {
            l["responses"][2]["magnitude"].as_array().unwrap().iter().filter_map(Value::as_f64).fold(0.0, f64::max)
        };
        assert!(peak(&linear[0]) > peak(&linear[1]));
        let summary = plan.summary(&[plan.run_cell(0, &mut ()), cell.clone()]).unwrap();
        assert_eq!(summary["dampings"][1]["responses"][2]["magnitude"]["mean"][0].as_f64().unwrap(), est.magnitude[k]);
    }
}
