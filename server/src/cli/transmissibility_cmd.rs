//! `hddas transmissibility`: how road and UMP reach each response (the paper's Figs. 15–16), from
//! a coupled run (H1 estimate with coherence, or the spectrum ratio) beside the linearised
//! model's frequency response. With several `--seeds` its cells are the study's
//! (`hddas_core::analysis::study::transmissibility`, one per seed at the spec's damping), and
//! `--shard K/N` runs one slice of them for `hddas merge`.

use clap::{Args, ValueEnum};
use hddas_core::analysis::linear_model::{FrfInput, LinearModel};
use hddas_core::analysis::spectrum::to_db;
use hddas_core::analysis::study::transmissibility::{LINEAR_FRF_POINTS, RESPONSES, TRANSMISSIBILITY_BAND_HZ};
use hddas_core::analysis::study::{Study, StudyPlan, StudyRequest};
use hddas_core::analysis::transmissibility::{Estimator, Excitation, run_transmissibility};
use hddas_core::run_spec::RunSpec;
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::shard_file::ShardArgs;
use super::study_figure::{Axis, Figure, Guide, Panel, Series, caption, render};
use super::study_output::{OutputArgs, cell, csv_preamble, list, write_outputs};
use super::{CliError, SpecArgs};
use crate::share_query::share_query;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InputArg {
    Road,
    Ump,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EstimatorArg {
    H1,
    SpectrumRatio,
}

#[derive(Debug, Clone, Args)]
pub struct TransmissibilityArgs {
    #[command(flatten)]
    pub spec: SpecArgs,
    /// Excitation: road height q (per m) or the vertical UMP (per N).
    #[arg(long, value_enum, default_value = "road")]
    pub input: InputArg,
    /// How the run's transmissibility is estimated.
    #[arg(long, value_enum, default_value = "h1")]
    pub estimator: EstimatorArg,
    /// Welch segment length (s).
    #[arg(long, default_value_t = 4.0)]
    pub segment_s: f64,
    /// Road seeds, comma-separated (default: the spec's own seed); with several, the run's |H| is
    /// the mean over the seeds with its spread, bin by bin.
    #[arg(long, value_delimiter = ',')]
    pub seeds: Vec<u64>,
    /// Frequencies to report (Hz), comma-separated.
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

/// What a transmissibility over several seeds is run on; a shard file carries it so merge can
/// check it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransmissibilityParams {
    pub base: RunSpec,
    pub input: InputArg,
    pub estimator: EstimatorArg,
    pub segment_s: f64,
    pub seeds: Vec<u64>,
    pub frequencies_hz: Vec<f64>,
}

impl TransmissibilityParams {
    /// The study's plan (the one definition in `hddas_core::analysis::study::transmissibility`):
    /// the spec's own damping, one cell per seed.
    fn plan(&self) -> Result<StudyPlan, CliError> {
        let mut request = StudyRequest::defaults(Study::Transmissibility);
        request.set("input", if self.input == InputArg::Ump { "ump" } else { "road" })?;
        request.set("estimator", if self.estimator == EstimatorArg::H1 { "h1" } else { "spectrum-ratio" })?;
        request.set("segment_s", &self.segment_s.to_string())?;
        request.set("seeds", &self.seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(","))?;
        Ok(request.plan(&self.base)?)
    }
}

pub fn run(args: &TransmissibilityArgs) -> Result<(), CliError> {
    let mut spec = args.spec.build()?;
    if !(args.segment_s > 0.0 && args.segment_s <= spec.duration_s - spec.transient_s) {
        return Err(CliError::Usage(format!(
            "--segment-s must be in (0, duration_s − transient_s = {} s], got {}",
            spec.duration_s - spec.transient_s,
            args.segment_s
        )));
    }
    if args.seeds.len() > 1 {
        return run_seeds(args, spec);
    }
    if args.sharding.shard.is_some() {
        return Err(CliError::Usage(
            "--shard needs --seeds with at least two seeds: the transmissibility's cells are its seeds".into(),
        ));
    }
    if let Some(&seed) = args.seeds.first() {
        spec.seed = seed;
        spec.validate()?;
    }
    let run = hddas_core::simulate(&spec, &mut ())?;
    let linear = LinearModel::for_spec(&spec);
    let (excitation, frf_input) = match args.input {
        InputArg::Road => (Excitation::Road, FrfInput::Road),
        InputArg::Ump => (Excitation::Ump, FrfInput::Ump),
    };
    let estimator = match args.estimator {
        EstimatorArg::H1 => Estimator::H1,
        EstimatorArg::SpectrumRatio => Estimator::SpectrumRatio,
    };
    let mut rows = Vec::new();
    for (signal, output) in RESPONSES {
        let est = run_transmissibility(&run, excitation, signal, estimator, args.segment_s);
        let lin = linear.frequency_response(frf_input, output, &args.frequencies_hz);
        for (k, &f) in args.frequencies_hz.iter().enumerate() {
            // The estimate's bin nearest to f.
            let j = est
                .frequency_hz
                .iter()
                .enumerate()
                .min_by(|a, b| (a.1 - f).abs().total_cmp(&(b.1 - f).abs()))
                .map(|(j, _)| j);
            let (run_db, coherence) = j.map_or((f64::NAN, f64::NAN), |j| (to_db(est.magnitude[j]), est.coherence[j]));
            rows.push((signal.name(), f, run_db, coherence, to_db(lin[k].norm())));
        }
    }
    let list_json: Vec<_> = rows
        .iter()
        .map(|(s, f, r, c, l)| json!({ "response": s, "frequency_hz": f, "run_db": r, "coherence": c, "linear_db": l }))
        .collect();
    let query = share_query(&spec);
    let report = json!({
        "study": "transmissibility",
        "spec": spec,
        "query": query,
        "input": format!("{:?}", excitation),
        "estimator": format!("{:?}", estimator),
        "segment_s": args.segment_s,
        "rows": list_json,
    });
    let csv = || {
        let mut text = csv_preamble(
            "transmissibility",
            &query,
            &[
                ("input", format!("{excitation:?}")),
                ("estimator", format!("{estimator:?}")),
                ("segment_s", args.segment_s.to_string()),
                ("frequencies_hz", list(&args.frequencies_hz)),
            ],
        );
        text.push_str("response,frequency_hz,run_db,coherence,linear_db\n");
        for (s, f, r, c, l) in &rows {
            text.push_str(&format!("{s},{f},{},{},{}\n", cell(Some(*r)), cell(Some(*c)), cell(Some(*l))));
        }
        text
    };
    let svg = || figure(&run, &spec, &linear, (excitation, frf_input), estimator, args.segment_s, &args.seeds);
    write_outputs(&args.out, csv, &report, svg)?;
    if args.json {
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
    run: &hddas_core::RunResult,
    spec: &RunSpec,
    linear: &LinearModel,
    (excitation, frf_input): (Excitation, FrfInput),
    estimator: Estimator,
    segment_s: f64,
    seeds: &[u64],
) -> Result<String, CliError> {
    let (lo, hi) = FIGURE_RANGE_HZ;
    let grid = hddas_core::analysis::linear_model::log_frequencies_hz(lo, hi, FIGURE_FRF_POINTS);
    let guides = mode_guides(linear);
    let run_name = match estimator {
        Estimator::H1 => "coupled run, H1 estimate",
        Estimator::SpectrumRatio => "coupled run, spectrum ratio",
    };
    let panels = RESPONSES
        .iter()
        .map(|&(signal, output)| {
            let est = run_transmissibility(run, excitation, signal, estimator, segment_s);
            let run_points = est
                .frequency_hz
                .iter()
                .zip(&est.magnitude)
                .filter(|(f, m)| **f >= lo && **f <= hi && **m > 0.0)
                .map(|(f, m)| (*f, to_db(*m)))
                .collect();
            let lin = linear.frequency_response(frf_input, output, &grid);
            let lin_points = grid.iter().zip(&lin).map(|(f, h)| (*f, to_db(h.norm()))).collect();
            let series = vec![Series::line(run_name, 0, run_points), Series::line("linear model FRF", 1, lin_points)];
            response_panel(signal, excitation, series, &guides)
        })
        .collect::<Vec<_>>();
    render(&Figure { panels, columns: 2, caption: figure_caption(spec, excitation, estimator, segment_s, seeds) })
}

/// Several seeds: the run on every seed (the one study definition), or the shard's slice of them.
fn run_seeds(args: &TransmissibilityArgs, base: RunSpec) -> Result<(), CliError> {
    let params = TransmissibilityParams {
        base,
        input: args.input,
        estimator: args.estimator,
        segment_s: args.segment_s,
        seeds: args.seeds.clone(),
        frequencies_hz: args.frequencies_hz.clone(),
    };
    match args.sharding.run_plan("transmissibility", &params, &params.plan()?)? {
        Some(results) => emit(&params, &results, args.json, &args.out),
        None => Ok(()),
    }
}

/// Several seeds' outputs from the params and every cell (a serialised `TransmissibilityCell`)
/// in grid order: each response's |H| as its mean and spread over the seeds bin by bin, beside
/// the linear FRF. Shared by a whole run and `hddas merge`, so both write the same bytes.
pub fn emit(
    params: &TransmissibilityParams,
    cells: &[Value],
    print_json: bool,
    out: &OutputArgs,
) -> Result<(), CliError> {
    let summary = params.plan()?.summary(cells).map_err(CliError::Usage)?;
    let (spec, p) = (&params.base, params);
    let linear = LinearModel::for_spec(spec);
    let frf_input = if p.input == InputArg::Ump { FrfInput::Ump } else { FrfInput::Road };
    let floats = |v: &Value| -> Vec<f64> {
        v.as_array().map(|a| a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect()).unwrap_or_default()
    };
    let at = &summary["dampings"][0];
    let freqs = floats(&at["frequency_hz"]);
    let mut rows = Vec::new();
    for (r, (signal, output)) in RESPONSES.iter().enumerate() {
        let m = &at["responses"][r]["magnitude"];
        let (mean, std, min, max) = (floats(&m["mean"]), floats(&m["std"]), floats(&m["min"]), floats(&m["max"]));
        let lin = linear.frequency_response(frf_input, *output, &p.frequencies_hz);
        for (k, &f) in p.frequencies_hz.iter().enumerate() {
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
        "input": format!("{:?}", plan_excitation(p)),
        "estimator": format!("{:?}", plan_estimator(p)),
        "segment_s": p.segment_s,
        "seeds": p.seeds,
        "rows": rows.iter().map(|(s, f, mean, std, min, max, l)| json!({ "response": s, "frequency_hz": f, "magnitude_mean": mean, "magnitude_std": std, "magnitude_min": min, "magnitude_max": max, "linear_db": l })).collect::<Vec<_>>(),
        "summary": summary,
    });
    let csv = || {
        let mut text = csv_preamble(
            "transmissibility",
            &query,
            &[
                ("input", format!("{:?}", plan_excitation(p))),
                ("estimator", format!("{:?}", plan_estimator(p))),
                ("segment_s", p.segment_s.to_string()),
                ("frequencies_hz", list(&p.frequencies_hz)),
                ("seeds", p.seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(";")),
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
                    Series::line(format!("coupled run, mean |H| of {} seeds", p.seeds.len()), 0, curve(mean.clone())),
                    Series::band_edge(0, curve(mean.iter().zip(&std).map(|(a, s)| a - s).collect())),
                    Series::band_edge(0, curve(mean.iter().zip(&std).map(|(a, s)| a + s).collect())),
                    Series::line(
                        "linear model FRF",
                        1,
                        grid.iter().zip(&lin).map(|(f, h)| (*f, to_db(h.norm()))).collect(),
                    ),
                    Series::legend_note("mean ± 1 std (dashed)", 0),
                ];
                response_panel(signal, plan_excitation(p), series, &guides)
            })
            .collect();
        let caption = figure_caption(spec, plan_excitation(p), plan_estimator(p), p.segment_s, &p.seeds);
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

fn plan_excitation(p: &TransmissibilityParams) -> Excitation {
    if p.input == InputArg::Ump { Excitation::Ump } else { Excitation::Road }
}

fn plan_estimator(p: &TransmissibilityParams) -> Estimator {
    if p.estimator == EstimatorArg::H1 { Estimator::H1 } else { Estimator::SpectrumRatio }
}
