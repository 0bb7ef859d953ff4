//! The options that name a run spec, shared by `simulate` and `modes`.

use std::path::PathBuf;

use clap::Args;
use hddas_core::{Preset, RunSpec};

use super::CliError;

/// How the spec is built: the JSON file (if any), then the preset's changes from the
/// defaults, then the field flags, then each `--set` in order; a later value wins. All of
/// it goes through the share-link parser, so a name or value is refused exactly as in a
/// dashboard link.
#[derive(Debug, Clone, Default, Args)]
pub struct SpecArgs {
    /// Run spec as JSON; missing fields take their defaults.
    #[arg(long = "spec", value_name = "FILE.json")]
    pub spec_file: Option<PathBuf>,
    /// Named case: default, bench, fig15, fig11-low-speed-low-damping, … (see `hddas modes --help`).
    #[arg(long, value_name = "NAME")]
    pub preset: Option<String>,
    /// Any field by its dotted name, e.g. `--set vehicle.sprung_mass_kg=300`. Repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Motor (= wheel) speed (rpm).
    #[arg(long, value_name = "RPM")]
    pub speed_rpm: Option<String>,
    /// Suspension damping (N·s/m).
    #[arg(long, value_name = "N_S_PER_M")]
    pub damping_ns_per_m: Option<String>,
    /// Static eccentricity e₀ (mm).
    #[arg(long, value_name = "MM")]
    pub eccentricity_mm: Option<String>,
    /// ISO 8608 road class, A–H.
    #[arg(long, value_name = "CLASS")]
    pub road_class: Option<String>,
    /// Road seed.
    #[arg(long)]
    pub seed: Option<String>,
    /// Simulated time (s).
    #[arg(long, value_name = "S")]
    pub duration_s: Option<String>,
    /// Model variant: hdd-as, traditional-3dof, traditional-2dof.
    #[arg(long)]
    pub model: Option<String>,
}

impl SpecArgs {
    /// The spec these options describe.
    pub fn build(&self) -> Result<RunSpec, CliError> {
        let mut pairs: Vec<(String, String)> = Vec::new();
        if let Some(path) = &self.spec_file {
            let text = std::fs::read_to_string(path)
                .map_err(|e| CliError::Io(format!("cannot read {}: {e}", path.display())))?;
            pairs.extend(RunSpec::from_json_str(&text)?.to_pairs_diff());
        }
        if let Some(name) = &self.preset {
            let preset = Preset::from_name(name).ok_or_else(|| {
                let names: Vec<&str> = Preset::ALL.iter().map(|p| p.name()).collect();
                CliError::Usage(format!("unknown preset `{name}`; presets: {}", names.join(", ")))
            })?;
            pairs.extend(preset.spec().to_pairs_diff());
        }
        let flags = [
            ("speed_rpm", &self.speed_rpm),
            ("damping_ns_per_m", &self.damping_ns_per_m),
            ("eccentricity_mm", &self.eccentricity_mm),
            ("road_class", &self.road_class),
            ("seed", &self.seed),
            ("duration_s", &self.duration_s),
            ("model", &self.model),
        ];
        for (name, value) in flags {
            if let Some(value) = value {
                pairs.push((name.to_string(), value.clone()));
            }
        }
        for item in &self.set {
            let (name, value) = item
                .split_once('=')
                .ok_or_else(|| CliError::Usage(format!("--set expects NAME=VALUE, got `{item}`")))?;
            pairs.push((name.trim().to_string(), value.to_string()));
        }
        Ok(RunSpec::from_pairs(pairs.iter().map(|(k, v)| (k.as_str(), v.as_str())))?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn later_sources_win() {
        let args = SpecArgs {
            preset: Some("fig11-high-speed-low-damping".into()),
            damping_ns_per_m: Some("1500".into()),
            set: vec!["seed=9".into(), "seed=11".into()],
            ..SpecArgs::default()
        };
        let spec = args.build().unwrap();
        assert_eq!(spec.speed_rpm, 700.0);
        assert_eq!(spec.damping_ns_per_m, 1500.0);
        assert_eq!(spec.seed, 11);
    }

    #[test]
    fn preset_reproduces_its_spec_exactly() {
        for preset in Preset::ALL {
            let args = SpecArgs { preset: Some(preset.name().into()), ..SpecArgs::default() };
            assert_eq!(args.build().unwrap(), preset.spec(), "{}", preset.name());
        }
    }

    #[test]
    fn bad_inputs_name_the_field() {
        let args = SpecArgs { damping_ns_per_m: Some("abc".into()), ..SpecArgs::default() };
        match args.build() {
            Err(CliError::Spec(e)) => assert_eq!(e.field, "damping_ns_per_m"),
            other => panic!("expected a spec error, got {other:?}"),
        }
        let args = SpecArgs { set: vec!["vehicle.sprung_mass_kg".into()], ..SpecArgs::default() };
        assert!(matches!(args.build(), Err(CliError::Usage(_))));
        let args = SpecArgs { preset: Some("nope".into()), ..SpecArgs::default() };
        assert!(matches!(args.build(), Err(CliError::Usage(m)) if m.contains("bench")));
    }
}
