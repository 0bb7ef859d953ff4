//! The road's entry over the start-up window: the run starts at rest on a flat road at the
//! height q(0) under the tyre, and the road's deviation from q(0) is faded in with the C¹
//! cubic smoothstep
//!
//! ```text
//! q_in(t, x) = q(0) + w(t/T) · (q(x) − q(0)),    w(s) = 3s² − 2s³ on [0, 1], 0 before, 1 after
//! dq_in/dt   = w'(t/T)/T · (q(x) − q(0)) + w(t/T) · q'(x) · v,    w'(s) = 6 s (1 − s)
//! ```
//!
//! so that at t = 0 the tyre sees neither a height step nor a velocity step (w(0) = w'(0) = 0)
//! and at t = T the full road is on without a kink (w(1) = 1, w'(1) = 0). T = 0 is the road
//! from t = 0, as in run-spec version 1. See `docs/model/road-and-spectra.md` §8.

/// The fade-in weight of the road over the start-up window T (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StartupRamp {
    /// T (s); 0 switches the ramp off.
    pub duration_s: f64,
}

impl StartupRamp {
    pub fn new(duration_s: f64) -> Self {
        Self { duration_s }
    }

    /// Whether the road is still being faded in at time t (s).
    #[inline]
    pub fn active(&self, t_s: f64) -> bool {
        t_s < self.duration_s
    }

    /// (w(t/T), dw/dt (1/s)) at time t (s): 0 before the start, 1 from T on.
    #[inline]
    pub fn weight(&self, t_s: f64) -> (f64, f64) {
        if !self.active(t_s) {
            return (1.0, 0.0);
        }
        let s = (t_s / self.duration_s).max(0.0);
        (s * s * (3.0 - 2.0 * s), 6.0 * s * (1.0 - s) / self.duration_s)
    }

    /// The height (m) and rate (m/s) the tyre sees at time t (s), from the road's height q(x)
    /// (m) and rate q'(x) v (m/s) under it and the height q(0) (m) the run starts on.
    #[inline]
    pub fn apply(&self, t_s: f64, height_m: f64, rate_mps: f64, start_height_m: f64) -> (f64, f64) {
        if !self.active(t_s) {
            return (height_m, rate_mps);
        }
        let (w, dw) = self.weight(t_s);
        let deviation = height_m - start_height_m;
        (start_height_m + w * deviation, dw * deviation + w * rate_mps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoothstep_closed_form_and_c1_ends() {
        let r = StartupRamp::new(0.8);
        assert_eq!(r.weight(0.0), (0.0, 0.0));
        assert_eq!(r.weight(0.8), (1.0, 0.0));
        assert_eq!(r.weight(5.0), (1.0, 0.0));
        let (w, dw) = r.weight(0.4);
        assert!((w - 0.5).abs() < 1e-15);
        assert!((dw - 1.5 / 0.8).abs() < 1e-12, "{dw}");
        // Continuous at both ends, with a zero derivative there.
        let e = 1e-9;
        let (w_end, dw_end) = r.weight(0.8 - e);
        assert!((1.0 - w_end).abs() < 1e-15 && dw_end.abs() < 1e-7);
        let (w_start, dw_start) = r.weight(e);
        assert!(w_start < 1e-15 && dw_start.abs() < 1e-7);
        // The rate is the derivative of the weight (central difference).
        for t in [0.05, 0.2, 0.55, 0.79] {
            let h = 1e-6;
            let fd = (r.weight(t + h).0 - r.weight(t - h).0) / (2.0 * h);
            assert!((fd - r.weight(t).1).abs() < 1e-6, "t = {t}: {fd} vs {}", r.weight(t).1);
        }
    }

    #[test]
    fn a_zero_window_leaves_the_road_untouched_bit_for_bit() {
        let r = StartupRamp::new(0.0);
        for t in [0.0, 1e-9, 3.0] {
            assert_eq!(r.apply(t, 0.0123, -0.4, 0.5), (0.0123, -0.4));
        }
    }
}
