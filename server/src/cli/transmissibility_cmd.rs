//! `hddas transmissibility`: how road and UMP reach each response (the paper's Figs. 15–16), from
//! a coupled run (H1 estimate with coherence, or the spectrum ratio) beside the linearised
//! model's frequency response.

use clap::{Args, ValueEnum};
use hddas_core::Signal;
use hddas_core::analysis::linear_model::{FrfInput, FrfOutput, LinearModel};
use hddas_core::analysis::spectrum::to_db;
use hddas_core::analysis::transmissibility::{Estimator, Excitation, run_transmissibility};
use serde_json::json;

use super::{CliError, SpecArgs};

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum InputArg {
    Road,
    Ump,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EstimatorArg {
    H1,
    SpectrumRatio,
}

#[derive(Debug, Clone, Args)]
pub struct TransmissibilityArgs {
    #[command(flatten)]
    pub spec: SpecArgs,
    /// Excitation: road height q (per m) or the vertical UMP (per N).
    #[arg(long, value_enum, default_value = "road")]
    pub input: InputArg,
    /// How the run's transmissibility is estimated.
    #[arg(long, value_enum, default_value = "h1")]
    pub estimator: EstimatorArg,
    /// Welch segment length (s).
    #[arg(long, default_value_t = 4.0)]
    pub segment_s: f64,
    /// Frequencies to report (Hz), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "0.5,1,1.2,2,5,8,10,20,40,60,100")]
    pub frequencies_hz: Vec<f64>,
    /// Print everything as JSON.
    #[arg(long)]
    pub json: bool,
}

const RESPONSES: [(Signal, FrfOutput); 4] = [
    (Signal::SuspensionDeflection, FrfOutput::SuspensionDeflection),
    (Signal::TireDynamicLoad, FrfOutput::TireDynamicLoad),
    (Signal::SprungAccel, FrfOutput::SprungAccel),
    (Signal::Eccentricity, FrfOutput::Eccentricity),
];

pub fn run(args: &TransmissibilityArgs) -> Result<(), CliError> {
    let spec = args.spec.build()?;
    if !(args.segment_s > 0.0 && args.segment_s <= spec.duration_s - spec.transient_s) {
        return Err(CliError::Usage(format!(
            "--segment-s must be in (0, duration_s − transient_s = {} s], got {}",
            spec.duration_s - spec.transient_s,
            args.segment_s
        )));
    }
    let run = hddas_core::simulate(&spec, &mut ())?;
    let linear = LinearModel::for_spec(&spec);
    let (excitation, frf_input) = match args.input {
        InputArg::Road => (Excitation::Road, FrfInput::Road),
        InputArg::Ump => (Excitation::Ump, FrfInput::Ump),
    };
    let estimator = match args.estimator {
        EstimatorArg::H1 => Estimator::H1,
        EstimatorArg::SpectrumRatio => Estimator::SpectrumRatio,
    };
    let mut rows = Vec::new();
    for (signal, output) in RESPONSES {
        let est = run_transmissibility(&run, excitation, signal, estimator, args.segment_s);
        let lin = linear.frequency_response(frf_input, output, &args.frequencies_hz);
        for (k, &f) in args.frequencies_hz.iter().enumerate() {
            // The estimate's bin nearest to f.
            let j = est
                .frequency_hz
                .iter()
                .enumerate()
                .min_by(|a, b| (a.1 - f).abs().total_cmp(&(b.1 - f).abs()))
                .map(|(j, _)| j);
            let (run_db, coherence) = j.map_or((f64::NAN, f64::NAN), |j| (to_db(est.magnitude[j]), est.coherence[j]));
            rows.push((signal.name(), f, run_db, coherence, to_db(lin[k].norm())));
        }
    }
    if args.json {
        let list: Vec<_> = rows
            .iter()
            .map(|(s, f, r, c, l)| json!({ "response": s, "frequency_hz": f, "run_db": r, "coherence": c, "linear_db": l }))
            .collect();
        let report = json!({ "spec": spec, "input": format!("{:?}", excitation), "estimator": format!("{:?}", estimator), "rows": list });
        println!("{}", serde_json::to_string_pretty(&report).unwrap_or_default());
        return Ok(());
    }
    let per = match excitation {
        Excitation::Road => "per m of road",
        Excitation::Ump => "per N of UMP",
    };
    println!("transmissibility {per} (dB re 1 unit of the response; run: {estimator:?}, linear: FRF)");
    println!("{:<28} {:>9} {:>10} {:>10} {:>10}", "response", "f (Hz)", "run dB", "coherence", "linear dB");
    for (s, f, r, c, l) in rows {
        println!("{s:<28} {f:>9.2} {r:>10.2} {c:>10.3} {l:>10.2}");
    }
    Ok(())
}
