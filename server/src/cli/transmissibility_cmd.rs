//! `hddas transmissibility`: how road and UMP reach each response (the paper's Figs. 15–16), from
//! a coupled run (H1 estimate with coherence, or the spectrum ratio) beside the linearised
//! model's frequency response. With several `--seeds` its cells are the study's
//! (`hddas_core::analysis::study::transmissibility`, one per seed at the spec's damping), and
//! `--shard K/N` runs one slice of them for `hddas merge`.

use clap::Args;
use hddas_core::analysis::linear_model::{FrfInput, LinearModel};
use hddas_core::analysis::spectrum::to_db;
use hddas_core::analysis::study::transmissibility::{
    LINEAR_FRF_POINTS, RESPONSES, TRANSMISSIBILITY_BAND_HZ, Transmissibility, TransmissibilityCell,
    TransmissibilityParams,
};
use hddas_core::analysis::transfer_estimate::{Estimator, Excitation};
use hddas_core::run_spec::RunSpec;
use serde_json::{Map, Value, json};

use super::shard_file::ShardArgs;
use super::study_args::{StudyParamArgs, StudyRun, TransmissibilityStudy};
use super::study_figure::{Axis, Figure, Guide, Panel, Series, caption, render};
use super::study_output::{OutputArgs, cell, csv_preamble, list, write_outputs};
use super::{CliError, SpecArgs};
use crate::payload::share_query::share_query;

#[derive(Debug, Clone, Args)]
pub struct TransmissibilityArgs {
    #[command(flatten)]
    pub spec: SpecArgs,
    /// The study's parameters (`--input`, `--estimator`, `--segment-s`, `--seeds`), from its
    /// table; the damping is the run spec's `--damping-ns-per-m`.
    #[command(flatten)]
    pub params: StudyParamArgs<TransmissibilityStudy>,
    /// Frequencies to report (Hz), comma-separated: the table's rows (the figure and the JSON's
    /// summary hold every bin).
    #[arg(long, value_delimiter = ',', default_value = "0.5,1,1.2,2,5,8,10,20,40,60,100")]
    pub frequencies_hz: Vec<f64>,
    /// Print everything as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub out: OutputArgs,
    #[command(flatten)]
    pub sharding: ShardArgs,
}

/// The key of `--frequencies-hz` in a shard file's `params`.
pub const FREQUENCIES_KEY: &str = "frequencies_hz";

pub fn run(args: &TransmissibilityArgs) -> Result<(), CliError> {
    let run = args.params.run_on(&args.spec.build()?)?;
    if args.sharding.shard.is_some() && run.seeds_given().len() < 2 {
        return Err(CliError::Usage(
            "--shard needs --seeds with at least two seeds: the transmissibility's cells are its seeds".into(),
        ));
    }
    let extra = Map::from_iter([(FREQUENCIES_KEY.to_string(), json!(args.frequencies_hz))]);
    match args.sharding.run_plan(&run, extra)? {
        Some(cells) => emit(&run, &args.frequencies_hz, &cells, args.json, &args.out),
        None => Ok(()),
    }
}

/// The `--frequencies-hz` a shard file's `params` carry.
pub fn frequencies_of(params: &Value) -> Result<Vec<f64>, CliError> {
    serde_json::from_value(params[FREQUENCIES_KEY].clone())
        .map_err(|e| CliError::Usage(format!("the shards' transmissibility {FREQUENCIES_KEY} cannot be read: {e}")))
}

/// The outputs from the run and every cell (a `TransmissibilityCell`) in grid order, one seed or
/// several: shared by a whole run and `hddas merge`, so both write the same bytes.
pub fn emit(
    run: &StudyRun,
    frequencies_hz: &[f64],
    cells: &[Value],
    print_json: bool,
    out: &OutputArgs,
) -> Result<(), CliError> {
    let p = run.typed::<Transmissibility>()?;
    if run.seeds_given().len() > 1 {
        return emit_seeds(run, &p, frequencies_hz, cells, print_json, out);
    }
    let one: TransmissibilityCell = serde_json::from_value(cells[0].clone())
        .map_err(|e| CliError::Usage(format!("a transmissibility cell cannot be read: {e}")))?;
    if let Some(error) = one.error.clone() {
        return Err(CliError::Cell(error));
    }
    // The one cell's spec: the base at its own damping, on the seed given (or its own).
    let spec = &run.plan.cells[0];
    let linear = LinearModel::for_spec(spec);
    let (excitation, estimator, frf_input) = (p.excitation, p.estimator, p.frf_input());
    let mut rows = Vec::new();
    for (response, (signal, output)) in one.responses.iter().zip(RESPONSES) {
        let lin = linear.frequency_response(frf_input, output, frequencies_hz);
        for (k, &f) in frequencies_hz.iter().enumerate() {
            // The estimate's bin nearest to f.
            let j = one
                .frequency_hz
                .iter()
                .enumerate()
                .min_by(|a, b| (a.1 - f).abs().total_cmp(&(b.1 - f).abs()))
                .map(|(j, _)| j);
            let coherence = |j: usize| response.coherence.as_ref().map_or(f64::NAN, |c| c[j]);
            let (run_db, coherence) = j.map_or((f64::NAN, f64::NAN), |j| (to_db(response.magnitude[j]), coherence(j)));
            rows.push((signal.name(), f, run_db, coherence, to_db(lin[k].norm())));
        }
    }
    let list_json: Vec<_> = rows
        .iter()
        .map(|(s, f, r, c, l)| json!({ "response": s, "frequency_hz": f, "run_db": r, "coherence": c, "linear_db": l }))
        .collect();
    let query = share_query(spec);
    let report = json!({
        "study": "transmissibility",
        "spec": spec,
        "query": query,
        "input": format!("{:?}", excitation),
        "estimator": format!("{:?}", estimator),
        "segment_s": p.segment_s,
        "rows": list_json,
    });
    let csv = || {
        let mut text = csv_preamble(
            "transmissibility",
            &query,
            &[
                ("input", format!("{excitation:?}")),
                ("estimator", format!("{estimator:?}")),
                ("segment_s", p.segment_s.to_string()),
                ("frequencies_hz", list(frequencies_hz)),
            ],
        );
        text.push_str("response,frequency_hz,run_db,coherence,linear_db\n");
        for (s, f, r, c, l) in &rows {
            text.push_str(&format!("{s},{f},{},{},{}\n", cell(Some(*r)), cell(Some(*c)), cell(Some(*l))));
        }
        text
    };
    let svg = || figure(&one, spec, &linear, &p, &run.seeds_given());
    write_outputs(out, csv, &report, svg)?;
    if print_json {
        say!("{}", serde_json::to_string_pretty(&report).unwrap_or_default());
        return Ok(());
    }
    let per = match excitation {
        Excitation::Road => "per m of road",
        Excitation::Ump => "per N of UMP",
    };
    say!("transmissibility {per} (dB re 1 unit of the response; run: {estimator:?}, linear: FRF)");
    say!("{:<28} {:>9} {:>10} {:>10} {:>10}", "response", "f (Hz)", "run dB", "coherence", "linear dB");
    for (s, f, r, c, l) in rows {
        say!("{s:<28} {f:>9.2} {r:>10.2} {c:>10.3} {l:>10.2}");
    }
    Ok(())
}

/// Frequency range of the figure (Hz): the study's band.
const FIGURE_RANGE_HZ: (f64, f64) = TRANSMISSIBILITY_BAND_HZ;
/// Points of the linear FRF curve in the figure (log-spaced over the range).
const FIGURE_FRF_POINTS: usize = LINEAR_FRF_POINTS;

/// The input of a transmissibility as the figure names it, and its unit.
fn input_words(excitation: Excitation) -> (&'static str, &'static str) {
    match excitation {
        Excitation::Road => ("road height q", "m"),
        Excitation::Ump => ("vertical UMP F_y", "N"),
    }
}

fn estimator_words(estimator: Estimator) -> &'static str {
    match estimator {
        Estimator::H1 => "H1 estimate (cross-spectrum / input auto-spectrum)",
        Estimator::SpectrumRatio => "spectrum ratio (output ASD / input ASD)",
    }
}

/// A unit as the numerator or denominator of a ratio: "m", "(m/s²)".
fn ratio_part(unit: &str) -> String {
    if unit.contains('/') { format!("({unit})") } else { unit.to_string() }
}

/// One response's panel: its title names output and input, its y axis the dB reference.
fn response_panel(
    signal: hddas_core::solver::Signal,
    excitation: Excitation,
    series: Vec<Series>,
    guides: &[Guide],
) -> Panel {
    let (input, in_unit) = input_words(excitation);
    Panel {
        title: format!("{} per {input}", signal.label()),
        x: Axis::log("frequency (Hz)"),
        y: Axis::linear(format!("|H| (dB re 1 {}/{in_unit})", ratio_part(signal.unit()))),
        series,
        guides: guides.to_vec(),
        ..Panel::default()
    }
}

/// The linear model's natural frequencies inside the band, as vertical guides.
fn mode_guides(linear: &LinearModel) -> Vec<Guide> {
    let (lo, hi) = FIGURE_RANGE_HZ;
    linear
        .modes()
        .iter()
        .filter(|m| m.natural_frequency_hz >= lo && m.natural_frequency_hz <= hi)
        .map(|m| Guide {
            vertical: true,
            at: m.natural_frequency_hz,
            label: format!("{} {:.2} Hz", m.name, m.natural_frequency_hz),
        })
        .collect()
}

fn figure_caption(
    spec: &RunSpec,
    excitation: Excitation,
    estimator: Estimator,
    segment_s: f64,
    seeds: &[u64],
) -> Vec<String> {
    let (input, in_unit) = input_words(excitation);
    let grid = format!(
        "input {input} ({in_unit}), run {}, Welch segment {segment_s} s; linear FRF of the linearised model; dB = 20 log₁₀ |H|",
        estimator_words(estimator)
    );
    caption("transmissibility", &grid, spec, seeds, &share_query(spec))
}

/// One panel per response: the run's estimate (dB, its bins inside the band) and the linear
/// FRF (dB) on a log frequency axis, the linear model's natural frequencies as guides.
fn figure(
    cell: &TransmissibilityCell,
    spec: &RunSpec,
    linear: &LinearModel,
    p: &TransmissibilityParams,
    seeds: &[u64],
) -> Result<String, CliError> {
    let (lo, hi) = FIGURE_RANGE_HZ;
    let grid = hddas_core::analysis::linear_model::log_frequencies_hz(lo, hi, FIGURE_FRF_POINTS);
    let guides = mode_guides(linear);
    let run_name = match p.estimator {
        Estimator::H1 => "coupled run, H1 estimate",
        Estimator::SpectrumRatio => "coupled run, spectrum ratio",
    };
    let panels = cell
        .responses
        .iter()
        .zip(RESPONSES)
        .map(|(response, (signal, output))| {
            let run_points = cell
                .frequency_hz
                .iter()
                .zip(&response.magnitude)
                .filter(|(f, m)| **f >= lo && **f <= hi && **m > 0.0)
                .map(|(f, m)| (*f, to_db(*m)))
                .collect();
            let lin = linear.frequency_response(p.frf_input(), output, &grid);
            let lin_points = grid.iter().zip(&lin).map(|(f, h)| (*f, to_db(h.norm()))).collect();
            let series = vec![Series::line(run_name, 0, run_points), Series::line("linear model FRF", 1, lin_points)];
            response_panel(signal, p.excitation, series, &guides)
        })
        .collect::<Vec<_>>();
    render(&Figure { panels, columns: 2, caption: figure_caption(spec, p.excitation, p.estimator, p.segment_s, seeds) })
}

/// Several seeds' outputs from every cell in grid order: each response's |H| as its mean and
/// spread over the seeds bin by bin, beside the linear FRF.
fn emit_seeds(
    run: &StudyRun,
    p: &TransmissibilityParams,
    frequencies_hz: &[f64],
    cells: &[Value],
    print_json: bool,
    out: &OutputArgs,
) -> Result<(), CliError> {
    let summary = run.plan.summary(cells).map_err(CliError::Usage)?;
    let spec = run.base();
    let linear = LinearModel::for_spec(spec);
    let frf_input: FrfInput = p.frf_input();
    let floats = |v: &Value| -> Vec<f64> {
        v.as_array().map(|a| a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect()).unwrap_or_default()
    };
    let at = &summary["dampings"][0];
    let freqs = floats(&at["frequency_hz"]);
    let mut rows = Vec::new();
    for (r, (signal, output)) in RESPONSES.iter().enumerate() {
        let m = &at["responses"][r]["magnitude"];
        let (mean, std, min, max) = (floats(&m["mean"]), floats(&m["std"]), floats(&m["min"]), floats(&m["max"]));
        let lin = linear.frequency_response(frf_input, *output, frequencies_hz);
        for (k, &f) in frequencies_hz.iter().enumerate() {
            let j = freqs.iter().enumerate().min_by(|a, b| (a.1 - f).abs().total_cmp(&(b.1 - f).abs())).map(|(j, _)| j);
            let pick = |v: &[f64]| j.and_then(|j| v.get(j).copied());
            rows.push((signal.name(), f, pick(&mean), pick(&std), pick(&min), pick(&max), to_db(lin[k].norm())));
        }
    }
    let query = share_query(spec);
    let report = json!({
        "study": "transmissibility",
        "spec": spec,
        "query": query,
        "input": format!("{:?}", p.excitation),
        "estimator": format!("{:?}", p.estimator),
        "segment_s": p.segment_s,
        "seeds": run.seeds_given(),
        "rows": rows.iter().map(|(s, f, mean, std, min, max, l)| json!({ "response": s, "frequency_hz": f, "magnitude_mean": mean, "magnitude_std": std, "magnitude_min": min, "magnitude_max": max, "linear_db": l })).collect::<Vec<_>>(),
        "summary": summary,
    });
    let csv = || {
        let mut text = csv_preamble(
            "transmissibility",
            &query,
            &[
                ("input", format!("{:?}", p.excitation)),
                ("estimator", format!("{:?}", p.estimator)),
                ("segment_s", p.segment_s.to_string()),
                ("frequencies_hz", list(frequencies_hz)),
                ("seeds", run.seeds_given().iter().map(u64::to_string).collect::<Vec<_>>().join(";")),
                ("finished_seeds", at["finished"].to_string()),
                ("spread", "mean, sample std (n - 1), min, max of |H| over the seeds that finished".into()),
            ],
        );
        text.push_str(
            "response,frequency_hz,run_db_mean,magnitude_mean,magnitude_std,magnitude_min,magnitude_max,linear_db\n",
        );
        for (s, f, mean, std, min, max, l) in &rows {
            text.push_str(&format!(
                "{s},{f},{},{},{},{},{},{}\n",
                cell(mean.map(to_db)),
                cell(*mean),
                cell(*std),
                cell(*min),
                cell(*max),
                cell(Some(*l))
            ));
        }
        text
    };
    let svg = || {
        let (lo, hi) = FIGURE_RANGE_HZ;
        let grid = hddas_core::analysis::linear_model::log_frequencies_hz(lo, hi, FIGURE_FRF_POINTS);
        let guides = mode_guides(&linear);
        let panels: Vec<Panel> = RESPONSES
            .iter()
            .enumerate()
            .map(|(r, &(signal, output))| {
                let m = &at["responses"][r]["magnitude"];
                let (mean, std) = (floats(&m["mean"]), floats(&m["std"]));
                let curve = |v: Vec<f64>| -> Vec<(f64, f64)> {
                    freqs
                        .iter()
                        .zip(v)
                        .filter(|(f, a)| **f >= lo && **f <= hi && *a > 0.0)
                        .map(|(f, a)| (*f, to_db(a)))
                        .collect()
                };
                let lin = linear.frequency_response(frf_input, output, &grid);
                let series = vec![
                    Series::line(
                        format!("coupled run, mean |H| of {} seeds", run.seeds_given().len()),
                        0,
                        curve(mean.clone()),
                    ),
                    Series::band_edge(0, curve(mean.iter().zip(&std).map(|(a, s)| a - s).collect())),
                    Series::band_edge(0, curve(mean.iter().zip(&std).map(|(a, s)| a + s).collect())),
                    Series::line(
                        "linear model FRF",
                        1,
                        grid.iter().zip(&lin).map(|(f, h)| (*f, to_db(h.norm()))).collect(),
                    ),
                    Series::legend_note("mean ± 1 std (dashed)", 0),
                ];
                response_panel(signal, p.excitation, series, &guides)
            })
            .collect();
        let caption = figure_caption(spec, p.excitation, p.estimator, p.segment_s, &run.seeds_given());
        render(&Figure { panels, columns: 2, caption })
    };
    write_outputs(out, csv, &report, svg)?;
    if print_json {
        say!("{}", serde_json::to_string_pretty(&report).unwrap_or_default());
        return Ok(());
    }
    say!("{:<28} {:>9} {:>12} {:>12} {:>10}", "response", "f (Hz)", "mean dB", "std |H|", "linear dB");
    for (s, f, mean, std, _, _, l) in rows {
        say!("{s:<28} {f:>9.2} {:>12.2} {:>12.4e} {l:>10.2}", mean.map_or(f64::NAN, to_db), std.unwrap_or(f64::NAN));
    }
    Ok(())
}
