use serde::{Deserialize, Serialize};

/// How the inverter's phase voltages are modelled (spec §1.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InverterModel {
    /// All three phases integrated; the phase just switched off free-wheels through its
    /// diode until its current reaches zero (commutation ripple at 6·f_e is reproduced).
    ThreePhase,
    /// Two-phase equivalent of the conducting pair; ignores commutation transients.
    TwoPhase,
}

/// Outer-rotor PMBLDC hub motor (spec Table 2). Geometry radii increase outwards:
/// stator iron to `stator_outer_radius_m`, air gap, magnets, rotor yoke.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MotorParams {
    /// DC-link voltage U_dc (V).
    pub dc_link_voltage_v: f64,
    /// Pole pairs p (-).
    pub pole_pairs: u32,
    /// Stator slots Q_s (-).
    pub slots: u32,
    /// Turns per coil N_c (-).
    pub turns_per_coil: u32,
    /// Parallel branches a (-).
    pub parallel_branches: u32,
    /// Coil pitch y in slots (-).
    pub coil_pitch_slots: u32,
    /// Stator outer radius R_s (m).
    pub stator_outer_radius_m: f64,
    /// Mechanical air gap g = R_m − R_s (m).
    pub air_gap_m: f64,
    /// Radial magnet thickness h_m = R_r − R_m (m).
    pub magnet_thickness_m: f64,
    /// Axial stack length L (m).
    pub stack_length_m: f64,
    /// Magnet remanence B_r (T).
    pub remanence_t: f64,
    /// Relative recoil permeability μ_r of the magnets (-).
    pub recoil_permeability: f64,
    /// Pole-arc to pole-pitch ratio α_p (-).
    pub pole_arc_ratio: f64,
    /// Slot opening width b₀ (m).
    pub slot_opening_m: f64,
    /// Highest odd harmonic order n of the magnet field kept (-).
    pub field_harmonics: u32,
    /// Phase resistance R (Ω).
    pub phase_resistance_ohm: f64,
    /// Effective phase inductance L₁ = L − M (H).
    pub inductance_h: f64,
    /// Phase EMF constant k_e on the flat top (V·s/rad per mechanical rad/s).
    pub emf_constant_v_s_per_rad: f64,
    /// Inertia of rotor, rim and tyre J (kg·m²).
    pub inertia_kg_m2: f64,
    /// Viscous friction B (N·m·s/rad).
    pub friction_n_m_s_per_rad: f64,
    /// Speed-loop proportional gain K_p (V·s/rad).
    pub speed_kp_v_s_per_rad: f64,
    /// Speed-loop integral gain K_i (V/rad).
    pub speed_ki_v_per_rad: f64,
    /// Commutation offset θ_off = θ_e − p·θ_m (degrees electrical).
    pub commutation_offset_deg: f64,
    /// Inverter model.
    pub inverter: InverterModel,
}

impl Default for MotorParams {
    fn default() -> Self {
        Self {
            dc_link_voltage_v: 72.0,
            pole_pairs: 4,
            slots: 24,
            turns_per_coil: 8,
            parallel_branches: 1,
            coil_pitch_slots: 3,
            stator_outer_radius_m: 0.115,
            air_gap_m: 0.002,
            magnet_thickness_m: 0.004,
            stack_length_m: 0.030,
            remanence_t: 1.05,
            recoil_permeability: 1.05,
            pole_arc_ratio: 0.8,
            slot_opening_m: 0.003,
            field_harmonics: 41,
            phase_resistance_ohm: 0.03,
            inductance_h: 0.55e-3,
            emf_constant_v_s_per_rad: 0.313,
            inertia_kg_m2: 0.6,
            friction_n_m_s_per_rad: 0.01,
            speed_kp_v_s_per_rad: 4.0,
            speed_ki_v_per_rad: 400.0,
            commutation_offset_deg: 90.0,
            inverter: InverterModel::ThreePhase,
        }
    }
}

impl MotorParams {
    /// Magnet inner radius R_m = R_s + g (m).
    pub fn magnet_inner_radius_m(&self) -> f64 {
        self.stator_outer_radius_m + self.air_gap_m
    }
    /// Rotor-yoke inner radius R_r = R_m + h_m (m).
    pub fn rotor_yoke_radius_m(&self) -> f64 {
        self.magnet_inner_radius_m() + self.magnet_thickness_m
    }
    /// Radius where the field and the Maxwell stress are evaluated, mid-gap (m).
    pub fn mid_gap_radius_m(&self) -> f64 {
        self.stator_outer_radius_m + 0.5 * self.air_gap_m
    }
    /// Effective magnetic gap δ_eff = g + h_m/μ_r (m), the denominator of ε.
    pub fn effective_gap_m(&self) -> f64 {
        self.air_gap_m + self.magnet_thickness_m / self.recoil_permeability
    }
}
