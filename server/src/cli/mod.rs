//! The `hddas` command line: `serve` (the default), `simulate`, `modes`, `sweep`, `compare`, `transmissibility`, `bench`, `campbell`, `merge`.

mod bench_cmd;
mod campbell_cmd;
mod cli_error;
mod compare_cmd;
mod merge_cmd;
mod modes_cmd;
mod progress;
mod serve_cmd;
mod shard_file;
mod simulate_cmd;
mod spec_args;
mod study_figure;
mod study_output;
mod sweep_cmd;
mod transmissibility_cmd;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub use bench_cmd::BenchArgs;
pub use campbell_cmd::CampbellArgs;
pub use cli_error::CliError;
pub use compare_cmd::CompareArgs;
pub use merge_cmd::MergeArgs;
pub use modes_cmd::ModesArgs;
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
    Bench(BenchArgs),
    /// Campbell diagram: a fine speed sweep × seeds as frequency × speed spectra of e, UMP, F_x, T_L, with orders and modes.
    Campbell(CampbellArgs),
    /// Combine the shard files of one study (`--shard K/N`) into its tables and figure.
    Merge(MergeArgs),
}

/// Parses the arguments, runs the command, and turns its error into a message and an exit
/// code (2 for a refused spec or bad usage, 1 for a run that failed).
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match cli.command {
        None => serve_cmd::run(&cli.serve),
        Some(Command::Serve(args)) => serve_cmd::run(&args),
        Some(Command::Simulate(args)) => simulate_cmd::run(&args),
        Some(Command::Modes(args)) => modes_cmd::run(&args),
        Some(Command::Sweep(args)) => sweep_cmd::run(&args),
        Some(Command::Compare(args)) => compare_cmd::run(&args),
        Some(Command::Transmissibility(args)) => transmissibility_cmd::run(&args),
        Some(Command::Bench(args)) => bench_cmd::run(&args),
        Some(Command::Campbell(args)) => campbell_cmd::run(&args),
        Some(Command::Merge(args)) => merge_cmd::run(&args),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("{err}");
            err.exit_code()
        }
    }
}
