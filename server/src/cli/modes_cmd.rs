//! `hddas modes`: natural frequencies of the linearised model.

use clap::Args;
use hddas_core::analysis::linear_model::LinearModel;
use serde_json::json;

use super::{CliError, SpecArgs};
use crate::payload::share_query::share_query;

#[derive(Debug, Clone, Args)]
pub struct ModesArgs {
    #[command(flatten)]
    pub spec: SpecArgs,
    /// Print `{spec, query, modes}` as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &ModesArgs) -> Result<(), CliError> {
    let spec = args.spec.build()?;
    let modes = LinearModel::for_spec(&spec).modes();
    if args.json {
        let report = json!({ "spec": spec, "query": share_query(&spec), "modes": modes });
        say!("{}", serde_json::to_string_pretty(&report).unwrap_or_default());
        return Ok(());
    }
    say!("{:<16} {:>12} {:>8}  {:<44}  shape", "mode", "f_n (Hz)", "ζ", "damped motion (f_d or time constants)");
    for m in &modes {
        let shape: Vec<String> = m.dofs.iter().zip(&m.shape).map(|(d, v)| format!("{d} {v:+.3}")).collect();
        say!(
            "{:<16} {:>12.4} {:>8.4}  {:<44}  {}",
            m.name,
            m.natural_frequency_hz,
            m.damping_ratio,
            m.damped_motion_text(),
            shape.join(", ")
        );
    }
    Ok(())
}
