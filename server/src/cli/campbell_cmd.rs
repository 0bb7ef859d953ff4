//! `hddas campbell`: a fine speed sweep × road seeds drawn as a Campbell diagram (frequency ×
//! speed, colour = amplitude spectral density) of e, the vertical UMP, F_x and T_L, with the
//! linear model's natural frequencies and the rotor orders (1×, p×, 6p×, slot order) over it.
//! `--shard K/N` runs one slice of the speeds × seeds grid for `hddas merge`.

use clap::Args;
use hddas_core::analysis::campbell::{
    CAMPBELL_SEGMENT_S, CAMPBELL_SIGNALS, CampbellCell, EXTRA_ORDER, campbell_frequencies_hz, mean_over_seeds,
    natural_frequencies_hz, order_seen, rotor_orders_hz,
};
use hddas_core::analysis::study::campbell::{CampbellCell as StudyCell, speeds_between};
use hddas_core::analysis::study::{Study, StudyRequest};
use hddas_core::run_spec::RunSpec;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::shard_file::ShardArgs;
use super::study_figure::{Axis, Figure, Heat, Panel, Series, caption, display_unit, list_caption, render};
use super::study_output::{OutputArgs, cell, csv_preamble, list, write_outputs};
use super::{CliError, SpecArgs};
use crate::share_query::share_query;

#[derive(Debug, Clone, Args)]
pub struct CampbellArgs {
    #[command(flatten)]
    pub spec: SpecArgs,
    /// Lowest speed of the sweep (rpm); 50 rpm is the lowest the run spec allows.
    #[arg(long, default_value_t = 50.0)]
    pub from_rpm: f64,
    /// Highest speed of the sweep (rpm); 1000 rpm is the highest the run spec allows.
    #[arg(long, default_value_t = 1000.0)]
    pub to_rpm: f64,
    /// Number of evenly spaced speeds, ends included: 61 gives 15.8 rpm steps.
    #[arg(long, default_value_t = 61)]
    pub speed_count: usize,
    /// Road seeds each speed runs with, comma-separated (the diagram is their mean).
    #[arg(long, value_delimiter = ',', default_value = "1,2,3,4,5")]
    pub seeds: Vec<u64>,
    /// Highest frequency the figure draws (Hz); the tables hold every bin to the Nyquist frequency.
    #[arg(long, default_value_t = 200.0)]
    pub figure_max_hz: f64,
    /// Print the diagram as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub out: OutputArgs,
    #[command(flatten)]
    pub sharding: ShardArgs,
}

/// What a Campbell sweep is run on; a shard file carries it so merge can check it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampbellParams {
    pub base: RunSpec,
    pub speeds_rpm: Vec<f64>,
    pub seeds: Vec<u64>,
    pub figure_max_hz: f64,
}

pub fn run(args: &CampbellArgs) -> Result<(), CliError> {
    let base = args.spec.build()?;
    // The one study definition (`hddas_core::analysis::study::campbell`) checks the parameters,
    // spaces the speeds and gives the cells (speeds outer, seeds inner).
    let mut request = StudyRequest::defaults(Study::Campbell);
    request.set("from_rpm", &args.from_rpm.to_string())?;
    request.set("to_rpm", &args.to_rpm.to_string())?;
    request.set("speed_count", &args.speed_count.to_string())?;
    request.set("seeds", &args.seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(","))?;
    request.set("figure_max_hz", &args.figure_max_hz.to_string())?;
    let plan = request.plan(&base)?;
    let speeds_rpm = speeds_between(args.from_rpm, args.to_rpm, args.speed_count);
    let params = CampbellParams { base, speeds_rpm, seeds: args.seeds.clone(), figure_max_hz: args.figure_max_hz };
    let total = plan.cells.len();
    let cells = args.sharding.cells(total);
    let results = cells_of(&plan.run_cells(&cells).iter().map(to_core_value).collect::<Vec<_>>())?;
    if args.sharding.write_if_sharded(
        "campbell",
        &params,
        total,
        &cells,
        results.iter().map(|r| serde_json::to_value(r).unwrap_or_default()),
    )? {
        return Ok(());
    }
    emit(&params, &results, args.json, &args.out)
}

/// A study cell as the shard files and tables hold it (`CampbellCell`: the error as its message).
fn to_core_value(cell: &Value) -> Value {
    serde_json::from_value::<StudyCell>(cell.clone())
        .map(|c| serde_json::to_value(c.to_core()).unwrap_or_default())
        .unwrap_or_default()
}

/// Reads a merged shard's cells back.
pub fn cells_of(values: &[Value]) -> Result<Vec<CampbellCell>, CliError> {
    values
        .iter()
        .map(|v| {
            serde_json::from_value(v.clone())
                .map_err(|e| CliError::Usage(format!("a campbell shard cell cannot be read: {e}")))
        })
        .collect()
}

/// The diagram's outputs from every cell in grid order (speeds outer, seeds inner): shared by a
/// whole run and `hddas merge`, so both write the same bytes.
pub fn emit(
    params: &CampbellParams,
    cells: &[CampbellCell],
    print_json: bool,
    out: &OutputArgs,
) -> Result<(), CliError> {
    let freqs = campbell_frequencies_hz(&params.base);
    let (table, finished) = mean_over_seeds(cells, params.speeds_rpm.len(), freqs.len());
    let orders: Vec<_> = params.speeds_rpm.iter().map(|&n| rotor_orders_hz(&params.base, n)).collect();
    let naturals: Vec<_> = params.speeds_rpm.iter().map(|&n| natural_frequencies_hz(&params.base, n)).collect();
    let query = share_query(&params.base);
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
        let caption = caption("campbell", &grid, &params.base, &params.seeds, &query);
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
