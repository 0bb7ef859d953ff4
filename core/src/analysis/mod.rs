//! Post-processing of runs and of the linearised model.

pub mod campbell;
pub mod contact_map;
pub mod indices;
pub mod linear_model;
pub mod parallel;
pub mod peaks;
pub mod rig;
pub mod shard;
pub mod spectrum;
pub mod study;
pub mod transfer_estimate;
