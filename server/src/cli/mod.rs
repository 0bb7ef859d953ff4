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
mod text_metrics;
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

#[cfg(test)]
mod study_defaults {
    //! The command-line defaults of the study flags are those of the one study definition
    //! (`hddas_core::analysis::study`), so nothing about a study's parameters is written twice
    //! without a check.

    use clap::Parser;
    use hddas_core::analysis::study::{ParamDefault, Study};

    use super::{Cli, Command};

    fn default(study: Study, name: &str) -> ParamDefault {
        study.info().params.iter().find(|p| p.name == name).map(|p| p.default).unwrap()
    }

    fn list(study: Study, name: &str) -> Vec<f64> {
        match default(study, name) {
            ParamDefault::List(v) => v.to_vec(),
            other => panic!("{other:?}"),
        }
    }

    fn number(study: Study, name: &str) -> f64 {
        match default(study, name) {
            ParamDefault::Number(v) => v,
            other => panic!("{other:?}"),
        }
    }

    fn parse(args: &[&str]) -> Command {
        Cli::try_parse_from(std::iter::once("hddas").chain(args.iter().copied())).unwrap().command.unwrap()
    }

    #[test]
    fn the_flags_defaults_are_the_study_definitions() {
        let Command::Sweep(s) = parse(&["sweep"]) else { panic!() };
        assert_eq!(s.speeds_rpm, list(Study::Sweep, "speeds_rpm"));
        assert_eq!(s.dampings_ns_per_m, list(Study::Sweep, "dampings_ns_per_m"));
        assert!(s.seeds.is_empty() && list(Study::Sweep, "seeds").is_empty());
        let Command::Transmissibility(t) = parse(&["transmissibility"]) else { panic!() };
        assert_eq!(t.segment_s, number(Study::Transmissibility, "segment_s"));
        assert!(matches!(default(Study::Transmissibility, "input"), ParamDefault::Choice("road")));
        assert!(matches!(default(Study::Transmissibility, "estimator"), ParamDefault::Choice("h1")));
        assert_eq!(t.input, super::transmissibility_cmd::InputArg::Road);
        assert_eq!(t.estimator, super::transmissibility_cmd::EstimatorArg::H1);
        let Command::Bench(b) = parse(&["bench"]) else { panic!() };
        assert_eq!(b.segment_s, number(Study::Bench, "segment_s"));
        let Command::Campbell(c) = parse(&["campbell"]) else { panic!() };
        assert_eq!(c.from_rpm, number(Study::Campbell, "from_rpm"));
        assert_eq!(c.to_rpm, number(Study::Campbell, "to_rpm"));
        assert_eq!(c.speed_count as f64, number(Study::Campbell, "speed_count"));
        assert_eq!(c.figure_max_hz, number(Study::Campbell, "figure_max_hz"));
        let seeds: Vec<f64> = c.seeds.iter().map(|&s| s as f64).collect();
        assert_eq!(seeds, list(Study::Campbell, "seeds"));
    }
}
