//! A study request: the study and its parameters as asked for, read from a query's name = value
//! pairs or set one flag at a time, and its plan against a base run spec.

use super::info::Study;
use super::params::ParamInfo;
use super::plan::{StudyPlan, plan_of};
use super::values::ParamValues;
use super::{campbell, compare, rig, sweep, transmissibility};
use crate::run_spec::{RunSpec, SpecError};

/// A study and its parameters as asked for (not yet normalised against a spec).
#[derive(Debug, Clone, PartialEq)]
pub struct StudyRequest {
    pub params: ParamValues,
}

/// One `name=value` pair of a query, as decoded.
pub type Pair<'a> = (&'a str, &'a str);

impl StudyRequest {
    /// The request of `study` with every parameter at its default.
    pub fn defaults(study: Study) -> Self {
        let info = study.info();
        Self { params: ParamValues { info, values: info.params.iter().map(ParamInfo::default_value).collect() } }
    }

    pub fn study(&self) -> Study {
        self.params.info.study
    }

    /// Reads `study=NAME` and the study's parameters from `pairs`; returns the request and the
    /// pairs left over (the base run spec's). A parameter given twice is refused.
    pub fn from_pairs<'a>(pairs: &[Pair<'a>]) -> Result<(Self, Vec<Pair<'a>>), SpecError> {
        let names: Vec<&str> = Study::ALL.iter().map(|s| s.name()).collect();
        let study = match pairs.iter().filter(|(k, _)| *k == "study").collect::<Vec<_>>().as_slice() {
            [(_, name)] => Study::parse(name)?,
            [] => {
                return Err(SpecError::invalid(
                    "study",
                    "",
                    format!("one of {}", names.join(", ")),
                    format!("name the study: study=NAME, one of {}", names.join(", ")),
                ));
            }
            _ => return Err(SpecError::invalid("study", "", "one study", "the query names `study` more than once")),
        };
        let mut request = Self::defaults(study);
        let mut rest = Vec::new();
        let mut seen: Vec<&str> = Vec::new();
        for &(name, text) in pairs {
            if name == "study" {
                continue;
            }
            match study.info().params.iter().find(|p| p.name == name) {
                Some(p) => {
                    if seen.contains(&name) {
                        return Err(SpecError::invalid(name, text, p.allowed(), format!("`{name}` is given twice")));
                    }
                    seen.push(name);
                    request.params.set(name, p.parse(text)?);
                }
                None => rest.push((name, text)),
            }
        }
        Ok((request, rest))
    }

    /// The request of `study` with the parameters `values` names (`{name: value}`, as
    /// [`ParamValues::to_json`] writes them; other keys are not read), the rest at their
    /// defaults.
    pub fn from_json(study: Study, values: &serde_json::Map<String, serde_json::Value>) -> Result<Self, SpecError> {
        let mut request = Self::defaults(study);
        for p in study.info().params {
            if let Some(v) = values.get(p.name) {
                request.params.set(p.name, p.from_json(v)?);
            }
        }
        Ok(request)
    }

    /// Sets one parameter from its text (a CLI flag).
    pub fn set(&mut self, name: &str, text: &str) -> Result<(), SpecError> {
        let p = self
            .params
            .info
            .params
            .iter()
            .find(|p| p.name == name)
            .unwrap_or_else(|| panic!("{name} is not a parameter of {}", self.params.info.name));
        let v = p.parse(text)?;
        self.params.set(name, v);
        Ok(())
    }

    /// Normalises the request against `spec` and checks it: the base spec (the bench preset for
    /// `bench` unless `base=spec`), every parameter explicit, every cell a valid spec, at most
    /// [`MAX_CELLS`](super::MAX_CELLS) cells. The first problem is returned, naming the parameter or field.
    pub fn plan(&self, spec: &RunSpec) -> Result<StudyPlan, SpecError> {
        match self.study() {
            Study::Sweep => plan_of::<sweep::Sweep>(self.params.clone(), spec),
            Study::Compare => plan_of::<compare::Compare>(self.params.clone(), spec),
            Study::Transmissibility => plan_of::<transmissibility::Transmissibility>(self.params.clone(), spec),
            Study::Rig => plan_of::<rig::Rig>(self.params.clone(), spec),
            Study::Campbell => plan_of::<campbell::Campbell>(self.params.clone(), spec),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn pairs(q: &'static str) -> Vec<(&'static str, &'static str)> {
        q.split('&').filter_map(|p| p.split_once('=')).collect()
    }

    #[test]
    fn a_bad_parameter_names_itself_and_its_range() {
        for (q, field, allowed) in [
            ("study=sweep&speeds_rpm=100,20000", "speeds_rpm", "50 to 1000 rpm"),
            ("study=sweep&dampings_ns_per_m=abc", "dampings_ns_per_m", "200 to 10000 N·s/m"),
            ("study=sweep&seeds=1.5", "seeds", "whole numbers"),
            ("study=sweep&speeds_rpm=", "speeds_rpm", "1 to 100 values"),
            ("study=transmissibility&input=wind", "input", "one of road, ump"),
            ("study=campbell&speed_count=0", "speed_count", "1 to 201"),
            ("study=nope", "study", "one of sweep, compare, transmissibility, bench, campbell"),
            ("speeds_rpm=100", "study", "one of sweep"),
            ("study=sweep&speeds_rpm=1&speeds_rpm=2", "speeds_rpm", "50 to 1000"),
        ] {
            let err = StudyRequest::from_pairs(&pairs(q)).unwrap_err();
            assert_eq!(err.field, field, "{q}: {err:?}");
            assert!(err.allowed.contains(allowed), "{q}: {err:?}");
        }
        let long = format!("study=sweep&speeds_rpm={}", vec!["100"; 101].join(","));
        let p: Vec<(&str, &str)> = long.split('&').filter_map(|p| p.split_once('=')).collect();
        assert!(StudyRequest::from_pairs(&p).unwrap_err().message.contains("at most 100"));
    }

    #[test]
    fn too_many_cells_are_refused_before_any_runs() {
        let speeds = (0..100).map(|k| (100 + k).to_string()).collect::<Vec<_>>().join(",");
        let q = format!("study=sweep&speeds_rpm={speeds}&dampings_ns_per_m=1000,2000,3000&seeds=1,2,3,4,5,6,7");
        let p: Vec<(&str, &str)> = q.split('&').filter_map(|p| p.split_once('=')).collect();
        let (req, rest) = StudyRequest::from_pairs(&p).unwrap();
        assert!(rest.is_empty());
        let err = req.plan(&RunSpec::default()).unwrap_err();
        assert_eq!(err.field, "cells");
        assert!(err.message.contains("2100 cells"), "{err:?}");
    }

    #[test]
    fn the_spec_pairs_are_left_over_and_own_values_filled_in() {
        let (req, rest) = StudyRequest::from_pairs(&pairs("study=sweep&v=2&seed=9&speeds_rpm=300")).unwrap();
        assert_eq!(rest, vec![("v", "2"), ("seed", "9")]);
        let spec = RunSpec { seed: 9, ..RunSpec::default() };
        let plan = req.plan(&spec).unwrap();
        assert_eq!(plan.params.list("seeds"), &[9.0]);
        assert_eq!(plan.params.to_json()["speeds_rpm"], json!([300.0]));
        assert_eq!(plan.param_pairs()[0], ("study".into(), "sweep".into()));
        assert!(plan.param_pairs().contains(&("seeds".into(), "9".into())));
    }
}
