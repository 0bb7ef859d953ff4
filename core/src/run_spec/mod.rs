//! The run spec: one serde type that describes a run completely, shared by the CLI, the
//! websocket protocol and share links; its versions; the signals a run records; and what a
//! run costs.

mod choices;
mod definition;
pub mod field_rules;
pub mod field_table;
mod link_pairs;
pub mod run_cost;
pub mod schema;
mod signals;
mod spec_error;
mod validation;
pub mod versions;

/// The road's choices live with the parameters (`crate::params`), below the road model; the run
/// spec names them too.
pub use crate::params::{RoadClass, RoadEnveloping, RoadGenerator};
pub use choices::{ContactSearch, CurrentZeroSearch, IndexAveraging, LongitudinalModel, ModelVariant, TimeStepRule};
pub use definition::{MAX_SEED, MAX_SPEC_BYTES, RunSpec};
pub use run_cost::{BudgetError, BudgetLimit, CostBudget, RunCost};
pub use signals::{SIGNAL_COUNT, Signal};
pub use spec_error::{SpecError, range_text};
pub use versions::{SPEC_VERSION, VERSION_PARAM};
