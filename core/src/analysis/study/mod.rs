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

pub mod campbell;
mod catalog;
mod cells;
pub mod compare;
mod def;
mod info;
pub mod nullable;
mod params;
mod plan;
mod request;
pub mod rig;
pub mod spread;
pub mod sweep;
pub mod transmissibility;
mod values;

pub use catalog::{params_markdown, studies_json};
pub(crate) use cells::index_point_summary;
pub use cells::{error_json, per_point};
pub(crate) use def::bins_in_band;
pub use def::{CELL_OVERHEAD_BYTES, SUMMARY_BYTES_PER_VALUE, StudyDef};
pub use info::{Study, StudyInfo};
pub use params::{MAX_SEEDS, ParamDefault, ParamInfo, ParamKind, ParamRange, ParamValue, seeds_param, segment_param};
pub use plan::{FinishedCell, KeptCell, MAX_CELLS, StudyPlan};
pub use request::StudyRequest;
pub use values::ParamValues;
pub(crate) use values::segment_within_window;
