//! (being written) Linearised model: modes and frequency responses.

use serde::Serialize;

/// One mode of the linearised model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mode {
    /// Readable name: "body", "wheel hop" or "rotor–stator".
    pub name: String,
    /// Undamped natural frequency (Hz).
    pub natural_frequency_hz: f64,
    /// Damped natural frequency (Hz).
    pub damped_frequency_hz: f64,
    /// Modal damping ratio ζ (-).
    pub damping_ratio: f64,
    /// Undamped mode shape over the degrees of freedom, largest entry scaled to 1.
    pub shape: Vec<f64>,
    /// Names of the degrees of freedom, in the order of `shape`.
    pub dofs: Vec<String>,
}
