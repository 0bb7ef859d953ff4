//! The running sums the solver accumulates over the index window, at its own step rate.
//!
//! Every solver step n with t_n = n h ≥ `transient_s` (up to `duration_s`, excluded) adds one
//! sample of the six index signals, from the state and the algebraic values of the step's first
//! stage. After N such steps the sums are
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
}

/// The window integrals of a run: sums of squares of the four RMS signals and running moments
/// of the two fluctuating ones, over the solver steps in [transient_s, duration_s).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WindowIntegrals {
    /// Solver steps in the window, N (-).
    pub count: u64,
    /// Σ (z_s − z_st)² of the suspension deflection (m²).
    pub suspension_deflection_sum_sq_m2: f64,
    /// Σ (F_t0 − F_z)² of the tyre dynamic load (N²).
    pub tire_dynamic_load_sum_sq_n2: f64,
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
    pub fn push(&mut self, deflection_m: f64, tire_load_n: f64, accel_mps2: f64, ecc_m: f64, fx_n: f64, tl_nm: f64) {
        self.count += 1;
        self.suspension_deflection_sum_sq_m2 += deflection_m * deflection_m;
        self.tire_dynamic_load_sum_sq_n2 += tire_load_n * tire_load_n;
        self.sprung_accel_sum_sq_m2ps4 += accel_mps2 * accel_mps2;
        self.eccentricity_sum_sq_m2 += ecc_m * ecc_m;
        let n = self.count as f64;
        self.driving_force_n.push(fx_n, n);
        self.load_torque_nm.push(tl_nm, n);
    }
}
