//! One study's behaviour ([`StudyDef`]): its base spec, typed parameters, cells, the reduction of
//! a cell's run and the summary of its cells, with the sizes the memory budget reads.

use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::{Map, Value};

use super::values::ParamValues;
use crate::run_spec::{RunSpec, SpecError};
use crate::solver::{RunResult, SimError};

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
