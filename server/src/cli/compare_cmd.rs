//! `hddas compare`: the traditional models against HDD-AS under the same road and seed (paper
//! Fig. 14), as a table, CSV, JSON and a figure of the ratios per index.

use clap::Args;
use hddas_core::analysis::indices::INDEX_INFO;
use hddas_core::analysis::studies::{ModelComparison, compare_models};
use serde_json::json;

use super::study_figure::{Guide, Panel, Series, render};
use super::study_output::{OutputArgs, csv_preamble, write_outputs};
use super::{CliError, SpecArgs};
use crate::share_query::share_query;

/// Traditional models against HDD-AS (paper Fig. 14).
#[derive(Debug, Clone, Args)]
pub struct CompareArgs {
    #[command(flatten)]
    pub spec: SpecArgs,
    /// Print the comparison as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub out: OutputArgs,
}

pub fn run(args: &CompareArgs) -> Result<(), CliError> {
    let base = args.spec.build()?;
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
