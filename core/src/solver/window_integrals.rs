//! The running sums the solver accumulates over the index window.
//!
//! With `index_averaging = step-samples` (run-spec versions 1–4) every solver step n with
//! t_n = n h ≥ `transient_s` (up to `duration_s`, excluded) adds one sample of the six index
//! signals, from the state and the algebraic values of the step's first stage. After N such
//! steps the sums are
//!
//! ```text
//! Σ_sq[x] = Σ_{n=1..N} x_n²                     for x ∈ {z_s − z_st, F_t0 − F_z, z̈_s, e}
//! mean_N  = mean_{N−1} + (x_N − mean_{N−1}) / N  for x ∈ {F_x, T_L}   (Welford 1962)
//! M2_N    = M2_{N−1} + (x_N − mean_{N−1}) (x_N − mean_N)
//! ```
//!
//! so that RMS = √(Σ_sq / N) and the population standard deviation = √(M2 / N) (formed by
//! `analysis::indices`). Welford's update keeps the variance accurate over long runs, where the
//! textbook Σx² − N·mean² would cancel. Accumulating at the step rate makes the indices
//! independent of the output rate.
//!
//! With `index_averaging = dense-output-gauss` the sums are time integrals instead: each RK4
//! sub-step [t, t + s] adds its two Gauss–Legendre nodes t + s(½ ∓ √3/6) with weights
//! w = s/2 each, the signals read from the step's dense output (z̈_s as the derivative of v_s's
//! cubic), and
//!
//! ```text
//! W       = Σ w                                     (s: the window's length)
//! Σ_sq[x] = Σ w x²                                  (the unit of x² times s)
//! mean   += (w / W) (x − mean),  M2 += w (x − mean_old) (x − mean_new)   (West 1979)
//! ```
//!
//! so that RMS = √(Σ_sq / W) and σ = √(M2 / W) are the time averages over the window.

/// Welford's running mean and sum of squared deviations of one signal.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RunningMoments {
    /// Mean of the samples so far, in the signal's unit.
    pub mean: f64,
    /// M2 = Σ (x_n − mean)² over the samples so far, in the signal's unit squared.
    pub m2: f64,
}

impl RunningMoments {
    /// Adds sample `x`, the `count`-th one (count ≥ 1).
    #[inline]
    fn push(&mut self, x: f64, count: f64) {
        let d = x - self.mean;
        self.mean += d / count;
        self.m2 += d * (x - self.mean);
    }

    /// Adds `x` with weight `w` (> 0), `share` = w / (the weights so far including `w`)
    /// (West 1979).
    #[inline]
    fn push_weighted(&mut self, x: f64, w: f64, share: f64) {
        let d = x - self.mean;
        self.mean += d * share;
        self.m2 += w * d * (x - self.mean);
    }
}

/// The window integrals of a run: sums of squares of the four RMS signals and running moments
/// of the two fluctuating ones, over [transient_s, duration_s): of the solver steps' samples, or
/// (time averages) weighted by time, each sum's unit then times s.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WindowIntegrals {
    /// Solver steps in the window, N (-).
    pub count: u64,
    /// The summed weights W (s) of time averages (`index_averaging = dense-output-gauss`): the
    /// window's length; 0 when the sums are of step samples.
    pub window_s: f64,
    /// Σ (z_s − z_st)² of the suspension deflection (m²).
    pub suspension_deflection_sum_sq_m2: f64,
    /// Σ (F_t0 − F_z)² of the tyre dynamic load (N²).
    pub tyre_dynamic_load_sum_sq_n2: f64,
    /// Σ z̈_s² of the sprung-mass vertical acceleration ((m/s²)²).
    pub sprung_accel_sum_sq_m2ps4: f64,
    /// Σ e² of the eccentricity, its mean included (m²).
    pub eccentricity_sum_sq_m2: f64,
    /// Running moments of the longitudinal driving force F_x (N, N²).
    pub driving_force_n: RunningMoments,
    /// Running moments of the motor load torque T_L (N·m, (N·m)²).
    pub load_torque_nm: RunningMoments,
}

impl WindowIntegrals {
    /// Adds one step's sample: suspension deflection (m), tyre dynamic load (N), sprung
    /// acceleration (m/s²), eccentricity (m), driving force (N), load torque (N·m).
    #[inline]
    pub fn push(&mut self, deflection_m: f64, tyre_load_n: f64, accel_mps2: f64, ecc_m: f64, fx_n: f64, tl_nm: f64) {
        self.count += 1;
        self.suspension_deflection_sum_sq_m2 += deflection_m * deflection_m;
        self.tyre_dynamic_load_sum_sq_n2 += tyre_load_n * tyre_load_n;
        self.sprung_accel_sum_sq_m2ps4 += accel_mps2 * accel_mps2;
        self.eccentricity_sum_sq_m2 += ecc_m * ecc_m;
        let n = self.count as f64;
        self.driving_force_n.push(fx_n, n);
        self.load_torque_nm.push(tl_nm, n);
    }

    /// Adds the index signals `x` (as for [`Self::push`], in that order) at one quadrature
    /// node of weight `w_s` (s).
    #[inline]
    pub fn push_weighted(&mut self, w_s: f64, x: [f64; 6]) {
        let [deflection_m, tyre_load_n, accel_mps2, ecc_m, fx_n, tl_nm] = x;
        self.window_s += w_s;
        self.suspension_deflection_sum_sq_m2 += w_s * deflection_m * deflection_m;
        self.tyre_dynamic_load_sum_sq_n2 += w_s * tyre_load_n * tyre_load_n;
        self.sprung_accel_sum_sq_m2ps4 += w_s * accel_mps2 * accel_mps2;
        self.eccentricity_sum_sq_m2 += w_s * ecc_m * ecc_m;
        let share = w_s / self.window_s;
        self.driving_force_n.push_weighted(fx_n, w_s, share);
        self.load_torque_nm.push_weighted(tl_nm, w_s, share);
    }

    /// The divisor of the index averages: W (s) for time averages, N (at least 1) for samples.
    pub fn averaging_weight(&self) -> f64 {
        if self.window_s > 0.0 { self.window_s } else { self.count.max(1) as f64 }
    }
}
