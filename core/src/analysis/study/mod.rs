//! The paper's studies, each defined once: its name, title, figure and parameter table, from
//! which the query parser, the validation, `GET /api/studies`, the CLI's flags and the docs
//! derive; its cells (the run specs of its grid × road seeds, in grid order so that `--shard K/N`
//! slices it); a reducer from a cell's run to the cell's numbers; and an assemble step from the
//! cells to the study's tables, with the spread over seeds ([`spread`]).
//!
//! A request is read from name = value pairs ([`StudyRequest::from_pairs`]: the study's
//! parameters by their table names; lists comma-separated) over a base run spec, and becomes a
//! [`StudyPlan`]: the normalised parameters (every one explicit), the base spec, the cells and
//! the study's static data. Running the cells is the caller's (the CLI on its threads, the server
//! in its run slots); each cell is independent, so the result does not depend on the order, the
//! thread count or the shard that ran it.

pub mod bench;
pub mod campbell;
pub mod compare;
pub mod spread;
pub mod sweep;
pub mod transmissibility;

use std::any::Any;
use std::sync::Arc;

use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::{Map, Value, json};

use crate::run_spec::field_table;
use crate::run_spec::range_text;
use crate::run_spec::{BudgetError, BudgetLimit, RunCost, RunSpec, SpecError};
use crate::solver::{RunObserver, RunResult, SimError, simulate};

/// Most cells (runs) one study may have: the default Campbell diagram has 305; 2000 runs of
/// 10 s are about a minute of a 2-core machine.
pub const MAX_CELLS: usize = 2000;

/// Most road seeds a study runs each grid point with.
pub const MAX_SEEDS: usize = 50;

/// The studies, in the order they are listed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Study {
    Sweep,
    Compare,
    Transmissibility,
    Bench,
    Campbell,
}

impl Study {
    pub const ALL: [Study; 5] = [Self::Sweep, Self::Compare, Self::Transmissibility, Self::Bench, Self::Campbell];

    /// The study's definition.
    pub fn info(self) -> &'static StudyInfo {
        match self {
            Self::Sweep => &sweep::INFO,
            Self::Compare => &compare::INFO,
            Self::Transmissibility => &transmissibility::INFO,
            Self::Bench => &bench::INFO,
            Self::Campbell => &campbell::INFO,
        }
    }

    pub fn name(self) -> &'static str {
        self.info().name
    }

    /// The study of that name; the error lists the studies.
    pub fn parse(name: &str) -> Result<Study, SpecError> {
        Self::ALL.into_iter().find(|s| s.name() == name).ok_or_else(|| {
            let names: Vec<&str> = Self::ALL.iter().map(|s| s.name()).collect();
            SpecError::invalid(
                "study",
                name,
                format!("one of {}", names.join(", ")),
                format!("there is no study {name:?}; the studies are {}", names.join(", ")),
            )
        })
    }
}

/// One study's definition.
#[derive(Debug)]
pub struct StudyInfo {
    pub study: Study,
    /// Its name in queries and on the command line (`sweep`).
    pub name: &'static str,
    pub title: &'static str,
    /// The paper's figure it reproduces ("Figs. 11–12"; "—" for none).
    pub figure: &'static str,
    /// One line for a person.
    pub description: &'static str,
    /// Its parameters, in the order they are shown and written.
    pub params: &'static [ParamInfo],
}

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
    fn fill_own(&mut self, base: &RunSpec) {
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

/// A study and its parameters as asked for (not yet normalised against a spec).
#[derive(Debug, Clone, PartialEq)]
pub struct StudyRequest {
    pub params: ParamValues,
}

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
    pub fn from_pairs<'a>(pairs: &[(&'a str, &'a str)]) -> Result<(Self, Vec<(&'a str, &'a str)>), SpecError> {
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
    /// [`MAX_CELLS`] cells. The first problem is returned, naming the parameter or field.
    pub fn plan(&self, spec: &RunSpec) -> Result<StudyPlan, SpecError> {
        match self.study() {
            Study::Sweep => plan_of::<sweep::Sweep>(self.params.clone(), spec),
            Study::Compare => plan_of::<compare::Compare>(self.params.clone(), spec),
            Study::Transmissibility => plan_of::<transmissibility::Transmissibility>(self.params.clone(), spec),
            Study::Bench => plan_of::<bench::Bench>(self.params.clone(), spec),
            Study::Campbell => plan_of::<campbell::Campbell>(self.params.clone(), spec),
        }
    }
}

/// `GET /api/studies`: every study with its parameters, and the cell cap.
pub fn studies_json() -> Value {
    let studies: Vec<Value> = Study::ALL
        .iter()
        .map(|s| {
            let i = s.info();
            json!({
                "name": i.name,
                "title": i.title,
                "figure": i.figure,
                "description": i.description,
                "params": i.params.iter().map(ParamInfo::to_json).collect::<Vec<_>>(),
            })
        })
        .collect();
    json!({ "max_cells": MAX_CELLS, "max_seeds": MAX_SEEDS, "studies": studies })
}

/// The parameter table of every study as Markdown, as `docs/studies.md` prints it (a test keeps
/// the two the same).
pub fn params_markdown() -> String {
    let mut out =
        String::from("| study | parameter | unit | allowed | default | why |\n| --- | --- | --- | --- | --- | --- |\n");
    for s in Study::ALL {
        for p in s.info().params {
            let default = match p.default {
                ParamDefault::List([]) => "the spec's own".to_string(),
                _ => p.default_value().to_json_as(p.integer).to_string().replace(',', ", ").replace('"', ""),
            };
            out.push_str(&format!(
                "| `{}` | `{}` | {} | {} | {} | {} |\n",
                s.name(),
                p.name,
                if p.unit.is_empty() { "—" } else { p.unit },
                p.allowed(),
                default,
                p.default_reason
            ));
        }
    }
    out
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

/// A run error as a cell carries it: the error's JSON (`kind` and its fields) with `message`.
pub fn error_json(err: &SimError) -> Value {
    let mut v = serde_json::to_value(err).unwrap_or_else(|_| json!({ "kind": "internal" }));
    if let Value::Object(map) = &mut v {
        map.insert("message".into(), Value::String(err.to_string()));
    }
    v
}

/// One study's behaviour; the table lives in its `INFO`.
pub trait StudyDef: 'static {
    /// The study's typed parameters, read from the normalised values.
    type Params: Send + Sync + 'static;
    /// One cell's numbers (or its error).
    type Cell: Serialize + DeserializeOwned + Send + 'static;

    /// The base spec the cells vary (default: the spec as given); may rewrite parameters (the
    /// bench's `base`).
    fn base(_values: &mut ParamValues, spec: &RunSpec) -> RunSpec {
        spec.clone()
    }
    /// Typed parameters from the normalised values, with the checks that tie them to the spec.
    fn params(values: &ParamValues, base: &RunSpec) -> Result<Self::Params, SpecError>;
    /// The cells' run specs, in grid order (seeds innermost).
    fn cells(params: &Self::Params, base: &RunSpec) -> Vec<RunSpec>;
    /// The cell's numbers from its run.
    fn reduce(params: &Self::Params, spec: &RunSpec, run: Result<RunResult, SimError>) -> Self::Cell;
    /// Data of the plan that no cell needs to run for (FRFs, modes, orders, labels).
    fn static_data(params: &Self::Params, base: &RunSpec) -> Map<String, Value>;
    /// The study's tables from every cell, in grid order.
    fn summary(params: &Self::Params, base: &RunSpec, cells: &[Self::Cell]) -> Value;

    /// What [`summary`](StudyDef::summary) reads of a cell, kept while the study runs: the cell
    /// with the rest dropped (default: all of it). The summary of kept cells is the summary.
    fn keep(cell: Self::Cell) -> Self::Cell {
        cell
    }
    /// Numbers (8 bytes each) a kept cell holds at most, from the plan alone.
    fn kept_values_per_cell(params: &Self::Params, base: &RunSpec) -> u64;
    /// Numbers the summary holds at most, from the plan alone.
    fn summary_values(params: &Self::Params, base: &RunSpec) -> u64;
    /// Parameters (or run-spec fields) besides the grid's lists that make a cell's results
    /// large, most to blame first.
    const SIZE_FIELDS: &'static [&'static str] = &[];
    /// Number parameters that count grid points (the lists count theirs).
    const COUNT_PARAMS: &'static [&'static str] = &[];
}

/// Bytes a kept cell holds besides its numbers: the struct, its vectors' headers and the
/// allocator's rounding (≈ 150 bytes measured for an index cell, `core/tests/study_retained_bytes.rs`),
/// and for a cell that stopped its error's JSON with its message (a few hundred bytes).
pub const CELL_OVERHEAD_BYTES: u64 = 1024;

/// Bytes one number of a summary takes at the peak of making the `done` line: its
/// `serde_json::Value` (80 bytes with `preserve_order`), its text (at most 24 characters and a
/// comma), each twice for the vectors' and the string's doubling growth (measured: 186 bytes a
/// number for a transmissibility summary, `core/tests/study_retained_bytes.rs`).
pub const SUMMARY_BYTES_PER_VALUE: u64 = 2 * (std::mem::size_of::<Value>() as u64 + 25);

/// Upper bound on the bins of a Welch spectrum of `segment_s` inside `band_hz` (bins are
/// 1 / segment_s apart, whatever the sample rate).
pub(crate) fn bins_in_band(band_hz: (f64, f64), segment_s: f64) -> u64 {
    ((band_hz.1 - band_hz.0) * segment_s).max(0.0).floor() as u64 + 2
}

/// A cell that finished: its JSON object written out (as [`StudyPlan::run_cell`] gives it) and
/// what the summary needs of it.
pub struct FinishedCell {
    /// The cell's JSON object, as text.
    pub json: String,
    /// The simulated time (s) at which the run was cancelled, if it was.
    pub cancelled_at_s: Option<f64>,
    /// What the summary reads of it.
    pub kept: KeptCell,
}

/// The part of a finished cell its study's summary reads, typed (see [`StudyDef::keep`]).
pub struct KeptCell(Box<dyn Any + Send>);

/// A checked, normalised study ready to run.
pub struct StudyPlan {
    pub study: Study,
    /// Every parameter explicit.
    pub params: ParamValues,
    pub base: RunSpec,
    /// The cells' run specs, in grid order.
    pub cells: Vec<RunSpec>,
    ops: Arc<dyn PlanOps>,
}

impl std::fmt::Debug for StudyPlan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StudyPlan").field("study", &self.study).field("cells", &self.cells.len()).finish()
    }
}

impl StudyPlan {
    /// The study's static data (merged into the plan line).
    pub fn static_data(&self) -> Map<String, Value> {
        self.ops.static_data()
    }

    /// Runs cell `index` with `observer` (which may cancel it) and reduces it to its numbers.
    pub fn run_cell(&self, index: usize, observer: &mut dyn RunObserver) -> Value {
        let spec = &self.cells[index];
        self.ops.reduce(spec, simulate(spec, observer))
    }

    /// The cell's numbers from a run made elsewhere.
    pub fn reduce(&self, index: usize, run: Result<RunResult, SimError>) -> Value {
        self.ops.reduce(&self.cells[index], run)
    }

    /// The study's tables from every cell's numbers, in grid order.
    pub fn summary(&self, cells: &[Value]) -> Result<Value, String> {
        self.ops.summary(cells)
    }

    /// Runs cell `index` as [`run_cell`](Self::run_cell) does, giving its JSON as text and its
    /// kept part typed (no `Value` tree is built: a spectral cell's tree is ≈ 80 bytes a number).
    pub fn run_cell_kept(&self, index: usize, observer: &mut dyn RunObserver) -> FinishedCell {
        let spec = &self.cells[index];
        let run = simulate(spec, observer);
        let cancelled_at_s = match &run {
            Err(SimError::Cancelled { time_s }) => Some(*time_s),
            _ => None,
        };
        let (json, kept) = self.ops.reduce_kept(spec, run);
        FinishedCell { json, cancelled_at_s, kept }
    }

    /// The study's tables from every kept cell, in grid order; the same as [`summary`](Self::summary)
    /// of the cells' JSON.
    pub fn summary_of_kept(&self, cells: Vec<KeptCell>) -> Result<Value, String> {
        self.ops.summary_kept(cells)
    }

    /// Bytes one kept cell holds at most: its numbers and [`CELL_OVERHEAD_BYTES`].
    pub fn retained_bytes_per_cell(&self) -> u64 {
        self.ops.kept_values_per_cell().saturating_mul(8).saturating_add(CELL_OVERHEAD_BYTES)
    }

    /// Bytes the summary and its `done` line hold at most while they are made.
    pub fn summary_bytes(&self) -> u64 {
        self.ops.summary_values().saturating_mul(SUMMARY_BYTES_PER_VALUE)
    }

    /// Bytes the study keeps at most: every cell's kept part, then the summary beside them.
    pub fn retained_bytes(&self) -> u64 {
        (self.cells.len() as u64).saturating_mul(self.retained_bytes_per_cell()).saturating_add(self.summary_bytes())
    }

    /// Compute of every cell together, in solver steps ([`RunCost::compute_steps`]).
    pub fn compute_steps(&self) -> u64 {
        self.cells.iter().fold(0u64, |sum, c| sum.saturating_add(RunCost::of(c).compute_steps()))
    }

    /// The parameters that multiply the cells, in the study's order: each list of two values or
    /// more (`None`) and each point count over one (`Some(count)`), with how many cells it makes.
    fn grid_params(&self) -> Vec<(&'static str, usize, Option<f64>)> {
        let info = self.params.info.params.iter();
        info.zip(&self.params.values)
            .filter_map(|(p, v)| match v {
                ParamValue::List(list) if list.len() > 1 => Some((p.name, list.len(), None)),
                ParamValue::Number(n) if self.ops.count_params().contains(&p.name) && *n as usize > 1 => {
                    Some((p.name, *n as usize, Some(*n)))
                }
                _ => None,
            })
            .collect()
    }

    /// The parameters that multiply the cells (lists of two values or more and point counts),
    /// the longest first.
    pub fn grid_fields(&self) -> Vec<String> {
        let mut counts = self.grid_params();
        counts.sort_by_key(|c| std::cmp::Reverse(c.1));
        counts.into_iter().map(|(name, _, _)| name.to_string()).collect()
    }

    /// Refuses the study if its cells together cost more than `max_steps` solver steps,
    /// naming the grid's parameters and the fields of a cell's cost; else gives the cost.
    pub fn check_cost(&self, max_steps: u64) -> Result<u64, BudgetError> {
        let cost = self.compute_steps();
        if cost <= max_steps {
            return Ok(cost);
        }
        let mut fields = self.grid_fields();
        fields.extend(["duration_s", "time_step_s"].map(String::from));
        let each = RunCost::of(&self.cells[0]).compute_steps();
        Err(BudgetError {
            limit: BudgetLimit::StudyCost,
            message: format!(
                "the {} study costs {cost} solver steps ({} cells, {}; the first cell {each} steps: duration_s = {} s, \
                 time_step_s = {} s), over this server's budget of {max_steps} steps for one study \
                 (hddas serve --max-study-cost); shorten its lists or the runs (the CLI runs it)",
                self.study.name(),
                self.cells.len(),
                self.grid_text(),
                self.base.duration_s,
                self.base.time_step_s,
            ),
            fields,
            cost: cost as f64,
            budget: max_steps as f64,
            unit: "solver steps",
        })
    }

    /// The refusal of a study that needs `needed` bytes (its retained results and, beside them,
    /// `running` bytes for its cells in flight) where a client may hold `allowed`.
    pub fn memory_refusal(&self, needed: u64, running: u64, allowed: u64) -> BudgetError {
        let mut fields = self.grid_fields();
        fields.extend(self.ops.size_fields().iter().map(|f| f.to_string()));
        let mb = |b: u64| b.div_ceil(1 << 20);
        BudgetError {
            limit: BudgetLimit::StudyMemory,
            message: format!(
                "the {} study would hold about {} MB while it runs ({} cells × {} KB of results kept for the summary, \
                 {} MB for the summary, {} MB for its runs in flight; {}), more than one client may hold on this \
                 server ({} MB, hddas serve --max-memory-mb); shorten its lists{} (the CLI runs it)",
                self.study.name(),
                mb(needed),
                self.cells.len(),
                self.retained_bytes_per_cell().div_ceil(1024),
                mb(self.summary_bytes()),
                mb(running),
                self.grid_text(),
                mb(allowed),
                if self.ops.size_fields().is_empty() {
                    String::new()
                } else {
                    format!(" or lower {}", self.ops.size_fields().join(", "))
                },
            ),
            fields,
            cost: mb(needed) as f64,
            budget: mb(allowed) as f64,
            unit: "MB",
        }
    }

    /// The grid's counts in words: "seeds: 50 values, dampings_ns_per_m: 20 values".
    fn grid_text(&self) -> String {
        let counts: Vec<String> = self
            .grid_params()
            .into_iter()
            .map(|(name, count, point_count)| match point_count {
                None => format!("{name}: {count} values"),
                Some(n) => format!("{name} = {n}"),
            })
            .collect();
        if counts.is_empty() { "one grid point".into() } else { counts.join(", ") }
    }

    /// `study=NAME` and the parameters, as query pairs (the base spec's share pairs follow them
    /// in a canonical query).
    pub fn param_pairs(&self) -> Vec<(String, String)> {
        std::iter::once(("study".to_string(), self.study.name().to_string())).chain(self.params.to_pairs()).collect()
    }

    /// Runs every cell on the available cores (results in grid order), or only `cells`.
    pub fn run_cells(&self, cells: &[usize]) -> Vec<Value> {
        let specs: Vec<usize> = cells.to_vec();
        crate::analysis::studies::run_each_index(&specs, |&k| self.run_cell(k, &mut ()))
    }
}

trait PlanOps: Send + Sync {
    fn static_data(&self) -> Map<String, Value>;
    fn reduce(&self, spec: &RunSpec, run: Result<RunResult, SimError>) -> Value;
    fn summary(&self, cells: &[Value]) -> Result<Value, String>;
    fn reduce_kept(&self, spec: &RunSpec, run: Result<RunResult, SimError>) -> (String, KeptCell);
    fn summary_kept(&self, cells: Vec<KeptCell>) -> Result<Value, String>;
    fn kept_values_per_cell(&self) -> u64;
    fn summary_values(&self) -> u64;
    fn size_fields(&self) -> &'static [&'static str];
    fn count_params(&self) -> &'static [&'static str];
}

struct Typed<S: StudyDef> {
    params: S::Params,
    base: RunSpec,
}

impl<S: StudyDef> PlanOps for Typed<S> {
    fn static_data(&self) -> Map<String, Value> {
        S::static_data(&self.params, &self.base)
    }
    fn reduce(&self, spec: &RunSpec, run: Result<RunResult, SimError>) -> Value {
        serde_json::to_value(S::reduce(&self.params, spec, run)).expect("a cell serialises")
    }
    fn summary(&self, cells: &[Value]) -> Result<Value, String> {
        let cells = cells
            .iter()
            .map(|c| serde_json::from_value::<S::Cell>(c.clone()).map_err(|e| format!("a cell cannot be read: {e}")))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(S::summary(&self.params, &self.base, &cells))
    }
    fn reduce_kept(&self, spec: &RunSpec, run: Result<RunResult, SimError>) -> (String, KeptCell) {
        let cell = S::reduce(&self.params, spec, run);
        let json = serde_json::to_string(&cell).expect("a cell serialises");
        (json, KeptCell(Box::new(S::keep(cell))))
    }
    fn summary_kept(&self, cells: Vec<KeptCell>) -> Result<Value, String> {
        let cells = cells
            .into_iter()
            .map(|KeptCell(c)| {
                c.downcast::<S::Cell>().map(|c| *c).map_err(|_| "a kept cell of another study".to_string())
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(S::summary(&self.params, &self.base, &cells))
    }
    fn kept_values_per_cell(&self) -> u64 {
        S::kept_values_per_cell(&self.params, &self.base)
    }
    fn summary_values(&self) -> u64 {
        S::summary_values(&self.params, &self.base)
    }
    fn size_fields(&self) -> &'static [&'static str] {
        S::SIZE_FIELDS
    }
    fn count_params(&self) -> &'static [&'static str] {
        S::COUNT_PARAMS
    }
}

fn plan_of<S: StudyDef>(mut values: ParamValues, spec: &RunSpec) -> Result<StudyPlan, SpecError> {
    let base = S::base(&mut values, spec);
    base.validate()?;
    values.fill_own(&base);
    let params = S::params(&values, &base)?;
    let cells = S::cells(&params, &base);
    if cells.len() > MAX_CELLS {
        return Err(SpecError::invalid(
            "cells",
            cells.len().to_string(),
            format!("at most {MAX_CELLS} cells"),
            format!(
                "the study has {} cells (its grid × {} seeds); at most {MAX_CELLS} are allowed: shorten its lists",
                cells.len(),
                values.list("seeds").len()
            ),
        ));
    }
    for cell in &cells {
        cell.validate()?;
    }
    let study = values.info.study;
    Ok(StudyPlan { study, params: values, base: base.clone(), cells, ops: Arc::new(Typed::<S> { params, base }) })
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

/// One grid point of an index study over its seeds, as its summary shows it: how many runs
/// finished, every index's spread over them (`{name: Spread}`, report order), and the seeds that
/// stopped with their errors. `group` yields each seed's (seed, indices if finished, error).
pub(crate) fn index_point_summary<'a>(
    group: impl IntoIterator<Item = (u64, Option<&'a crate::analysis::indices::Indices>, Option<&'a Value>)>,
) -> (usize, Map<String, Value>, Vec<Value>) {
    let mut finished = Vec::new();
    let mut stopped = Vec::new();
    for (seed, indices, error) in group {
        match indices {
            Some(ix) => finished.push(*ix),
            None => stopped.push(json!({ "seed": seed, "error": error })),
        }
    }
    let spreads = crate::analysis::indices::INDEX_INFO
        .iter()
        .enumerate()
        .map(|(k, info)| {
            let values: Vec<f64> = finished.iter().map(|ix| ix.entries()[k].1).collect();
            (info.name.to_string(), json!(spread::Spread::of(&values)))
        })
        .collect();
    (finished.len(), spreads, stopped)
}

/// Indices of the finished values among `cells` grouped by grid point: `cells` in grid order with
/// `seeds` cells per grid point; `pick` gives a finished cell's value.
pub fn per_point<C, T>(cells: &[C], seeds: usize, pick: impl Fn(&C) -> Option<T>) -> Vec<Vec<T>> {
    cells.chunks(seeds.max(1)).map(|group| group.iter().filter_map(&pick).collect()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pairs(q: &'static str) -> Vec<(&'static str, &'static str)> {
        q.split('&').filter_map(|p| p.split_once('=')).collect()
    }

    #[test]
    fn every_parameter_default_is_allowed_and_no_name_is_a_spec_field() {
        for s in Study::ALL {
            let info = s.info();
            assert_eq!(info.study, s);
            assert!(info.params.iter().any(|p| p.name == "seeds"), "{}: every study has seeds", info.name);
            for p in info.params {
                assert!(field_table::field(p.name).is_none(), "{} collides with a run-spec field", p.name);
                assert_ne!(p.name, "study");
                assert!(p.parse(&p.default_value().to_text()).is_ok() || p.own.is_some(), "{}", p.name);
                assert!(!p.default_reason.is_empty(), "{}.{} needs the reason of its default", info.name, p.name);
            }
            let plan = StudyRequest::defaults(s).plan(&RunSpec::default()).unwrap();
            assert!(!plan.cells.is_empty() && plan.cells.len() <= MAX_CELLS, "{}", info.name);
        }
    }

    #[test]
    fn docs_studies_md_prints_the_parameter_table() {
        let docs = include_str!("../../../../docs/studies.md");
        let table = params_markdown();
        assert!(docs.contains(&table), "docs/studies.md must hold this table:\n{table}");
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

/// Serde helpers for f64 curves that may hold NaN: written as `null` (as serde_json writes a
/// NaN), read back as NaN.
pub mod nullable {
    use serde::{Deserialize, Deserializer};

    pub fn vec<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        Ok(Vec::<Option<f64>>::deserialize(d)?.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect())
    }

    pub fn vec_vec<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<Vec<f64>>>, D::Error> {
        Ok(Option::<Vec<Vec<Option<f64>>>>::deserialize(d)?
            .map(|rows| rows.into_iter().map(|r| r.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect()).collect()))
    }
}
