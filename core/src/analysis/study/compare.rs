//! The traditional quarter-car models against HDD-AS (paper Fig. 14): the three model variants
//! on the same road and seed, and the ratio of each index traditional / HDD-AS.

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value, json};

use super::spread::Spread;
use super::{ParamInfo, ParamValues, StudyDef, StudyInfo, error_json, index_point_summary, seeds_param};
use crate::analysis::indices::{INDEX_INFO, Indices};
use crate::analysis::parallel::run_all;
use crate::run_spec::{ModelVariant, RunSpec, SpecError};
use crate::solver::{RunResult, SimError};

pub static INFO: StudyInfo = StudyInfo {
    study: super::Study::Compare,
    name: "compare",
    title: "Traditional models against HDD-AS",
    figure: "Fig. 14",
    description: "The three model variants on the same road and seed, and each index's ratio traditional / HDD-AS.",
    params: &PARAMS,
};

static PARAMS: [ParamInfo; 1] = [seeds_param(&[], "the run spec's own seed: one road, as the paper's figure")];

#[derive(Debug, Clone, PartialEq)]
pub struct CompareParams {
    pub seeds: Vec<u64>,
}

/// One cell: one model's run on one seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CompareCell {
    pub model: ModelVariant,
    pub seed: u64,
    pub indices: Option<Indices>,
    pub error: Option<Value>,
}

pub struct Compare;

impl StudyDef for Compare {
    type Params = CompareParams;
    type Cell = CompareCell;

    fn params(values: &ParamValues, _base: &RunSpec) -> Result<CompareParams, SpecError> {
        Ok(CompareParams { seeds: values.whole_list("seeds") })
    }

    /// Models outer (HDD-AS, traditional 3-DOF, traditional 2-DOF), seeds inner.
    fn cells(p: &CompareParams, base: &RunSpec) -> Vec<RunSpec> {
        ModelVariant::ALL
            .iter()
            .flat_map(|&model| p.seeds.iter().map(move |&seed| RunSpec { model, seed, ..base.clone() }))
            .collect()
    }

    fn reduce(_p: &CompareParams, spec: &RunSpec, run: Result<RunResult, SimError>) -> CompareCell {
        let (indices, error) = match run {
            Ok(r) => (Some(Indices::of_run(&r)), None),
            Err(e) => (None, Some(error_json(&e))),
        };
        CompareCell { model: spec.model, seed: spec.seed, indices, error }
    }

    fn static_data(_p: &CompareParams, _base: &RunSpec) -> Map<String, Value> {
        let mut m = Map::new();
        m.insert("indices".into(), serde_json::to_value(INDEX_INFO).expect("index info serialises"));
        m.insert("models".into(), json!(ModelVariant::ALL.map(ModelVariant::name)));
        m
    }

    /// Per model, each index's spread over its finished seeds; per index, the spread of the
    /// ratios traditional / HDD-AS over the seeds on which all three models finished.
    fn summary(p: &CompareParams, _base: &RunSpec, cells: &[CompareCell]) -> Value {
        let s = p.seeds.len();
        let by_model: Vec<&[CompareCell]> = cells.chunks(s.max(1)).collect();
        let models: Vec<Value> = by_model
            .iter()
            .zip(ModelVariant::ALL)
            .map(|(group, model)| {
                let (finished, spreads, stopped) =
                    index_point_summary(group.iter().map(|c| (c.seed, c.indices.as_ref(), c.error.as_ref())));
                json!({ "model": model.name(), "finished": finished, "indices": spreads, "stopped": stopped })
            })
            .collect();
        let complete: Vec<(Indices, Indices, Indices)> = (0..s)
            .filter_map(|j| {
                Some((by_model.first()?[j].indices?, by_model.get(1)?[j].indices?, by_model.get(2)?[j].indices?))
            })
            .collect();
        let ratios: Vec<Value> = INDEX_INFO
            .iter()
            .enumerate()
            .map(|(k, info)| {
                let r = |pick: fn(&(Indices, Indices, Indices)) -> Indices| -> Vec<f64> {
                    complete.iter().map(|t| pick(t).entries()[k].1 / t.0.entries()[k].1).collect()
                };
                json!({
                    "index": info.name,
                    "traditional_3dof_over_hdd_as": Spread::of(&r(|t| t.1)),
                    "traditional_2dof_over_hdd_as": Spread::of(&r(|t| t.2)),
                })
            })
            .collect();
        json!({ "seeds": p.seeds, "complete_seeds": complete.len(), "models": models, "ratios": ratios })
    }

    /// The six indices.
    fn kept_values_per_cell(_p: &CompareParams, _base: &RunSpec) -> u64 {
        INDEX_INFO.len() as u64
    }

    /// Per model six spreads, per index two ratio spreads (five numbers each), and the seeds.
    fn summary_values(p: &CompareParams, _base: &RunSpec) -> u64 {
        (ModelVariant::ALL.len() as u64 + 2) * INDEX_INFO.len() as u64 * 16 + 4 * p.seeds.len() as u64
    }
}

/// Index ratios traditional / HDD-AS under the same inputs (the paper's Fig. 14).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelComparison {
    pub hdd_as: Indices,
    pub traditional_3dof: Indices,
    pub traditional_2dof: Indices,
    /// (index name, traditional-3dof / hdd-as, traditional-2dof / hdd-as).
    pub ratios: Vec<(String, f64, f64)>,
}

/// Runs the three model variants on `base` and forms the ratios.
pub fn compare_models(base: &RunSpec) -> Result<ModelComparison, SimError> {
    let specs: Vec<RunSpec> = ModelVariant::ALL.iter().map(|&model| RunSpec { model, ..base.clone() }).collect();
    let mut out = run_all(&specs).into_iter();
    let (hdd, three, two) = (out.next().unwrap()?, out.next().unwrap()?, out.next().unwrap()?);
    Ok(ModelComparison::of(hdd, three, two))
}

impl ModelComparison {
    /// The comparison of the three models' indices: each traditional index over the HDD-AS one.
    pub fn of(hdd_as: Indices, traditional_3dof: Indices, traditional_2dof: Indices) -> Self {
        let ratios = hdd_as
            .entries()
            .iter()
            .zip(traditional_3dof.entries())
            .zip(traditional_2dof.entries())
            .map(|(((name, h), (_, t3)), (_, t2))| (name.to_string(), t3 / h, t2 / h))
            .collect();
        Self { hdd_as, traditional_3dof, traditional_2dof, ratios }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Study, StudyRequest};
    use super::*;

    #[test]
    fn one_seed_gives_the_ratios_of_compare_models() {
        let base = RunSpec { duration_s: 2.0, transient_s: 1.0, ..RunSpec::default() };
        let plan = StudyRequest::defaults(Study::Compare).plan(&base).unwrap();
        assert_eq!(plan.cells.len(), 3);
        let cells = plan.run_cells(&[0, 1, 2]);
        let summary = plan.summary(&cells).unwrap();
        let want = compare_models(&base).unwrap();
        for (k, (name, r3, r2)) in want.ratios.iter().enumerate() {
            let got = &summary["ratios"][k];
            assert_eq!(got["index"], name.as_str());
            assert_eq!(got["traditional_3dof_over_hdd_as"]["mean"].as_f64().unwrap(), *r3);
            assert_eq!(got["traditional_2dof_over_hdd_as"]["mean"].as_f64().unwrap(), *r2);
            assert!(got["traditional_2dof_over_hdd_as"]["std"].is_null());
        }
    }
}
