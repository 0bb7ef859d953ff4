//! The speed × damping sweep (paper Figs. 11–12): the six indices of every (speed, damping)
//! point, each run with every road seed.

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value, json};

use super::{
    ParamDefault, ParamInfo, ParamKind, ParamRange, ParamValues, StudyDef, StudyInfo, error_json, index_point_summary,
    seeds_param,
};
use crate::analysis::indices::{INDEX_INFO, Indices};
use crate::analysis::parallel::run_all;
use crate::run_spec::{RunSpec, SpecError};
use crate::solver::{RunResult, SimError};

pub static INFO: StudyInfo = StudyInfo {
    study: super::Study::Sweep,
    name: "sweep",
    title: "Speed × damping sweep",
    figure: "Figs. 11–12",
    description: "The six evaluation indices over a grid of motor speeds and damping coefficients.",
    params: &PARAMS,
};

static PARAMS: [ParamInfo; 3] = [
    ParamInfo {
        name: "speeds_rpm",
        label: "Motor speeds",
        unit: "rpm",
        description: "Motor speeds of the grid.",
        kind: ParamKind::List,
        default: ParamDefault::List(&[100.0, 200.0, 300.0, 400.0, 500.0, 600.0, 700.0]),
        range: ParamRange::OfField("speed_rpm"),
        integer: false,
        max_items: 100,
        choices: &[],
        own: None,
        default_reason: "100–700 rpm in steps of 100: the speed axis of the paper's Figs. 11–12",
    },
    ParamInfo {
        name: "dampings_ns_per_m",
        label: "Damping coefficients",
        unit: "N·s/m",
        description: "Damping coefficients of the grid.",
        kind: ParamKind::List,
        default: ParamDefault::List(&[1200.0, 2300.0, 3600.0]),
        range: ParamRange::OfField("damping_ns_per_m"),
        integer: false,
        max_items: 100,
        choices: &[],
        own: None,
        default_reason: "the paper's low, nominal and high damping of Figs. 11–12",
    },
    seeds_param(&[], "the run spec's own seed: one road, as the paper's figures"),
];

/// The sweep's grid.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepParams {
    pub speeds_rpm: Vec<f64>,
    pub dampings_ns_per_m: Vec<f64>,
    pub seeds: Vec<u64>,
}

/// One cell: a (speed, damping, seed) run's indices, or why it stopped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepCell {
    pub speed_rpm: f64,
    pub damping_ns_per_m: f64,
    pub seed: u64,
    pub indices: Option<Indices>,
    /// The run's error (`kind`, its fields, `message`), if it stopped.
    pub error: Option<Value>,
}

impl SweepCell {
    /// The time the rotor touched the stator (s), if that is why the run stopped.
    pub fn contact_time_s(&self) -> Option<f64> {
        let e = self.error.as_ref()?;
        (e["kind"] == "rotor-stator-contact").then(|| e["time_s"].as_f64()).flatten()
    }
}

pub struct Sweep;

impl StudyDef for Sweep {
    type Params = SweepParams;
    type Cell = SweepCell;

    fn params(values: &ParamValues, _base: &RunSpec) -> Result<SweepParams, SpecError> {
        Ok(SweepParams {
            speeds_rpm: values.list("speeds_rpm").to_vec(),
            dampings_ns_per_m: values.list("dampings_ns_per_m").to_vec(),
            seeds: values.whole_list("seeds"),
        })
    }

    fn cells(p: &SweepParams, base: &RunSpec) -> Vec<RunSpec> {
        let mut out = Vec::new();
        for &speed_rpm in &p.speeds_rpm {
            for &damping_ns_per_m in &p.dampings_ns_per_m {
                for &seed in &p.seeds {
                    out.push(RunSpec { speed_rpm, damping_ns_per_m, seed, ..base.clone() });
                }
            }
        }
        out
    }

    fn reduce(_p: &SweepParams, spec: &RunSpec, run: Result<RunResult, SimError>) -> SweepCell {
        let (indices, error) = match run {
            Ok(r) => (Some(Indices::of_run(&r)), None),
            Err(e) => (None, Some(error_json(&e))),
        };
        SweepCell {
            speed_rpm: spec.speed_rpm,
            damping_ns_per_m: spec.damping_ns_per_m,
            seed: spec.seed,
            indices,
            error,
        }
    }

    fn static_data(p: &SweepParams, _base: &RunSpec) -> Map<String, Value> {
        let mut m = Map::new();
        m.insert("indices".into(), serde_json::to_value(INDEX_INFO).expect("index info serialises"));
        m.insert(
            "grid".into(),
            json!({ "speeds_rpm": p.speeds_rpm, "dampings_ns_per_m": p.dampings_ns_per_m, "seeds": p.seeds }),
        );
        m
    }

    fn summary(p: &SweepParams, _base: &RunSpec, cells: &[SweepCell]) -> Value {
        let points: Vec<Value> = cells
            .chunks(p.seeds.len().max(1))
            .map(|group| {
                let (finished, spreads, stopped) =
                    index_point_summary(group.iter().map(|c| (c.seed, c.indices.as_ref(), c.error.as_ref())));
                json!({
                    "speed_rpm": group[0].speed_rpm,
                    "damping_ns_per_m": group[0].damping_ns_per_m,
                    "finished": finished,
                    "indices": spreads,
                    "stopped": stopped,
                })
            })
            .collect();
        json!({ "seeds": p.seeds, "points": points })
    }

    /// The six indices.
    fn kept_values_per_cell(_p: &SweepParams, _base: &RunSpec) -> u64 {
        crate::analysis::indices::INDEX_INFO.len() as u64
    }

    /// Per grid point its coordinates, count and six spreads of five numbers, with room for
    /// its stopped seeds.
    fn summary_values(p: &SweepParams, _base: &RunSpec) -> u64 {
        (p.speeds_rpm.len() * p.dampings_ns_per_m.len()) as u64 * 96 + p.seeds.len() as u64
    }
}

/// The sweep run directly, without a plan: each (speed, damping) point's indices on the base's own
/// seed, as the speed benchmarks and the paper-finding tests run it.
/// One grid point of a speed × damping study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepPoint {
    pub speed_rpm: f64,
    pub damping_ns_per_m: f64,
    /// The run's indices, or why it stopped (e.g. rotor–stator contact).
    pub indices: Result<Indices, SimError>,
}

/// Runs `base` at every (speed, damping) pair, speeds outer, dampings inner.
pub fn speed_damping_sweep(base: &RunSpec, speeds_rpm: &[f64], dampings_ns_per_m: &[f64]) -> Vec<SweepPoint> {
    let cells: Vec<usize> = (0..speeds_rpm.len() * dampings_ns_per_m.len()).collect();
    speed_damping_cells(base, speeds_rpm, dampings_ns_per_m, &cells)
}

/// Runs only the given cells of the speed × damping grid (cell i is speed i / D, damping i mod D
/// for D dampings), in the order given: one shard of [`speed_damping_sweep`], with the same
/// result for each cell.
pub fn speed_damping_cells(
    base: &RunSpec,
    speeds_rpm: &[f64],
    dampings_ns_per_m: &[f64],
    cells: &[usize],
) -> Vec<SweepPoint> {
    let d = dampings_ns_per_m.len();
    let specs: Vec<RunSpec> = cells
        .iter()
        .map(|&i| RunSpec { speed_rpm: speeds_rpm[i / d], damping_ns_per_m: dampings_ns_per_m[i % d], ..base.clone() })
        .collect();
    let results = run_all(&specs);
    specs
        .iter()
        .zip(results)
        .map(|(s, r)| SweepPoint { speed_rpm: s.speed_rpm, damping_ns_per_m: s.damping_ns_per_m, indices: r })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::{Study, StudyRequest};
    use super::*;

    #[test]
    fn the_cells_are_speeds_then_dampings_then_seeds() {
        let mut req = StudyRequest::defaults(Study::Sweep);
        req.set("speeds_rpm", "100,700").unwrap();
        req.set("dampings_ns_per_m", "1200,2300,3600").unwrap();
        req.set("seeds", "4,5").unwrap();
        let plan = req.plan(&RunSpec::default()).unwrap();
        assert_eq!(plan.cells.len(), 12);
        let c7 = &plan.cells[7];
        // 7 = (speed 1 × 3 + damping 0) × 2 + seed 1
        assert_eq!((c7.speed_rpm, c7.damping_ns_per_m, c7.seed), (700.0, 1200.0, 5));
        assert_eq!(plan.cells[0].duration_s, RunSpec::default().duration_s);
    }

    #[test]
    fn a_cell_holds_its_runs_indices_and_the_summary_their_spread() {
        let base = RunSpec { duration_s: 2.0, transient_s: 1.0, ..RunSpec::default() };
        let mut req = StudyRequest::defaults(Study::Sweep);
        req.set("speeds_rpm", "300").unwrap();
        req.set("dampings_ns_per_m", "2300").unwrap();
        req.set("seeds", "1,2").unwrap();
        let plan = req.plan(&base).unwrap();
        let cells = plan.run_cells(&[0, 1]);
        for (k, cell) in cells.iter().enumerate() {
            let direct = Indices::of_run(&crate::solver::simulate(&plan.cells[k], &mut ()).unwrap());
            let got: Indices = serde_json::from_value(cell["indices"].clone()).unwrap();
            assert_eq!(got, direct);
            assert_eq!(cell["seed"], k as u64 + 1);
        }
        let summary = plan.summary(&cells).unwrap();
        let p = &summary["points"][0];
        assert_eq!(p["finished"], 2);
        let a = cells[0]["indices"]["sprung_accel_rms_mps2"].as_f64().unwrap();
        let b = cells[1]["indices"]["sprung_accel_rms_mps2"].as_f64().unwrap();
        let s = &p["indices"]["sprung_accel_rms_mps2"];
        assert_eq!(s["mean"].as_f64().unwrap(), (a + b) / 2.0);
        assert_eq!(s["min"].as_f64().unwrap(), a.min(b));
        assert!((s["std"].as_f64().unwrap() - (a - b).abs() / 2f64.sqrt()).abs() < 1e-12 * a.max(b));
    }
}
