//! Force and torque on the stator from the Maxwell stress tensor on a circle in the air gap.
//!
//! For a circle of radius r enclosing the stator (axial length L), with radial and tangential
//! flux densities B_r, B_θ on it (Hague 1929; Binns, Lawrenson & Trowbridge 1992):
//!
//! ```text
//! F_x = (L r/(2μ0)) ∮ [(B_r² − B_θ²) cos θ − 2 B_r B_θ sin θ] dθ
//! F_y = (L r/(2μ0)) ∮ [(B_r² − B_θ²) sin θ + 2 B_r B_θ cos θ] dθ
//! T   = (L r²/μ0)   ∮ B_r B_θ dθ          (torque on the stator, = −T_e)
//! ```
//!
//! This file holds the brute-force reference: the eccentric field B = B_conc·λ is sampled on a
//! uniform grid and the integrals are summed by the trapezoid rule, which is spectrally
//! accurate for periodic integrands. The fast model in `ump_model` is checked against it.

use std::f64::consts::PI;

use crate::model::armature_field::phase_gap_fields;
use crate::model::gap_field::{GapField, MagneticForces};
use crate::model::permeance::{linear_relative_permeance, relative_permeance};
use crate::model::pm_field::pm_gap_field;
use crate::model::slot_permeance::SlotPermeance;
use crate::params::winding::Winding;
use crate::params::{MU0_H_PER_M, MotorParams, Slotting};

/// Maxwell-stress force and torque on the stator from samples of the (eccentric) field at
/// θ_i = 2π i/n on a circle of radius `radius_m`, stack length `length_m` (trapezoid rule).
pub fn maxwell_stress_forces(br_t: &[f64], bt_t: &[f64], radius_m: f64, length_m: f64) -> MagneticForces {
    let n = br_t.len();
    assert_eq!(n, bt_t.len(), "B_r and B_θ need the same grid");
    let (mut ix, mut iy, mut it) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let (s, c) = (2.0 * PI * i as f64 / n as f64).sin_cos();
        let (r, t) = (br_t[i], bt_t[i]);
        let sr = r * r - t * t;
        let pr = 2.0 * r * t;
        ix += sr * c - pr * s;
        iy += sr * s + pr * c;
        it += r * t;
    }
    let dtheta = 2.0 * PI / n as f64;
    let kf = length_m * radius_m / (2.0 * MU0_H_PER_M) * dtheta;
    MagneticForces {
        fx_n: kf * ix,
        fy_n: kf * iy,
        torque_on_stator_nm: length_m * radius_m * radius_m / MU0_H_PER_M * it * dtheta,
    }
}

/// Which relative permeance multiplies the concentric field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PermeanceForm {
    /// λ = 1/(1 − ε sin θ).
    Exact,
    /// λ = 1 + ε sin θ.
    Linear,
}

/// Forces on the stator of a concentric field `field` (on radius `radius_m`) scaled by the
/// relative permeance of eccentricity ε (stator displaced along +y), by quadrature on `n` points.
pub fn eccentric_field_forces(
    field: &GapField,
    eps: f64,
    form: PermeanceForm,
    radius_m: f64,
    length_m: f64,
    n: usize,
) -> MagneticForces {
    let permeance = |th: f64| match form {
        PermeanceForm::Exact => relative_permeance(eps, th),
        PermeanceForm::Linear => linear_relative_permeance(eps, th),
    };
    permeance_scaled_forces(field, permeance, radius_m, length_m, n)
}

/// Forces on the stator of a concentric field `field` (on radius `radius_m`) scaled by the exact
/// relative permeance of an offset (ε_x, ε_y) = (e_x, e_y)/δ_eff of the stator in any direction,
/// λ = 1/(1 − ε_x cos θ − ε_y sin θ), and, with `slot`, by the slot permeance λ_s(θ) as well;
/// quadrature on `n` points.
pub fn offset_field_forces(
    field: &GapField,
    eps_x: f64,
    eps_y: f64,
    slot: Option<&SlotPermeance>,
    radius_m: f64,
    length_m: f64,
    n: usize,
) -> MagneticForces {
    let permeance = |th: f64| {
        let (s, c) = th.sin_cos();
        1.0 / (1.0 - eps_x * c - eps_y * s) * slot.map_or(1.0, |l| l.value(th))
    };
    permeance_scaled_forces(field, permeance, radius_m, length_m, n)
}

/// The Maxwell-stress forces of `field` times the relative permeance λ(θ) `permeance`, by
/// quadrature on `n` points θ_i = 2πi/n: B_r and B_θ are both scaled by λ (the field of the
/// concentric machine under the eccentric or slotted gap's permeance).
fn permeance_scaled_forces(
    field: &GapField,
    permeance: impl Fn(f64) -> f64,
    radius_m: f64,
    length_m: f64,
    n: usize,
) -> MagneticForces {
    let (mut br, mut bt) = field.sample(n);
    for i in 0..n {
        let lam = permeance(2.0 * PI * i as f64 / n as f64);
        br[i] *= lam;
        bt[i] *= lam;
    }
    maxwell_stress_forces(&br, &bt, radius_m, length_m)
}

/// The motor's concentric mid-gap field parts, prepared once for repeated quadratures.
#[derive(Debug, Clone)]
pub struct MaxwellReference {
    /// Magnet field with the rotor d-axis at θ = 0 (T).
    pub pm: GapField,
    /// Armature field of phases a, b, c per ampere (T/A).
    pub phases: [GapField; 3],
    /// Integration radius, mid-gap r = R_s + g/2 (m).
    pub radius_m: f64,
    /// Stack length L (m).
    pub length_m: f64,
    /// Effective gap δ_eff (m), to turn e into ε.
    pub effective_gap_m: f64,
    /// The slot permeance, with `motor.slotting = slot-openings`.
    pub slot: Option<SlotPermeance>,
}

impl MaxwellReference {
    /// Builds the magnet and armature fields of `motor` at mid-gap.
    pub fn new(motor: &MotorParams) -> Self {
        let r = motor.mid_gap_radius_m();
        let winding = Winding::new(motor);
        Self {
            pm: pm_gap_field(motor, r),
            phases: phase_gap_fields(motor, &winding, r),
            radius_m: r,
            length_m: motor.stack_length_m,
            effective_gap_m: motor.effective_gap_m(),
            slot: match motor.slotting {
                Slotting::Smooth => None,
                Slotting::SlotOpenings => Some(SlotPermeance::new(motor)),
            },
        }
    }

    /// Smallest grid that keeps 8 points per period of the highest order of B² (-), B the
    /// slotted field when the motor has slotting.
    pub fn recommended_points(&self) -> usize {
        let k = self.phases.iter().map(GapField::max_order).chain([self.pm.max_order()]).max().unwrap_or(1);
        // The slot permeance's highest order M·Q adds to every order of the field.
        let k = k + self.slot.as_ref().map_or(0, SlotPermeance::highest_order);
        (16 * k as usize).next_power_of_two().max(2048)
    }

    /// Concentric field for rotor angle θ_m (rad) and phase currents (A).
    pub fn concentric_field(&self, rotor_angle_rad: f64, currents_a: [f64; 3]) -> GapField {
        let mut f = self.pm.rotated(rotor_angle_rad);
        for (x, phase) in self.phases.iter().enumerate() {
            if currents_a[x] != 0.0 {
                f = f.plus_scaled(phase, currents_a[x]);
            }
        }
        f
    }

    /// Force on the stator by quadrature on `n` points with the exact permeance.
    /// Arguments as in `UmpModel::forces`.
    pub fn forces(&self, eccentricity_m: f64, rotor_angle_rad: f64, currents_a: [f64; 3], n: usize) -> MagneticForces {
        // ε = e/δ_eff, as in `permeance::effective_eccentricity`.
        if self.slot.is_some() {
            return self.forces_offset(0.0, eccentricity_m, rotor_angle_rad, currents_a, n);
        }
        let eps = eccentricity_m / self.effective_gap_m;
        let field = self.concentric_field(rotor_angle_rad, currents_a);
        eccentric_field_forces(&field, eps, PermeanceForm::Exact, self.radius_m, self.length_m, n)
    }

    /// Force on the stator by quadrature on `n` points for a stator offset (`offset_x_m`,
    /// `offset_y_m`) (m) in any direction, with the exact permeance (and the slot permeance, if
    /// the motor has slotting). Other arguments as in `UmpModel::forces`.
    pub fn forces_offset(
        &self,
        offset_x_m: f64,
        offset_y_m: f64,
        rotor_angle_rad: f64,
        currents_a: [f64; 3],
        n: usize,
    ) -> MagneticForces {
        let (ex, ey) = (offset_x_m / self.effective_gap_m, offset_y_m / self.effective_gap_m);
        let field = self.concentric_field(rotor_angle_rad, currents_a);
        offset_field_forces(&field, ex, ey, self.slot.as_ref(), self.radius_m, self.length_m, n)
    }
}

/// One-shot reference: forces of the default-built fields of `motor` by quadrature on `n` points.
pub fn reference_forces(
    motor: &MotorParams,
    eccentricity_m: f64,
    rotor_angle_rad: f64,
    currents_a: [f64; 3],
    n: usize,
) -> MagneticForces {
    MaxwellReference::new(motor).forces(eccentricity_m, rotor_angle_rad, currents_a, n)
}
