//! PI speed loop with conditional-integration anti-windup.
//!
//! ω_ref = V_ref / r,  e_ω = ω_ref − ω,  u* = sat_[0, U_dc](K_p e_ω + K_i ∫e_ω dt).
//! The integrator only runs while the output is unsaturated (or when integrating would pull it
//! back out of saturation), so a long saturation does not wind it up.

/// Gains and limits of the speed loop.
#[derive(Debug, Clone, Copy)]
pub struct SpeedController {
    /// K_p (V·s/rad).
    pub kp_v_s_per_rad: f64,
    /// K_i (V/rad).
    pub ki_v_per_rad: f64,
    /// Upper output limit, the DC-link voltage (V).
    pub max_output_v: f64,
}

impl SpeedController {
    /// Unsaturated output K_p e + K_i ∫e (V) for a speed error (rad/s) and an integral state (rad).
    #[inline]
    fn raw(&self, speed_error_rad_s: f64, integral_rad: f64) -> f64 {
        self.kp_v_s_per_rad * speed_error_rad_s + self.ki_v_per_rad * integral_rad
    }

    /// Command u* (V) after saturation.
    #[inline]
    pub fn output_v(&self, speed_error_rad_s: f64, integral_rad: f64) -> f64 {
        self.raw(speed_error_rad_s, integral_rad).clamp(0.0, self.max_output_v)
    }

    /// Time derivative of the integral state (rad/s): the error, or zero while saturated in the
    /// direction the error pushes.
    #[inline]
    pub fn integral_rate(&self, speed_error_rad_s: f64, integral_rad: f64) -> f64 {
        let u = self.raw(speed_error_rad_s, integral_rad);
        let winding_up = (u >= self.max_output_v && speed_error_rad_s > 0.0) || (u <= 0.0 && speed_error_rad_s < 0.0);
        if winding_up { 0.0 } else { speed_error_rad_s }
    }

    /// Integral state that gives output `u_v` at zero error (rad), to start a run in steady state.
    pub fn integral_for_output(&self, u_v: f64) -> f64 {
        if self.ki_v_per_rad > 0.0 { u_v / self.ki_v_per_rad } else { 0.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saturates_and_does_not_wind_up() {
        let c = SpeedController { kp_v_s_per_rad: 4.0, ki_v_per_rad: 40.0, max_output_v: 72.0 };
        assert_eq!(c.output_v(100.0, 0.0), 72.0);
        assert_eq!(c.integral_rate(100.0, 0.0), 0.0);
        assert_eq!(c.output_v(-100.0, 0.0), 0.0);
        assert_eq!(c.integral_rate(-100.0, 0.0), 0.0);
        // Saturated high but the error now pulls it down: integrate.
        assert_eq!(c.integral_rate(-1.0, 10.0), -1.0);
        assert!((c.output_v(0.0, c.integral_for_output(30.0)) - 30.0).abs() < 1e-12);
    }
}
