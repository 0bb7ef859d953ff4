//! Coil table of a double-layer stator winding, built from the star of slots: the layout the
//! motor parameters define (in `params`, below the field models that read it).
//!
//! Slot `k` (k = 0 … Q_s − 1) is centred at the mechanical angle k·α, α = 2π/Q_s, measured
//! counter-clockwise from the +x axis. Coil `j` has its go-side in slot j and its return side in
//! slot j + y, so its magnetic axis sits at θ_j = (j + y/2)·α. The electrical angle of that axis,
//! p·θ_j, decides the phase: the six 60° phase belts are centred at 90° (+a), 150° (−c),
//! 210° (+b), 270° (−a), 330° (+c) and 30° (−b) electrical, which puts the MMF axis of phase a at
//! 90° el. For 24 slots, 8 poles and y = 3 this reproduces the usual q = 1 full-pitch table
//! (phase a: +1 coils at 22.5°, 112.5°, 202.5°, 292.5°; −1 coils at 67.5°, 157.5°, 247.5°, 337.5°).

use std::f64::consts::PI;

use num_complex::Complex64;

use crate::params::MotorParams;

/// Index of phase a, b, c in `[a, b, c]` arrays.
pub const PHASES: [usize; 3] = [0, 1, 2];

/// One coil of the double-layer winding.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coil {
    /// Slot holding the go-side (-).
    pub go_slot: u32,
    /// Mechanical angle θ_j of the coil's magnetic axis in stator coordinates (rad).
    pub axis_rad: f64,
    /// Direction s_j = ±1: +1 means a positive phase current drives flux outwards (+r) on the axis.
    pub sign: f64,
    /// Phase the coil belongs to: 0 = a, 1 = b, 2 = c.
    pub phase: usize,
}

/// The winding: its coils and the data the field and flux-linkage models need.
#[derive(Debug, Clone, PartialEq)]
pub struct Winding {
    /// All Q_s coils of the double layer.
    pub coils: Vec<Coil>,
    /// Pole pairs p (-).
    pub pole_pairs: u32,
    /// Turns per coil N_c (-).
    pub turns_per_coil: f64,
    /// Parallel branches a (-).
    pub parallel_branches: f64,
    /// Coil span y·α (mechanical rad).
    pub coil_span_rad: f64,
    /// Slot opening b₀/R_s as an angle (mechanical rad).
    pub slot_opening_rad: f64,
}

impl Winding {
    /// Builds the coil table for `motor` (slots, pole pairs, pitch, turns, branches, slot opening).
    pub fn new(motor: &MotorParams) -> Self {
        let slots = motor.slots.max(1);
        let p = motor.pole_pairs.max(1);
        let slot_pitch = 2.0 * PI / f64::from(slots);
        let y = f64::from(motor.coil_pitch_slots);
        let coils = (0..slots)
            .map(|j| {
                let axis_rad = ((f64::from(j) + 0.5 * y) * slot_pitch).rem_euclid(2.0 * PI);
                let (phase, sign) = belt_of(f64::from(p) * axis_rad);
                Coil { go_slot: j, axis_rad, sign, phase }
            })
            .collect();
        Self {
            coils,
            pole_pairs: p,
            turns_per_coil: f64::from(motor.turns_per_coil),
            parallel_branches: f64::from(motor.parallel_branches.max(1)),
            coil_span_rad: y * slot_pitch,
            slot_opening_rad: motor.slot_opening_m / motor.stator_outer_radius_m,
        }
    }

    /// Coils of one phase (0 = a, 1 = b, 2 = c).
    pub fn coils_of(&self, phase: usize) -> impl Iterator<Item = &Coil> + '_ {
        self.coils.iter().filter(move |c| c.phase == phase)
    }

    /// Series turns per phase N_w = (coils per phase)·N_c/a (-).
    pub fn series_turns_per_phase(&self, phase: usize) -> f64 {
        self.coils_of(phase).count() as f64 * self.turns_per_coil / self.parallel_branches
    }

    /// Phase distribution sum Σ_j s_j e^{i k θ_j} over the coils of `phase` at mechanical order k.
    /// Its real and imaginary parts are C_k = Σ s_j cos kθ_j and D_k = Σ s_j sin kθ_j.
    pub fn phase_sum(&self, phase: usize, order: u32) -> Complex64 {
        let k = f64::from(order);
        self.coils_of(phase).map(|c| c.sign * Complex64::from_polar(1.0, k * c.axis_rad)).sum()
    }

    /// Coil pitch factor sin(k y α/2) at mechanical order k (-).
    pub fn pitch_factor(&self, order: u32) -> f64 {
        (f64::from(order) * 0.5 * self.coil_span_rad).sin()
    }

    /// Slot-opening factor K_so,k = sin(k b₀/(2R_s))/(k b₀/(2R_s)): conductors spread evenly over
    /// the slot opening instead of sitting on a line (-).
    pub fn slot_opening_factor(&self, order: u32) -> f64 {
        let x = 0.5 * f64::from(order) * self.slot_opening_rad;
        if x.abs() < 1e-8 { 1.0 } else { x.sin() / x }
    }

    /// Electrical angle of phase a's MMF axis, arg Σ_j s_j e^{i p θ_j} (rad, in (−π, π]).
    pub fn phase_a_axis_electrical_rad(&self) -> f64 {
        self.phase_sum(0, self.pole_pairs).arg()
    }

    /// Whether every harmonic of the winding's MMF is an odd multiple of p, i.e. the coil
    /// table repeats every pole pair and reverses every pole. Integral-slot windings do;
    /// fractional-slot ones generally do not.
    pub fn has_pole_symmetry(&self) -> bool {
        let p = self.pole_pairs;
        let tol = 1e-9 * self.coils.len() as f64;
        let max_order = 4 * p * (self.coils.len() as u32).max(1);
        (1..=max_order)
            .filter(|k| !k.is_multiple_of(p) || (k / p).is_multiple_of(2))
            .all(|k| PHASES.iter().all(|&x| self.phase_sum(x, k).norm() * self.pitch_factor(k).abs() < tol))
    }
}

/// Phase and sign of the belt that contains the electrical angle `angle_el_rad`.
/// Belt centres: +a 90°, −c 150°, +b 210°, −a 270°, +c 330°, −b 30°.
fn belt_of(angle_el_rad: f64) -> (usize, f64) {
    // Sector m = 0…5 spans [60°·m, 60°·m + 60°); a tiny bias makes phasors that lie exactly on
    // a belt boundary fall into the later belt, deterministically.
    let wrapped = (angle_el_rad + 1e-9).rem_euclid(2.0 * PI);
    let m = ((wrapped / (PI / 3.0)).floor() as usize) % 6;
    // Sector m is centred at 30° + 60°·m.
    const TABLE: [(usize, f64); 6] = [(1, -1.0), (0, 1.0), (2, -1.0), (1, 1.0), (0, -1.0), (2, 1.0)];
    TABLE[m]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_table_matches_the_q1_full_pitch_layout() {
        let w = Winding::new(&MotorParams::default());
        assert_eq!(w.coils.len(), 24);
        let deg = |phase: usize, sign: f64| -> Vec<f64> {
            let mut v: Vec<f64> = w
                .coils_of(phase)
                .filter(|c| c.sign == sign)
                .map(|c| (c.axis_rad.to_degrees() * 10.0).round() / 10.0)
                .collect();
            v.sort_by(f64::total_cmp);
            v
        };
        assert_eq!(deg(0, 1.0), vec![22.5, 112.5, 202.5, 292.5]);
        assert_eq!(deg(0, -1.0), vec![67.5, 157.5, 247.5, 337.5]);
        assert_eq!(deg(1, 1.0), vec![52.5, 142.5, 232.5, 322.5]);
        assert_eq!(deg(1, -1.0), vec![7.5, 97.5, 187.5, 277.5]);
        assert_eq!(deg(2, 1.0), vec![82.5, 172.5, 262.5, 352.5]);
        assert_eq!(deg(2, -1.0), vec![37.5, 127.5, 217.5, 307.5]);
        assert!((w.series_turns_per_phase(0) - 64.0).abs() < 1e-12);
        assert!((w.phase_a_axis_electrical_rad().to_degrees() - 90.0).abs() < 1e-9);
        assert!(w.has_pole_symmetry());
    }

    #[test]
    fn phase_axes_are_120_degrees_apart() {
        let w = Winding::new(&MotorParams::default());
        let ax = |x| w.phase_sum(x, w.pole_pairs).arg().to_degrees().rem_euclid(360.0);
        assert!((ax(1) - 210.0).abs() < 1e-9);
        assert!((ax(2) - 330.0).abs() < 1e-9);
    }

    #[test]
    fn fractional_slot_winding_lacks_pole_symmetry() {
        let motor = MotorParams { slots: 12, pole_pairs: 5, coil_pitch_slots: 1, ..MotorParams::default() };
        assert!(!Winding::new(&motor).has_pole_symmetry());
    }
}
