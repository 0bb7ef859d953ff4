//! `hddas campbell`: a fine speed sweep × road seeds drawn as a Campbell diagram (frequency ×
//! speed, colour = amplitude spectral density) of e, the vertical UMP, F_x and T_L, with the
//! linear model's natural frequencies and the rotor orders (1×, p×, 6p×, slot order) over it.
//! `--shard K/N` runs one slice of the speeds × seeds grid for `hddas merge`.

use clap::Args;
use hddas_core::analysis::campbell::{
    CAMPBELL_SEGMENT_S, CAMPBELL_SIGNALS, CampbellCell, EXTRA_ORDER, campbell_frequencies_hz, mean_over_seeds,
    natural_frequencies_hz, order_seen, rotor_orders_hz,
};
use hddas_core::analysis::study::campbell::{Campbell, CampbellCell as StudyCell, CampbellParams};
use serde_json::{Value, json};

use super::shard_file::ShardArgs;
use super::study_args::{CampbellStudy, StudyParamArgs, StudyRun};
use super::study_figure::{Axis, Figure, Heat, Panel, Series, caption, display_unit, list_caption, render};
use super::study_output::{OutputArgs, cell, csv_preamble, list, write_outputs};
use super::{CliError, SpecArgs};
use crate::payload::share_query::share_query;

#[derive(Debug, Clone, Args)]
pub struct CampbellArgs {
    #[command(flatten)]
    pub spec: SpecArgs,
    /// The study's parameters (`--from-rpm`, `--to-rpm`, `--speed-count`, `--seeds`,
    /// `--figure-max-hz`), from its table.
    #[command(flatten)]
    pub params: StudyParamArgs<CampbellStudy>,
    /// Print the diagram as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub out: OutputArgs,
    #[command(flatten)]
    pub sharding: ShardArgs,
}

pub fn run(args: &CampbellArgs) -> Result<(), CliError> {
    // The one study definition (`hddas_core::analysis::study::campbell`) checks the parameters,
    // spaces the speeds and gives the cells (speeds outer, seeds inner).
    let run = args.params.run_on(&args.spec.build()?)?;
    match args.sharding.run_plan(&run, Default::default())? {
        Some(cells) => emit(&run, &cells, args.json, &args.out),
        None => Ok(()),
    }
}

/// A study cell as the tables read it (`CampbellCell`: the error as its message).
fn cells_of(values: &[Value]) -> Result<Vec<CampbellCell>, CliError> {
    values
        .iter()
        .map(|v| {
            serde_json::from_value::<StudyCell>(v.clone())
                .map(|c| c.to_core())
                .map_err(|e| CliError::Usage(format!("a campbell cell cannot be read: {e}")))
        })
        .collect()
}

/// What the diagram's outputs name: the base spec and the study's typed parameters.
struct Params<'a> {
    base: &'a hddas_core::RunSpec,
    speeds_rpm: Vec<f64>,
    seeds: Vec<u64>,
    figure_max_hz: f64,
}

/// The diagram's outputs from every cell in grid order (speeds outer, seeds inner): shared by a
/// whole run and `hddas merge`, so both write the same bytes.
pub fn emit(run: &StudyRun, cells: &[Value], print_json: bool, out: &OutputArgs) -> Result<(), CliError> {
    let cells = &cells_of(cells)?;
    let p: CampbellParams = run.typed::<Campbell>()?;
    let params = &Params { base: run.base(), speeds_rpm: p.speeds_rpm, seeds: p.seeds, figure_max_hz: p.figure_max_hz };
    let freqs = campbell_frequencies_hz(params.base);
    let (table, finished) = mean_over_seeds(cells, params.speeds_rpm.len(), freqs.len());
    let orders: Vec<_> = params.speeds_rpm.iter().map(|&n| rotor_orders_hz(params.base, n)).collect();
    let naturals: Vec<_> = params.speeds_rpm.iter().map(|&n| natural_frequencies_hz(params.base, n)).collect();
    let query = share_query(params.base);
    let signals: Vec<Value> = CAMPBELL_SIGNALS
        .iter()
        .zip(&table)
        .map(|(s, t)| json!({ "name": s.name(), "unit": format!("{}/√Hz", s.unit()), "asd_by_speed": t }))
        .collect();
    let stopped: Vec<Value> = cells
        .iter()
        .filter_map(|c| c.asd.as_ref().err().map(|e| json!({ "speed_rpm": c.speed_rpm, "seed": c.seed, "error": e })))
        .collect();
    let report = json!({
        "study": "campbell",
        "base": params.base,
        "query": query,
        "speeds_rpm": params.speeds_rpm,
        "seeds": params.seeds,
        "segment_s": CAMPBELL_SEGMENT_S,
        "frequency_hz": freqs,
        "finished_seeds": finished,
        "stopped": stopped,
        "signals": signals,
        "rotor_orders_hz": orders.iter().map(|o| o.iter().map(|(n, f)| json!({ "name": n, "frequency_hz": f })).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "natural_frequencies_hz": naturals.iter().map(|o| o.iter().map(|(n, f)| json!({ "name": n, "frequency_hz": f })).collect::<Vec<_>>()).collect::<Vec<_>>(),
    });
    let csv = || {
        let mut text = csv_preamble(
            "campbell",
            &query,
            &[
                ("speeds_rpm", list(&params.speeds_rpm)),
                ("seeds", params.seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(";")),
                ("segment_s", CAMPBELL_SEGMENT_S.to_string()),
                ("finished_seeds", finished.iter().map(usize::to_string).collect::<Vec<_>>().join(";")),
            ],
        );
        text.push_str("signal,unit,speed_rpm,frequency_hz,asd_mean\n");
        for (s, t) in CAMPBELL_SIGNALS.iter().zip(&table) {
            for (j, n) in params.speeds_rpm.iter().enumerate() {
                for (k, f) in freqs.iter().enumerate() {
                    text.push_str(&format!("{},{}/√Hz,{n},{f},{}\n", s.name(), s.unit(), cell(Some(t[j][k]))));
                }
            }
        }
        text
    };
    let svg = || {
        let shown: Vec<usize> = (0..freqs.len()).filter(|&k| freqs[k] <= params.figure_max_hz).collect();
        // The rotor orders are rays from the origin: drawn over the whole speed range and clipped
        // by the plot, each labelled where it leaves it.
        let mut lines: Vec<Series> = (0..4)
            .map(|o| Series {
                name: orders.first().map_or(String::new(), |first| first[o].0.clone()),
                points: params.speeds_rpm.iter().zip(&orders).map(|(n, ord)| (*n, ord[o].1)).collect(),
                ..Series::default()
            })
            .collect();
        let modes = naturals.first().map_or(0, Vec::len);
        lines.extend((0..modes).map(|m| {
            Series {
                name: format!("f_n {}", naturals[0][m].0),
                points: params
                    .speeds_rpm
                    .iter()
                    .zip(&naturals)
                    .map(|(n, nat)| (*n, nat[m].1))
                    .filter(|p| p.1 >= 0.0 && p.1 <= params.figure_max_hz)
                    .collect(),
                dashed: true,
                ..Series::default()
            }
        }));
        let panels: Vec<Panel> = CAMPBELL_SIGNALS
            .iter()
            .zip(&table)
            .map(|(s, t)| {
                // The Run view's units (mm for the eccentricity): 20 log₁₀ of the scaled ASD.
                let (scale, unit) = display_unit(s.unit());
                // The 12× order, where this signal's map shows it (core's rule, as the page's).
                let shown_map: Vec<Vec<f64>> = t.iter().map(|row| shown.iter().map(|&k| row[k]).collect()).collect();
                let shown_freqs: Vec<f64> = shown.iter().map(|&k| freqs[k]).collect();
                let mut series = lines.clone();
                if order_seen(&shown_map, &shown_freqs, &params.speeds_rpm, EXTRA_ORDER) {
                    series.push(Series::line(
                        format!("{EXTRA_ORDER}× (in the runs)"),
                        lines.len(),
                        params.speeds_rpm.iter().map(|&n| (n, EXTRA_ORDER * n / 60.0)).collect(),
                    ));
                }
                Panel {
                    title: format!("{} ASD", s.label()),
                    x: Axis::linear("motor speed (rpm)"),
                    y: Axis::linear("frequency (Hz)"),
                    series,
                    heat: Some(Heat {
                        x: params.speeds_rpm.clone(),
                        y: shown.iter().map(|&k| freqs[k]).collect(),
                        z_db: t
                            .iter()
                            .map(|row| shown.iter().map(|&k| 20.0 * (row[k] * scale).log10()).collect())
                            .collect(),
                        span_db: 60.0,
                        unit: format!("ASD (dB re 1 {unit}/√Hz)"),
                    }),
                    ..Panel::default()
                }
            })
            .collect();
        let grid = format!(
            "speed {} × {} (mean ASD), Welch {} s segments; colour over each panel's top 60 dB",
            list_caption(&params.speeds_rpm, "rpm"),
            if params.seeds.len() == 1 { "1 seed".to_string() } else { format!("{} seeds", params.seeds.len()) },
            CAMPBELL_SEGMENT_S
        );
        let caption = caption("campbell", &grid, params.base, &params.seeds, &query);
        render(&Figure { panels, columns: 2, caption })
    };
    write_outputs(out, csv, &report, svg)?;
    if print_json {
        say!("{}", serde_json::to_string_pretty(&report).unwrap_or_default());
        return Ok(());
    }
    say!(
        "campbell: {} speeds × {} seeds, {} bins of {} Hz; peak ASD per speed (frequency Hz):",
        params.speeds_rpm.len(),
        params.seeds.len(),
        freqs.len(),
        1.0 / CAMPBELL_SEGMENT_S
    );
    say!("{:>8} {:>6} {}", "rpm", "seeds", CAMPBELL_SIGNALS.map(|s| format!("{:>22}", s.name())).join(""));
    for (j, n) in params.speeds_rpm.iter().enumerate() {
        let peaks: Vec<String> = table
            .iter()
            .map(|t| {
                let k = (1..freqs.len()).max_by(|&a, &b| t[j][a].total_cmp(&t[j][b])).unwrap_or(0);
                format!("{:>22}", format!("{:.1}", freqs[k]))
            })
            .collect();
        say!("{n:>8.1} {:>6} {}", finished[j], peaks.join(""));
    }
    Ok(())
}
