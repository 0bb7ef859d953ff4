//! The run spec: one serde type that describes a run completely, shared by the CLI, the
//! websocket protocol and share links; and what a run costs.

mod definition;
pub mod field_rules;
pub mod field_table;
pub mod run_cost;
pub mod schema;
mod spec_error;
pub mod versions;

pub use definition::{
    ContactSearch, CurrentZeroSearch, IndexAveraging, LongitudinalModel, MAX_SEED, MAX_SPEC_BYTES, ModelVariant,
    RoadClass, RoadEnveloping, RoadGenerator, RunSpec, TimeStepRule,
};
pub use run_cost::{BudgetError, BudgetLimit, CostBudget, RunCost};
pub use spec_error::{SpecError, range_text};
pub use versions::{SPEC_VERSION, VERSION_PARAM};
