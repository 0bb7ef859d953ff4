//! Physical models, one concept per file.

pub mod air_spring;
pub mod armature_field;
pub mod back_emf;
pub mod commutation;
pub mod gap_field;
pub mod maxwell_stress;
pub mod motor_constants;
pub mod permeance;
pub mod pm_field;
pub mod quarter_car;
pub mod road;
pub mod slot_permeance;
pub mod speed_controller;
pub mod startup_ramp;
pub mod tread_ring;
pub mod tyre;
pub mod tyre_enveloping;
pub mod ump_model;
