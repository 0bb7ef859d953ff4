//! Rigid-ring tyre, rotational part (Zegelaar 1998, *The dynamic response of tyres to brake
//! torque variations and road unevennesses*, TU Delft; Maurice 2000; Pacejka, *Tyre and Vehicle
//! Dynamics*, 2nd ed. 2006, §9): the belt and tread form a rigid ring with its own rotation θ_ring,
//! tied to the rim (θ_rim, the motor's rotor) by a torsional spring k_θ and damper c_θ. With the
//! twist φ = θ_rim − θ_ring the rim–ring torque is
//!   T_c = k_θ φ + c_θ (ω_rim − ω_ring),
//! and, the rim and rotor carrying J_wheel = J − J_ring of the wheel's inertia J,
//!   J_wheel ω̇_rim  = T_e − T_c − B ω_rim,
//!   J_ring  ω̇_ring = T_c − (F_x + f F_z) r,        φ̇ = ω_rim − ω_ring,
//! with the brush slip taken at the ring, s = (ω_ring r − v) / max(ω_ring r, v, v_min).
//!
//! Free of the road and the motor, the two inertias on the spring have one mode,
//!   f = (1/2π) √(k_θ (1/J_ring + 1/J_wheel)),   ζ = c_θ / (2 √(k_θ J_eff)),  J_eff = J_ring J_wheel / (J_ring + J_wheel),
//! and under a steady torque T through the ring the twist is φ = T / k_θ.

use crate::params::VehicleParams;

/// Constants of the tread ring, resolved from [`VehicleParams`] and the wheel's inertia.
#[derive(Debug, Clone, Copy)]
pub struct TreadRing {
    /// J_ring (kg·m²).
    pub ring_inertia_kg_m2: f64,
    /// J_wheel = J − J_ring, rotor and rim (kg·m²).
    pub wheel_inertia_kg_m2: f64,
    /// k_θ (N·m/rad).
    pub stiffness_n_m_per_rad: f64,
    /// c_θ (N·m·s/rad).
    pub damping_n_m_s_per_rad: f64,
}

impl TreadRing {
    /// The ring of `v` on a wheel of total inertia `wheel_total_inertia_kg_m2` (kg·m²), of
    /// which the ring takes its own J_ring.
    pub fn new(v: &VehicleParams, wheel_total_inertia_kg_m2: f64) -> Self {
        Self {
            ring_inertia_kg_m2: v.tread_ring_inertia_kg_m2,
            wheel_inertia_kg_m2: wheel_total_inertia_kg_m2 - v.tread_ring_inertia_kg_m2,
            stiffness_n_m_per_rad: v.tread_ring_stiffness_n_m_per_rad,
            damping_n_m_s_per_rad: v.tread_ring_damping_n_m_s_per_rad,
        }
    }

    /// Rim-to-ring torque T_c (N·m) for the twist φ (rad) and the rim's speed over the ring's
    /// ω_rim − ω_ring (rad/s).
    #[inline]
    pub fn coupling_torque_nm(&self, twist_rad: f64, relative_speed_rad_s: f64) -> f64 {
        self.stiffness_n_m_per_rad * twist_rad + self.damping_n_m_s_per_rad * relative_speed_rad_s
    }

    /// Undamped frequency of the free tread–rim mode (Hz).
    pub fn free_mode_hz(&self) -> f64 {
        (self.stiffness_n_m_per_rad * (1.0 / self.ring_inertia_kg_m2 + 1.0 / self.wheel_inertia_kg_m2)).sqrt()
            / (2.0 * std::f64::consts::PI)
    }

    /// Damping ratio ζ of the free tread–rim mode (-).
    pub fn free_mode_damping_ratio(&self) -> f64 {
        let j_eff =
            self.ring_inertia_kg_m2 * self.wheel_inertia_kg_m2 / (self.ring_inertia_kg_m2 + self.wheel_inertia_kg_m2);
        self.damping_n_m_s_per_rad / (2.0 * (self.stiffness_n_m_per_rad * j_eff).sqrt())
    }

    /// Twist (rad) that carries a steady torque `torque_nm` (N·m) from the rim to the ring.
    pub fn static_twist_rad(&self, torque_nm: f64) -> f64 {
        torque_nm / self.stiffness_n_m_per_rad
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring() -> TreadRing {
        TreadRing::new(&VehicleParams::default(), 0.6)
    }

    /// The free two-inertia system [φ, ω_rim, ω_ring] integrated by classical RK4 with
    /// `coupling_torque_nm`, an outside torque `torque_nm` on the rim and the ring held
    /// (`ring_held`) or free; returns φ at every step.
    fn integrate(r: &TreadRing, phi0: f64, torque_nm: f64, ring_held: bool, h: f64, steps: usize) -> Vec<f64> {
        let f = |y: [f64; 3]| -> [f64; 3] {
            let t = r.coupling_torque_nm(y[0], y[1] - y[2]);
            let ring = if ring_held { 0.0 } else { t / r.ring_inertia_kg_m2 };
            [y[1] - y[2], (torque_nm - t) / r.wheel_inertia_kg_m2, ring]
        };
        let add = |a: [f64; 3], k: [f64; 3], s: f64| [a[0] + s * k[0], a[1] + s * k[1], a[2] + s * k[2]];
        let mut y = [phi0, 0.0, 0.0];
        let mut out = Vec::with_capacity(steps);
        for _ in 0..steps {
            let k1 = f(y);
            let k2 = f(add(y, k1, 0.5 * h));
            let k3 = f(add(y, k2, 0.5 * h));
            let k4 = f(add(y, k3, h));
            for j in 0..3 {
                y[j] += h / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]);
            }
            out.push(y[0]);
        }
        out
    }

    #[test]
    fn the_defaults_put_the_free_mode_at_40_hz_with_5_percent_damping() {
        let r = ring();
        assert!((r.free_mode_hz() - 40.05).abs() < 0.01, "{}", r.free_mode_hz());
        assert!((r.free_mode_damping_ratio() - 0.05).abs() < 0.001, "{}", r.free_mode_damping_ratio());
    }

    /// A released twist rings at the damped frequency f √(1 − ζ²) of the closed form, and its
    /// successive peaks fall by the logarithmic decrement 2πζ / √(1 − ζ²).
    #[test]
    fn a_released_twist_rings_at_the_closed_form_frequency_and_decrement() {
        let r = ring();
        let h = 1.0e-5;
        let phi = integrate(&r, 1.0e-3, 0.0, false, h, 40_000);
        // Peaks: samples above both neighbours, refined by a parabola through the three.
        let peaks: Vec<(f64, f64)> = (1..phi.len() - 1)
            .filter(|&k| phi[k] > phi[k - 1] && phi[k] >= phi[k + 1])
            .map(|k| {
                let (a, b, c) = (phi[k - 1], phi[k], phi[k + 1]);
                let d = 0.5 * (a - c) / (a - 2.0 * b + c);
                ((k as f64 + d) * h, b - 0.25 * (a - c) * d)
            })
            .collect();
        assert!(peaks.len() > 10, "{} peaks", peaks.len());
        let n = peaks.len() - 1;
        let period = (peaks[n].0 - peaks[0].0) / n as f64;
        let zeta = r.free_mode_damping_ratio();
        let damped_hz = r.free_mode_hz() * (1.0 - zeta * zeta).sqrt();
        assert!((1.0 / period - damped_hz).abs() < 1e-4 * damped_hz, "{} Hz vs {damped_hz} Hz", 1.0 / period);
        let decrement = (peaks[0].1 / peaks[n].1).ln() / n as f64;
        let closed = 2.0 * std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt();
        assert!((decrement - closed).abs() < 1e-3 * closed, "decrement {decrement} vs {closed}");
    }

    /// A steady torque on the rim with the ring held settles at the twist T / k_θ.
    #[test]
    fn a_steady_torque_twists_the_ring_by_t_over_k() {
        let r = ring();
        let torque = 25.0;
        let phi = integrate(&r, 0.0, torque, true, 1.0e-5, 400_000);
        let last = *phi.last().unwrap();
        assert!((last - torque / r.stiffness_n_m_per_rad).abs() < 1e-9 * torque, "{last}");
        assert_eq!(r.static_twist_rad(torque), torque / r.stiffness_n_m_per_rad);
    }
}
