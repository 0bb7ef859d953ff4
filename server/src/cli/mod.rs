//! The `hddas` command line: `serve` (the default), `simulate`, `modes`, `sweep`, `compare`, `transmissibility`, `bench`, `campbell`, `merge`.
//!
//! In a pipe: standard output carries only the data asked for. `-` is standard output for
//! `--csv`, `--json-out`, `--svg` and `--current-csv` (at most one of them), and standard input
//! for `--spec`; while standard output carries a file, the summary a command prints (its table,
//! or its `--json` report) goes to standard error. With `--json`, every failure, a usage error
//! included, is also printed on standard output as `{"error": {"kind", "message", …}}`, the body
//! the HTTP endpoints answer; the exit code is the error's (2 refused spec or usage, 1 run failed
//! or file unusable).

/// `println!` for a command's summary: on standard output, or on standard error while standard
/// output carries a data file (see [`study_output::summary_to_stderr`]). A closed pipe is not an
/// error for a summary.
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::cli::study_output::say(format_args!($($arg)*))
    };
}

mod campbell_cmd;
mod cli_error;
mod compare_cmd;
mod link_args;
mod merge_cmd;
mod modes_cmd;
mod progress;
mod rig_cmd;
mod serve_cmd;
mod shard_file;
mod simulate_cmd;
mod spec_args;
mod study_args;
mod study_figure;
mod study_output;
mod sweep_cmd;
mod text_metrics;
mod transmissibility_cmd;

use std::ffi::OsString;
use std::path::Path;
use std::process::ExitCode;

use clap::parser::ValueSource;
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use serde_json::json;

pub use campbell_cmd::CampbellArgs;
pub use cli_error::CliError;
pub use compare_cmd::CompareArgs;
pub use merge_cmd::MergeArgs;
pub use modes_cmd::ModesArgs;
pub use rig_cmd::RigArgs;
pub use serve_cmd::ServeArgs;
pub use simulate_cmd::SimulateArgs;
pub use spec_args::SpecArgs;
pub use sweep_cmd::SweepArgs;
pub use transmissibility_cmd::TransmissibilityArgs;

/// HDD-AS Lab: a hub direct-drive electric wheel with air suspension, simulated.
///
/// Without a subcommand, starts the dashboard server (`hddas serve`).
#[derive(Debug, Parser)]
#[command(name = "hddas", version, args_conflicts_with_subcommands = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Options of `serve`, for the no-subcommand form.
    #[command(flatten)]
    pub serve: ServeArgs,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Serve the dashboard (static page, JSON endpoints and the run websocket).
    Serve(ServeArgs),
    /// Run one spec and print its indices, modes and diagnostics.
    Simulate(SimulateArgs),
    /// Print the natural frequencies, damping ratios and mode shapes of the linearised model.
    Modes(ModesArgs),
    /// Run a speed × damping grid and print the six indices of each point (paper Figs. 11–12).
    Sweep(SweepArgs),
    /// Run the three model variants on one spec and print traditional / HDD-AS index ratios (Fig. 14).
    Compare(CompareArgs),
    /// Transmissibility of the responses to road or UMP, from a run and from the linear model (Figs. 15–16).
    Transmissibility(TransmissibilityArgs),
    /// Bench validation (Figs. 9–10): rotor acceleration spectrum over 1–70 Hz with its peaks, and the phase current.
    #[command(name = "bench")]
    Rig(RigArgs),
    /// Campbell diagram: a fine speed sweep × seeds as frequency × speed spectra of e, UMP, F_x, T_L, with orders and modes.
    Campbell(CampbellArgs),
    /// Combine the shard files of one study (`--shard K/N`) into its tables and figure.
    Merge(MergeArgs),
}

/// Parses the arguments, runs the command, and turns its error into a message and an exit
/// code (2 for a refused spec or bad usage, 1 for a run that failed); with `--json`, the error
/// is also printed on standard output as `{"error": {…}}`.
pub fn main() -> ExitCode {
    let argv: Vec<OsString> = std::env::args_os().collect();
    // Before parsing, so that a usage error clap finds is JSON too.
    let json = argv.iter().skip(1).take_while(|a| *a != "--").any(|a| a == "--json");
    let outcome = parse(argv).and_then(|cli| {
        let outputs = cli.command.as_ref().map(Command::stdout_outputs).unwrap_or_default();
        if let [first, second, ..] = &outputs[..] {
            return Err(CliError::Usage(format!(
                "{first} - and {second} - both write standard output; give one of them a file"
            )));
        }
        study_output::summary_to_stderr(!outputs.is_empty());
        run(cli)
    });
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            if json {
                use std::io::Write;
                let body = json!({ "error": err.json_body() });
                let _ =
                    writeln!(std::io::stdout().lock(), "{}", serde_json::to_string_pretty(&body).unwrap_or_default());
            }
            eprintln!("{err}");
            err.exit_code()
        }
    }
}

fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        None => serve_cmd::run(&cli.serve),
        Some(Command::Serve(args)) => serve_cmd::run(&args),
        Some(Command::Simulate(args)) => simulate_cmd::run(&args),
        Some(Command::Modes(args)) => modes_cmd::run(&args),
        Some(Command::Sweep(args)) => sweep_cmd::run(&args),
        Some(Command::Compare(args)) => compare_cmd::run(&args),
        Some(Command::Transmissibility(args)) => transmissibility_cmd::run(&args),
        Some(Command::Rig(args)) => rig_cmd::run(&args),
        Some(Command::Campbell(args)) => campbell_cmd::run(&args),
        Some(Command::Merge(args)) => merge_cmd::run(&args),
    }
}

/// The commands that run a study, and so take a Studies-view link's parameters.
fn is_study_command(name: &str) -> bool {
    hddas_core::analysis::study::Study::ALL.iter().any(|s| s.name() == name)
}

/// Parses the arguments. A `--link` to a Studies-view link gives the study command the link's
/// parameters as flags (parsed as if typed, so they are checked as flags are), refusing a flag
/// the link also sets; `simulate` and `modes` refuse a study link. `--help` and `--version`
/// print and exit here; clap's other errors become usage errors.
fn parse(argv: Vec<OsString>) -> Result<Cli, CliError> {
    let usage = |e: clap::Error| match e.kind() {
        clap::error::ErrorKind::DisplayHelp
        | clap::error::ErrorKind::DisplayVersion
        | clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => e.exit(),
        _ => {
            let text = e.to_string();
            let text = text.trim_end().strip_prefix("error: ").unwrap_or(text.trim_end());
            CliError::Usage(text.to_string())
        }
    };
    let matches = Cli::command().try_get_matches_from(&argv).map_err(usage)?;
    let link = matches.subcommand().and_then(|(name, sub)| {
        let has_link = sub.try_contains_id("link").unwrap_or(false);
        has_link.then(|| sub.get_one::<String>("link").map(|l| (name.to_string(), sub, l.clone()))).flatten()
    });
    let Some((name, sub, link)) = link else {
        return Cli::from_arg_matches(&matches).map_err(usage);
    };
    let read = link_args::parse_link(&link)?;
    if read.pinned {
        eprintln!("note: the link pins a run A beside its run B; this runs B (A's pairs are the link's `pinned`)");
    }
    let Some(request) = &read.study else {
        return Cli::from_arg_matches(&matches).map_err(usage);
    };
    if !is_study_command(&name) {
        return Err(CliError::Usage(format!(
            "--link: this is a Studies-view link (study `{0}`); run it with `hddas {0} --link …`",
            request.study().name()
        )));
    }
    let flags = link_args::study_flags(&name, request)?;
    for (id, flag) in &flags.flags {
        if sub.value_source(id) == Some(ValueSource::CommandLine) {
            let given = flag.split('=').next().unwrap_or(flag);
            return Err(CliError::Usage(format!(
                "{given} is given twice: by the command line and by the study link ({flag}); drop one"
            )));
        }
    }
    let mut argv = argv;
    if flags.drop_link {
        argv = without_link(argv);
    }
    argv.extend(flags.flags.iter().map(|(_, f)| OsString::from(f)));
    Cli::try_parse_from(argv).map_err(usage)
}

/// The arguments without `--link URL` (or `--link=URL`).
fn without_link(argv: Vec<OsString>) -> Vec<OsString> {
    let mut out = Vec::with_capacity(argv.len());
    let mut skip_next = false;
    for arg in argv {
        if std::mem::take(&mut skip_next) {
            continue;
        }
        if arg == "--link" {
            skip_next = true;
        } else if !arg.to_string_lossy().starts_with("--link=") {
            out.push(arg);
        }
    }
    out
}

impl Command {
    /// The output flags given `-` (standard output).
    fn stdout_outputs(&self) -> Vec<&'static str> {
        let out = match self {
            Self::Simulate(a) => return if a.csv.as_deref().is_some_and(is_stdout) { vec!["--csv"] } else { vec![] },
            Self::Sweep(a) => &a.out,
            Self::Compare(a) => &a.out,
            Self::Transmissibility(a) => &a.out,
            Self::Rig(a) => &a.out,
            Self::Campbell(a) => &a.out,
            Self::Merge(a) => &a.out,
            Self::Serve(_) | Self::Modes(_) => return vec![],
        };
        let mut flags: Vec<&'static str> = [("--csv", &out.csv), ("--json-out", &out.json_out), ("--svg", &out.svg)]
            .into_iter()
            .filter(|(_, p)| p.as_deref().is_some_and(is_stdout))
            .map(|(f, _)| f)
            .collect();
        if let Self::Rig(a) = self
            && a.current_csv.as_deref().is_some_and(is_stdout)
        {
            flags.push("--current-csv");
        }
        flags
    }
}

/// Whether an output path is `-`, standard output.
pub fn is_stdout(path: &Path) -> bool {
    path.as_os_str() == "-"
}
