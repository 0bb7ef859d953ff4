//! Coupled time integration of motor, air-gap field, quarter car, tyre and road. A run returns
//! what the integration produced: the recorded histories, the window integrals behind the
//! indices, and the outcome; `analysis` computes indices, spectra and modes from it.

mod plant;
mod signal;
mod simulation;
mod stepper;
mod window_integrals;

pub use signal::{SIGNAL_COUNT, Signal, SignalChunk, TimeHistories};
pub use simulation::{
    OUTCOME_INFO, QuantityInfo, RunObserver, RunOutcome, RunResult, SimError, SimOptions, simulate, simulate_with,
};
pub use window_integrals::{RunningMoments, WindowIntegrals};
