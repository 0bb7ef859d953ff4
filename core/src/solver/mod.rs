//! Coupled time integration of motor, air-gap field, quarter car, tyre and road.

mod signal;
mod simulation;

pub use signal::{SIGNAL_COUNT, Signal, SignalChunk, TimeHistories};
pub use simulation::{RunObserver, RunOutcome, RunResult, SimError, SimOptions, simulate, simulate_with};
