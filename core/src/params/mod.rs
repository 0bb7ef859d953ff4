//! Physical parameter sets, the road's choices, and the winding layout they define (the coil table that slots, pole
//! pairs and pitch give, which both the run spec's validation and the field models read).
//! Every default is listed with its source in `docs/parameters.md`.

mod motor_params;
mod road;
mod vehicle_params;
pub mod winding;

pub use motor_params::{InverterModel, MotorParams, Slotting};
pub use road::{RoadClass, RoadEnveloping, RoadGenerator};
pub use vehicle_params::{
    ContactLength, DEFAULT_TREAD_RING_DAMPING_N_M_S_PER_RAD, DEFAULT_TREAD_RING_INERTIA_KG_M2,
    DEFAULT_TREAD_RING_STIFFNESS_N_M_PER_RAD, TyreModel, VehicleParams,
};

/// Vacuum permeability μ0 (H/m).
pub const MU0_H_PER_M: f64 = 4.0e-7 * std::f64::consts::PI;
