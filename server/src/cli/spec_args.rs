//! The options that name a run spec, shared by every command that runs or analyses one. Besides
//! `--spec`, `--preset` and `--set`, every field of the run spec is a flag of its own
//! (`--speed-rpm`, `--vehicle.sprung-mass-kg`), generated from the spec's field table
//! (`hddas_core::run_spec::field_table`): its help text, unit, range and default are the ones the
//! field declares, so a new field is a new flag without an edit here.

use std::path::PathBuf;

use clap::{Arg, ArgAction, ArgMatches, Command, FromArgMatches};
use hddas_core::run_spec::MAX_SPEC_BYTES;
use hddas_core::run_spec::field_table::{FieldInfo, fields};
use hddas_core::{Preset, RunSpec};

use super::CliError;

/// How the spec is built: the JSON file (if any), then the preset's changes from the
/// defaults, then the field flags, then each `--set` in order; a later value wins. All of
/// it goes through the share-link parser, so a name or value is refused exactly as in a
/// dashboard link.
#[derive(Debug, Clone, Default)]
pub struct SpecArgs {
    /// Run-spec version whose frozen defaults everything else applies to (what a `v=N` link is
    /// read over); none: today's defaults.
    pub spec_version: Option<u32>,
    /// Run spec as JSON (`-`: standard input); missing fields take their defaults.
    pub spec_file: Option<PathBuf>,
    /// A page's share link (the whole address or its query), read as the server reads it; see
    /// [`super::link_args`].
    pub link: Option<String>,
    /// Named case: default, bench, fig15, fig11-…
    pub preset: Option<String>,
    /// `NAME=VALUE` items, in order.
    pub set: Vec<String>,
    /// Field flags given, as (dotted field name, value), in field-table order.
    pub fields: Vec<(String, String)>,
}

/// `--speed-rpm` for `speed_rpm`, `--vehicle.sprung-mass-kg` for `vehicle.sprung_mass_kg`.
pub fn flag_name(field: &FieldInfo) -> String {
    field.name.replace('_', "-")
}

/// The one-line help of a field's flag: label, range or choices, default; then its doc comment.
fn flag_help(field: &FieldInfo) -> String {
    let default = match &field.default {
        serde_json::Value::String(s) => s.clone(),
        // Rust's float Display is the shortest text that reads back to the same value ("500").
        serde_json::Value::Number(n) if n.is_f64() => format!("{}", n.as_f64().unwrap_or(f64::NAN)),
        other => other.to_string(),
    };
    format!("{} — {}, default {default}. {}", field.label, field.allowed(), field.description)
}

fn heading(field: &FieldInfo) -> &'static str {
    match field.name.split_once('.') {
        Some(("vehicle", _)) => "Vehicle parameters (run spec)",
        Some(("motor", _)) => "Motor parameters (run spec)",
        _ => "Run spec",
    }
}

impl clap::Args for SpecArgs {
    fn augment_args(cmd: Command) -> Command {
        let cmd = cmd
            .arg(
                Arg::new("spec")
                    .long("spec")
                    .value_name("FILE.json")
                    .value_parser(clap::value_parser!(PathBuf))
                    .help("Run spec as JSON (`-`: read it from standard input); missing fields take their defaults")
                    .help_heading("Run spec"),
            )
            .arg(
                Arg::new("link")
                    .long("link")
                    .value_name("URL")
                    .conflicts_with_all(["spec", "spec-version", "preset"])
                    .help(
                        "A share link copied from the page (the whole address, or its query): runs what the page \
                         runs, its pairs read over the run-spec version its `v` names; a Studies-view link also \
                         gives the study's parameters (to that study's command). Field flags and --set change it \
                         from there",
                    )
                    .help_heading("Run spec"),
            )
            .arg(
                Arg::new("spec-version")
                    .long("spec-version")
                    .value_name("N")
                    .value_parser(clap::value_parser!(u32))
                    .help(
                        "Start from run-spec version N's frozen defaults (core/spec-versions/vN.json with the \
                         fields added since set to what version N did), as a `v=N` share link is read; the other \
                         options change it from there. Default: this version's defaults",
                    )
                    .help_heading("Run spec"),
            )
            .arg(
                Arg::new("preset")
                    .long("preset")
                    .value_name("NAME")
                    .help(format!(
                        "Named case: {}",
                        Preset::ALL.iter().map(|p| p.name()).collect::<Vec<_>>().join(", ")
                    ))
                    .help_heading("Run spec"),
            )
            .arg(
                Arg::new("set")
                    .long("set")
                    .value_name("NAME=VALUE")
                    .action(ArgAction::Append)
                    .help("Any field by its dotted name, e.g. `--set vehicle.sprung_mass_kg=300`. Repeatable")
                    .help_heading("Run spec"),
            );
        fields().iter().fold(cmd, |cmd, field| {
            let nested = field.name.contains('.');
            cmd.arg(
                Arg::new(field.name.clone())
                    .long(flag_name(field))
                    .value_name(if field.unit.is_empty() { "VALUE".to_string() } else { field.unit.clone() })
                    .help(flag_help(field))
                    .help_heading(heading(field))
                    // `-h` lists the top-level fields; `--help` lists every one.
                    .hide_short_help(nested),
            )
        })
    }

    fn augment_args_for_update(cmd: Command) -> Command {
        Self::augment_args(cmd)
    }
}

impl FromArgMatches for SpecArgs {
    fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
        let mut args = Self::default();
        args.update_from_arg_matches(m)?;
        Ok(args)
    }

    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        self.spec_version = m.get_one::<u32>("spec-version").copied().or(self.spec_version.take());
        self.spec_file = m.get_one::<PathBuf>("spec").cloned().or(self.spec_file.take());
        self.link = m.get_one::<String>("link").cloned().or(self.link.take());
        self.preset = m.get_one::<String>("preset").cloned().or(self.preset.take());
        if let Some(items) = m.get_many::<String>("set") {
            self.set = items.cloned().collect();
        }
        for field in fields() {
            if let Some(v) = m.get_one::<String>(&field.name) {
                self.fields.push((field.name.clone(), v.clone()));
            }
        }
        Ok(())
    }
}

impl SpecArgs {
    /// The spec these options describe.
    pub fn build(&self) -> Result<RunSpec, CliError> {
        let mut pairs: Vec<(String, String)> = Vec::new();
        let mut base = match self.spec_version {
            // Clap refuses `--link` beside `--spec-version`, `--spec` and `--preset`.
            None if self.link.is_some() => super::link_args::parse_link(self.link.as_deref().unwrap_or(""))?.spec()?,
            None => RunSpec::default(),
            Some(version) => hddas_core::run_spec::versions::defaults_of(version).ok_or_else(|| {
                let known: Vec<String> =
                    hddas_core::run_spec::versions::known_versions().iter().map(u32::to_string).collect();
                CliError::Usage(format!(
                    "--spec-version {version}: not a run-spec version this hddas knows ({})",
                    known.join(", ")
                ))
            })?,
        };
        if let Some(path) = &self.spec_file {
            // The file's fields over the base: a field it leaves out keeps the base's value.
            base = read_spec_file_over(path, &base)?;
        }
        if let Some(name) = &self.preset {
            let preset = Preset::from_name(name).ok_or_else(|| {
                let names: Vec<&str> = Preset::ALL.iter().map(|p| p.name()).collect();
                CliError::Usage(format!("unknown preset `{name}`; presets: {}", names.join(", ")))
            })?;
            pairs.extend(preset.spec().to_pairs_diff());
        }
        pairs.extend(self.fields.iter().cloned());
        for item in &self.set {
            let (name, value) = item
                .split_once('=')
                .ok_or_else(|| CliError::Usage(format!("--set expects NAME=VALUE, got `{item}`")))?;
            pairs.push((name.trim().to_string(), value.to_string()));
        }
        Ok(RunSpec::from_pairs_over(&base, pairs.iter().map(|(k, v)| (k.as_str(), v.as_str())))?)
    }
}

/// A JSON spec file's fields over `base`: every field the file names (by its dotted name or
/// nested in its group) replaces base's; text that is not JSON is refused with its line and
/// column.
fn read_spec_file_over(path: &std::path::Path, base: &RunSpec) -> Result<RunSpec, CliError> {
    let text = read_spec_text(path)?;
    RunSpec::from_json_str_over(base, &text).map_err(|err| {
        if text.len() > MAX_SPEC_BYTES {
            return CliError::Spec(err);
        }
        // Where in the file: serde_json's path to the place the text stops being JSON, or to a
        // value of the wrong type (when that is the field the spec reader refused).
        let json: Result<serde_json::Value, _> =
            serde_path_to_error::deserialize(&mut serde_json::Deserializer::from_str(&text));
        match json {
            Err(e) => located(path, &text, e),
            Ok(_) => {
                let typed: Result<RunSpec, _> =
                    serde_path_to_error::deserialize(&mut serde_json::Deserializer::from_str(&text));
                match typed {
                    Err(e) if e.path().to_string() == err.field => located(path, &text, e),
                    _ => CliError::Spec(err),
                }
            }
        }
    })
}

/// A spec file's JSON error as a spec error that names the field (its path, as far as the
/// parser got), the line and column, and the line's text as the value. (The spec parser's own
/// error drops serde_json's position, which a request body's error does not need; a file's
/// does.)
fn located(path: &std::path::Path, text: &str, err: serde_path_to_error::Error<serde_json::Error>) -> CliError {
    let field = err.path().to_string();
    let inner = err.into_inner();
    let (line, column) = (inner.line(), inner.column());
    // serde_json's message ends in " at line L column C"; said once, below, with the file.
    let message = inner.to_string();
    let message = message.split(" at line ").next().unwrap_or_default();
    // `?` stands for a key the parser had not read yet: the field is the object around it.
    let field = field.trim_end_matches('?').trim_end_matches('.');
    let field = if field.is_empty() { "(spec)" } else { field };
    let line_text = text.lines().nth(line.saturating_sub(1)).unwrap_or_default().trim();
    let line_text: String = line_text.chars().take(120).collect();
    let shown = if path.as_os_str() == "-" { "standard input".to_string() } else { path.display().to_string() };
    let allowed = if inner.is_syntax() || inner.is_eof() {
        "JSON (RFC 8259): an object of the run spec's fields".to_string()
    } else {
        // The field's own range or choices, as a flag's help gives them.
        hddas_core::run_spec::field_table::fields()
            .iter()
            .find(|f| f.name == field)
            .map_or_else(|| "a field of the run spec (see `--help`)".to_string(), |f| f.allowed())
    };
    CliError::Spec(hddas_core::SpecError::invalid(
        field,
        line_text,
        allowed,
        format!("{shown}, line {line}, column {column}: {message}"),
    ))
}

/// A spec file's text (`-`: standard input), read no further than one byte past what the
/// parser accepts.
fn read_spec_text(path: &std::path::Path) -> Result<String, CliError> {
    use std::io::Read;
    let failed = |e: std::io::Error| CliError::Io(format!("cannot read {}: {e}", path.display()));
    let source: Box<dyn Read> = if path.as_os_str() == "-" {
        Box::new(std::io::stdin().lock())
    } else {
        Box::new(std::fs::File::open(path).map_err(failed)?)
    };
    let mut text = String::new();
    source.take(MAX_SPEC_BYTES as u64 + 1).read_to_string(&mut text).map_err(failed)?;
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Debug, Parser)]
    struct Cli {
        #[command(flatten)]
        spec: SpecArgs,
    }

    fn parse(args: &[&str]) -> SpecArgs {
        Cli::try_parse_from(std::iter::once("hddas").chain(args.iter().copied())).unwrap().spec
    }

    #[test]
    fn a_spec_version_starts_from_its_frozen_defaults_and_a_file_over_it_keeps_them() {
        use hddas_core::run_spec::CurrentZeroSearch;
        use hddas_core::run_spec::versions::defaults_of;
        // Version 2's defaults with the fields added since at what version 2 did.
        assert_eq!(parse(&["--spec-version", "2"]).build().unwrap(), defaults_of(2).unwrap());
        let v2 = parse(&["--spec-version", "2", "--speed-rpm", "700"]).build().unwrap();
        assert_eq!((v2.time_step_s, v2.current_zero_search), (2.0e-4, CurrentZeroSearch::FourSecantTrials));
        assert_eq!(v2.speed_rpm, 700.0);
        // Version 2's frozen file read as a plain spec takes today's value for a field it does
        // not name; over --spec-version 2 it is version 2's run.
        let file = concat!(env!("CARGO_MANIFEST_DIR"), "/../core/spec-versions/v2.json");
        let plain = parse(&["--spec", file]).build().unwrap();
        assert_eq!(plain.current_zero_search, RunSpec::default().current_zero_search);
        assert_eq!(parse(&["--spec-version", "2", "--spec", file]).build().unwrap(), defaults_of(2).unwrap());
        let err = parse(&["--spec-version", "99"]).build().unwrap_err();
        assert!(err.to_string().contains("--spec-version 99"), "{err}");
    }

    #[test]
    fn later_sources_win() {
        let args = parse(&[
            "--preset",
            "fig11-high-speed-low-damping",
            "--damping-ns-per-m",
            "1500",
            "--set",
            "seed=9",
            "--set",
            "seed=11",
        ]);
        let spec = args.build().unwrap();
        assert_eq!(spec.speed_rpm, 700.0);
        assert_eq!(spec.damping_ns_per_m, 1500.0);
        assert_eq!(spec.seed, 11);
    }

    #[test]
    fn every_field_of_the_table_is_a_flag_with_its_range_in_the_help() {
        let cmd = <Cli as clap::CommandFactory>::command();
        for field in fields() {
            let arg = cmd
                .get_arguments()
                .find(|a| a.get_long() == Some(flag_name(field).as_str()))
                .unwrap_or_else(|| panic!("no flag for {}", field.name));
            let help = arg.get_help().unwrap().to_string();
            assert!(help.contains(&field.allowed()), "{}: {help}", field.name);
        }
        let spec = parse(&["--vehicle.sprung-mass-kg", "300", "--motor.inverter", "two-phase"]).build().unwrap();
        assert_eq!(spec.vehicle.sprung_mass_kg, 300.0);
        assert_eq!(spec.motor.inverter, hddas_core::params::InverterModel::TwoPhase);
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
        match parse(&["--damping-ns-per-m", "abc"]).build() {
            Err(CliError::Spec(e)) => assert_eq!(e.field, "damping_ns_per_m"),
            other => panic!("expected a spec error, got {other:?}"),
        }
        let args = SpecArgs { set: vec!["vehicle.sprung_mass_kg".into()], ..SpecArgs::default() };
        assert!(matches!(args.build(), Err(CliError::Usage(_))));
        let args = SpecArgs { preset: Some("nope".into()), ..SpecArgs::default() };
        assert!(matches!(args.build(), Err(CliError::Usage(m)) if m.contains("bench")));
    }
}
