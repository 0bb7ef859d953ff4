//! A study's parameters: how each is declared ([`ParamInfo`]: kind, default, range, unit, why
//! the default), how its text (or JSON) is read and checked into a [`ParamValue`], and the two
//! parameters several studies share (`seeds`, `segment_s`).

use serde::Serialize;
use serde_json::{Value, json};

use crate::run_spec::SpecError;
use crate::run_spec::field_table;
use crate::run_spec::range_text;

/// Most road seeds a study runs each grid point with.
pub const MAX_SEEDS: usize = 50;

/// What values a study parameter takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ParamKind {
    /// One number in its range.
    Number,
    /// Comma-separated numbers, each in its range.
    List,
    /// One of its choices.
    Choice,
}

/// A parameter's default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParamDefault {
    Number(f64),
    /// A list; empty means the run spec's own value ([`ParamInfo::own`]).
    List(&'static [f64]),
    Choice(&'static str),
}

/// Where a parameter's range comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParamRange {
    /// `min ..= max`, in the parameter's unit.
    Between(f64, f64),
    /// The declared range of this run-spec field (e.g. `speed_rpm`), so it is written once.
    OfField(&'static str),
    /// For a choice.
    None,
}

/// One parameter of a study.
#[derive(Debug)]
pub struct ParamInfo {
    /// Its name in queries (`speeds_rpm`); the CLI flag is the same in kebab case.
    pub name: &'static str,
    pub label: &'static str,
    /// Unit as text ("" for a count or a choice).
    pub unit: &'static str,
    pub description: &'static str,
    pub kind: ParamKind,
    pub default: ParamDefault,
    pub range: ParamRange,
    /// Whole numbers only.
    pub integer: bool,
    /// Longest list (lists only).
    pub max_items: usize,
    pub choices: &'static [&'static str],
    /// For a list whose default is empty: the run-spec field whose value an empty list stands for.
    pub own: Option<&'static str>,
    /// Why the default is what it is (`docs/studies.md` prints it).
    pub default_reason: &'static str,
}

impl ParamInfo {
    /// The allowed range (for a number or a list's items).
    pub fn min_max(&self) -> Option<(f64, f64)> {
        match self.range {
            ParamRange::Between(lo, hi) => Some((lo, hi)),
            ParamRange::OfField(name) => match &field_table::field(name)?.kind {
                field_table::FieldKind::Number { min, max } => Some((*min, *max)),
                field_table::FieldKind::Integer { min, max } => Some((*min as f64, *max as f64)),
                _ => None,
            },
            ParamRange::None => None,
        }
    }

    /// The allowed values in words, as the errors say them.
    pub fn allowed(&self) -> String {
        let range = || {
            let (lo, hi) = self.min_max().unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
            let whole = if self.integer { "whole numbers " } else { "" };
            format!("{whole}{}", range_text(lo, hi, self.unit))
        };
        match self.kind {
            ParamKind::Number => range(),
            ParamKind::List => {
                let empty = if self.own.is_some() { ", or empty for the run spec's own value" } else { "" };
                format!("{}, comma-separated, 1 to {} values{empty}", range(), self.max_items)
            }
            ParamKind::Choice => format!("one of {}", self.choices.join(", ")),
        }
    }

    /// The default as a value.
    pub fn default_value(&self) -> ParamValue {
        match self.default {
            ParamDefault::Number(v) => ParamValue::Number(v),
            ParamDefault::List(v) => ParamValue::List(v.to_vec()),
            ParamDefault::Choice(c) => ParamValue::Choice(c.to_string()),
        }
    }

    /// The JSON entry of `GET /api/studies`.
    pub fn to_json(&self) -> Value {
        let (min, max) = self.min_max().map_or((Value::Null, Value::Null), |(lo, hi)| (json!(lo), json!(hi)));
        json!({
            "name": self.name,
            "label": self.label,
            "unit": self.unit,
            "kind": self.kind,
            "default": self.default_value().to_json_as(self.integer),
            "min": min,
            "max": max,
            "integer": self.integer,
            "max_items": if self.kind == ParamKind::List { json!(self.max_items) } else { Value::Null },
            "choices": if self.kind == ParamKind::Choice { json!(self.choices) } else { Value::Null },
            "own": self.own,
            "description": self.description,
        })
    }

    /// Reads the parameter's text (a query value or a flag's).
    pub fn parse(&self, text: &str) -> Result<ParamValue, SpecError> {
        let bad = |message: String| SpecError::invalid(self.name, text, self.allowed(), message);
        match self.kind {
            ParamKind::Choice => self
                .choices
                .iter()
                .find(|c| **c == text.trim())
                .map(|c| ParamValue::Choice(c.to_string()))
                .ok_or_else(|| bad(format!("{text:?} is not one of {}", self.choices.join(", ")))),
            ParamKind::Number => Ok(ParamValue::Number(self.number(text.trim()).map_err(bad)?)),
            ParamKind::List => {
                let text = text.trim();
                if text.is_empty() {
                    return if self.own.is_some() {
                        Ok(ParamValue::List(Vec::new()))
                    } else {
                        Err(bad("the list needs at least one value".into()))
                    };
                }
                let items: Vec<&str> = text.split(',').collect();
                if items.len() > self.max_items {
                    return Err(bad(format!("{} values given; at most {} are allowed", items.len(), self.max_items)));
                }
                let values = items.iter().map(|t| self.number(t.trim())).collect::<Result<Vec<_>, _>>().map_err(bad)?;
                Ok(ParamValue::List(values))
            }
        }
    }

    /// One number of this parameter, checked against its range.
    fn number(&self, text: &str) -> Result<f64, String> {
        let v: f64 = text.parse().map_err(|_| format!("{text:?} is not a number"))?;
        self.checked(v, text)
    }

    /// Reads the parameter's JSON value, as [`ParamValue::to_json_as`] writes it (a number, a
    /// list of numbers, a choice's text), checked as [`parse`](Self::parse) checks its text.
    pub fn from_json(&self, value: &Value) -> Result<ParamValue, SpecError> {
        let shown = value.to_string();
        let bad = |message: String| SpecError::invalid(self.name, shown.clone(), self.allowed(), message);
        let number = |v: &Value| match v.as_f64() {
            Some(x) => self.checked(x, &v.to_string()),
            None => Err(format!("{v} is not a number")),
        };
        match (self.kind, value) {
            (ParamKind::Choice, Value::String(text)) => self.parse(text),
            (ParamKind::Number, v) => Ok(ParamValue::Number(number(v).map_err(bad)?)),
            (ParamKind::List, Value::Array(items)) => {
                if items.len() > self.max_items || (items.is_empty() && self.own.is_none()) {
                    return Err(bad(format!("{} values given; 1 to {} are allowed", items.len(), self.max_items)));
                }
                Ok(ParamValue::List(items.iter().map(number).collect::<Result<Vec<_>, _>>().map_err(bad)?))
            }
            _ => Err(bad(format!("{shown} is not {}", self.allowed()))),
        }
    }

    /// `v` (read from `text`) checked: finite, whole if the parameter is, inside its range.
    fn checked(&self, v: f64, text: &str) -> Result<f64, String> {
        if !v.is_finite() {
            return Err(format!("{text} is not a finite number"));
        }
        if self.integer && v.fract() != 0.0 {
            return Err(format!("{text} is not a whole number"));
        }
        if let Some((lo, hi)) = self.min_max()
            && !(lo..=hi).contains(&v)
        {
            let of = match self.range {
                ParamRange::OfField(field) => format!(" of the run spec's {field}"),
                _ => String::new(),
            };
            return Err(format!("{text} is outside the allowed range{of} {}", range_text(lo, hi, self.unit)));
        }
        Ok(v)
    }
}

/// A parameter's value.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    Number(f64),
    List(Vec<f64>),
    Choice(String),
}

impl ParamValue {
    /// Its JSON form; `integer` writes whole numbers as JSON integers (`7`, not `7.0`).
    pub fn to_json_as(&self, integer: bool) -> Value {
        let number = |v: f64| if integer { json!(v as u64) } else { json!(v) };
        match self {
            Self::Number(v) => number(*v),
            Self::List(v) => v.iter().map(|x| number(*x)).collect(),
            Self::Choice(c) => json!(c),
        }
    }

    /// Its text in a query (numbers in their shortest round-trip form, lists comma-separated).
    pub fn to_text(&self) -> String {
        match self {
            Self::Number(v) => v.to_string(),
            Self::List(v) => v.iter().map(f64::to_string).collect::<Vec<_>>().join(","),
            Self::Choice(c) => c.clone(),
        }
    }
}

/// The `seeds` parameter every study has: road seeds each grid point runs with (the spread over
/// seeds is reported when there are several).
pub const fn seeds_param(default: &'static [f64], reason: &'static str) -> ParamInfo {
    ParamInfo {
        name: "seeds",
        label: "Road seeds",
        unit: "",
        description: "Road seeds each grid point runs with; with several, every number is reported as the mean with its spread over the seeds that finished.",
        kind: ParamKind::List,
        default: ParamDefault::List(default),
        range: ParamRange::OfField("seed"),
        integer: true,
        max_items: MAX_SEEDS,
        choices: &[],
        own: if default.is_empty() { Some("seed") } else { None },
        default_reason: reason,
    }
}

/// The Welch segment parameter of a spectral study (s), with its default and the reason for it;
/// checked against the index window by [`segment_within_window`].
pub const fn segment_param(default_s: f64, reason: &'static str) -> ParamInfo {
    ParamInfo {
        name: "segment_s",
        label: "Welch segment",
        unit: "s",
        description: "Welch segment length; at most the index window duration_s − transient_s.",
        kind: ParamKind::Number,
        default: ParamDefault::Number(default_s),
        range: ParamRange::Between(0.01, 120.0),
        integer: false,
        max_items: 0,
        choices: &[],
        own: None,
        default_reason: reason,
    }
}
