//! `hddas sweep`: the speed × damping grid (paper Figs. 11–12) from the command line, as a table,
//! CSV, JSON and the paper's figure (each index a line family: one line per damping against
//! speed; cells whose rotor touched the stator marked with the time of contact). `--shard K/N`
//! runs one slice of the grid for `hddas merge`.

use clap::Args;
use hddas_core::analysis::indices::INDEX_INFO;
use hddas_core::analysis::study::spread::Spread;
use hddas_core::analysis::study::sweep::{Sweep, SweepParams};
use serde_json::{Value, json};

use super::shard_file::ShardArgs;
use super::study_args::{StudyParamArgs, StudyRun, SweepStudy};
use super::study_figure::{Axis, Figure, Mark, Panel, Series, caption, display_unit, list_caption, render};
use super::study_output::{OutputArgs, cell, csv_preamble, list, write_outputs};
use super::{CliError, SpecArgs};
use crate::payload::share_query::share_query;

/// Speed × damping grid (paper Figs. 11–12).
#[derive(Debug, Clone, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub spec: SpecArgs,
    /// The study's parameters (`--speeds-rpm`, `--dampings-ns-per-m`, `--seeds`), from its table.
    #[command(flatten)]
    pub params: StudyParamArgs<SweepStudy>,
    /// Print the grid as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub out: OutputArgs,
    #[command(flatten)]
    pub sharding: ShardArgs,
}

/// What the outputs are made of: the grid (the study's own parameters, normalised), the base
/// spec, and the seeds given (none: the base spec's own seed, and the outputs of a sweep without
/// seeds).
struct Grid<'a> {
    base: &'a hddas_core::RunSpec,
    p: SweepParams,
    seeds: Vec<u64>,
}

impl Grid<'_> {
    /// Seeds per grid point.
    fn seed_count(&self) -> usize {
        self.seeds.len().max(1)
    }
}

/// A study cell (`SweepCell` JSON) as a point of the sweep's outputs: speed, damping, the seed
/// when `--seeds` was given, and `indices` as `{"Ok": …}` or `{"Err": the run error}`.
fn point_of(cell: &Value, seeded: bool) -> Value {
    let mut point = json!({ "speed_rpm": cell["speed_rpm"], "damping_ns_per_m": cell["damping_ns_per_m"] });
    if seeded {
        point["seed"] = cell["seed"].clone();
    }
    point["indices"] = match &cell["indices"] {
        Value::Null => {
            let mut err = cell["error"].clone();
            if let Value::Object(map) = &mut err {
                map.shift_remove("message");
            }
            json!({ "Err": err })
        }
        ok => json!({ "Ok": ok }),
    };
    point
}

pub fn run(args: &SweepArgs) -> Result<(), CliError> {
    let run = args.params.run_on(&args.spec.build()?)?;
    match args.sharding.run_plan(&run, Default::default())? {
        Some(cells) => emit(&run, &cells, args.json, &args.out),
        None => Ok(()),
    }
}

/// The sweep's outputs from its run and every cell (a `SweepCell`), in grid order: shared by a
/// whole run and `hddas merge`, so both write the same bytes.
pub fn emit(run: &StudyRun, cells: &[Value], print_json: bool, out: &OutputArgs) -> Result<(), CliError> {
    let params = &Grid { base: run.base(), p: run.typed::<Sweep>()?, seeds: run.seeds_given() };
    let seeded = !params.seeds.is_empty();
    let points: Vec<Value> = cells.iter().map(|c| point_of(c, seeded)).collect();
    let points = &points[..];
    let query = share_query(params.base);
    let mut report = json!({
        "study": "sweep",
        "base": params.base,
        "query": query,
        "speeds_rpm": params.p.speeds_rpm,
        "dampings_ns_per_m": params.p.dampings_ns_per_m,
        "points": points,
    });
    if params.seed_count() > 1 {
        let spread = spread_of(params, points);
        report["seeds"] = json!(params.seeds);
        report["spread"] = json!(spread.iter().map(GridSpread::to_json).collect::<Vec<_>>());
        write_outputs(out, || spread_csv(params, &query, &spread), &report, || spread_svg(params, &spread))?;
        if print_json {
            say!("{}", serde_json::to_string_pretty(&report).unwrap_or_default());
        } else {
            print_table(points);
        }
        return Ok(());
    }
    write_outputs(out, || csv(params, &query, points), &report, || svg(params, points))?;
    if print_json {
        say!("{}", serde_json::to_string_pretty(&report).unwrap_or_default());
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

fn csv(params: &Grid, query: &str, points: &[Value]) -> String {
    let mut text = csv_preamble(
        "sweep",
        query,
        &[("speeds_rpm", list(&params.p.speeds_rpm)), ("dampings_ns_per_m", list(&params.p.dampings_ns_per_m))],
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

/// The figure's caption: the grid, road, seeds, model, version and the share-link query.
fn figure_caption(params: &Grid) -> Vec<String> {
    let grid = format!(
        "speed {} × damping {}",
        list_caption(&params.p.speeds_rpm, "rpm"),
        list_caption(&params.p.dampings_ns_per_m, "N·s/m")
    );
    caption("sweep", &grid, params.base, &params.seeds, &share_query(params.base))
}

/// Six panels, one per index (in the Run view's units: lengths in mm): one line per damping
/// against speed; the cells whose rotor touched the stator marked at the top of the plot with
/// the time of contact, in their damping's colour.
fn svg(params: &Grid, points: &[Value]) -> Result<String, CliError> {
    let d = params.p.dampings_ns_per_m.len();
    let panels: Vec<Panel> = INDEX_INFO
        .iter()
        .enumerate()
        .map(|(k, info)| {
            let (scale, unit) = display_unit(info.unit);
            let series: Vec<Series> = params
                .p
                .dampings_ns_per_m
                .iter()
                .enumerate()
                .map(|(j, c)| {
                    Series::line(
                        format!("c = {c} N·s/m"),
                        j,
                        points
                            .iter()
                            .skip(j)
                            .step_by(d)
                            .filter_map(|p| Some((p["speed_rpm"].as_f64()?, indices_of(p)?[k] * scale)))
                            .collect(),
                    )
                })
                .collect();
            let marks = points
                .iter()
                .enumerate()
                .filter_map(|(i, p)| {
                    let t = contact_time_s(p)?;
                    let label = format!("contact {t:.2} s (c = {})", p["damping_ns_per_m"].as_f64()?);
                    Some(Mark { x: p["speed_rpm"].as_f64()?, y: None, label, color: i % d })
                })
                .collect();
            Panel {
                title: info.label.to_string(),
                x: Axis::linear("motor speed (rpm)"),
                y: Axis::linear(format!("{} ({unit})", info.label)),
                series,
                marks,
                ..Panel::default()
            }
        })
        .collect();
    render(&Figure { panels, columns: 2, caption: figure_caption(params) })
}

fn print_table(points: &[Value]) {
    say!(
        "{:>8} {:>8} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12}",
        "rpm",
        "c N·s/m",
        "f_d RMS mm",
        "F_d RMS N",
        "z̈_s m/s²",
        "e RMS mm",
        "σ F_x N",
        "σ T_L N·m"
    );
    for p in points {
        let (n, c) = (p["speed_rpm"].as_f64().unwrap_or(f64::NAN), p["damping_ns_per_m"].as_f64().unwrap_or(f64::NAN));
        match indices_of(p) {
            Some(ix) => say!(
                "{n:>8.0} {c:>8.0} {:>12.4} {:>12.2} {:>12.4} {:>12.4} {:>12.3} {:>12.4}",
                ix[0] * 1e3,
                ix[1],
                ix[2],
                ix[3] * 1e3,
                ix[4],
                ix[5]
            ),
            None => match contact_time_s(p) {
                Some(t) => say!("{n:>8.0} {c:>8.0}  run stopped: rotor touches the stator at t = {t:.4} s"),
                None => say!("{n:>8.0} {c:>8.0}  run stopped: {}", stopped(p)),
            },
        }
    }
}

/// One grid point's spread over its seeds.
struct GridSpread {
    speed_rpm: f64,
    damping_ns_per_m: f64,
    /// Per index (report order), over the seeds that finished.
    indices: Vec<Spread>,
    /// Seeds whose rotor touched the stator.
    contact_seeds: usize,
}

impl GridSpread {
    fn to_json(&self) -> Value {
        let indices: serde_json::Map<String, Value> =
            INDEX_INFO.iter().zip(&self.indices).map(|(i, s)| (i.name.to_string(), json!(s))).collect();
        json!({
            "speed_rpm": self.speed_rpm,
            "damping_ns_per_m": self.damping_ns_per_m,
            "finished_seeds": self.indices.first().map_or(0, |s| s.n),
            "contact_seeds": self.contact_seeds,
            "indices": indices,
        })
    }
}

/// Each grid point's spread (points in grid order, `seed_count` per grid point).
fn spread_of(params: &Grid, points: &[Value]) -> Vec<GridSpread> {
    points
        .chunks(params.seed_count())
        .map(|group| {
            let finished: Vec<[f64; 6]> = group.iter().filter_map(indices_of).collect();
            GridSpread {
                speed_rpm: group[0]["speed_rpm"].as_f64().unwrap_or(f64::NAN),
                damping_ns_per_m: group[0]["damping_ns_per_m"].as_f64().unwrap_or(f64::NAN),
                indices: (0..6).map(|k| Spread::of(&finished.iter().map(|v| v[k]).collect::<Vec<_>>())).collect(),
                contact_seeds: group.iter().filter(|p| contact_time_s(p).is_some()).count(),
            }
        })
        .collect()
}

/// With several seeds: one row per grid point, each index as mean, sample std, min and max over
/// the seeds that finished.
fn spread_csv(params: &Grid, query: &str, spread: &[GridSpread]) -> String {
    let seeds = params.seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(";");
    let mut text = csv_preamble(
        "sweep",
        query,
        &[
            ("speeds_rpm", list(&params.p.speeds_rpm)),
            ("dampings_ns_per_m", list(&params.p.dampings_ns_per_m)),
            ("seeds", seeds),
            ("spread", "mean, sample std (n - 1), min, max over the seeds that finished".into()),
        ],
    );
    let columns: Vec<String> =
        INDEX_INFO.iter().flat_map(|i| ["mean", "std", "min", "max"].map(|s| format!("{}_{s}", i.name))).collect();
    text.push_str(&format!("speed_rpm,damping_ns_per_m,finished_seeds,contact_seeds,{}\n", columns.join(",")));
    for g in spread {
        let values: Vec<String> = g.indices.iter().flat_map(|s| [s.mean, s.std, s.min, s.max].map(cell)).collect();
        text.push_str(&format!(
            "{},{},{},{},{}\n",
            g.speed_rpm,
            g.damping_ns_per_m,
            g.indices.first().map_or(0, |s| s.n),
            g.contact_seeds,
            values.join(",")
        ));
    }
    text
}

/// With several seeds: per index, one mean line per damping against speed, and its band (mean ±
/// one sample standard deviation) as two dashed lines in its colour.
fn spread_svg(params: &Grid, spread: &[GridSpread]) -> Result<String, CliError> {
    let d = params.p.dampings_ns_per_m.len();
    let panels: Vec<Panel> = INDEX_INFO
        .iter()
        .enumerate()
        .map(|(k, info)| {
            let (scale, unit) = display_unit(info.unit);
            let mut series = Vec::new();
            for (j, c) in params.p.dampings_ns_per_m.iter().enumerate() {
                let column = || spread.iter().skip(j).step_by(d);
                let line = |pick: &dyn Fn(&Spread) -> Option<f64>| -> Vec<(f64, f64)> {
                    column().filter_map(|g| Some((g.speed_rpm, pick(&g.indices[k])? * scale))).collect()
                };
                series.push(Series::line(format!("c = {c} N·s/m"), j, line(&|s| s.mean)));
                series.push(Series::band_edge(j, line(&|s| s.band().map(|b| b.0))));
                series.push(Series::band_edge(j, line(&|s| s.band().map(|b| b.1))));
            }
            series.push(Series::legend_note(format!("mean ± 1 std over {} seeds (dashed)", params.seeds.len()), 7));
            Panel {
                title: info.label.to_string(),
                x: Axis::linear("motor speed (rpm)"),
                y: Axis::linear(format!("{} ({unit})", info.label)),
                series,
                ..Panel::default()
            }
        })
        .collect();
    render(&Figure { panels, columns: 2, caption: figure_caption(params) })
}
