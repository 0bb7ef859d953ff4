//! The Campbell diagram as a study: a fine speed sweep × road seeds, each cell's ASDs of e, the
//! vertical UMP, F_x and T_L; the diagram is their mean over the seeds that finished
//! (`crate::analysis::campbell`).

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value, json};

use super::{ParamDefault, ParamInfo, ParamKind, ParamRange, ParamValues, StudyDef, StudyInfo, error_json, nullable};
use crate::analysis::campbell::{
    CAMPBELL_SEGMENT_S, CAMPBELL_SIGNALS, CampbellCell as CoreCell, campbell_asd, campbell_frequencies_hz,
    mean_over_seeds, natural_frequencies_hz, rotor_orders_hz,
};
use crate::run_spec::{RunSpec, SpecError};
use crate::solver::{RunResult, SimError};

pub static INFO: StudyInfo = StudyInfo {
    study: super::Study::Campbell,
    name: "campbell",
    title: "Campbell diagram",
    figure: "—",
    description: "Spectra of e, UMP, F_x and T_L over a fine speed sweep, with the rotor orders and natural frequencies.",
    params: &PARAMS,
};

static PARAMS: [ParamInfo; 5] = [
    ParamInfo {
        name: "from_rpm",
        label: "Lowest speed",
        unit: "rpm",
        description: "Lowest speed of the sweep.",
        kind: ParamKind::Number,
        default: ParamDefault::Number(50.0),
        range: ParamRange::OfField("speed_rpm"),
        integer: false,
        max_items: 0,
        choices: &[],
        own: None,
        default_reason: "the lowest speed the run spec allows",
    },
    ParamInfo {
        name: "to_rpm",
        label: "Highest speed",
        unit: "rpm",
        description: "Highest speed of the sweep (at least the lowest).",
        kind: ParamKind::Number,
        default: ParamDefault::Number(1000.0),
        range: ParamRange::OfField("speed_rpm"),
        integer: false,
        max_items: 0,
        choices: &[],
        own: None,
        default_reason: "the highest speed the run spec allows",
    },
    ParamInfo {
        name: "speed_count",
        label: "Speeds",
        unit: "",
        description: "Number of evenly spaced speeds, ends included.",
        kind: ParamKind::Number,
        default: ParamDefault::Number(61.0),
        range: ParamRange::Between(1.0, 201.0),
        integer: true,
        max_items: 0,
        choices: &[],
        own: None,
        default_reason: "15.8 rpm steps: the 6p× order moves less than 10 Hz between columns below 400 rpm",
    },
    super::seeds_param(&[1.0, 2.0, 3.0, 4.0, 5.0], "the mean of five roads settles the random part of the spectra"),
    ParamInfo {
        name: "figure_max_hz",
        label: "Figure's top frequency",
        unit: "Hz",
        description: "Highest frequency the figure draws; the tables hold every bin to the Nyquist frequency.",
        kind: ParamKind::Number,
        default: ParamDefault::Number(200.0),
        range: ParamRange::Between(1.0, 10_000.0),
        integer: false,
        max_items: 0,
        choices: &[],
        own: None,
        default_reason: "0–200 Hz holds the modes and the low orders",
    },
];

#[derive(Debug, Clone, PartialEq)]
pub struct CampbellParams {
    pub speeds_rpm: Vec<f64>,
    pub seeds: Vec<u64>,
    pub figure_max_hz: f64,
}

/// One cell: a (speed, seed) run's spectra, `asd[s][k]` of `CAMPBELL_SIGNALS[s]` at bin k.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampbellCell {
    pub speed_rpm: f64,
    pub seed: u64,
    #[serde(deserialize_with = "nullable::vec_vec")]
    pub asd: Option<Vec<Vec<f64>>>,
    pub error: Option<Value>,
}

impl CampbellCell {
    /// The form `crate::analysis::campbell` averages (the error as its message).
    pub fn to_core(&self) -> CoreCell {
        let message = || self.error.as_ref().and_then(|e| e["message"].as_str()).unwrap_or("").to_string();
        CoreCell { speed_rpm: self.speed_rpm, seed: self.seed, asd: self.asd.clone().ok_or_else(message) }
    }
}

/// `count` evenly spaced speeds from `from` to `to` (rpm), ends included.
pub fn speeds_between(from: f64, to: f64, count: usize) -> Vec<f64> {
    (0..count).map(|k| if count == 1 { from } else { from + (to - from) * k as f64 / (count - 1) as f64 }).collect()
}

pub struct Campbell;

impl StudyDef for Campbell {
    type Params = CampbellParams;
    type Cell = CampbellCell;

    fn params(values: &ParamValues, _base: &RunSpec) -> Result<CampbellParams, SpecError> {
        let (from, to) = (values.number("from_rpm"), values.number("to_rpm"));
        if from > to {
            return Err(SpecError::invalid(
                "to_rpm",
                to.to_string(),
                format!("from_rpm ({from} rpm) to 1000 rpm"),
                format!("to_rpm ({to}) must not be below from_rpm ({from})"),
            ));
        }
        Ok(CampbellParams {
            speeds_rpm: speeds_between(from, to, values.number("speed_count") as usize),
            seeds: values.whole_list("seeds"),
            figure_max_hz: values.number("figure_max_hz"),
        })
    }

    fn cells(p: &CampbellParams, base: &RunSpec) -> Vec<RunSpec> {
        p.speeds_rpm
            .iter()
            .flat_map(|&speed_rpm| p.seeds.iter().map(move |&seed| RunSpec { speed_rpm, seed, ..base.clone() }))
            .collect()
    }

    fn reduce(_p: &CampbellParams, spec: &RunSpec, run: Result<RunResult, SimError>) -> CampbellCell {
        let (asd, error) = match run {
            Ok(r) => (Some(campbell_asd(&r)), None),
            Err(e) => (None, Some(error_json(&e))),
        };
        CampbellCell { speed_rpm: spec.speed_rpm, seed: spec.seed, asd, error }
    }

    fn static_data(p: &CampbellParams, base: &RunSpec) -> Map<String, Value> {
        let named = |list: Vec<(String, f64)>| -> Value {
            list.into_iter().map(|(n, f)| json!({ "name": n, "frequency_hz": f })).collect()
        };
        let mut m = Map::new();
        m.insert("speeds_rpm".into(), json!(p.speeds_rpm));
        m.insert("segment_s".into(), json!(CAMPBELL_SEGMENT_S));
        m.insert("frequency_hz".into(), json!(campbell_frequencies_hz(base)));
        m.insert(
            "signals".into(),
            CAMPBELL_SIGNALS
                .iter()
                .map(|s| json!({ "name": s.name(), "label": s.label(), "unit": format!("{}/√Hz", s.unit()) }))
                .collect(),
        );
        m.insert(
            "rotor_orders_hz".into(),
            p.speeds_rpm.iter().map(|&n| named(rotor_orders_hz(base, n).to_vec())).collect(),
        );
        m.insert(
            "natural_frequencies_hz".into(),
            p.speeds_rpm.iter().map(|&n| named(natural_frequencies_hz(base, n))).collect(),
        );
        m
    }

    /// The mean over the finished seeds of each speed (the diagram), and their count.
    fn summary(p: &CampbellParams, base: &RunSpec, cells: &[CampbellCell]) -> Value {
        let core: Vec<CoreCell> = cells.iter().map(CampbellCell::to_core).collect();
        let bins = campbell_frequencies_hz(base).len();
        let (table, finished) = mean_over_seeds(&core, p.speeds_rpm.len(), bins);
        let signals: Vec<Value> =
            CAMPBELL_SIGNALS.iter().zip(&table).map(|(s, t)| json!({ "name": s.name(), "asd_by_speed": t })).collect();
        let stopped: Vec<Value> = cells
            .iter()
            .filter(|c| c.error.is_some())
            .map(|c| json!({ "speed_rpm": c.speed_rpm, "seed": c.seed, "error": c.error }))
            .collect();
        json!({ "seeds": p.seeds, "finished_seeds": finished, "signals": signals, "stopped": stopped })
    }

    /// Each signal's ASD to the Nyquist frequency.
    fn kept_values_per_cell(_p: &CampbellParams, base: &RunSpec) -> u64 {
        (CAMPBELL_SIGNALS.len() * campbell_frequencies_hz(base).len()) as u64
    }

    /// The table (signal × speed × bin) and, while it is made, a copy of every cell's ASD (8
    /// bytes a number, counted here in summary numbers).
    fn summary_values(p: &CampbellParams, base: &RunSpec) -> u64 {
        let per_cell = Self::kept_values_per_cell(p, base);
        let table = p.speeds_rpm.len() as u64 * per_cell;
        let copy = (p.speeds_rpm.len() * p.seeds.len()) as u64 * per_cell * 8;
        table + copy.div_ceil(super::SUMMARY_BYTES_PER_VALUE) + 2 * p.seeds.len() as u64
    }

    const SIZE_FIELDS: &'static [&'static str] = &["output_rate_hz"];
    const COUNT_PARAMS: &'static [&'static str] = &["speed_count"];
}

#[cfg(test)]
mod tests {
    use super::super::{Study, StudyRequest};
    use super::*;
    use crate::analysis::campbell::campbell_cells;

    #[test]
    fn the_cells_are_the_campbell_grid_and_give_its_spectra() {
        let base = RunSpec { duration_s: 3.0, ..RunSpec::default() };
        let mut req = StudyRequest::defaults(Study::Campbell);
        req.set("from_rpm", "200").unwrap();
        req.set("to_rpm", "600").unwrap();
        req.set("speed_count", "2").unwrap();
        req.set("seeds", "1,2").unwrap();
        let plan = req.plan(&base).unwrap();
        assert_eq!(plan.cells.len(), 4);
        let cell: CampbellCell = serde_json::from_value(plan.run_cell(3, &mut ())).unwrap();
        let want = campbell_cells(&base, &[200.0, 600.0], &[1, 2], &[3]);
        assert_eq!(cell.to_core(), want[0]);
        let err = {
            let mut r = StudyRequest::defaults(Study::Campbell);
            r.set("from_rpm", "700").unwrap();
            r.set("to_rpm", "600").unwrap();
            r.plan(&base).unwrap_err()
        };
        assert_eq!(err.field, "to_rpm");
    }
}
