//! `hddas sweep`: the speed × damping grid (paper Figs. 11–12) from the command line, as a table,
//! CSV, JSON and the paper's figure (each index a line family: one line per damping against
//! speed; cells whose rotor touched the stator marked with the time of contact). `--shard K/N`
//! runs one slice of the grid for `hddas merge`.

use clap::Args;
use hddas_core::analysis::indices::INDEX_INFO;
use hddas_core::analysis::studies::speed_damping_cells;
use hddas_core::spec::RunSpec;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::shard_file::ShardArgs;
use super::study_figure::{Mark, Panel, Series, render};
use super::study_output::{OutputArgs, cell, csv_preamble, list, write_outputs};
use super::{CliError, SpecArgs};
use crate::share_query::share_query;

/// Speed × damping grid (paper Figs. 11–12).
#[derive(Debug, Clone, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub spec: SpecArgs,
    /// Motor speeds (rpm), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "100,200,300,400,500,600,700")]
    pub speeds_rpm: Vec<f64>,
    /// Damping coefficients (N·s/m), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1200,2300,3600")]
    pub dampings_ns_per_m: Vec<f64>,
    /// Print the grid as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub out: OutputArgs,
    #[command(flatten)]
    pub sharding: ShardArgs,
}

/// What a sweep is run on: its base spec and grid. A shard file carries it so merge can check it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepParams {
    pub base: RunSpec,
    pub speeds_rpm: Vec<f64>,
    pub dampings_ns_per_m: Vec<f64>,
}

/// Every grid point must itself be a valid spec; the first invalid one names its field.
fn check_grid(base: &RunSpec, speeds: &[f64], dampings: &[f64]) -> Result<(), CliError> {
    for &n in speeds {
        for &c in dampings {
            RunSpec { speed_rpm: n, damping_ns_per_m: c, ..base.clone() }.validate()?;
        }
    }
    if speeds.is_empty() || dampings.is_empty() {
        return Err(CliError::Usage("the grid needs at least one speed and one damping".into()));
    }
    Ok(())
}

pub fn run(args: &SweepArgs) -> Result<(), CliError> {
    let base = args.spec.build()?;
    check_grid(&base, &args.speeds_rpm, &args.dampings_ns_per_m)?;
    let params =
        SweepParams { base, speeds_rpm: args.speeds_rpm.clone(), dampings_ns_per_m: args.dampings_ns_per_m.clone() };
    let total = params.speeds_rpm.len() * params.dampings_ns_per_m.len();
    let cells = args.sharding.cells(total);
    let points = speed_damping_cells(&params.base, &params.speeds_rpm, &params.dampings_ns_per_m, &cells);
    let results: Vec<Value> = points.iter().map(|p| serde_json::to_value(p).unwrap_or_default()).collect();
    if args.sharding.write_if_sharded("sweep", &params, total, &cells, results.iter().cloned())? {
        return Ok(());
    }
    emit(&params, &results, args.json, &args.out)
}

/// The sweep's outputs from its params and every cell's result (a serialised `SweepPoint`), in
/// grid order: shared by a whole run and `hddas merge`, so both write the same bytes.
pub fn emit(params: &SweepParams, points: &[Value], print_json: bool, out: &OutputArgs) -> Result<(), CliError> {
    let query = share_query(&params.base);
    let report = json!({
        "study": "sweep",
        "base": params.base,
        "query": query,
        "speeds_rpm": params.speeds_rpm,
        "dampings_ns_per_m": params.dampings_ns_per_m,
        "points": points,
    });
    write_outputs(out, || csv(params, &query, points), &report, || svg(params, points))?;
    if print_json {
        println!("{}", serde_json::to_string_pretty(&report).unwrap_or_default());
    } else {
        print_table(points);
    }
    Ok(())
}

/// A cell's indices (report order), or None if its run stopped.
fn indices_of(point: &Value) -> Option<[f64; 6]> {
    let ok = point["indices"].get("Ok")?;
    let mut values = [0.0; 6];
    for (v, info) in values.iter_mut().zip(INDEX_INFO) {
        *v = ok[info.name].as_f64()?;
    }
    Some(values)
}

/// The time a cell's rotor touched the stator (s), if that is why it stopped.
fn contact_time_s(point: &Value) -> Option<f64> {
    let err = point["indices"].get("Err")?;
    (err["kind"] == "rotor-stator-contact").then(|| err["time_s"].as_f64()).flatten()
}

/// Why a cell's run stopped, in the words of its error kind (empty if it finished).
fn stopped(point: &Value) -> String {
    point["indices"].get("Err").and_then(|e| e["kind"].as_str()).unwrap_or("").to_string()
}

fn csv(params: &SweepParams, query: &str, points: &[Value]) -> String {
    let mut text = csv_preamble(
        "sweep",
        query,
        &[("speeds_rpm", list(&params.speeds_rpm)), ("dampings_ns_per_m", list(&params.dampings_ns_per_m))],
    );
    let names: Vec<&str> = INDEX_INFO.iter().map(|i| i.name).collect();
    text.push_str(&format!("speed_rpm,damping_ns_per_m,{},contact_time_s,stopped\n", names.join(",")));
    for p in points {
        let ix = indices_of(p);
        let values: Vec<String> = (0..6).map(|k| cell(ix.map(|v| v[k]))).collect();
        text.push_str(&format!(
            "{},{},{},{},{}\n",
            cell(p["speed_rpm"].as_f64()),
            cell(p["damping_ns_per_m"].as_f64()),
            values.join(","),
            cell(contact_time_s(p)),
            stopped(p)
        ));
    }
    text
}

/// Display scale of an index: lengths in mm (the paper's axes), the rest in their SI unit.
fn display(unit: &str) -> (f64, &str) {
    if unit == "m" { (1e3, "mm") } else { (1.0, unit) }
}

/// Six panels, one per index: one line per damping against speed, contact cells marked.
fn svg(params: &SweepParams, points: &[Value]) -> Result<String, CliError> {
    let d = params.dampings_ns_per_m.len();
    let panels: Vec<Panel> = INDEX_INFO
        .iter()
        .enumerate()
        .map(|(k, info)| {
            let (scale, unit) = display(info.unit);
            let series: Vec<Series> = params
                .dampings_ns_per_m
                .iter()
                .enumerate()
                .map(|(j, c)| Series {
                    name: format!("c = {c} N·s/m"),
                    points: points
                        .iter()
                        .skip(j)
                        .step_by(d)
                        .filter_map(|p| Some((p["speed_rpm"].as_f64()?, indices_of(p)?[k] * scale)))
                        .collect(),
                })
                .collect();
            let top = series.iter().flat_map(|s| s.points.iter().map(|p| p.1)).fold(0.0_f64, f64::max);
            let marks = points
                .iter()
                .filter_map(|p| {
                    let t = contact_time_s(p)?;
                    let label = format!("contact {t:.2} s (c = {})", p["damping_ns_per_m"].as_f64()?);
                    Some(Mark { x: p["speed_rpm"].as_f64()?, y: top, label })
                })
                .collect();
            Panel {
                title: info.label.to_string(),
                x_label: "motor speed (rpm)".into(),
                y_label: format!("{} ({unit})", info.label),
                series,
                marks,
                guides: Vec::new(),
            }
        })
        .collect();
    render(&panels, 2)
}

fn print_table(points: &[Value]) {
    println!(
        "{:>8} {:>8} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12}",
        "rpm", "c N·s/m", "f_d RMS mm", "F_d RMS N", "z̈_s m/s²", "e RMS mm", "σ F_x N", "σ T_L N·m"
    );
    for p in points {
        let (n, c) = (p["speed_rpm"].as_f64().unwrap_or(f64::NAN), p["damping_ns_per_m"].as_f64().unwrap_or(f64::NAN));
        match indices_of(p) {
            Some(ix) => println!(
                "{n:>8.0} {c:>8.0} {:>12.4} {:>12.2} {:>12.4} {:>12.4} {:>12.3} {:>12.4}",
                ix[0] * 1e3,
                ix[1],
                ix[2],
                ix[3] * 1e3,
                ix[4],
                ix[5]
            ),
            None => match contact_time_s(p) {
                Some(t) => println!("{n:>8.0} {c:>8.0}  run stopped: rotor touches the stator at t = {t:.4} s"),
                None => println!("{n:>8.0} {c:>8.0}  run stopped: {}", stopped(p)),
            },
        }
    }
}
