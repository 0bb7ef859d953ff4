//! Tyre: vertical spring with lift-off, brush-model longitudinal force, rolling resistance.
//!
//! Vertical (rigid-ring tyre reduced to a spring, Zegelaar & Pacejka):
//!   F_z = F_t0 + k_t (q − z_r) + c_t (q̇ − ż_r),  F_z ≥ 0 (the tyre may leave the road).
//!
//! Longitudinal, brush model with a parabolic contact pressure (Pacejka, *Tyre and Vehicle
//! Dynamics*, 2nd ed. 2006, §3.2), tread stiffness k_x per unit length, half contact length a:
//!   θ_b = 2 k_x a² / (3 μ F_z)
//!   F_x = sgn(s) μ F_z [1 − (1 − θ_b |s|)³]   for |s| ≤ 1/θ_b (adhesion and partial sliding)
//!   F_x = sgn(s) μ F_z                           beyond (full sliding)
//! so that the slip stiffness at s = 0 is C_s = 2 k_x a².
//!
//! Contact length: fixed (a = a₀), or growing with the load as a = a₀ √(F_z / F_z0) (a Hertz-like
//! contact of a pressurised tyre, whose patch area grows in proportion to the load; Pacejka §3.2
//! uses the same scaling), F_z0 = F_t0 the static load. Then C_s(F_z) = 2 k_x a₀² F_z / F_z0 and
//! θ_b = 2 k_x a₀² / (3 μ F_z0) no longer depends on F_z: at a given slip F_x / F_z is constant, so
//! at a mean slip the driving force follows the vertical load.
//!
//! Slip ratio (driving convention, regularised at standstill):
//!   s = (ω r − v) / max(ω r, v, v_min).
//!
//! Load torque on the motor (rigid wheel, rolling resistance as a moment):
//!   T_L = (F_x + f F_z) r.

use crate::params::{ContactLength, VehicleParams};

/// Tyre constants resolved from [`VehicleParams`].
#[derive(Debug, Clone, Copy)]
pub struct Tyre {
    /// k_t (N/m).
    pub vertical_stiffness_n_per_m: f64,
    /// c_t (N·s/m).
    pub vertical_damping_ns_per_m: f64,
    /// F_t0 (N).
    pub static_load_n: f64,
    /// μ (-).
    pub friction_coeff: f64,
    /// 2 k_x a² = C_s (N per unit slip); with a load-dependent contact length, at F_z = F_t0.
    pub slip_stiffness_n: f64,
    /// a grows with F_z as a₀ √(F_z / F_t0) (true) or stays a₀ (false).
    pub load_dependent_contact: bool,
    /// r (m).
    pub rolling_radius_m: f64,
    /// f (-).
    pub rolling_resistance_coeff: f64,
    /// v_min (m/s).
    pub slip_min_speed_mps: f64,
}

impl Tyre {
    pub fn new(v: &VehicleParams) -> Self {
        Self {
            vertical_stiffness_n_per_m: v.tire_stiffness_n_per_m,
            vertical_damping_ns_per_m: v.tire_damping_ns_per_m,
            static_load_n: v.static_tyre_load_n(),
            friction_coeff: v.friction_coeff,
            slip_stiffness_n: v.slip_stiffness_n(),
            load_dependent_contact: v.contact_length == ContactLength::LoadDependent,
            rolling_radius_m: v.rolling_radius_m,
            rolling_resistance_coeff: v.rolling_resistance_coeff,
            slip_min_speed_mps: v.slip_min_speed_mps,
        }
    }

    /// Total vertical force F_z ≥ 0 (N) for road height/velocity and rotor displacement/velocity
    /// measured from static equilibrium (m, m/s).
    #[inline]
    pub fn vertical_force_n(&self, road_m: f64, road_rate_mps: f64, z_r_m: f64, zr_rate_mps: f64) -> f64 {
        let f = self.static_load_n
            + self.vertical_stiffness_n_per_m * (road_m - z_r_m)
            + self.vertical_damping_ns_per_m * (road_rate_mps - zr_rate_mps);
        f.max(0.0)
    }

    /// Slip ratio s (-) for wheel speed ω (rad/s) and vehicle speed v (m/s).
    #[inline]
    pub fn slip_ratio(&self, wheel_speed_rad_s: f64, vehicle_speed_mps: f64) -> f64 {
        let vw = wheel_speed_rad_s * self.rolling_radius_m;
        (vw - vehicle_speed_mps) / vw.max(vehicle_speed_mps).max(self.slip_min_speed_mps)
    }

    /// Slip stiffness C_s = 2 k_x a² (N per unit slip) at the vertical load `fz_n` (N).
    #[inline]
    pub fn slip_stiffness_at_n(&self, fz_n: f64) -> f64 {
        if self.load_dependent_contact {
            // 2 k_x a² with a² = a₀² F_z / F_t0.
            self.slip_stiffness_n * fz_n / self.static_load_n
        } else {
            self.slip_stiffness_n
        }
    }

    /// Brush-model longitudinal force F_x (N) at slip `s` and vertical load `fz_n` (N).
    #[inline]
    pub fn longitudinal_force_n(&self, slip: f64, fz_n: f64) -> f64 {
        if fz_n <= 0.0 {
            return 0.0;
        }
        let limit = self.friction_coeff * fz_n;
        // θ_b |s| = C_s |s| / (3 μ F_z)
        let u = self.slip_stiffness_at_n(fz_n) * slip.abs() / (3.0 * limit);
        let magnitude = if u >= 1.0 { limit } else { limit * (1.0 - (1.0 - u).powi(3)) };
        magnitude.copysign(slip)
    }

    /// Load torque on the motor T_L = (F_x + f F_z) r (N·m).
    #[inline]
    pub fn load_torque_nm(&self, fx_n: f64, fz_n: f64) -> f64 {
        (fx_n + self.rolling_resistance_coeff * fz_n) * self.rolling_radius_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tyre() -> Tyre {
        Tyre::new(&VehicleParams::default())
    }

    #[test]
    fn slip_stiffness_at_small_slip() {
        let t = tyre();
        let fz = t.static_load_n;
        let s = 1e-6;
        let cs = t.longitudinal_force_n(s, fz) / s;
        assert!((cs - 6.0e4).abs() < 1e-3 * 6.0e4, "C_s = {cs}");
    }

    #[test]
    fn saturates_at_friction_limit_and_is_odd() {
        let t = tyre();
        let fz = 3000.0;
        assert_eq!(t.longitudinal_force_n(0.9, fz), 0.8 * fz);
        assert_eq!(t.longitudinal_force_n(-0.9, fz), -0.8 * fz);
        let s_c = 3.0 * 0.8 * fz / t.slip_stiffness_n;
        // Continuous at the sliding limit.
        assert!((t.longitudinal_force_n(s_c * (1.0 - 1e-9), fz) - 0.8 * fz).abs() < 1e-6);
        assert_eq!(t.longitudinal_force_n(0.01, fz), -t.longitudinal_force_n(-0.01, fz));
        assert_eq!(t.longitudinal_force_n(0.1, 0.0), 0.0);
    }

    #[test]
    fn slip_ratio_conventions() {
        let t = tyre();
        let v = 10.0;
        let w = v / t.rolling_radius_m;
        assert!(t.slip_ratio(w, v).abs() < 1e-15);
        assert!((t.slip_ratio(1.1 * w, v) - (0.1 / 1.1)).abs() < 1e-12); // driving: / ωr
        assert!((t.slip_ratio(0.9 * w, v) + 0.1).abs() < 1e-12); // braking: / v
    }

    fn load_dependent() -> Tyre {
        Tyre::new(&VehicleParams { contact_length: ContactLength::LoadDependent, ..VehicleParams::default() })
    }

    /// dF_x/dκ at κ → 0 is 2 k_x a² with a = a₀ √(F_z / F_z0): proportional to the load, and
    /// 2 k_x a₀² at the static load.
    #[test]
    fn load_dependent_slip_stiffness_is_two_kx_a_squared_with_a_from_the_load() {
        let v = VehicleParams::default();
        let t = load_dependent();
        let f0 = t.static_load_n;
        let s = 1e-7;
        for ratio in [0.25, 0.5, 1.0, 1.5, 2.0] {
            let fz = ratio * f0;
            let a = v.contact_half_length_m * (fz / f0).sqrt();
            let closed = 2.0 * v.tread_stiffness_n_per_m2 * a * a;
            let slope = (t.longitudinal_force_n(s, fz) - t.longitudinal_force_n(-s, fz)) / (2.0 * s);
            assert!((slope - closed).abs() < 1e-6 * closed, "F_z = {fz}: dF_x/ds {slope} vs 2 k_x a² {closed}");
            assert!((t.slip_stiffness_at_n(fz) - ratio * tyre().slip_stiffness_n).abs() < 1e-9 * closed);
        }
        // At the static load a = a₀: the fixed and the load-dependent tyre agree.
        assert_eq!(t.slip_stiffness_at_n(f0), tyre().slip_stiffness_n);
        for s in [1e-4, 0.01, 0.05, 0.2] {
            assert_eq!(t.longitudinal_force_n(s, f0), tyre().longitudinal_force_n(s, f0));
        }
    }

    /// θ_b = 2 k_x a₀² / (3 μ F_z0) does not depend on the load: at a fixed slip below the
    /// sliding limit F_x / F_z is the same at every load, as is the sliding slip itself.
    #[test]
    fn load_dependent_force_over_load_is_constant_at_a_fixed_slip() {
        let t = load_dependent();
        let f0 = t.static_load_n;
        let s_c = 3.0 * t.friction_coeff * f0 / t.slip_stiffness_n;
        for s in [0.001, 0.01, 0.5 * s_c, 0.9 * s_c] {
            let at_static = t.longitudinal_force_n(s, f0) / f0;
            // The brush closed form μ [1 − (1 − θ_b s)³] with θ_b = 1 / s_c.
            let closed = t.friction_coeff * (1.0 - (1.0 - s / s_c).powi(3));
            assert!((at_static - closed).abs() < 1e-12, "s = {s}");
            for ratio in [0.3, 0.7, 1.3, 2.5] {
                let fz = ratio * f0;
                let r = t.longitudinal_force_n(s, fz) / fz;
                assert!(
                    (r - at_static).abs() < 1e-12 * at_static.abs().max(1e-3),
                    "s = {s}, F_z = {fz}: {r} vs {at_static}"
                );
            }
        }
        // The fixed contact length does not scale: at a quarter of the load the same slip is
        // nearer saturation, F_x / F_z larger.
        let fixed = tyre();
        assert!(fixed.longitudinal_force_n(0.01, 0.25 * f0) / (0.25 * f0) > fixed.longitudinal_force_n(0.01, f0) / f0);
    }

    #[test]
    fn lift_off_clamps_at_zero() {
        let t = tyre();
        assert_eq!(t.vertical_force_n(0.0, 0.0, 1.0, 0.0), 0.0);
        assert_eq!(t.vertical_force_n(0.0, 0.0, 0.0, 0.0), t.static_load_n);
    }
}
