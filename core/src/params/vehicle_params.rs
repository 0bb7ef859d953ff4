use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// How the brush tyre's half contact length a follows the vertical tyre load.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum ContactLength {
    /// a is `contact_half_length_m` whatever the load (run-spec versions 1–3).
    #[schemars(title = "Fixed contact length")]
    Fixed,
    /// a = a₀ √(F_z / F_z0) with a₀ = `contact_half_length_m` at the static load F_z0, so the
    /// slip stiffness 2 k_x a² grows in proportion to F_z (Pacejka, Tyre and Vehicle Dynamics §3.2).
    #[schemars(title = "Load-dependent contact length")]
    LoadDependent,
}

/// How the tyre's tread turns against the rim.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum TyreModel {
    /// The tread turns with the rim: the brush model's slip is taken at the wheel speed
    /// (run-spec versions 1–3).
    #[schemars(title = "Brush tyre")]
    Brush,
    /// Rigid ring (Zegelaar 1998, Maurice 2000, Pacejka §9): the tread ring has its own rotation,
    /// tied to the rim by a torsional spring and damper; the slip is taken at the ring's speed.
    #[schemars(title = "Rigid ring")]
    RigidRing,
}

/// Quarter car, air spring and tyre (spec Table 3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct VehicleParams {
    /// Sprung mass m_s (kg).
    #[schemars(range(min = 50.0, max = 2000.0), extend("x-unit" = "kg", "x-label" = "Sprung mass m_s"))]
    pub sprung_mass_kg: f64,
    /// Stator + axle mass m_st (kg).
    #[schemars(range(min = 1.0, max = 500.0), extend("x-unit" = "kg", "x-label" = "Stator + axle mass m_st"))]
    pub stator_mass_kg: f64,
    /// Rotor + rim + tyre mass m_r (kg).
    #[schemars(range(min = 1.0, max = 500.0), extend("x-unit" = "kg", "x-label" = "Rotor + wheel mass m_r"))]
    pub rotor_mass_kg: f64,
    /// Bearing stiffness between stator and rotor k_b (N/m).
    #[schemars(range(min = 1.0e4, max = 1.0e10), extend("x-unit" = "N/m", "x-label" = "Bearing stiffness k_b"))]
    pub bearing_stiffness_n_per_m: f64,
    /// Tyre vertical stiffness k_t (N/m).
    #[schemars(range(min = 1.0e4, max = 1.0e7), extend("x-unit" = "N/m", "x-label" = "Tyre stiffness k_t"))]
    pub tire_stiffness_n_per_m: f64,
    /// Tyre vertical damping c_t (N·s/m); the paper lists none, default 0.
    #[schemars(range(min = 0.0, max = 1.0e4), extend("x-unit" = "N·s/m", "x-label" = "Tyre damping c_t"))]
    pub tire_damping_ns_per_m: f64,
    /// Air-spring effective area at design height A₀ (m²).
    #[schemars(range(min = 1.0e-3, max = 0.2), extend("x-unit" = "m²", "x-label" = "Air-spring effective area A₀"))]
    pub air_spring_area_m2: f64,
    /// Air-spring volume at design height V₀ (m³).
    #[schemars(range(min = 1.0e-4, max = 0.1), extend("x-unit" = "m³", "x-label" = "Air-spring volume V₀"))]
    pub air_spring_volume_m3: f64,
    /// Active-volume conversion rate β = −dV/dx (m²).
    #[schemars(range(min = 0.0, max = 0.2), extend("x-unit" = "m²", "x-label" = "Active-volume rate β"))]
    pub air_spring_volume_rate_m2: f64,
    /// Active-area conversion rate α = dA_e/dx (m).
    #[schemars(range(min = -0.2, max = 0.2), extend("x-unit" = "m", "x-label" = "Active-area rate α"))]
    pub air_spring_area_rate_m: f64,
    /// Atmospheric pressure P_a (Pa).
    #[schemars(range(min = 5.0e4, max = 1.2e5), extend("x-unit" = "Pa", "x-label" = "Atmospheric pressure P_a"))]
    pub atmospheric_pressure_pa: f64,
    /// Polytropic exponent κ (-).
    #[schemars(range(min = 1.0, max = 1.67), extend("x-unit" = "", "x-label" = "Polytropic exponent κ"))]
    pub polytropic_exponent: f64,
    /// Tyre rolling radius r (m).
    #[schemars(range(min = 0.1, max = 1.0), extend("x-unit" = "m", "x-label" = "Rolling radius r"))]
    pub rolling_radius_m: f64,
    /// Rolling-resistance coefficient f (-).
    #[schemars(range(min = 0.0, max = 0.1), extend("x-unit" = "", "x-label" = "Rolling-resistance coefficient f"))]
    pub rolling_resistance_coeff: f64,
    /// Tyre–road friction coefficient μ (-).
    #[schemars(range(min = 0.05, max = 2.0), extend("x-unit" = "", "x-label" = "Friction coefficient μ"))]
    pub friction_coeff: f64,
    /// Brush tread stiffness per unit contact length k_x (N/m²).
    #[schemars(range(min = 1.0e5, max = 1.0e9), extend("x-unit" = "N/m²", "x-label" = "Tread stiffness k_x"))]
    pub tread_stiffness_n_per_m2: f64,
    /// Half contact length a (m); with a load-dependent contact length, its value a₀ at the static load.
    #[schemars(range(min = 0.005, max = 0.3), extend("x-unit" = "m", "x-label" = "Half contact length a"))]
    pub contact_half_length_m: f64,
    /// Contact length: fixed, or growing with the vertical tyre load as a = a₀ √(F_z / F_z0), so
    /// that the slip stiffness is proportional to F_z and, at a mean slip, F_x follows F_z.
    #[schemars(extend("x-label" = "Contact length"))]
    pub contact_length: ContactLength,
    /// Tyre model: the brush tyre on a rigid wheel, or a rigid tread ring turning against the rim
    /// on a torsional spring and damper (a tread–rim rotational mode).
    #[schemars(extend("x-label" = "Tyre model"))]
    pub tyre_model: TyreModel,
    /// Rotational inertia J_ring of the tread ring (belt and tread) about the axle (kg·m²); the
    /// rotor and rim keep the rest of motor.inertia_kg_m2. Used only with the rigid-ring tyre.
    #[schemars(range(min = 0.01, max = 5.0), extend("x-unit" = "kg·m²", "x-label" = "Tread-ring inertia J_ring"))]
    pub tread_ring_inertia_kg_m2: f64,
    /// Torsional stiffness k_θ between the rim and the tread ring (N·m/rad). Used only with the
    /// rigid-ring tyre.
    #[schemars(range(min = 100.0, max = 1.0e6), extend("x-unit" = "N·m/rad", "x-label" = "Tread-ring torsional stiffness k_θ"))]
    pub tread_ring_stiffness_n_m_per_rad: f64,
    /// Torsional damping c_θ between the rim and the tread ring (N·m·s/rad). Used only with the
    /// rigid-ring tyre.
    #[schemars(range(min = 0.0, max = 1000.0), extend("x-unit" = "N·m·s/rad", "x-label" = "Tread-ring torsional damping c_θ"))]
    pub tread_ring_damping_n_m_s_per_rad: f64,
    /// Speed below which the slip denominator is held (m/s), a regularisation.
    #[schemars(range(min = 0.01, max = 5.0), extend("x-unit" = "m/s", "x-label" = "Slip regularisation speed"))]
    pub slip_min_speed_mps: f64,
    /// Gravitational acceleration g (m/s²).
    #[schemars(range(min = 9.0, max = 10.5), extend("x-unit" = "m/s²", "x-label" = "Gravity g"))]
    pub gravity_mps2: f64,
    /// Drag area C_d·A of the whole vehicle (m²); a quarter of the drag acts on the quarter car.
    /// Used only with the longitudinal degree of freedom.
    #[schemars(range(min = 0.0, max = 5.0), extend("x-unit" = "m²", "x-label" = "Drag area C_d·A"))]
    pub drag_area_m2: f64,
    /// Air density ρ (kg/m³).
    #[schemars(range(min = 0.5, max = 1.5), extend("x-unit" = "kg/m³", "x-label" = "Air density ρ"))]
    pub air_density_kg_per_m3: f64,
}

/// Tread-ring inertia (kg·m²): half of the default wheel's 0.6 kg·m², the belt-and-tread share
/// of a passenger-car tyre and rim (`docs/parameters.md`).
pub const DEFAULT_TREAD_RING_INERTIA_KG_M2: f64 = 0.3;
/// Tread–rim torsional stiffness (N·m/rad): puts the free tread–rim mode,
/// (1/2π)√(k_θ (1/J_ring + 1/J_wheel)), at 40.05 Hz with the default inertias (`docs/parameters.md`).
pub const DEFAULT_TREAD_RING_STIFFNESS_N_M_PER_RAD: f64 = 9500.0;
/// Tread–rim torsional damping (N·m·s/rad): 5 % of critical for the free mode,
/// 2 · 0.05 · √(k_θ J_ring J_wheel / (J_ring + J_wheel)) (`docs/parameters.md`).
pub const DEFAULT_TREAD_RING_DAMPING_N_M_S_PER_RAD: f64 = 3.8;

impl Default for VehicleParams {
    fn default() -> Self {
        Self {
            sprung_mass_kg: 320.0,
            stator_mass_kg: 25.0,
            rotor_mass_kg: 35.0,
            bearing_stiffness_n_per_m: 1.45e6,
            tire_stiffness_n_per_m: 1.5e5,
            tire_damping_ns_per_m: 0.0,
            air_spring_area_m2: 0.010,
            air_spring_volume_m3: 4.0e-3,
            air_spring_volume_rate_m2: 0.010,
            air_spring_area_rate_m: 0.0111,
            atmospheric_pressure_pa: 101_325.0,
            polytropic_exponent: 1.4,
            rolling_radius_m: 0.27,
            rolling_resistance_coeff: 0.015,
            friction_coeff: 0.8,
            tread_stiffness_n_per_m2: 1.2e7,
            contact_half_length_m: 0.05,
            contact_length: ContactLength::Fixed,
            tyre_model: TyreModel::Brush,
            tread_ring_inertia_kg_m2: DEFAULT_TREAD_RING_INERTIA_KG_M2,
            tread_ring_stiffness_n_m_per_rad: DEFAULT_TREAD_RING_STIFFNESS_N_M_PER_RAD,
            tread_ring_damping_n_m_s_per_rad: DEFAULT_TREAD_RING_DAMPING_N_M_S_PER_RAD,
            slip_min_speed_mps: 0.5,
            gravity_mps2: 9.8,
            drag_area_m2: 0.7,
            air_density_kg_per_m3: 1.2,
        }
    }
}

impl VehicleParams {
    /// Design gauge pressure P₀ = m_s g / A₀ (Pa), so that the spring carries the body at x = 0.
    pub fn air_spring_gauge_pressure_pa(&self) -> f64 {
        self.sprung_mass_kg * self.gravity_mps2 / self.air_spring_area_m2
    }
    /// Static tyre load F_t0 = (m_s + m_st + m_r) g (N).
    pub fn static_tyre_load_n(&self) -> f64 {
        (self.sprung_mass_kg + self.stator_mass_kg + self.rotor_mass_kg) * self.gravity_mps2
    }
    /// Aerodynamic drag on the quarter vehicle ¼ · ½ ρ C_dA v² (N) at speed v (m/s).
    pub fn quarter_drag_n(&self, speed_mps: f64) -> f64 {
        0.125 * self.air_density_kg_per_m3 * self.drag_area_m2 * speed_mps * speed_mps.abs()
    }

    /// Mass the quarter car's tyre accelerates along the road, m_s + m_st + m_r (kg).
    pub fn quarter_mass_kg(&self) -> f64 {
        self.sprung_mass_kg + self.stator_mass_kg + self.rotor_mass_kg
    }

    /// Longitudinal slip stiffness C_s = 2 k_x a² (N per unit slip).
    pub fn slip_stiffness_n(&self) -> f64 {
        2.0 * self.tread_stiffness_n_per_m2 * self.contact_half_length_m.powi(2)
    }
}
