//! The values of one study's parameters ([`ParamValues`]), every one present, in table order,
//! and the check that ties the Welch segment to the spec's index window.

use serde_json::Value;

use super::info::StudyInfo;
use super::params::ParamValue;
use crate::run_spec::{RunSpec, SpecError};

/// The values of one study's parameters, in table order, every one present.
#[derive(Debug, Clone)]
pub struct ParamValues {
    pub info: &'static StudyInfo,
    pub values: Vec<ParamValue>,
}

impl PartialEq for ParamValues {
    fn eq(&self, other: &Self) -> bool {
        self.info.study == other.info.study && self.values == other.values
    }
}

impl ParamValues {
    fn index(&self, name: &str) -> usize {
        self.info.params.iter().position(|p| p.name == name).unwrap_or_else(|| panic!("{name} is not a parameter"))
    }

    /// A number parameter (panics on a name not in the table: a definition bug).
    pub fn number(&self, name: &str) -> f64 {
        match &self.values[self.index(name)] {
            ParamValue::Number(v) => *v,
            other => panic!("{name} is not a number: {other:?}"),
        }
    }

    pub fn list(&self, name: &str) -> &[f64] {
        match &self.values[self.index(name)] {
            ParamValue::List(v) => v,
            other => panic!("{name} is not a list: {other:?}"),
        }
    }

    /// A list of whole numbers (seeds); the table keeps them whole and within 2⁵³.
    pub fn whole_list(&self, name: &str) -> Vec<u64> {
        self.list(name).iter().map(|v| *v as u64).collect()
    }

    pub fn choice(&self, name: &str) -> &str {
        match &self.values[self.index(name)] {
            ParamValue::Choice(c) => c,
            other => panic!("{name} is not a choice: {other:?}"),
        }
    }

    pub fn set(&mut self, name: &str, value: ParamValue) {
        let k = self.index(name);
        self.values[k] = value;
    }

    /// Fills each empty "own value" list with the run spec's value of its field.
    pub(super) fn fill_own(&mut self, base: &RunSpec) {
        let spec = serde_json::to_value(base).expect("spec serialises");
        for (p, v) in self.info.params.iter().zip(&mut self.values) {
            if let (Some(field), ParamValue::List(list)) = (p.own, &mut *v)
                && list.is_empty()
            {
                let own = field.split('.').fold(&spec, |node, key| &node[key]);
                list.push(own.as_f64().expect("an own-value field is a number"));
            }
        }
    }

    /// `{name: value}` in table order.
    pub fn to_json(&self) -> Value {
        Value::Object(
            self.info
                .params
                .iter()
                .zip(&self.values)
                .map(|(p, v)| (p.name.to_string(), v.to_json_as(p.integer)))
                .collect(),
        )
    }

    /// `(name, text)` pairs in table order, as a query writes them.
    pub fn to_pairs(&self) -> Vec<(String, String)> {
        self.info.params.iter().zip(&self.values).map(|(p, v)| (p.name.to_string(), v.to_text())).collect()
    }
}

/// The Welch segment of a spectral study, checked against the index window of `base`: at most
/// `duration_s − transient_s` (s).
pub(crate) fn segment_within_window(values: &ParamValues, base: &RunSpec) -> Result<f64, SpecError> {
    let segment_s = values.number("segment_s");
    let window_s = base.duration_s - base.transient_s;
    if segment_s > window_s {
        return Err(SpecError::invalid(
            "segment_s",
            segment_s.to_string(),
            format!("0.01 s to the index window duration_s − transient_s = {window_s} s"),
            format!("a {segment_s} s segment is longer than the {window_s} s index window"),
        ));
    }
    Ok(segment_s)
}
