//! Coupled time integration of motor, air-gap field, quarter car, tyre and road. A run returns
//! what the integration produced: the recorded histories, the window integrals behind the
//! indices, and the outcome; `analysis` computes indices, spectra and modes from it.

mod histories;
mod plant;
mod simulation;
mod stepper;
mod window_integrals;

pub use crate::run_spec::{SIGNAL_COUNT, Signal};
pub use histories::{SignalChunk, TimeHistories};
pub use simulation::{
    OUTCOME_INFO, QuantityInfo, RunObserver, RunOutcome, RunResult, SimError, SimOptions, simulate, simulate_with,
};
pub use window_integrals::{RunningMoments, WindowIntegrals};
