//! The files a study writes: its numbers as CSV (`--csv FILE`) or JSON (`--json-out FILE`, or
//! `--json` on standard output) and its figure as SVG (`--svg FILE`).
//!
//! Every CSV opens with `#` comment lines: the base run spec's share-link query (paste it after
//! `?` in the page's address to rerun the spec) and the study's own parameters, so a table is
//! never separated from what produced it. Numbers are written with Rust's shortest round-trip
//! form of an f64, so a CSV read back gives the very same values.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use clap::Args;

use super::CliError;

/// Standard output carries a data file (an output flag given `-`): summaries go to standard error.
static SUMMARY_TO_STDERR: AtomicBool = AtomicBool::new(false);

/// Sends the command's summary (table or `--json` report) to standard error from now on, so
/// that standard output carries only the data file; set once, before the command runs.
pub fn summary_to_stderr(yes: bool) {
    SUMMARY_TO_STDERR.store(yes, Ordering::Relaxed);
}

/// One line of a command's summary (the `say!` macro): standard output, or standard error while
/// standard output carries data. A closed pipe (`| head`) ends nothing: the line is dropped.
pub fn say(line: std::fmt::Arguments<'_>) {
    if SUMMARY_TO_STDERR.load(Ordering::Relaxed) {
        let _ = writeln!(std::io::stderr().lock(), "{line}");
    } else {
        let _ = writeln!(std::io::stdout().lock(), "{line}");
    }
}

/// Where a study writes its numbers and its figure; any combination, or none (a table on
/// standard output).
#[derive(Debug, Clone, Default, Args)]
pub struct OutputArgs {
    /// Write the study's numbers as CSV to FILE, `-` for standard output (comment lines first:
    /// share-link query, parameters).
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Write the study's numbers as JSON to FILE, `-` for standard output (the same document
    /// `--json` prints).
    #[arg(long, value_name = "FILE")]
    pub json_out: Option<PathBuf>,
    /// Write the study's figure as SVG to FILE, `-` for standard output.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
}

/// The comment lines every study CSV starts with: `# study: NAME`, `# query: QUERY`, then one
/// `# NAME: VALUE` line per parameter.
pub fn csv_preamble(study: &str, query: &str, params: &[(&str, String)]) -> String {
    let mut out = format!("# study: {study}\n# query: {query}\n");
    for (name, value) in params {
        out.push_str(&format!("# {name}: {value}\n"));
    }
    out
}

/// A list of numbers as a parameter value: `100;200;300` (semicolons, so the CSV comment never
/// looks like extra columns).
pub fn list(values: &[f64]) -> String {
    values.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(";")
}

/// One CSV cell of a number: shortest round-trip form, empty for NaN or none.
pub fn cell(value: Option<f64>) -> String {
    match value {
        Some(v) if !v.is_nan() => v.to_string(),
        _ => String::new(),
    }
}

/// Writes `contents` to `path` (`-`: standard output); a failure names the flag it came from.
pub fn write_file(flag: &str, path: &Path, contents: &str) -> Result<(), CliError> {
    let failed = |e: std::io::Error| CliError::Io(format!("{flag} {}: {e}", path.display()));
    if super::is_stdout(path) {
        let mut out = std::io::stdout().lock();
        return out.write_all(contents.as_bytes()).and_then(|()| out.flush()).map_err(failed);
    }
    std::fs::write(path, contents).map_err(failed)
}

/// Writes whichever of the CSV, JSON and SVG outputs were asked for; `svg` is only drawn if asked.
pub fn write_outputs(
    out: &OutputArgs,
    csv: impl FnOnce() -> String,
    json: &serde_json::Value,
    svg: impl FnOnce() -> Result<String, CliError>,
) -> Result<(), CliError> {
    if let Some(path) = &out.csv {
        write_file("--csv", path, &csv())?;
    }
    if let Some(path) = &out.json_out {
        write_file("--json-out", path, &(serde_json::to_string_pretty(json).unwrap_or_default() + "\n"))?;
    }
    if let Some(path) = &out.svg {
        write_file("--svg", path, &svg()?)?;
    }
    Ok(())
}
