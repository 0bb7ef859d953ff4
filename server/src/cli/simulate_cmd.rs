//! `hddas simulate`: one run, summarised.

use std::path::{Path, PathBuf};

use clap::Args;
use hddas_core::{RunResult, simulate};
use serde_json::json;

use super::progress::Progress;
use super::{CliError, SpecArgs};
use crate::http::downloads::csv_comment_lines;
use crate::payload::report::RunReport;
use crate::payload::share_query::share_link;

#[derive(Debug, Clone, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub spec: SpecArgs,
    /// Print `{spec, query, link, indices, natural_frequencies, outcome, wall_time_s}` as JSON
    /// (on standard error when `--csv -` takes standard output); a failure as `{"error": …}`.
    #[arg(long)]
    pub json: bool,
    /// No progress line (it is shown only while standard error is a terminal).
    #[arg(long, short)]
    pub quiet: bool,
    /// Address of the dashboard the printed share link points at.
    #[arg(long, value_name = "URL", default_value = "http://127.0.0.1:8080/")]
    pub link_base: String,
    /// Also write the time histories as CSV (`-`: standard output, and the summary goes to
    /// standard error), opening with the `#` lines of `/api/run.csv` (the share query, the spec).
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Also write a Rerun recording (`.rrd`) of the run (needs the `rerun` feature).
    #[arg(long, value_name = "FILE")]
    pub rrd: Option<PathBuf>,
    /// Also stream the recording to a running Rerun viewer [default address:
    /// 127.0.0.1:9876] (needs the `rerun` feature).
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "")]
    pub rerun_connect: Option<String>,
}

/// Runs the command (with `--json`, `cli::main` prints a failure as JSON on stdout).
pub fn run(args: &SimulateArgs) -> Result<(), CliError> {
    let spec = args.spec.build()?;
    // Refuse before the run, not after it.
    if !cfg!(feature = "rerun") && (args.rrd.is_some() || args.rerun_connect.is_some()) {
        return Err(CliError::Usage(RERUN_MISSING.to_string()));
    }
    if let Some(path) = args.csv.as_deref().filter(|p| p.as_os_str() != "-") {
        check_writable("--csv", path)?;
    }
    if let Some(path) = &args.rrd {
        check_writable("--rrd", path)?;
    }
    let mut progress = Progress::new(args.quiet);
    let outcome = simulate(&spec, &mut progress);
    progress.finish();
    let result = outcome?;
    if let Some(path) = &args.csv {
        write_csv(&result, path)?;
    }
    // `--csv -`: standard output carries the CSV and `say!` writes to standard error.
    #[cfg(feature = "rerun")]
    record(&result, args)?;
    let report = RunReport::new(&result);
    if args.json {
        let value = json!({
            "spec": report.spec,
            "query": report.query,
            "link": share_link(&args.link_base, &report.spec),
            "indices": report.indices,
            "natural_frequencies": report.modes,
            "outcome": report.outcome,
            "wall_time_s": report.wall_time_s,
            "samples": result.histories.len(),
        });
        say!("{}", serde_json::to_string_pretty(&value).unwrap_or_default());
    } else {
        print_summary(&report);
        say!("link: {}", share_link(&args.link_base, &report.spec));
    }
    Ok(())
}

/// Why `--rrd` / `--rerun-connect` are refused by a binary built without the feature.
const RERUN_MISSING: &str = "this hddas was built without the `rerun` feature, so --rrd and --rerun-connect \
     are not available; rebuild with `cargo build -p hddas --features rerun`";

#[cfg(feature = "rerun")]
fn record(result: &RunResult, args: &SimulateArgs) -> Result<(), CliError> {
    use crate::payload::recording::{self, RunToRecord};
    let runs = [RunToRecord::new(result)];
    if let Some(path) = &args.rrd {
        let started = std::time::Instant::now();
        recording::save_rrd(&runs, path).map_err(|e| CliError::Io(format!("cannot write {}: {e}", path.display())))?;
        let bytes = std::fs::metadata(path).map_or(0, |m| m.len());
        eprintln!(
            "recording written to {} ({bytes} bytes) in {:.3} s",
            path.display(),
            started.elapsed().as_secs_f64()
        );
    }
    if let Some(address) = &args.rerun_connect {
        let started = std::time::Instant::now();
        recording::send_to_viewer(&runs, address).map_err(|e| CliError::Io(e.to_string()))?;
        eprintln!("recording sent to {} in {:.3} s", recording::viewer_url(address), started.elapsed().as_secs_f64());
    }
    Ok(())
}

/// Fails, naming `flag` and `path`, unless `path` can be written: an existing file is opened
/// for writing (not truncated), a missing one is created and removed again. Run before the
/// run, so that a typo in an output path costs no run.
fn check_writable(flag: &str, path: &Path) -> Result<(), CliError> {
    let existed = path.exists();
    std::fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(|e| CliError::Io(format!("{flag} {}: cannot write this file: {e}", path.display())))?;
    if !existed {
        let _ = std::fs::remove_file(path);
    }
    Ok(())
}

/// The run's CSV: the `#` lines `/api/run.csv` opens with (one function writes both), then the
/// histories, one row per recorded sample.
fn write_csv(result: &RunResult, path: &PathBuf) -> Result<(), CliError> {
    use std::io::Write;
    let failed = |e: std::io::Error| CliError::Io(format!("--csv {}: cannot write: {e}", path.display()));
    let write = |mut w: Box<dyn Write>| -> std::io::Result<()> {
        csv_comment_lines(&result.spec, &mut w)?;
        result.histories.write_csv(&mut w)?;
        w.flush()
    };
    if super::is_stdout(path) {
        return write(Box::new(std::io::BufWriter::new(std::io::stdout().lock()))).map_err(failed);
    }
    let file = std::fs::File::create(path).map_err(failed)?;
    write(Box::new(std::io::BufWriter::new(file))).map_err(failed)
}

fn print_summary(r: &RunReport) {
    let s = &r.spec;
    say!(
        "HDD-AS Lab run: {} model, {} rpm ({:.1} km/h), c = {} N·s/m, e₀ = {} mm, ISO {} road, seed {}, {} s",
        s.model.name(),
        s.speed_rpm,
        s.vehicle_speed_mps() * 3.6,
        s.damping_ns_per_m,
        s.eccentricity_mm,
        s.road_class.letter(),
        s.seed,
        s.duration_s
    );
    say!("share query: {}", if r.query.is_empty() { "(defaults)" } else { &r.query });
    say!("indices over [{} s, {} s]:", s.transient_s, s.duration_s);
    for (name, value) in r.indices.entries() {
        say!("  {name:<30} {value}");
    }
    say!("natural frequencies of the linearised model:");
    for m in &r.modes {
        say!("  {:<16} {:>9.4} Hz   ζ = {:.4}", m.name, m.natural_frequency_hz, m.damping_ratio);
    }
    let o = &r.outcome;
    say!(
        "eccentricity: mean {:.6} mm, max |e| {:.6} mm; mean rotor speed {:.3} rpm; tyre lift-off: {}",
        o.eccentricity_mean_m * 1e3,
        o.eccentricity_max_abs_m * 1e3,
        o.rotor_speed_mean_rpm,
        if o.tire_lift_off { "yes" } else { "no" }
    );
    say!("{} steps in {:.3} s wall time", o.steps, r.wall_time_s);
}
