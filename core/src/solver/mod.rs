//! Coupled time integration of motor, air-gap field, quarter car, tyre and road.

mod plant;
mod signal;
mod simulation;
mod stepper;

pub use signal::{SIGNAL_COUNT, Signal, SignalChunk, TimeHistories};
pub use simulation::{RunObserver, RunOutcome, RunResult, SimError, SimOptions, simulate, simulate_with};
