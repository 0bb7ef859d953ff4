//! `hddas sweep` and `hddas compare`: the paper's parameter studies from the command line.

use clap::Args;
use hddas_core::analysis::studies::{compare_models, speed_damping_sweep};
use hddas_core::spec::RunSpec;
use serde_json::json;

use super::{CliError, SpecArgs};
use crate::share_query::share_query;

/// Speed × damping grid (paper Figs. 11–12).
#[derive(Debug, Clone, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub spec: SpecArgs,
    /// Motor speeds (rpm), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "100,200,300,400,500,600,700")]
    pub speeds_rpm: Vec<f64>,
    /// Damping coefficients (N·s/m), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1200,2300,3600")]
    pub dampings_ns_per_m: Vec<f64>,
    /// Print the grid as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Traditional models against HDD-AS (paper Fig. 14).
#[derive(Debug, Clone, Args)]
pub struct CompareArgs {
    #[command(flatten)]
    pub spec: SpecArgs,
    /// Print the comparison as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Every grid point must itself be a valid spec; the first invalid one names its field.
fn check_grid(base: &RunSpec, speeds: &[f64], dampings: &[f64]) -> Result<(), CliError> {
    for &n in speeds {
        for &c in dampings {
            RunSpec { speed_rpm: n, damping_ns_per_m: c, ..base.clone() }.validate()?;
        }
    }
    if speeds.is_empty() || dampings.is_empty() {
        return Err(CliError::Usage("the grid needs at least one speed and one damping".into()));
    }
    Ok(())
}

pub fn run_sweep(args: &SweepArgs) -> Result<(), CliError> {
    let base = args.spec.build()?;
    check_grid(&base, &args.speeds_rpm, &args.dampings_ns_per_m)?;
    let grid = speed_damping_sweep(&base, &args.speeds_rpm, &args.dampings_ns_per_m);
    if args.json {
        let report = json!({ "base": base, "query": share_query(&base), "points": grid });
        println!("{}", serde_json::to_string_pretty(&report).unwrap_or_default());
        return Ok(());
    }
    println!(
        "{:>8} {:>8} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12}",
        "rpm", "c N·s/m", "f_d RMS mm", "F_d RMS N", "z̈_s m/s²", "e RMS mm", "σ F_x N", "σ T_L N·m"
    );
    for p in &grid {
        match &p.indices {
            Ok(ix) => println!(
                "{:>8.0} {:>8.0} {:>12.4} {:>12.2} {:>12.4} {:>12.4} {:>12.3} {:>12.4}",
                p.speed_rpm,
                p.damping_ns_per_m,
                ix.suspension_deflection_rms_m * 1e3,
                ix.tire_dynamic_load_rms_n,
                ix.sprung_accel_rms_mps2,
                ix.eccentricity_rms_m * 1e3,
                ix.driving_force_std_n,
                ix.load_torque_std_nm
            ),
            Err(e) => println!("{:>8.0} {:>8.0}  run stopped: {e}", p.speed_rpm, p.damping_ns_per_m),
        }
    }
    Ok(())
}

pub fn run_compare(args: &CompareArgs) -> Result<(), CliError> {
    let base = args.spec.build()?;
    let cmp = compare_models(&base)?;
    if args.json {
        let report = json!({ "base": base, "query": share_query(&base), "comparison": cmp });
        println!("{}", serde_json::to_string_pretty(&report).unwrap_or_default());
        return Ok(());
    }
    println!("{:<30} {:>22} {:>22}", "index", "traditional-3dof/hdd-as", "traditional-2dof/hdd-as");
    for (name, r3, r2) in &cmp.ratios {
        println!("{name:<30} {r3:>22.4} {r2:>22.4}");
    }
    Ok(())
}
