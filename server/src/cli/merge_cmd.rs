//! `hddas merge SHARD…`: combines the shard files of one study (written by `--shard K/N`) into
//! the tables and figures the unsharded study writes, byte for byte.

use std::path::PathBuf;

use clap::Args;

use super::CliError;
use super::bench_cmd::{self, BenchParams};
use super::campbell_cmd::{self, CampbellParams};
use super::compare_cmd::{self, CompareParams};
use super::shard_file::merge_shards;
use super::study_output::OutputArgs;
use super::sweep_cmd::{self, SweepParams};
use super::transmissibility_cmd::{self, TransmissibilityParams};

#[derive(Debug, Clone, Args)]
pub struct MergeArgs {
    /// The shard files of one run of sweep, compare, transmissibility, bench or campbell: all N
    /// of them, in any order.
    #[arg(required = true, value_name = "SHARD")]
    pub shards: Vec<PathBuf>,
    /// Print the merged study as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub out: OutputArgs,
}

pub fn run(args: &MergeArgs) -> Result<(), CliError> {
    let (study, params, results) = merge_shards(&args.shards)?;
    let bad_params =
        |e: serde_json::Error| CliError::Usage(format!("the shards' {study} parameters cannot be read: {e}"));
    match study.as_str() {
        "sweep" => {
            let params: SweepParams = serde_json::from_value(params).map_err(bad_params)?;
            sweep_cmd::emit(&params, &results, args.json, &args.out)
        }
        "campbell" => {
            let params: CampbellParams = serde_json::from_value(params).map_err(bad_params)?;
            campbell_cmd::emit(&params, &campbell_cmd::cells_of(&results)?, args.json, &args.out)
        }
        "compare" => {
            let params: CompareParams = serde_json::from_value(params).map_err(bad_params)?;
            compare_cmd::emit(&params, &results, args.json, &args.out)
        }
        "transmissibility" => {
            let params: TransmissibilityParams = serde_json::from_value(params).map_err(bad_params)?;
            transmissibility_cmd::emit(&params, &results, args.json, &args.out)
        }
        "bench" => {
            let params: BenchParams = serde_json::from_value(params).map_err(bad_params)?;
            bench_cmd::emit(&params, &results, args.json, &args.out)
        }
        other => Err(CliError::Usage(format!(
            "shards of study {other:?} cannot be merged by this hddas (it merges: sweep, compare, transmissibility, bench, campbell)"
        ))),
    }
}
