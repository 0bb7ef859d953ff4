//! `hddas bench`: the bench validation (paper Figs. 9–10). A run of the bench preset (or of the
//! spec given), the rotor (unsprung) acceleration spectrum over 1–70 Hz with its peaks found and
//! labelled beside the linear model's natural frequencies, and the phase current. With several
//! `--seeds` its cells are the study's (`hddas_core::analysis::study::rig`, one per seed), and
//! `--shard K/N` runs one slice of them for `hddas merge`.

use std::path::PathBuf;

use clap::Args;
use hddas_core::analysis::linear_model::{LinearModel, Mode};
use hddas_core::analysis::rig::{PEAK_MIN_PROMINENCE_DB, RIG_BAND_HZ, RIG_DEFAULT_DURATION_S, rig_report};
use hddas_core::analysis::study::rig::Rig;
use hddas_core::run_spec::RunSpec;
use serde_json::{Value, json};

use super::shard_file::ShardArgs;
use super::study_args::{RigStudy, StudyParamArgs, StudyRun};
use super::study_figure::{Axis, Figure, Guide, Mark, Panel, Series, caption, render};
use super::study_output::{OutputArgs, csv_preamble, write_file, write_outputs};
use super::{CliError, SpecArgs};
use crate::payload::share_query::share_query;

/// Length of phase current the figure draws, from the start of the index window (s): a few
/// electrical periods at bench speed, so the waveform reads (the CSV and JSON hold all of it).
const CURRENT_FIGURE_S: f64 = 0.5;

/// `hddas bench`: the test rig's validation.
#[derive(Debug, Clone, Args)]
pub struct RigArgs {
    /// The spec options; without `--preset`, `--spec` or `--link` the bench preset is the base, and
    /// without `--spec` or `--link` the run lasts 30 s unless `--duration-s` says otherwise.
    #[command(flatten)]
    pub spec: SpecArgs,
    /// The study's parameters (`--segment-s`, `--seeds`), from its table.
    #[command(flatten)]
    pub params: StudyParamArgs<RigStudy>,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub out: OutputArgs,
    /// Write the phase current (time_s, current_a_a) as CSV to FILE.
    #[arg(long, value_name = "FILE", conflicts_with = "shard")]
    pub current_csv: Option<PathBuf>,
    #[command(flatten)]
    pub sharding: ShardArgs,
}

pub fn run(args: &RigArgs) -> Result<(), CliError> {
    let mut spec_args = args.spec.clone();
    // A spec file or a link names the whole spec (a bench-preset study link is run without its
    // link: see `link_args::study_flags`).
    if spec_args.spec_file.is_none() && spec_args.link.is_none() {
        if spec_args.preset.is_none() {
            spec_args.preset = Some("bench".into());
        }
        // First among the field flags, so `--duration-s` or `--set duration_s=…` still wins.
        spec_args.fields.insert(0, ("duration_s".into(), RIG_DEFAULT_DURATION_S.to_string()));
    }
    let run = args.params.run_on(&spec_args.build()?)?;
    let seeds = run.seeds_given();
    if seeds.len() > 1 {
        if args.current_csv.is_some() {
            // The phase current is one run's; over several seeds there is no one current to write.
            return Err(CliError::Usage(
                "--current-csv writes one run's phase current: give it one seed (--seeds N), not several".into(),
            ));
        }
        return match args.sharding.run_plan(&run, Default::default())? {
            Some(cells) => emit(&run, &cells, args.json, &args.out),
            None => Ok(()),
        };
    }
    if args.sharding.shard.is_some() {
        return Err(CliError::Usage(
            "--shard needs --seeds with at least two seeds: the bench's cells are its seeds".into(),
        ));
    }
    one_seed(&run, args)
}

/// One seed: the plan's one cell run here, its whole record kept (a study cell keeps the first
/// half second of the phase current; `--current-csv` and the JSON hold all of it).
fn one_seed(study: &StudyRun, args: &RigArgs) -> Result<(), CliError> {
    let p = study.typed::<Rig>()?;
    let spec = study.plan.cells[0].clone();
    let run = hddas_core::simulate(&spec, &mut ())?;
    let report = rig_report(&run, p.segment_s);
    let modes = LinearModel::for_spec(&spec).modes();
    let query = share_query(&spec);
    let doc = json!({
        "study": "bench",
        "spec": spec,
        "query": query,
        "segment_s": p.segment_s,
        "band_hz": [RIG_BAND_HZ.0, RIG_BAND_HZ.1],
        "peak_min_prominence_db": PEAK_MIN_PROMINENCE_DB,
        "modes": modes.iter().map(|m| json!({ "name": m.name, "natural_frequency_hz": m.natural_frequency_hz, "damping_ratio": m.damping_ratio })).collect::<Vec<_>>(),
        "report": report,
    });
    let params = [
        ("segment_s", p.segment_s.to_string()),
        ("band_hz", format!("{};{}", RIG_BAND_HZ.0, RIG_BAND_HZ.1)),
        ("peak_min_prominence_db", PEAK_MIN_PROMINENCE_DB.to_string()),
        ("peaks_hz", report.peaks.iter().map(|p| p.x.to_string()).collect::<Vec<_>>().join(";")),
    ];
    let csv = || {
        let mut text = csv_preamble("bench", &query, &params);
        text.push_str("frequency_hz,accel_asd_mps2_per_sqrt_hz,accel_asd_db,peak\n");
        for (k, (f, a)) in report.frequency_hz.iter().zip(&report.accel_asd_mps2_per_sqrt_hz).enumerate() {
            let peak = report.peaks.iter().any(|p| p.x == report.frequency_hz[k]);
            text.push_str(&format!("{f},{a},{},{}\n", 20.0 * a.log10(), if peak { "peak" } else { "" }));
        }
        text
    };
    let svg = || {
        let db: Vec<(f64, f64)> = report
            .frequency_hz
            .iter()
            .zip(&report.accel_asd_mps2_per_sqrt_hz)
            .map(|(f, a)| (*f, 20.0 * a.log10()))
            .collect();
        let peaks = report.peaks.iter().map(|p| peak_mark(p.x, p.value)).collect();
        let spectrum = spectrum_panel(vec![Series::line("rotor acceleration ASD", 0, db)], peaks, &modes);
        let t0 = report.time_s.first().copied().unwrap_or(0.0);
        let current: Vec<(f64, f64)> = report
            .time_s
            .iter()
            .zip(&report.current_a_a)
            .take_while(|(t, _)| **t - t0 <= CURRENT_FIGURE_S)
            .map(|(t, i)| (*t, *i))
            .collect();
        let current = current_panel("Phase-a current", current);
        render(&Figure {
            panels: vec![spectrum, current],
            columns: 1,
            caption: figure_caption(&spec, p.segment_s, &study.seeds_given()),
        })
    };
    write_outputs(&args.out, csv, &doc, svg)?;
    if let Some(path) = &args.current_csv {
        let mut text = csv_preamble("bench", &query, &params);
        text.push_str("time_s,current_a_a\n");
        for (t, i) in report.time_s.iter().zip(&report.current_a_a) {
            text.push_str(&format!("{t},{i}\n"));
        }
        write_file("--current-csv", path, &text)?;
    }
    if args.json {
        say!("{}", serde_json::to_string_pretty(&doc).unwrap_or_default());
        return Ok(());
    }
    say!(
        "rotor acceleration peaks over {}–{} Hz (prominence ≥ {PEAK_MIN_PROMINENCE_DB} dB):",
        RIG_BAND_HZ.0,
        RIG_BAND_HZ.1
    );
    say!("{:>10} {:>14} {:>16}", "f (Hz)", "ASD dB", "prominence dB");
    for p in &report.peaks {
        say!("{:>10.2} {:>14.2} {:>16.2}", p.x, p.value, p.prominence);
    }
    say!(
        "linear model: {}",
        modes.iter().map(|m| format!("{} {:.2} Hz", m.name, m.natural_frequency_hz)).collect::<Vec<_>>().join(", ")
    );
    Ok(())
}

/// Several seeds' outputs from the run and every cell (a `RigCell`) in grid order: the ASD's mean and spread bin by bin, the peaks of the mean ASD, and the phase current
/// of the first seed that finished. Shared by a whole run and `hddas merge`, so both write the
/// same bytes.
pub fn emit(run: &StudyRun, cells: &[Value], print_json: bool, out: &OutputArgs) -> Result<(), CliError> {
    let summary = run.plan.summary(cells).map_err(CliError::Usage)?;
    let (spec, p) = (run.base(), run.typed::<Rig>()?);
    let modes = LinearModel::for_spec(spec).modes();
    let query = share_query(spec);
    let doc = json!({
        "study": "bench",
        "spec": spec,
        "query": query,
        "segment_s": p.segment_s,
        "seeds": p.seeds,
        "band_hz": [RIG_BAND_HZ.0, RIG_BAND_HZ.1],
        "peak_min_prominence_db": PEAK_MIN_PROMINENCE_DB,
        "cells": cells,
        "summary": summary,
    });
    let floats = |v: &Value| -> Vec<f64> {
        v.as_array().map(|a| a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect()).unwrap_or_default()
    };
    let asd = &summary["accel_asd_mps2_per_sqrt_hz"];
    let (f, mean, std, min, max) = (
        floats(&summary["frequency_hz"]),
        floats(&asd["mean"]),
        floats(&asd["std"]),
        floats(&asd["min"]),
        floats(&asd["max"]),
    );
    let peaks: Vec<f64> = summary["peaks_of_mean"]
        .as_array()
        .map(|a| a.iter().filter_map(|p| p["x"].as_f64()).collect())
        .unwrap_or_default();
    let csv = || {
        let mut text = csv_preamble(
            "bench",
            &query,
            &[
                ("segment_s", p.segment_s.to_string()),
                ("band_hz", format!("{};{}", RIG_BAND_HZ.0, RIG_BAND_HZ.1)),
                ("peak_min_prominence_db", PEAK_MIN_PROMINENCE_DB.to_string()),
                ("seeds", p.seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(";")),
                ("finished_seeds", summary["finished"].to_string()),
                ("spread", "mean, sample std (n - 1), min, max over the seeds that finished".into()),
                ("peaks_hz", peaks.iter().map(f64::to_string).collect::<Vec<_>>().join(";")),
            ],
        );
        text.push_str("frequency_hz,accel_asd_mean,accel_asd_std,accel_asd_min,accel_asd_max,accel_asd_mean_db,peak\n");
        for (k, fk) in f.iter().enumerate() {
            let at = |v: &[f64]| super::study_output::cell(v.get(k).copied());
            let peak = if peaks.contains(fk) { "peak" } else { "" };
            text.push_str(&format!(
                "{fk},{},{},{},{},{},{peak}\n",
                at(&mean),
                at(&std),
                at(&min),
                at(&max),
                20.0 * mean[k].log10()
            ));
        }
        text
    };
    let svg = || {
        let db = |v: &[f64]| -> Vec<(f64, f64)> {
            f.iter().zip(v).filter(|(_, a)| **a > 0.0).map(|(f, a)| (*f, 20.0 * a.log10())).collect()
        };
        let lower: Vec<f64> = mean.iter().zip(&std).map(|(m, s)| m - s).collect();
        let upper: Vec<f64> = mean.iter().zip(&std).map(|(m, s)| m + s).collect();
        let marks = summary["peaks_of_mean"]
            .as_array()
            .map(|a| a.iter().filter_map(|p| Some(peak_mark(p["x"].as_f64()?, p["value"].as_f64()?))).collect())
            .unwrap_or_default();
        let spectrum = spectrum_panel(
            vec![
                Series::line(format!("rotor acceleration ASD, mean of {} seeds", p.seeds.len()), 0, db(&mean)),
                Series::band_edge(0, db(&lower)),
                Series::band_edge(0, db(&upper)),
                Series::legend_note("mean ± 1 std (dashed)", 0),
            ],
            marks,
            &modes,
        );
        let first = cells.iter().find(|c| c["error"].is_null());
        let current = current_panel(
            "Phase-a current (first seed that finished)",
            first
                .map(|c| floats(&c["time_s"]).into_iter().zip(floats(&c["current_a_a"])).collect())
                .unwrap_or_default(),
        );
        render(&Figure {
            panels: vec![spectrum, current],
            columns: 1,
            caption: figure_caption(spec, p.segment_s, &p.seeds),
        })
    };
    write_outputs(out, csv, &doc, svg)?;
    if print_json {
        say!("{}", serde_json::to_string_pretty(&doc).unwrap_or_default());
        return Ok(());
    }
    say!(
        "rotor acceleration peaks of the mean over {} seeds, {}–{} Hz (prominence ≥ {PEAK_MIN_PROMINENCE_DB} dB):",
        summary["finished"],
        RIG_BAND_HZ.0,
        RIG_BAND_HZ.1
    );
    for p in summary["peaks_of_mean"].as_array().into_iter().flatten() {
        say!("{:>10.2} Hz {:>10.2} dB", p["x"].as_f64().unwrap_or(f64::NAN), p["value"].as_f64().unwrap_or(f64::NAN));
    }
    Ok(())
}

/// A peak of the spectrum: its marker at the peak, its label above the plot.
fn peak_mark(x: f64, value_db: f64) -> Mark {
    Mark { x, y: Some(value_db), label: format!("peak {x:.1} Hz"), color: 3 }
}

/// The spectrum panel: on a log frequency axis over the bench band, with the peaks and modes.
fn spectrum_panel(series: Vec<Series>, marks: Vec<Mark>, modes: &[Mode]) -> Panel {
    Panel {
        title: "Rotor (unsprung) acceleration spectrum".into(),
        x: Axis::log("frequency (Hz)"),
        y: Axis::linear("ASD (dB re 1 (m/s²)/√Hz)"),
        series,
        marks,
        guides: mode_guides(modes),
        ..Panel::default()
    }
}

fn current_panel(title: &str, points: Vec<(f64, f64)>) -> Panel {
    Panel {
        title: title.into(),
        x: Axis::linear("time (s)"),
        y: Axis::linear("phase-a current i_a (A)"),
        series: vec![Series::line("i_a", 0, points)],
        ..Panel::default()
    }
}

fn figure_caption(spec: &RunSpec, segment_s: f64, seeds: &[u64]) -> Vec<String> {
    let grid = format!(
        "speed {} rpm, ASD of the rotor acceleration (Welch, {segment_s} s segments) over {}–{} Hz, peaks of prominence ≥ {PEAK_MIN_PROMINENCE_DB} dB; phase current over {CURRENT_FIGURE_S} s from the index window's start",
        spec.speed_rpm, RIG_BAND_HZ.0, RIG_BAND_HZ.1
    );
    caption("bench", &grid, spec, seeds, &share_query(spec))
}

/// The linear model's modes inside the bench band, as vertical guides on the spectrum.
fn mode_guides(modes: &[Mode]) -> Vec<Guide> {
    modes
        .iter()
        .filter(|m| (RIG_BAND_HZ.0..=RIG_BAND_HZ.1).contains(&m.natural_frequency_hz))
        .map(|m| Guide {
            vertical: true,
            at: m.natural_frequency_hz,
            label: format!("{} f_n = {:.2} Hz", m.name, m.natural_frequency_hz),
        })
        .collect()
}
