//! `hddas compare`: the traditional models against HDD-AS under the same road and seed (paper
//! Fig. 14), as a table, CSV, JSON and a figure of the ratios per index.

use clap::Args;
use hddas_core::analysis::indices::INDEX_INFO;
use hddas_core::analysis::studies::{ModelComparison, compare_models};
use hddas_core::analysis::study::{Study, StudyRequest};
use serde_json::{Value, json};

use super::study_figure::{Guide, Panel, Series, render};
use super::study_output::{OutputArgs, csv_preamble, write_outputs};
use super::{CliError, SpecArgs};
use crate::share_query::share_query;

/// Traditional models against HDD-AS (paper Fig. 14).
#[derive(Debug, Clone, Args)]
pub struct CompareArgs {
    #[command(flatten)]
    pub spec: SpecArgs,
    /// Road seeds to compare on, comma-separated (default: the spec's own seed); with several,
    /// each index and ratio is reported as its mean and spread over the seeds.
    #[arg(long, value_delimiter = ',')]
    pub seeds: Vec<u64>,
    /// Print the comparison as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub out: OutputArgs,
}

pub fn run(args: &CompareArgs) -> Result<(), CliError> {
    let mut base = args.spec.build()?;
    if args.seeds.len() > 1 {
        return run_seeds(args, &base);
    }
    if let Some(&seed) = args.seeds.first() {
        base.seed = seed;
        base.validate()?;
    }
    let cmp = compare_models(&base)?;
    let query = share_query(&base);
    let report = json!({ "study": "compare", "base": base, "query": query, "comparison": cmp });
    write_outputs(&args.out, || csv(&query, &cmp), &report, || svg(&cmp))?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report).unwrap_or_default());
        return Ok(());
    }
    println!("{:<30} {:>22} {:>22}", "index", "traditional-3dof/hdd-as", "traditional-2dof/hdd-as");
    for (name, r3, r2) in &cmp.ratios {
        println!("{name:<30} {r3:>22.4} {r2:>22.4}");
    }
    Ok(())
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

/// One panel: each traditional model's ratio against the index number (1–6, report order), with
/// the ratio 1 (same as HDD-AS) drawn as a guide.
fn svg(cmp: &ModelComparison) -> Result<String, CliError> {
    let line = |pick: fn(&(String, f64, f64)) -> f64| -> Vec<(f64, f64)> {
        cmp.ratios.iter().enumerate().map(|(k, r)| ((k + 1) as f64, pick(r))).collect()
    };
    let names: Vec<String> = INDEX_INFO.iter().enumerate().map(|(k, i)| format!("{} = {}", k + 1, i.label)).collect();
    let panel = Panel {
        title: "Traditional / HDD-AS index ratio".into(),
        x_label: format!("index (1–6: {})", names.join("; ")),
        y_label: "ratio (1)".into(),
        series: vec![
            Series { name: "traditional-3dof / hdd-as".into(), points: line(|r| r.1) },
            Series { name: "traditional-2dof / hdd-as".into(), points: line(|r| r.2) },
        ],
        marks: Vec::new(),
        guides: vec![Guide { vertical: false, at: 1.0, label: "same as HDD-AS".into() }],
    };
    render(&[panel], 1)
}

/// Several seeds: the three models on every seed (the one study definition), each index's and
/// each ratio's mean and spread over the seeds.
fn run_seeds(args: &CompareArgs, base: &hddas_core::RunSpec) -> Result<(), CliError> {
    let mut request = StudyRequest::defaults(Study::Compare);
    request.set("seeds", &args.seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(","))?;
    let plan = request.plan(base)?;
    let cells = plan.run_cells(&(0..plan.cells.len()).collect::<Vec<_>>());
    let summary = plan.summary(&cells).map_err(CliError::Usage)?;
    let query = share_query(base);
    let report = json!({ "study": "compare", "base": base, "query": query, "seeds": args.seeds, "cells": cells, "summary": summary });
    let stat = |v: &Value, k: &str| v[k].as_f64();
    let csv = || {
        let seeds = args.seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(";");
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
        let line = |key: &str, pick: &dyn Fn(&Value) -> Option<f64>| -> Vec<(f64, f64)> {
            (0..INDEX_INFO.len()).filter_map(|k| Some(((k + 1) as f64, pick(&summary["ratios"][k][key])?))).collect()
        };
        let mut series = Vec::new();
        for (key, name) in [
            ("traditional_3dof_over_hdd_as", "traditional-3dof / hdd-as"),
            ("traditional_2dof_over_hdd_as", "traditional-2dof / hdd-as"),
        ] {
            series.push(Series {
                name: format!("{name} (mean of {} seeds)", args.seeds.len()),
                points: line(key, &|s| stat(s, "mean")),
            });
            series.push(Series {
                name: format!("{name}: mean − 1 std"),
                points: line(key, &|s| Some(stat(s, "mean")? - stat(s, "std")?)),
            });
            series.push(Series {
                name: format!("{name}: mean + 1 std"),
                points: line(key, &|s| Some(stat(s, "mean")? + stat(s, "std")?)),
            });
        }
        let names: Vec<String> =
            INDEX_INFO.iter().enumerate().map(|(k, i)| format!("{} = {}", k + 1, i.label)).collect();
        let panel = Panel {
            title: "Traditional / HDD-AS index ratio".into(),
            x_label: format!("index (1–6: {})", names.join("; ")),
            y_label: "ratio (1)".into(),
            series,
            marks: Vec::new(),
            guides: vec![Guide { vertical: false, at: 1.0, label: "same as HDD-AS".into() }],
        };
        render(&[panel], 1)
    };
    write_outputs(&args.out, csv, &report, svg)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report).unwrap_or_default());
        return Ok(());
    }
    println!("{:<30} {:>26} {:>26}", "index", "trad-3dof/hdd-as mean±std", "trad-2dof/hdd-as mean±std");
    for (k, info) in INDEX_INFO.iter().enumerate() {
        let r = &summary["ratios"][k];
        let show = |s: &Value| {
            format!("{:.4} ± {:.4}", stat(s, "mean").unwrap_or(f64::NAN), stat(s, "std").unwrap_or(f64::NAN))
        };
        println!(
            "{:<30} {:>26} {:>26}",
            info.name,
            show(&r["traditional_3dof_over_hdd_as"]),
            show(&r["traditional_2dof_over_hdd_as"])
        );
    }
    Ok(())
}
