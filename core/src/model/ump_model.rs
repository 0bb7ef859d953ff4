//! Fast unbalanced magnetic pull (UMP) and torque on the stator of the eccentric machine.
//!
//! The eccentric field is the concentric mid-gap field times the relative permeance λ
//! (see `permeance`), and the force is the Maxwell-stress integral (see `maxwell_stress`).
//! Writing Z = B_r + iB_θ, the stress integrals are F_x + iF_y = (L r/(2μ0)) ∮ λ² Z² e^{iθ} dθ
//! and T = (L r²/(2μ0)) ∮ λ² Im Z² dθ. When every harmonic of the concentric field is an odd
//! multiple of p (magnets always; integral-slot windings too), Z² = S + iP contains only orders
//! that are multiples of 2p, and λ² = c_0 + Σ c_m cos(m(θ − π/2)) couples them to e^{iθ} only
//! through c_1 (order 0 of Z²) and c_{2p∓1} (orders ±2p). Keeping the leading terms,
//!
//! ```text
//! F_y = (π L r/(2μ0)) c_1 ⟨S⟩,   F_x = −(π L r/(2μ0)) c_1 ⟨P⟩,   T = (π L r²/μ0) c_0 ⟨P⟩
//! c_0 = 1/(1 − ε²)^{3/2},  c_1 = 2ε/(1 − ε²)^{3/2}
//! ```
//!
//! with ⟨·⟩ the circle mean. The neglected terms are smaller by about c_{2p−1}/c_1 ≈ ρ^{2p−2}
//! (ρ = ε/(1 + √(1 − ε²))) for the force and c_{2p}/c_0 for the torque. The means are quadratic in
//! the phase currents,
//!
//! ```text
//! ⟨S⟩ = S_pm + Σ_x i_x g_S,x(p θ_m) + iᵀ Q_S i,   ⟨P⟩ = P_pm + Σ_x i_x g_P,x(p θ_m) + iᵀ Q_P i
//! ```
//!
//! S_pm, P_pm (P_pm = 0) and Q are constants, and the magnet × armature cross terms g are
//! 2π-periodic in the electrical rotor position pθ_m. They are tabulated once over one
//! electrical period and read back with cubic (Catmull–Rom) interpolation, so one call costs a
//! square root, a table look-up and a few dozen flops. For a winding without that pole symmetry
//! (fractional slot) the model falls back to the brute-force quadrature, which is exact but slow.
//!
//! With stator slotting (`motor.slotting`, see `slot_permeance`) every mean is that of the slotted
//! fields λ_s·B, and the magnet means S_pm, P_pm turn with the rotor at the slot order: they are
//! tabulated beside the cross terms. [`UmpModel::forces_offset`] takes the stator's offset in any
//! direction (for the rotor-fixed eccentricity `dynamic_eccentricity_mm`). A smooth stator and a
//! vertical offset take the original path, bit for bit.

use std::f64::consts::PI;

use crate::model::gap_field::{GapField, MagneticForces};
use crate::model::maxwell_stress::MaxwellReference;
use crate::params::winding::Winding;
use crate::params::{MU0_H_PER_M, MotorParams};

/// Nodes of the cross-term table over one electrical period.
const TABLE_NODES: usize = 2048;
/// Largest |ε| used: the closed forms diverge at ε → 1 (the stator would touch well before).
const MAX_ABS_EPS: f64 = 0.99;

/// The UMP model of one motor, prepared once (a few milliseconds) and then evaluated cheaply.
#[derive(Debug, Clone)]
pub struct UmpModel {
    /// π L r/(2μ0) (m²/(H/m) = N/T²).
    force_scale: f64,
    /// π L r²/μ0 (N·m/T²).
    torque_scale: f64,
    /// δ_eff = g + h_m/μ_r (m).
    effective_gap_m: f64,
    /// p (-) as f64.
    pole_pairs: f64,
    /// ⟨S⟩ of the magnet field alone (T²).
    s_pm: f64,
    /// ⟨P⟩ of the magnet field alone (T²); zero for a slotless model, kept for clarity.
    p_pm: f64,
    /// Q_S, Q_P: armature × armature means per A² (T²/A²).
    q_s: [[f64; 3]; 3],
    q_p: [[f64; 3]; 3],
    /// Cross terms [g_S,a, g_S,b, g_S,c, g_P,a, g_P,b, g_P,c] (T²/A) at φ = 2π(j − 1)/N,
    /// j = 0 … N + 2 (one wrap-around node before and two after the period).
    table: Vec<[f64; 6]>,
    /// With stator slotting only: the magnet field's own means [⟨λ_s² S_pm⟩, ⟨λ_s² P_pm⟩] (T²),
    /// which then turn with the rotor (the slot order), at the nodes of `table`. `None` for a
    /// smooth stator, whose magnet means are the constants `s_pm`, `p_pm`.
    slot_pm_table: Option<Vec<[f64; 2]>>,
    /// Brute-force fallback for windings without pole symmetry.
    fallback: Option<Box<MaxwellReference>>,
}

impl UmpModel {
    /// Prepares the model from the motor's field model at mid-gap.
    pub fn new(motor: &MotorParams) -> Self {
        let reference = MaxwellReference::new(motor);
        let r = reference.radius_m;
        let l = reference.length_m;
        // The reference built the slot permeance already (`None` for a smooth stator).
        let slot = reference.slot.as_ref();
        // With slotting every mean is that of the slotted fields λ_s·B: ⟨λ_s B, λ_s B'⟩ = ⟨λ_s² B B'⟩.
        let phases = match slot {
            None => reference.phases.clone(),
            Some(slot) => reference.phases.each_ref().map(|f| slot.modulate(f)),
        };
        let (mut s_pm, mut p_pm) = reference.pm.bilinear_means(&reference.pm);
        let mut q_s = [[0.0; 3]; 3];
        let mut q_p = [[0.0; 3]; 3];
        for x in 0..3 {
            for y in 0..3 {
                let (s, p) = phases[x].bilinear_means(&phases[y]);
                q_s[x][y] = s;
                q_p[x][y] = p;
            }
        }
        let p = f64::from(motor.pole_pairs.max(1));
        let node_angle = |j: usize| 2.0 * PI * (j as f64 - 1.0) / TABLE_NODES as f64;
        let (table, slot_pm_table) = match slot {
            None => (
                (0..TABLE_NODES + 3).map(|j| cross_terms(&reference.pm.rotated(node_angle(j) / p), &phases)).collect(),
                None,
            ),
            Some(slot) => {
                let rows: Vec<([f64; 6], [f64; 2])> = (0..TABLE_NODES + 3)
                    .map(|j| {
                        let pm = slot.modulate(&reference.pm.rotated(node_angle(j) / p));
                        let (s, p) = pm.bilinear_means(&pm);
                        (cross_terms(&pm, &phases), [s, p])
                    })
                    .collect();
                // The magnet means over one electrical period (nodes 1 … N), for k_ump.
                let period = &rows[1..=TABLE_NODES];
                s_pm = period.iter().map(|(_, m)| m[0]).sum::<f64>() / TABLE_NODES as f64;
                p_pm = period.iter().map(|(_, m)| m[1]).sum::<f64>() / TABLE_NODES as f64;
                (rows.iter().map(|(g, _)| *g).collect(), Some(rows.iter().map(|(_, m)| *m).collect()))
            }
        };
        let symmetric = Winding::new(motor).has_pole_symmetry();
        Self {
            force_scale: PI * l * r / (2.0 * MU0_H_PER_M),
            torque_scale: PI * l * r * r / MU0_H_PER_M,
            effective_gap_m: reference.effective_gap_m,
            pole_pairs: p,
            s_pm,
            p_pm,
            q_s,
            q_p,
            table,
            slot_pm_table,
            fallback: if symmetric { None } else { Some(Box::new(reference)) },
        }
    }

    /// Force and torque on the stator. `eccentricity_m`: signed offset of the stator along +y (m);
    /// `rotor_angle_rad`: mechanical rotor angle θ_m in stator coordinates (the magnet d-axis
    /// sits at θ = θ_m; θ_e = p·θ_m + θ_off); `currents_a`: phase currents [i_a, i_b, i_c] (A).
    /// |ε| is clamped to 0.99.
    // Inlined into the solver's four RK4 stages, the quadrature fallback kept out of line: as a
    // call, each stage passed the currents and got the forces back through memory (1.3 % of
    // the instructions of the `coupled_run` bench case, counted with callgrind).
    #[inline(always)]
    pub fn forces(&self, eccentricity_m: f64, rotor_angle_rad: f64, currents_a: [f64; 3]) -> MagneticForces {
        let eps = (eccentricity_m / self.effective_gap_m).clamp(-MAX_ABS_EPS, MAX_ABS_EPS);
        if let Some(reference) = &self.fallback {
            return Self::fallback_forces(reference, eps * self.effective_gap_m, rotor_angle_rad, currents_a);
        }
        let (mean_s, mean_p) = self.mean_stress_t2(rotor_angle_rad, currents_a);
        let s2 = 1.0 - eps * eps;
        let c0 = 1.0 / (s2 * s2.sqrt());
        let c1 = 2.0 * eps * c0;
        MagneticForces {
            fx_n: -self.force_scale * c1 * mean_p,
            fy_n: self.force_scale * c1 * mean_s,
            torque_on_stator_nm: self.torque_scale * c0 * mean_p,
        }
    }

    /// Force and torque on the stator for an offset of the stator's axis from the rotor's in any
    /// direction, (`offset_x_m`, `offset_y_m`) (m), the other arguments as in [`forces`](Self::forces).
    /// The leading terms of `forces` rotated to the offset's direction: with E = e_x + i e_y,
    ///
    /// ```text
    /// F_x + i F_y = (π L r/(2μ0)) · 2 c_0/δ_eff · (⟨S⟩ + i⟨P⟩) · E,   T = (π L r²/μ0) c_0 ⟨P⟩
    /// ```
    ///
    /// (c_0 of |ε| = |E|/δ_eff); E = i e gives `forces`. |ε| is clamped to 0.99.
    #[inline(always)]
    pub fn forces_offset(
        &self,
        offset_x_m: f64,
        offset_y_m: f64,
        rotor_angle_rad: f64,
        currents_a: [f64; 3],
    ) -> MagneticForces {
        let delta = self.effective_gap_m;
        let e2 = offset_x_m * offset_x_m + offset_y_m * offset_y_m;
        let limit = MAX_ABS_EPS * delta;
        let scale = if e2 > limit * limit { limit / e2.sqrt() } else { 1.0 };
        let (ex, ey) = (offset_x_m * scale, offset_y_m * scale);
        if let Some(reference) = &self.fallback {
            return Self::fallback_offset_forces(reference, ex, ey, rotor_angle_rad, currents_a);
        }
        let (mean_s, mean_p) = self.mean_stress_t2(rotor_angle_rad, currents_a);
        let s2 = 1.0 - (ex * ex + ey * ey) / (delta * delta);
        let c0 = 1.0 / (s2 * s2.sqrt());
        let k = self.force_scale * 2.0 * c0 / delta;
        MagneticForces {
            fx_n: k * (ex * mean_s - ey * mean_p),
            fy_n: k * (ey * mean_s + ex * mean_p),
            torque_on_stator_nm: self.torque_scale * c0 * mean_p,
        }
    }

    /// The quadrature of the reference model for an offset in any direction.
    #[cold]
    #[inline(never)]
    fn fallback_offset_forces(
        reference: &MaxwellReference,
        offset_x_m: f64,
        offset_y_m: f64,
        rotor_angle_rad: f64,
        currents_a: [f64; 3],
    ) -> MagneticForces {
        reference.forces_offset(offset_x_m, offset_y_m, rotor_angle_rad, currents_a, reference.recommended_points())
    }

    /// The quadrature of the reference model, for windings without pole symmetry.
    #[cold]
    #[inline(never)]
    fn fallback_forces(
        reference: &MaxwellReference,
        eccentricity_m: f64,
        rotor_angle_rad: f64,
        currents_a: [f64; 3],
    ) -> MagneticForces {
        reference.forces(eccentricity_m, rotor_angle_rad, currents_a, reference.recommended_points())
    }

    /// Circle means (⟨S⟩, ⟨P⟩) = (⟨B_r² − B_θ²⟩, ⟨2 B_r B_θ⟩) (T²) of the concentric mid-gap field
    /// for rotor angle θ_m (rad) and phase currents (A).
    #[inline(always)]
    pub fn mean_stress_t2(&self, rotor_angle_rad: f64, currents_a: [f64; 3]) -> (f64, f64) {
        let [ia, ib, ic] = currents_a;
        let phi = self.pole_pairs * rotor_angle_rad;
        let g = self.cross_terms_at(phi);
        // A smooth stator's magnet means are constants; slotted, they turn with the rotor.
        let (s_pm, p_pm) = match &self.slot_pm_table {
            None => (self.s_pm, self.p_pm),
            Some(table) => self.slot_pm_at(table, phi),
        };
        let quad = |q: &[[f64; 3]; 3]| {
            q[0][0] * ia * ia
                + q[1][1] * ib * ib
                + q[2][2] * ic * ic
                + 2.0 * (q[0][1] * ia * ib + q[0][2] * ia * ic + q[1][2] * ib * ic)
        };
        let s = s_pm + g[0] * ia + g[1] * ib + g[2] * ic + quad(&self.q_s);
        let p = p_pm + g[3] * ia + g[4] * ib + g[5] * ic + quad(&self.q_p);
        (s, p)
    }

    /// Linear UMP stiffness k_ump = dF_y/de at e = 0 and zero current (N/m):
    /// k_ump = π L r Σ_n (B_rn² − B_θn²)/(2μ0 δ_eff) = (π L r/(2μ0))·2 S_pm/δ_eff.
    pub fn stiffness_n_per_m(&self) -> f64 {
        self.force_scale * 2.0 * self.s_pm / self.effective_gap_m
    }

    /// Whether the stator's slot openings are in the permeance (`motor.slotting`).
    pub fn is_slotted(&self) -> bool {
        self.slot_pm_table.is_some()
    }

    /// Whether `forces` uses the fast closed form (true) or the quadrature fallback (false).
    pub fn is_fast(&self) -> bool {
        self.fallback.is_none()
    }

    /// Cubic interpolation of the cross-term table at electrical position φ (rad).
    #[inline]
    fn cross_terms_at(&self, phi_rad: f64) -> [f64; 6] {
        let (j, w) = catmull_rom_weights(phi_rad);
        let rows = &self.table[j..j + 4];
        let mut out = [0.0; 6];
        for (wk, row) in w.iter().zip(rows) {
            for k in 0..6 {
                out[k] += wk * row[k];
            }
        }
        out
    }

    /// Cubic interpolation of the slotted magnet means at electrical position φ (rad).
    #[inline]
    fn slot_pm_at(&self, table: &[[f64; 2]], phi_rad: f64) -> (f64, f64) {
        let (j, w) = catmull_rom_weights(phi_rad);
        let rows = &table[j..j + 4];
        let mut out = (0.0, 0.0);
        for (wk, row) in w.iter().zip(rows) {
            out.0 += wk * row[0];
            out.1 += wk * row[1];
        }
        out
    }
}

/// First table row j and the Catmull–Rom weights of nodes j − 1 … j + 2 for electrical position
/// φ (rad), wrapped into one period (node j sits at table index j + 1).
#[inline(always)]
fn catmull_rom_weights(phi_rad: f64) -> (usize, [f64; 4]) {
    let nodes = TABLE_NODES as f64;
    let turns = phi_rad * (1.0 / (2.0 * PI));
    // Wrap with floor rather than fmod (rem_euclid), which is several times slower.
    let u = (turns - crate::numeric::floor_fast(turns)) * nodes;
    let j = (u as usize).min(TABLE_NODES - 1);
    let t = u - j as f64;
    let (t2, t3) = (t * t, t * t * t);
    let w = [
        0.5 * (-t + 2.0 * t2 - t3),
        0.5 * (2.0 - 5.0 * t2 + 3.0 * t3),
        0.5 * (t + 4.0 * t2 - 3.0 * t3),
        0.5 * (t3 - t2),
    ];
    (j, w)
}

/// Magnet × armature cross terms 2⟨·,·⟩ of the bilinear stress means for one rotor position:
/// [g_S,a, g_S,b, g_S,c, g_P,a, g_P,b, g_P,c] (T²/A).
fn cross_terms(pm: &GapField, phases: &[GapField; 3]) -> [f64; 6] {
    let mut g = [0.0; 6];
    for (x, phase) in phases.iter().enumerate() {
        let (s, p) = pm.bilinear_means(phase);
        g[x] = 2.0 * s;
        g[3 + x] = 2.0 * p;
    }
    g
}

/// Process-wide cache of prepared models, keyed by the motor parameters: building the
/// cross-term table takes a few milliseconds, a noticeable share of a 10 s run, and runs with
/// the same motor (every slider move on the dashboard) can share it.
pub fn shared_ump_model(motor: &MotorParams) -> std::sync::Arc<UmpModel> {
    use std::sync::{Arc, Mutex};
    const CAPACITY: usize = 8;
    static CACHE: Mutex<Vec<(MotorParams, Arc<UmpModel>)>> = Mutex::new(Vec::new());
    if let Ok(cache) = CACHE.lock()
        && let Some((_, model)) = cache.iter().find(|(m, _)| m == motor)
    {
        return Arc::clone(model);
    }
    let model = Arc::new(UmpModel::new(motor));
    if let Ok(mut cache) = CACHE.lock() {
        if cache.len() == CAPACITY {
            cache.remove(0);
        }
        cache.push((motor.clone(), Arc::clone(&model)));
    }
    model
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_interpolation_matches_the_exact_cross_terms() {
        let motor = MotorParams::default();
        let model = UmpModel::new(&motor);
        let reference = MaxwellReference::new(&motor);
        let scale = model.s_pm;
        let mut worst: f64 = 0.0;
        for i in 0..97 {
            let theta_m = -3.0 + 0.0731 * f64::from(i);
            let exact = cross_terms(&reference.pm.rotated(theta_m), &reference.phases);
            let fast = model.cross_terms_at(f64::from(motor.pole_pairs) * theta_m);
            for k in 0..6 {
                worst = worst.max((exact[k] - fast[k]).abs() / scale);
            }
        }
        // Per ampere relative to S_pm; at 50 A this is still far below the force tolerance.
        println!("worst interpolation error {worst:e} per A");
        assert!(worst < 2e-7, "worst interpolation error {worst:e} per A");
    }

    #[test]
    fn model_is_send_and_sync() {
        fn check<T: Send + Sync>() {}
        check::<UmpModel>();
    }
}
