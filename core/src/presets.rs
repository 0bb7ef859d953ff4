//! The paper's named cases as complete run specs. A layer above `model`: the bench case
//! re-solves an air-spring parameter with the air-spring model.

use serde::{Deserialize, Serialize};

use crate::model::air_spring::AirSpring;
use crate::run_spec::{RoadClass, RunSpec};

/// The paper's named cases, as complete run specs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// Defaults (ISO B, 500 rpm, 2300 N·s/m, e₀ = 0.1 mm).
    Default,
    /// Test bench (paper §3): m_s = 258.6 kg, spring re-tuned to 18 000 N/m, ISO A at 20 km/h.
    Rig,
    /// Fig. 15: 500 rpm, 2300 N·s/m, ISO B.
    Fig15,
    /// Fig. 11 grid corners, ISO B.
    Fig11LowSpeedLowDamping,
    Fig11LowSpeedHighDamping,
    Fig11HighSpeedLowDamping,
    Fig11HighSpeedHighDamping,
}

/// Bench spring stiffness the paper measured (N/m).
pub const RIG_SPRING_STIFFNESS_N_PER_M: f64 = 18_000.0;
/// Bench equivalent sprung mass, 2534.5 N / 9.8 m/s² (kg).
pub const RIG_SPRUNG_MASS_KG: f64 = 258.6;
/// Bench road speed (km/h).
pub const RIG_SPEED_KMH: f64 = 20.0;
/// Steps per rpm the bench preset's motor speed is rounded to (1/rpm): to 0.1 rpm, so its link
/// reads `speed_rpm=196.5` rather than `196.4875840640683`. 196.5 rpm is 20.0024 km/h with
/// r = 0.27 m, 0.012 % above the bench's 20 km/h.
pub const RIG_SPEED_STEPS_PER_RPM: f64 = 10.0;

/// Significant digits the bench preset's air-spring area rate α (m) is rounded to, so that its
/// link stays short.
pub const RIG_AREA_RATE_DIGITS: i32 = 6;

/// `x` rounded to `digits` significant digits (through its decimal text, so the result is
/// the double nearest the rounded decimal and prints as it).
fn round_to_significant_digits(x: f64, digits: i32) -> f64 {
    let text = format!("{:.*e}", (digits - 1).max(0) as usize, x);
    text.parse().unwrap_or(x)
}

impl Preset {
    pub const ALL: [Preset; 7] = [
        Self::Default,
        Self::Rig,
        Self::Fig15,
        Self::Fig11LowSpeedLowDamping,
        Self::Fig11LowSpeedHighDamping,
        Self::Fig11HighSpeedLowDamping,
        Self::Fig11HighSpeedHighDamping,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Self::Default => "default",
            Self::Rig => "bench",
            Self::Fig15 => "fig15",
            Self::Fig11LowSpeedLowDamping => "fig11-low-speed-low-damping",
            Self::Fig11LowSpeedHighDamping => "fig11-low-speed-high-damping",
            Self::Fig11HighSpeedLowDamping => "fig11-high-speed-low-damping",
            Self::Fig11HighSpeedHighDamping => "fig11-high-speed-high-damping",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    pub fn description(self) -> &'static str {
        match self {
            Self::Default => "defaults: ISO B, 500 rpm, c = 2300 N·s/m, e₀ = 0.1 mm",
            Self::Rig => "test bench: m_s = 258.6 kg, k = 18 000 N/m, ISO A at 20 km/h",
            Self::Fig15 => "Fig. 15: ISO B, 500 rpm, c = 2300 N·s/m",
            Self::Fig11LowSpeedLowDamping => "Fig. 11 corner: ISO B, 100 rpm, c = 1200 N·s/m",
            Self::Fig11LowSpeedHighDamping => "Fig. 11 corner: ISO B, 100 rpm, c = 3600 N·s/m",
            Self::Fig11HighSpeedLowDamping => "Fig. 11 corner: ISO B, 700 rpm, c = 1200 N·s/m",
            Self::Fig11HighSpeedHighDamping => "Fig. 11 corner: ISO B, 700 rpm, c = 3600 N·s/m",
        }
    }

    pub fn spec(self) -> RunSpec {
        self.spec_over(RunSpec::default())
    }

    /// The preset's settings over the defaults `base` (e.g. an older run-spec version's).
    pub fn spec_over(self, base: RunSpec) -> RunSpec {
        let corner = |rpm: f64, c: f64| RunSpec {
            speed_rpm: rpm,
            damping_ns_per_m: c,
            road_class: RoadClass::B,
            ..base.clone()
        };
        match self {
            Self::Default | Self::Fig15 => base,
            Self::Fig11LowSpeedLowDamping => corner(100.0, 1200.0),
            Self::Fig11LowSpeedHighDamping => corner(100.0, 3600.0),
            Self::Fig11HighSpeedLowDamping => corner(700.0, 1200.0),
            Self::Fig11HighSpeedHighDamping => corner(700.0, 3600.0),
            Self::Rig => {
                let mut spec = base;
                spec.vehicle.sprung_mass_kg = RIG_SPRUNG_MASS_KG;
                // The paper re-solves one air-spring parameter so that the initial stiffness
                // equals the bench coil spring; we keep V₀ and β and re-solve α (spec §4 (a)).
                // Rounded to six significant digits so that the preset prints short in a link
                // (`0.0123457`, not 17 digits); the stiffness then differs from 18 000 N/m by
                // about a millionth of itself (tested).
                let alpha = AirSpring::new(&spec.vehicle).area_rate_for_stiffness(RIG_SPRING_STIFFNESS_N_PER_M);
                spec.vehicle.air_spring_area_rate_m = round_to_significant_digits(alpha, RIG_AREA_RATE_DIGITS);
                spec.road_class = RoadClass::A;
                // Dividing the whole number of steps (not multiplying by 0.1) gives the double
                // nearest 196.5, which prints as 196.5.
                spec.speed_rpm =
                    (spec.rpm_for_kmh(RIG_SPEED_KMH) * RIG_SPEED_STEPS_PER_RPM).round() / RIG_SPEED_STEPS_PER_RPM;
                spec
            }
        }
    }
}
