//! A study command's own options, generated from the study's parameter table
//! (`hddas_core::analysis::study`, `StudyInfo.params`) as the run-spec field flags are generated
//! from the field table ([`super::spec_args`]): each parameter is a flag of its name in kebab case
//! (`speeds_rpm` is `--speeds-rpm`), its help the table's label, allowed values, unit, default and
//! description (with `--help`, why the default is what it is). A flag's text is read by the
//! study's own parser ([`StudyRequest::set`], the one a Studies-view link and `GET /api/study`
//! are read with), so a flag and a query pair are refused in the same words, and the command
//! holds no second copy of the parameters: it runs the study's plan ([`StudyRun`]) and reads the
//! typed parameters the study definition makes of it ([`StudyRun::typed`]).
//!
//! The walk of a study's arguments goes one way: the flags' text → [`StudyRequest`] (checked) →
//! [`StudyPlan`] (normalised, every cell a checked run spec) → the study's typed parameters and
//! the solver.

use std::marker::PhantomData;

use clap::{Arg, ArgMatches, Command, FromArgMatches};
use hddas_core::RunSpec;
use hddas_core::analysis::study::{
    ParamDefault, ParamInfo, ParamKind, ParamValue, Study, StudyDef, StudyPlan, StudyRequest,
};
use serde_json::{Map, Value};

use super::CliError;

/// The study a command runs, and the parameters its command line words otherwise.
pub trait StudyOf: std::fmt::Debug + Clone + Send + Sync + 'static {
    const STUDY: Study;
    /// Parameters that are not flags of their own, each with the options that give it (they are
    /// still read from a study link, see `link_args::study_flags`).
    const WORDED_OTHERWISE: &'static [(&'static str, &'static str)] = &[];
    /// Sets the parameters the command words otherwise to what it runs.
    fn fixed(_request: &mut StudyRequest) {}
}

/// `hddas sweep`.
#[derive(Debug, Clone)]
pub struct SweepStudy;
impl StudyOf for SweepStudy {
    const STUDY: Study = Study::Sweep;
}

/// `hddas compare`.
#[derive(Debug, Clone)]
pub struct CompareStudy;
impl StudyOf for CompareStudy {
    const STUDY: Study = Study::Compare;
}

/// `hddas transmissibility`: one damping, the run spec's (`--damping-ns-per-m`).
#[derive(Debug, Clone)]
pub struct TransmissibilityStudy;
impl StudyOf for TransmissibilityStudy {
    const STUDY: Study = Study::Transmissibility;
    const WORDED_OTHERWISE: &'static [(&'static str, &'static str)] =
        &[("dampings_ns_per_m", "the run spec's --damping-ns-per-m: the command runs one damping")];
}

/// `hddas bench`, the test rig's study: its base is the spec the options build (the rig preset
/// for 30 s unless `--preset`, `--spec` or `--link` say otherwise).
#[derive(Debug, Clone)]
pub struct RigStudy;
impl StudyOf for RigStudy {
    const STUDY: Study = Study::Rig;
    const WORDED_OTHERWISE: &'static [(&'static str, &'static str)] =
        &[("base", "--preset, --spec and --link: without them the command runs the bench preset for 30 s")];
    /// The command builds the base spec itself, the bench preset's included.
    fn fixed(request: &mut StudyRequest) {
        request.params.set("base", ParamValue::Choice("spec".into()));
    }
}

/// `hddas campbell`.
#[derive(Debug, Clone)]
pub struct CampbellStudy;
impl StudyOf for CampbellStudy {
    const STUDY: Study = Study::Campbell;
}

/// The parameters of `S::STUDY` that are flags, in table order.
pub fn flag_params<S: StudyOf>() -> impl Iterator<Item = &'static ParamInfo> {
    S::STUDY.info().params.iter().filter(|p| !S::WORDED_OTHERWISE.iter().any(|(name, _)| *name == p.name))
}

/// `--speeds-rpm` for `speeds_rpm`.
pub fn flag_name(param: &ParamInfo) -> String {
    param.name.replace('_', "-")
}

/// A parameter's default in words: its text (`100,200,300`, `4`, `road`), or the run spec's own
/// value for an empty "own value" list.
fn default_words(param: &ParamInfo) -> String {
    match (param.default, param.own) {
        (ParamDefault::List([]), Some(field)) => format!("the run spec's own {field}"),
        _ => param.default_value().to_text(),
    }
}

/// The one-line help of a parameter's flag: label, allowed values (with the unit), default; then
/// its description.
pub fn flag_help(param: &ParamInfo) -> String {
    format!("{} — {}, default {}. {}", param.label, param.allowed(), default_words(param), param.description)
}

/// The study's parameters given on the command line, as text, for the study's parser.
#[derive(Debug, Clone)]
pub struct StudyParamArgs<S: StudyOf> {
    /// `(parameter name, text)` of each flag given, in table order.
    pub given: Vec<(&'static str, String)>,
    study: PhantomData<S>,
}

impl<S: StudyOf> Default for StudyParamArgs<S> {
    fn default() -> Self {
        Self { given: Vec::new(), study: PhantomData }
    }
}

impl<S: StudyOf> clap::Args for StudyParamArgs<S> {
    fn augment_args(cmd: Command) -> Command {
        flag_params::<S>().fold(cmd, |cmd, p| {
            let value_name = match p.kind {
                ParamKind::Choice => p.choices.join("|"),
                _ => p.name.to_uppercase(),
            };
            cmd.arg(Arg::new(p.name).long(flag_name(p)).value_name(value_name).help(flag_help(p)).long_help(format!(
                "{}\n\nWhy this default: {}.",
                flag_help(p),
                p.default_reason
            )))
        })
    }

    fn augment_args_for_update(cmd: Command) -> Command {
        Self::augment_args(cmd)
    }
}

impl<S: StudyOf> FromArgMatches for StudyParamArgs<S> {
    fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
        let mut args = Self::default();
        args.update_from_arg_matches(m)?;
        Ok(args)
    }

    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        for p in flag_params::<S>() {
            if let Some(text) = m.get_one::<String>(p.name) {
                self.given.retain(|(name, _)| *name != p.name);
                self.given.push((p.name, text.clone()));
            }
        }
        Ok(())
    }
}

impl<S: StudyOf> StudyParamArgs<S> {
    /// The request these flags make: the study's defaults, each flag given read by the study's
    /// parser; a refused value names its flag, the parameter and its allowed values.
    pub fn request(&self) -> Result<StudyRequest, CliError> {
        let mut request = StudyRequest::defaults(S::STUDY);
        S::fixed(&mut request);
        for (name, text) in &self.given {
            request.set(name, text).map_err(|mut e| {
                e.message = format!("--{}: {}", name.replace('_', "-"), e.message);
                CliError::Spec(e)
            })?;
        }
        Ok(request)
    }

    /// The study run on `base`: the request and its plan.
    pub fn run_on(&self, base: &RunSpec) -> Result<StudyRun, CliError> {
        StudyRun::new::<S>(self.request()?, base)
    }
}

/// A study as a command runs it: the request as given (an empty "own value" list stays empty, as
/// the outputs tell "no `--seeds`" from "one seed") and its plan (every parameter explicit, every
/// cell a checked run spec).
#[derive(Debug)]
pub struct StudyRun {
    pub request: StudyRequest,
    pub plan: StudyPlan,
    /// The parameters the command words otherwise ([`StudyOf::WORDED_OTHERWISE`]).
    worded_otherwise: &'static [(&'static str, &'static str)],
}

impl StudyRun {
    /// The request's plan on `base`; a parameter the plan refuses (a Welch segment longer than
    /// the index window) is named by its flag too.
    pub fn new<S: StudyOf>(request: StudyRequest, base: &RunSpec) -> Result<Self, CliError> {
        let plan = request.plan(base).map_err(|mut e| {
            if let Some(p) = flag_params::<S>().find(|p| p.name == e.field) {
                e.message = format!("--{}: {}", flag_name(p), e.message);
            }
            CliError::Spec(e)
        })?;
        Ok(Self { request, plan, worded_otherwise: S::WORDED_OTHERWISE })
    }

    /// The base spec the cells vary.
    pub fn base(&self) -> &RunSpec {
        &self.plan.base
    }

    /// The seeds given (none: the base spec's own seed).
    pub fn seeds_given(&self) -> Vec<u64> {
        self.request.params.whole_list("seeds")
    }

    /// The study's typed parameters, as its definition makes them of the plan.
    pub fn typed<S: StudyDef>(&self) -> Result<S::Params, CliError> {
        Ok(S::params(&self.plan.params, &self.plan.base)?)
    }

    /// What a shard file carries to rebuild the run for `hddas merge`: `base` (the run spec),
    /// each flag's parameter as given (`{name: value}`; those the command words otherwise it sets
    /// again), and the command's own output options `extra`.
    pub fn shard_params(&self, extra: Map<String, Value>) -> Value {
        let mut params = Map::new();
        params.insert("base".into(), serde_json::to_value(self.base()).unwrap_or_default());
        if let Value::Object(values) = self.request.params.to_json() {
            let flags = values.into_iter().filter(|(k, _)| !self.worded_otherwise.iter().any(|(name, _)| name == k));
            params.extend(flags);
        }
        params.extend(extra);
        Value::Object(params)
    }

    /// The run a shard file's `params` describe (see [`shard_params`](Self::shard_params)).
    pub fn from_shard_params<S: StudyOf>(params: &Value) -> Result<Self, CliError> {
        let study = S::STUDY;
        let bad =
            |what: String| CliError::Usage(format!("the shards' {} parameters cannot be read: {what}", study.name()));
        let map = params.as_object().ok_or_else(|| bad("not an object".into()))?;
        let base: RunSpec =
            serde_json::from_value(map.get("base").cloned().unwrap_or_default()).map_err(|e| bad(e.to_string()))?;
        let flags: Map<String, Value> = map
            .iter()
            .filter(|(k, _)| !S::WORDED_OTHERWISE.iter().any(|(name, _)| name == k))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        let mut request = StudyRequest::from_json(study, &flags)?;
        S::fixed(&mut request);
        Self::new::<S>(request, &base)
    }
}

#[cfg(test)]
mod tests {
    use clap::{CommandFactory, Parser};
    use hddas_core::analysis::study::{Study, StudyRequest};

    use super::*;
    use crate::cli::{Cli, Command as Cmd};

    fn parse(args: &[&str]) -> Cmd {
        Cli::try_parse_from(std::iter::once("hddas").chain(args.iter().copied())).unwrap().command.unwrap()
    }

    /// The request a study command's flags make.
    fn request_of(args: &[&str]) -> Result<StudyRequest, CliError> {
        match parse(args) {
            Cmd::Sweep(a) => a.params.request(),
            Cmd::Compare(a) => a.params.request(),
            Cmd::Transmissibility(a) => a.params.request(),
            Cmd::Rig(a) => a.params.request(),
            Cmd::Campbell(a) => a.params.request(),
            other => panic!("not a study command: {other:?}"),
        }
    }

    /// The run a study command's flags make on `base`.
    fn run_of(args: &[&str], base: &RunSpec) -> StudyRun {
        match parse(args) {
            Cmd::Sweep(a) => a.params.run_on(base),
            Cmd::Compare(a) => a.params.run_on(base),
            Cmd::Transmissibility(a) => a.params.run_on(base),
            Cmd::Rig(a) => a.params.run_on(base),
            Cmd::Campbell(a) => a.params.run_on(base),
            other => panic!("not a study command: {other:?}"),
        }
        .unwrap()
    }

    fn worded_otherwise(study: Study) -> &'static [(&'static str, &'static str)] {
        match study {
            Study::Transmissibility => TransmissibilityStudy::WORDED_OTHERWISE,
            Study::Rig => RigStudy::WORDED_OTHERWISE,
            _ => &[],
        }
    }

    #[test]
    fn every_study_parameter_is_a_flag_with_its_allowed_values_unit_and_default_in_the_help() {
        let cli = Cli::command();
        for study in Study::ALL {
            let cmd = cli.find_subcommand(study.name()).unwrap_or_else(|| panic!("no command {}", study.name()));
            for p in study.info().params {
                let arg = cmd.get_arguments().find(|a| a.get_long() == Some(flag_name(p).as_str()));
                if let Some((_, instead)) = worded_otherwise(study).iter().find(|(name, _)| *name == p.name) {
                    assert!(arg.is_none(), "{}.{} is worded otherwise ({instead})", study.name(), p.name);
                    continue;
                }
                let arg = arg.unwrap_or_else(|| panic!("{} has no flag --{}", study.name(), flag_name(p)));
                let help = arg.get_help().unwrap().to_string();
                assert!(help.contains(&p.allowed()), "{}: {help}", p.name);
                assert!(help.contains(p.unit), "{}: {help}", p.name);
                let default = match (p.default, p.own) {
                    (ParamDefault::List([]), Some(field)) => format!("default the run spec's own {field}"),
                    _ => format!("default {}", p.default_value().to_text()),
                };
                assert!(help.contains(&default), "{}: {help} lacks {default:?}", p.name);
                let long = arg.get_long_help().unwrap().to_string();
                assert!(long.contains(p.default_reason), "{}: {long}", p.name);
            }
        }
    }

    #[test]
    fn the_flags_defaults_are_the_study_table_s() {
        for study in Study::ALL {
            let mut want = StudyRequest::defaults(study);
            if study == Study::Rig {
                RigStudy::fixed(&mut want);
            }
            assert_eq!(request_of(&[study.name()]).unwrap(), want, "{}", study.name());
        }
    }

    #[test]
    fn a_bad_value_names_the_flag_the_parameter_and_the_allowed_range() {
        for (args, flag, field, allowed) in [
            (&["sweep", "--speeds-rpm", "100,5000"][..], "--speeds-rpm", "speeds_rpm", "50 to 1000 rpm"),
            (
                &["sweep", "--dampings-ns-per-m", "abc"],
                "--dampings-ns-per-m",
                "dampings_ns_per_m",
                "200 to 10000 N·s/m",
            ),
            (&["compare", "--seeds", "1.5"], "--seeds", "seeds", "whole numbers"),
            (&["transmissibility", "--input", "wind"], "--input", "input", "one of road, ump"),
            (&["campbell", "--speed-count", "0"], "--speed-count", "speed_count", "1 to 201"),
            (&["bench", "--segment-s", "500"], "--segment-s", "segment_s", "0.01 to 120 s"),
        ] {
            match request_of(args) {
                Err(CliError::Spec(e)) => {
                    assert_eq!(e.field, field, "{args:?}");
                    assert!(e.allowed.contains(allowed), "{args:?}: {e:?}");
                    let shown = CliError::Spec(e).to_string();
                    assert!(shown.contains(flag) && shown.contains(allowed), "{args:?}: {shown}");
                }
                other => panic!("{args:?}: {other:?}"),
            }
        }
    }

    #[test]
    fn the_command_line_and_a_study_query_make_the_same_request() {
        for (args, query) in [
            (
                &["sweep", "--speeds-rpm", "100,400", "--dampings-ns-per-m", "1200,3600", "--seeds", "1,2"][..],
                "study=sweep&speeds_rpm=100,400&dampings_ns_per_m=1200,3600&seeds=1,2",
            ),
            (&["compare", "--seeds", "7"], "study=compare&seeds=7"),
            (
                &["transmissibility", "--input", "ump", "--estimator", "spectrum-ratio", "--segment-s", "2"],
                "study=transmissibility&input=ump&estimator=spectrum-ratio&segment_s=2",
            ),
            (&["bench", "--segment-s", "1", "--seeds", "4,5"], "study=bench&base=spec&segment_s=1&seeds=4,5"),
            (
                &["campbell", "--from-rpm", "300", "--to-rpm", "900", "--speed-count", "3", "--figure-max-hz", "100"],
                "study=campbell&from_rpm=300&to_rpm=900&speed_count=3&figure_max_hz=100",
            ),
        ] {
            let pairs: Vec<(&str, &str)> = query.split('&').filter_map(|p| p.split_once('=')).collect();
            let (from_query, rest) = StudyRequest::from_pairs(&pairs).unwrap();
            assert!(rest.is_empty());
            assert_eq!(request_of(args).unwrap(), from_query, "{query}");
        }
    }

    #[test]
    fn a_shard_file_s_params_rebuild_the_run() {
        let base = RunSpec { duration_s: 3.0, ..RunSpec::default() };
        for args in [
            &["sweep", "--speeds-rpm", "100,400", "--seeds", "1,2"][..],
            &["transmissibility", "--segment-s", "1", "--seeds", "1,2"],
            &["bench", "--segment-s", "1", "--seeds", "4,5"],
            &["campbell", "--speed-count", "3", "--seeds", "1"],
        ] {
            let run = run_of(args, &base);
            let params = run.shard_params(Map::new());
            let again = match run.plan.study {
                Study::Sweep => StudyRun::from_shard_params::<SweepStudy>(&params),
                Study::Transmissibility => StudyRun::from_shard_params::<TransmissibilityStudy>(&params),
                Study::Rig => StudyRun::from_shard_params::<RigStudy>(&params),
                _ => StudyRun::from_shard_params::<CampbellStudy>(&params),
            }
            .unwrap();
            assert_eq!(again.request, run.request, "{args:?}");
            assert_eq!((again.base(), &again.plan.cells), (run.base(), &run.plan.cells), "{args:?}");
        }
        // The shard keeps `--seeds` as given, and no parameter the command words otherwise.
        let params = run_of(&["bench", "--segment-s", "1", "--seeds", "1,2"], &base).shard_params(Map::new());
        assert_eq!(params["seeds"], serde_json::json!([1, 2]));
        assert_eq!(params["base"], serde_json::to_value(&base).unwrap());
    }
}
