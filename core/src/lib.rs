//! # hddas-core
//!
//! The physics of a hub direct-drive electric wheel with air suspension (HDD-AS), free of any
//! web or async code so that tests, benchmarks, the CLI and the server all run the same code.
//!
//! Layers, bottom up (each imports only from those below it; `core/tests/layers.rs` checks it,
//! `docs/layers.md` shows the graph):
//! - `numeric`: small numeric helpers for the inner loop;
//! - [`params`]: the physical parameters and the road's choices;
//! - [`model`]: one physical concept per file (air-gap field, UMP, motor drive, air spring,
//!   tyre, quarter car, road);
//! - [`run_spec`]: the run spec that describes a run, its versions, the signals a run records
//!   and what a run costs;
//! - [`presets`]: the paper's named cases (the bench case re-tunes the air spring with its model);
//! - [`solver`]: the coupled time integration; a run returns the time histories, the window
//!   integrals behind the indices and the outcome;
//! - [`analysis`]: what is computed from a run or a spec: indices, spectra, the linearised
//!   model's modes and frequency responses, parameter studies.
//!
//! The equations, with their sources, are written out in `docs/model.md`.

pub mod analysis;
pub mod model;
mod numeric;
pub mod params;
pub mod presets;
pub mod run_spec;
pub mod solver;

pub use presets::Preset;
pub use run_spec::{ModelVariant, RoadClass, RunSpec, SpecError};
pub use solver::{RunObserver, RunOutcome, RunResult, Signal, SignalChunk, SimError, simulate};
