//! `hddas compare`: the traditional models against HDD-AS under the same road and seed (paper
//! Fig. 14), as a table, CSV, JSON and a figure of the ratios per index. Its cells are the study's
//! (`hddas_core::analysis::study::compare`: models outer, seeds inner), run the same with one seed
//! or several; `--shard K/N` runs one slice of them for `hddas merge`.

use clap::Args;
use hddas_core::RunSpec;
use hddas_core::analysis::indices::INDEX_INFO;
use hddas_core::analysis::study::compare::{CompareCell, ModelComparison};
use serde_json::{Value, json};

use super::shard_file::ShardArgs;
use super::study_args::{CompareStudy, StudyParamArgs, StudyRun};
use super::study_figure::{Axis, BarMember, Bars, Figure, Guide, Panel, caption, render};
use super::study_output::{OutputArgs, csv_preamble, write_outputs};
use super::{CliError, SpecArgs};
use crate::payload::share_query::share_query;

/// Traditional models against HDD-AS (paper Fig. 14).
#[derive(Debug, Clone, Args)]
pub struct CompareArgs {
    #[command(flatten)]
    pub spec: SpecArgs,
    /// The study's parameters (`--seeds`), from its table.
    #[command(flatten)]
    pub params: StudyParamArgs<CompareStudy>,
    /// Print the comparison as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub out: OutputArgs,
    #[command(flatten)]
    pub sharding: ShardArgs,
}

/// What the outputs name: the base spec (its seed the one `--seeds` gave, if one) and the seeds
/// given (none: the base spec's own seed).
struct CompareParams {
    base: RunSpec,
    seeds: Vec<u64>,
}

impl CompareParams {
    fn of(run: &StudyRun) -> Self {
        let seeds = run.seeds_given();
        let mut base = run.base().clone();
        if let [seed] = seeds[..] {
            base.seed = seed;
        }
        Self { base, seeds }
    }
}

pub fn run(args: &CompareArgs) -> Result<(), CliError> {
    let run = args.params.run_on(&args.spec.build()?)?;
    match args.sharding.run_plan(&run, Default::default())? {
        Some(cells) => emit(&run, &cells, args.json, &args.out),
        None => Ok(()),
    }
}

/// The comparison's outputs from its params and every cell's result (a serialised
/// `CompareCell`), in grid order: shared by a whole run and `hddas merge`, so both write the same
/// bytes.
pub fn emit(run: &StudyRun, cells: &[Value], print_json: bool, out: &OutputArgs) -> Result<(), CliError> {
    let params = &CompareParams::of(run);
    if params.seeds.len() > 1 {
        return emit_seeds(run, params, cells, print_json, out);
    }
    let cmp = comparison_of(cells)?;
    let base = &params.base;
    let query = share_query(base);
    let report = json!({ "study": "compare", "base": base, "query": query, "comparison": cmp });
    write_outputs(out, || csv(&query, &cmp), &report, || svg(params, &cmp))?;
    if print_json {
        say!("{}", serde_json::to_string_pretty(&report).unwrap_or_default());
        return Ok(());
    }
    say!("{:<30} {:>22} {:>22}", "index", "traditional-3dof/hdd-as", "traditional-2dof/hdd-as");
    for (name, r3, r2) in &cmp.ratios {
        say!("{name:<30} {r3:>22.4} {r2:>22.4}");
    }
    Ok(())
}

/// One seed's three cells (HDD-AS, traditional 3-DOF, traditional 2-DOF) as the comparison: the
/// indices of each and the ratios traditional / HDD-AS. A run that stopped fails the comparison
/// with its error (the first in model order).
fn comparison_of(cells: &[Value]) -> Result<ModelComparison, CliError> {
    let mut indices = Vec::new();
    for value in cells {
        let cell: CompareCell = serde_json::from_value(value.clone())
            .map_err(|e| CliError::Usage(format!("a compare cell cannot be read: {e}")))?;
        match (cell.indices, cell.error) {
            (Some(ix), _) => indices.push(ix),
            (None, error) => return Err(CliError::Cell(error.unwrap_or_default())),
        }
    }
    let [hdd, three, two] = indices[..] else {
        return Err(CliError::Usage(format!("one seed's comparison has 3 cells, not {}", indices.len())));
    };
    Ok(ModelComparison::of(hdd, three, two))
}

fn csv(query: &str, cmp: &ModelComparison) -> String {
    let mut text = csv_preamble("compare", query, &[("models", "hdd-as;traditional-3dof;traditional-2dof".into())]);
    text.push_str("index,unit,hdd_as,traditional_3dof,traditional_2dof,traditional_3dof_over_hdd_as,traditional_2dof_over_hdd_as\n");
    let rows = cmp.hdd_as.entries().into_iter().zip(cmp.traditional_3dof.entries()).zip(cmp.traditional_2dof.entries());
    for ((((name, h), (_, t3)), (_, t2)), info) in rows.zip(INDEX_INFO) {
        text.push_str(&format!("{name},{},{h},{t3},{t2},{},{}\n", info.unit, t3 / h, t2 / h));
    }
    text
}

/// The comparison's figure: per index (a group, its full name under it), one bar per traditional
/// model, its ratio to HDD-AS (with `spread`, a whisker per bar), from 0, the ratio 1 dashed.
fn ratio_figure(
    params: &CompareParams,
    members: Vec<BarMember>,
    spread_note: Option<String>,
) -> Result<String, CliError> {
    let base = &params.base;
    let grid = match spread_note {
        Some(note) => format!("models hdd-as, traditional-3dof, traditional-2dof; {note}"),
        None => "models hdd-as, traditional-3dof, traditional-2dof".into(),
    };
    let panel = Panel {
        title: "Traditional models against HDD-AS: index ratio".into(),
        x: Axis::linear("index"),
        y: Axis::from_zero("traditional / HDD-AS (ratio, 1)"),
        bars: Some(Bars { categories: INDEX_INFO.iter().map(|i| i.label.to_string()).collect(), members }),
        guides: vec![Guide { vertical: false, at: 1.0, label: "ratio 1: same as HDD-AS".into() }],
        ..Panel::default()
    };
    let caption = caption("compare", &grid, base, &params.seeds, &share_query(base));
    render(&Figure { panels: vec![panel], columns: 1, caption })
}

/// One seed: each traditional model's ratio per index.
fn svg(params: &CompareParams, cmp: &ModelComparison) -> Result<String, CliError> {
    let member = |name: &str, pick: fn(&(String, f64, f64)) -> f64| BarMember {
        name: name.into(),
        values: cmp.ratios.iter().map(pick).collect(),
        spread: None,
    };
    ratio_figure(
        params,
        vec![member("traditional-3dof / hdd-as", |r| r.1), member("traditional-2dof / hdd-as", |r| r.2)],
        None,
    )
}

/// Several seeds: each index's and each ratio's mean and spread over the seeds.
fn emit_seeds(
    run: &StudyRun,
    params: &CompareParams,
    cells: &[Value],
    print_json: bool,
    out: &OutputArgs,
) -> Result<(), CliError> {
    let summary = run.plan.summary(cells).map_err(CliError::Usage)?;
    let (base, seeds) = (&params.base, &params.seeds);
    let query = share_query(base);
    let report =
        json!({ "study": "compare", "base": base, "query": query, "seeds": seeds, "cells": cells, "summary": summary });
    let stat = |v: &Value, k: &str| v[k].as_f64();
    let csv = || {
        let seeds = seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(";");
        let mut text = csv_preamble(
            "compare",
            &query,
            &[
                ("models", "hdd-as;traditional-3dof;traditional-2dof".into()),
                ("seeds", seeds),
                ("spread", "mean, sample std (n - 1), min, max over the seeds that finished".into()),
            ],
        );
        let cols = [
            "hdd_as",
            "traditional_3dof",
            "traditional_2dof",
            "traditional_3dof_over_hdd_as",
            "traditional_2dof_over_hdd_as",
        ];
        let header: Vec<String> =
            cols.iter().flat_map(|c| ["mean", "std", "min", "max"].map(|s| format!("{c}_{s}"))).collect();
        text.push_str(&format!("index,unit,{},complete_seeds\n", header.join(",")));
        for (k, info) in INDEX_INFO.iter().enumerate() {
            let mut spreads: Vec<&Value> = (0..3).map(|m| &summary["models"][m]["indices"][info.name]).collect();
            spreads.push(&summary["ratios"][k]["traditional_3dof_over_hdd_as"]);
            spreads.push(&summary["ratios"][k]["traditional_2dof_over_hdd_as"]);
            let values: Vec<String> = spreads
                .iter()
                .flat_map(|s| ["mean", "std", "min", "max"].map(|key| super::study_output::cell(stat(s, key))))
                .collect();
            text.push_str(&format!("{},{},{},{}\n", info.name, info.unit, values.join(","), summary["complete_seeds"]));
        }
        text
    };
    let svg = || {
        let member = |key: &str, name: &str| {
            let at = |k: usize, stat_name: &str| stat(&summary["ratios"][k][key], stat_name).unwrap_or(f64::NAN);
            BarMember {
                name: format!("{name} (mean)"),
                values: (0..INDEX_INFO.len()).map(|k| at(k, "mean")).collect(),
                spread: Some(
                    (0..INDEX_INFO.len())
                        .map(|k| (at(k, "mean") - at(k, "std"), at(k, "mean") + at(k, "std")))
                        .collect(),
                ),
            }
        };
        ratio_figure(
            params,
            vec![
                member("traditional_3dof_over_hdd_as", "traditional-3dof / hdd-as"),
                member("traditional_2dof_over_hdd_as", "traditional-2dof / hdd-as"),
            ],
            Some(format!("bars the mean over {} seeds, whiskers ± 1 sample std", seeds.len())),
        )
    };
    write_outputs(out, csv, &report, svg)?;
    if print_json {
        say!("{}", serde_json::to_string_pretty(&report).unwrap_or_default());
        return Ok(());
    }
    say!("{:<30} {:>26} {:>26}", "index", "trad-3dof/hdd-as mean±std", "trad-2dof/hdd-as mean±std");
    for (k, info) in INDEX_INFO.iter().enumerate() {
        let r = &summary["ratios"][k];
        let show = |s: &Value| {
            format!("{:.4} ± {:.4}", stat(s, "mean").unwrap_or(f64::NAN), stat(s, "std").unwrap_or(f64::NAN))
        };
        say!(
            "{:<30} {:>26} {:>26}",
            info.name,
            show(&r["traditional_3dof_over_hdd_as"]),
            show(&r["traditional_2dof_over_hdd_as"])
        );
    }
    Ok(())
}
