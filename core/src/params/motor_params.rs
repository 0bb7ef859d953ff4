use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// How the inverter's phase voltages are modelled (spec §1.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum InverterModel {
    /// All three phases integrated; the phase just switched off free-wheels through its
    /// diode until its current reaches zero (commutation ripple at 6·f_e is reproduced).
    #[schemars(title = "Three phases with free-wheeling")]
    ThreePhase,
    /// Two-phase equivalent of the conducting pair; ignores commutation transients.
    #[schemars(title = "Two-phase equivalent")]
    TwoPhase,
}

/// How the air-gap permeance treats the stator surface (`core/src/model/slot_permeance.rs`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Slotting {
    /// Smooth stator surface: no slot openings in the permeance (run-spec versions 1–3).
    #[schemars(title = "Smooth stator")]
    Smooth,
    /// Q slot openings of width `slot_opening_m` in the relative permeance (Zhu & Howe 1993,
    /// mean 1/Carter's coefficient): the UMP and torque gain the slot orders.
    #[schemars(title = "Slot openings")]
    SlotOpenings,
}

/// Outer-rotor PMBLDC hub motor (spec Table 2). Geometry radii increase outwards:
/// stator iron to `stator_outer_radius_m`, air gap, magnets, rotor yoke.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct MotorParams {
    /// DC-link voltage U_dc (V).
    #[schemars(range(min = 5.0, max = 1000.0), extend("x-unit" = "V", "x-label" = "DC-link voltage U_dc"))]
    pub dc_link_voltage_v: f64,
    /// Pole pairs p (-).
    #[schemars(range(min = 2, max = 32), extend("x-unit" = "", "x-label" = "Pole pairs p"))]
    pub pole_pairs: u32,
    /// Stator slots Q_s (-).
    #[schemars(range(min = 3, max = 240), extend("x-unit" = "", "x-label" = "Stator slots Q_s"))]
    pub slots: u32,
    /// Turns per coil N_c (-).
    #[schemars(range(min = 1, max = 1000), extend("x-unit" = "", "x-label" = "Turns per coil N_c"))]
    pub turns_per_coil: u32,
    /// Parallel branches a (-).
    #[schemars(range(min = 1, max = 32), extend("x-unit" = "", "x-label" = "Parallel branches a"))]
    pub parallel_branches: u32,
    /// Coil pitch y in slots (-).
    #[schemars(range(min = 1, max = 60), extend("x-unit" = "", "x-label" = "Coil pitch y (slots)"))]
    pub coil_pitch_slots: u32,
    /// Stator outer radius R_s (m).
    #[schemars(range(min = 0.02, max = 1.0), extend("x-unit" = "m", "x-label" = "Stator outer radius R_s"))]
    pub stator_outer_radius_m: f64,
    /// Mechanical air gap g = R_m − R_s (m).
    #[schemars(range(min = 2.0e-4, max = 0.02), extend("x-unit" = "m", "x-label" = "Air gap g"))]
    pub air_gap_m: f64,
    /// Radial magnet thickness h_m = R_r − R_m (m).
    #[schemars(range(min = 5.0e-4, max = 0.05), extend("x-unit" = "m", "x-label" = "Magnet thickness h_m"))]
    pub magnet_thickness_m: f64,
    /// Axial stack length L (m).
    #[schemars(range(min = 0.005, max = 0.5), extend("x-unit" = "m", "x-label" = "Stack length L"))]
    pub stack_length_m: f64,
    /// Magnet remanence B_r (T).
    #[schemars(range(min = 0.1, max = 1.6), extend("x-unit" = "T", "x-label" = "Remanence B_r"))]
    pub remanence_t: f64,
    /// Relative recoil permeability μ_r of the magnets (-).
    #[schemars(range(min = 1.0, max = 1.5), extend("x-unit" = "", "x-label" = "Recoil permeability μ_r"))]
    pub recoil_permeability: f64,
    /// Pole-arc to pole-pitch ratio α_p (-).
    #[schemars(range(min = 0.3, max = 1.0), extend("x-unit" = "", "x-label" = "Pole-arc ratio α_p"))]
    pub pole_arc_ratio: f64,
    /// Slot opening width b₀ (m).
    #[schemars(range(min = 0.0, max = 0.02), extend("x-unit" = "m", "x-label" = "Slot opening b₀"))]
    pub slot_opening_m: f64,
    /// Stator slotting in the air-gap permeance: smooth, or the slot openings (b₀ = slot_opening_m)
    /// modulating the field, which puts the slot orders into the UMP and the torque.
    #[schemars(extend("x-label" = "Stator slotting"))]
    pub slotting: Slotting,
    /// Highest odd harmonic order n of the magnet field kept (-).
    #[schemars(range(min = 1, max = 201), extend("x-unit" = "", "x-label" = "Highest odd field harmonic n"))]
    pub field_harmonics: u32,
    /// Phase resistance R (Ω).
    #[schemars(range(min = 1.0e-4, max = 10.0), extend("x-unit" = "Ω", "x-label" = "Phase resistance R"))]
    pub phase_resistance_ohm: f64,
    /// Effective phase inductance L₁ = L − M (H).
    #[schemars(range(min = 1.0e-6, max = 0.1), extend("x-unit" = "H", "x-label" = "Phase inductance L − M"))]
    pub inductance_h: f64,
    /// Phase EMF constant k_e on the flat top (V·s/rad per mechanical rad/s).
    #[schemars(range(min = 0.01, max = 10.0), extend("x-unit" = "V·s/rad", "x-label" = "EMF constant k_e"))]
    pub emf_constant_v_s_per_rad: f64,
    /// Inertia of rotor, rim and tyre J (kg·m²).
    #[schemars(range(min = 0.01, max = 50.0), extend("x-unit" = "kg·m²", "x-label" = "Inertia J"))]
    pub inertia_kg_m2: f64,
    /// Viscous friction B (N·m·s/rad).
    #[schemars(range(min = 0.0, max = 10.0), extend("x-unit" = "N·m·s/rad", "x-label" = "Viscous friction B"))]
    pub friction_n_m_s_per_rad: f64,
    /// Speed-loop proportional gain K_p (V·s/rad).
    #[schemars(range(min = 0.0, max = 1000.0), extend("x-unit" = "V·s/rad", "x-label" = "Speed-loop K_p"))]
    pub speed_kp_v_s_per_rad: f64,
    /// Speed-loop integral gain K_i (V/rad).
    #[schemars(range(min = 0.0, max = 1.0e4), extend("x-unit" = "V/rad", "x-label" = "Speed-loop K_i"))]
    pub speed_ki_v_per_rad: f64,
    /// Commutation offset θ_off = θ_e − p·θ_m (degrees electrical).
    #[schemars(range(min = -360.0, max = 360.0), extend("x-unit" = "deg", "x-label" = "Commutation offset θ_off"))]
    pub commutation_offset_deg: f64,
    /// Inverter model.
    #[schemars(extend("x-label" = "Inverter model"))]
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
            slotting: Slotting::Smooth,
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
