//! `hddas merge SHARD…`: combines the shard files of one study (written by `--shard K/N`) into
//! the tables and figures the unsharded study writes, byte for byte.

use std::path::PathBuf;

use clap::Args;

use super::shard_file::merge_shards;
use super::study_args::{CampbellStudy, CompareStudy, RigStudy, StudyRun, SweepStudy, TransmissibilityStudy};
use super::study_output::OutputArgs;
use super::{CliError, campbell_cmd, compare_cmd, rig_cmd, sweep_cmd, transmissibility_cmd};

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
    let (json, out) = (args.json, &args.out);
    match study.as_str() {
        "sweep" => sweep_cmd::emit(&StudyRun::from_shard_params::<SweepStudy>(&params)?, &results, json, out),
        "campbell" => campbell_cmd::emit(&StudyRun::from_shard_params::<CampbellStudy>(&params)?, &results, json, out),
        "compare" => compare_cmd::emit(&StudyRun::from_shard_params::<CompareStudy>(&params)?, &results, json, out),
        "transmissibility" => {
            let run = StudyRun::from_shard_params::<TransmissibilityStudy>(&params)?;
            transmissibility_cmd::emit(&run, &transmissibility_cmd::frequencies_of(&params)?, &results, json, out)
        }
        "bench" => rig_cmd::emit(&StudyRun::from_shard_params::<RigStudy>(&params)?, &results, json, out),
        other => Err(CliError::Usage(format!(
            "shards of study {other:?} cannot be merged by this hddas (it merges: sweep, compare, transmissibility, bench, campbell)"
        ))),
    }
}
