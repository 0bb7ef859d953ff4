//! The six evaluation indices of a run (spec §7), computed over the window after the
//! start-up transient: from the solver's window integrals (at the step rate, what a run
//! reports) or from recorded histories (at the output rate).

use serde::{Deserialize, Serialize};

use crate::solver::{QuantityInfo, RunResult, Signal, TimeHistories, WindowIntegrals};

/// The paper's six evaluation indices, plus the mean eccentricity they are read against.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Indices {
    /// RMS of the suspension deflection z_s − z_st (m).
    pub suspension_deflection_rms_m: f64,
    /// RMS of the tyre dynamic load F_t0 − F_z (N).
    pub tire_dynamic_load_rms_n: f64,
    /// RMS of the sprung-mass vertical acceleration (m/s²).
    pub sprung_accel_rms_mps2: f64,
    /// RMS of the eccentricity e, its mean included (m).
    pub eccentricity_rms_m: f64,
    /// Standard deviation of the longitudinal driving force F_x (N).
    pub driving_force_std_n: f64,
    /// Standard deviation of the motor load torque T_L (N·m).
    pub load_torque_std_nm: f64,
}

impl Indices {
    /// Index names and values in report order.
    pub fn entries(&self) -> [(&'static str, f64); 6] {
        [
            ("suspension_deflection_rms_m", self.suspension_deflection_rms_m),
            ("tire_dynamic_load_rms_n", self.tire_dynamic_load_rms_n),
            ("sprung_accel_rms_mps2", self.sprung_accel_rms_mps2),
            ("eccentricity_rms_m", self.eccentricity_rms_m),
            ("driving_force_std_n", self.driving_force_std_n),
            ("load_torque_std_nm", self.load_torque_std_nm),
        ]
    }

    /// Indices of a finished run, from the window integrals its solver accumulated over
    /// [transient_s, duration_s]; see [`Self::from_integrals`].
    pub fn of_run(run: &RunResult) -> Self {
        Self::from_integrals(&run.integrals)
    }

    /// Indices from window integrals over N steps, or over a window of W seconds for time
    /// averages ([`WindowIntegrals::averaging_weight`]; N taken as 1 for an empty window, which
    /// gives zeros): RMS = √(Σx² / N) for deflection, tyre load, acceleration and eccentricity,
    /// and the population standard deviation √(M2 / N) for driving force and load torque (W in
    /// place of N for time averages).
    pub fn from_integrals(w: &WindowIntegrals) -> Self {
        let n = w.averaging_weight();
        Self {
            suspension_deflection_rms_m: (w.suspension_deflection_sum_sq_m2 / n).sqrt(),
            tire_dynamic_load_rms_n: (w.tyre_dynamic_load_sum_sq_n2 / n).sqrt(),
            sprung_accel_rms_mps2: (w.sprung_accel_sum_sq_m2ps4 / n).sqrt(),
            eccentricity_rms_m: (w.eccentricity_sum_sq_m2 / n).sqrt(),
            driving_force_std_n: (w.driving_force_n.m2 / n).sqrt(),
            load_torque_std_nm: (w.load_torque_nm.m2 / n).sqrt(),
        }
    }

    /// Indices of recorded histories, over samples at or after `window_start_s`.
    pub fn from_histories(h: &TimeHistories, window_start_s: f64) -> Self {
        let w = |s| h.after(s, window_start_s);
        Self {
            suspension_deflection_rms_m: rms(w(Signal::SuspensionDeflection)),
            tire_dynamic_load_rms_n: rms(w(Signal::TyreDynamicLoad)),
            sprung_accel_rms_mps2: rms(w(Signal::SprungAccel)),
            eccentricity_rms_m: rms(w(Signal::Eccentricity)),
            driving_force_std_n: std_dev(w(Signal::DrivingForce)),
            load_torque_std_nm: std_dev(w(Signal::LoadTorque)),
        }
    }
}

/// Every index, in report order (the order of [`Indices::entries`]): its name there, a label and
/// its SI unit.
pub const INDEX_INFO: [QuantityInfo; 6] = [
    QuantityInfo { name: "suspension_deflection_rms_m", label: "Suspension deflection RMS", unit: "m" },
    QuantityInfo { name: "tire_dynamic_load_rms_n", label: "Tyre dynamic load RMS", unit: "N" },
    QuantityInfo { name: "sprung_accel_rms_mps2", label: "Body acceleration RMS", unit: "m/s²" },
    QuantityInfo { name: "eccentricity_rms_m", label: "Eccentricity RMS", unit: "m" },
    QuantityInfo { name: "driving_force_std_n", label: "Driving force std. dev.", unit: "N" },
    QuantityInfo { name: "load_torque_std_nm", label: "Load torque std. dev.", unit: "N·m" },
];

/// Root mean square (0 for an empty slice).
pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() { 0.0 } else { (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt() }
}

/// Population standard deviation (0 for an empty slice).
pub fn std_dev(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_info_follows_the_entries() {
        let ix = Indices {
            suspension_deflection_rms_m: 0.0,
            tire_dynamic_load_rms_n: 0.0,
            sprung_accel_rms_mps2: 0.0,
            eccentricity_rms_m: 0.0,
            driving_force_std_n: 0.0,
            load_torque_std_nm: 0.0,
        };
        let names: Vec<&str> = ix.entries().iter().map(|e| e.0).collect();
        assert_eq!(names, INDEX_INFO.map(|i| i.name));
        assert!(
            INDEX_INFO
                .iter()
                .all(|i| i.name.ends_with(&i.unit.replace("m/s²", "mps2").replace("N·m", "nm").to_lowercase()))
        );
    }

    #[test]
    fn window_integrals_match_slice_statistics() {
        let xs: Vec<f64> = (0..1000).map(|k| (k as f64 * 0.37).sin() + 3.0).collect();
        let mut w = WindowIntegrals::default();
        for &x in &xs {
            w.push(x, x, x, x, x, x);
        }
        let ix = Indices::from_integrals(&w);
        assert!((ix.suspension_deflection_rms_m - rms(&xs)).abs() < 1e-12);
        assert!((ix.driving_force_std_n - std_dev(&xs)).abs() < 1e-12);
        // sin over many periods: std ≈ 1/√2, RMS ≈ √(9 + 1/2)
        assert!((std_dev(&xs) - 0.5f64.sqrt()).abs() < 0.01);
    }
}
