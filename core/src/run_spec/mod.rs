//! The run spec: one serde type that describes a run completely, shared by the CLI, the
//! websocket protocol and share links; its versions; the signals a run records; and what a
//! run costs.

mod definition;
pub mod field_rules;
pub mod field_table;
pub mod run_cost;
pub mod schema;
mod signals;
mod spec_error;
pub mod versions;

/// The road's choices live with the parameters (`crate::params`), below the road model; the run
/// spec names them too.
pub use crate::params::{RoadClass, RoadEnveloping, RoadGenerator};
pub use definition::{
    ContactSearch, CurrentZeroSearch, IndexAveraging, LongitudinalModel, MAX_SEED, MAX_SPEC_BYTES, ModelVariant,
    RunSpec, TimeStepRule,
};
pub use run_cost::{BudgetError, BudgetLimit, CostBudget, RunCost};
pub use signals::{SIGNAL_COUNT, Signal};
pub use spec_error::{SpecError, range_text};
pub use versions::{SPEC_VERSION, VERSION_PARAM};
