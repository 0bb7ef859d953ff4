//! Vertical dynamics of the quarter car, written about static equilibrium (spec'd after the
//! HDD-AS paper's three-mass model; gravity and preloads cancel against the static forces).
//!
//! Three masses: body m_s (z_s), stator + axle m_st (z_st), rotor + wheel m_r (z_r), all in m,
//! positive up, zero at static equilibrium without UMP. With x = z_st − z_s the spring
//! compression and F_as(x) − F_as(0) the dynamic air-spring force:
//!
//! ```text
//! m_s  z̈_s  =  [F_as(x) − F_as(0)] − c (ż_s − ż_st)
//! m_st z̈_st = −[F_as(x) − F_as(0)] + c (ż_s − ż_st) + k_b (z_r − z_st) + F_ump
//! m_r  z̈_r  = −k_b (z_r − z_st) − F_ump + (F_z − F_t0)
//! ```
//!
//! F_ump is the vertical UMP on the stator (the rotor gets −F_ump). The two-mass traditional
//! model lumps stator and rotor into m_u = m_st + m_r (z_st = z_r = z_u) and applies F_ump to
//! it as an outside force:  m_u z̈_u = −[F_as(x) − F_as(0)] + c (ż_s − ż_u) + F_ump + (F_z − F_t0).

use super::air_spring::AirSpring;
use crate::params::VehicleParams;

/// Topology of the vertical model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Topology {
    /// Body, stator and rotor with the bearing between stator and rotor.
    ThreeMass,
    /// Body and one unsprung mass (stator and rotor rigidly together).
    TwoMass,
}

/// Constants of the vertical model.
#[derive(Debug, Clone, Copy)]
pub struct QuarterCar {
    pub topology: Topology,
    /// m_s (kg).
    pub sprung_mass_kg: f64,
    /// m_st (kg).
    pub stator_mass_kg: f64,
    /// m_r (kg).
    pub rotor_mass_kg: f64,
    /// c (N·s/m).
    pub damping_ns_per_m: f64,
    /// k_b (N/m).
    pub bearing_stiffness_n_per_m: f64,
    pub air_spring: AirSpring,
    /// Reciprocal masses 1/m_s, 1/m_st, 1/m_r, 1/(m_st + m_r) (1/kg), for the inner loop.
    inv_mass: [f64; 4],
}

/// Vertical positions (m) and velocities (m/s) of the three masses.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct VerticalState {
    pub z_s: f64,
    pub v_s: f64,
    pub z_st: f64,
    pub v_st: f64,
    pub z_r: f64,
    pub v_r: f64,
}

impl QuarterCar {
    pub fn new(v: &VehicleParams, damping_ns_per_m: f64, topology: Topology) -> Self {
        Self {
            topology,
            sprung_mass_kg: v.sprung_mass_kg,
            stator_mass_kg: v.stator_mass_kg,
            rotor_mass_kg: v.rotor_mass_kg,
            damping_ns_per_m,
            bearing_stiffness_n_per_m: v.bearing_stiffness_n_per_m,
            air_spring: AirSpring::new(v),
            inv_mass: [
                1.0 / v.sprung_mass_kg,
                1.0 / v.stator_mass_kg,
                1.0 / v.rotor_mass_kg,
                1.0 / (v.stator_mass_kg + v.rotor_mass_kg),
            ],
        }
    }

    /// The suspension's force on the body F = F_air(z_st − z_s) − c (ż_s − ż_st) (N, upwards):
    /// the air spring's part beyond the static load, and the damper.
    #[inline]
    pub fn suspension_force_n(&self, s: &VerticalState) -> f64 {
        self.air_spring.dynamic_force_n(s.z_st - s.z_s) - self.damping_ns_per_m * (s.v_s - s.v_st)
    }

    /// Accelerations (z̈_s, z̈_st, z̈_r) in m/s² for a state, the vertical UMP on the stator
    /// `ump_on_stator_n` (N) and the tyre's dynamic force F_z − F_t0 (N).
    #[inline]
    pub fn accelerations(&self, s: &VerticalState, ump_on_stator_n: f64, tyre_dynamic_force_n: f64) -> [f64; 3] {
        let suspension = self.suspension_force_n(s);
        let a_s = suspension * self.inv_mass[0];
        match self.topology {
            Topology::ThreeMass => {
                let bearing = self.bearing_stiffness_n_per_m * (s.z_r - s.z_st);
                let a_st = (-suspension + bearing + ump_on_stator_n) * self.inv_mass[1];
                let a_r = (-bearing - ump_on_stator_n + tyre_dynamic_force_n) * self.inv_mass[2];
                [a_s, a_st, a_r]
            }
            Topology::TwoMass => {
                let a_u = (-suspension + ump_on_stator_n + tyre_dynamic_force_n) * self.inv_mass[3];
                [a_s, a_u, a_u]
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equilibrium_has_zero_acceleration() {
        let q = QuarterCar::new(&VehicleParams::default(), 2300.0, Topology::ThreeMass);
        assert_eq!(q.accelerations(&VerticalState::default(), 0.0, 0.0), [0.0; 3]);
    }

    #[test]
    fn internal_forces_conserve_momentum() {
        // With no tyre force, the total momentum rate is zero whatever the state and UMP.
        let q = QuarterCar::new(&VehicleParams::default(), 2300.0, Topology::ThreeMass);
        let s = VerticalState { z_s: 0.01, v_s: -0.2, z_st: -0.003, v_st: 0.1, z_r: 0.002, v_r: 0.3 };
        let a = q.accelerations(&s, 57.0, 0.0);
        let p = q.sprung_mass_kg * a[0] + q.stator_mass_kg * a[1] + q.rotor_mass_kg * a[2];
        assert!(p.abs() < 1e-9, "{p}");
    }
}
