//! The road's choices: its ISO 8608 class, how its profile is generated, and how the tyre sees
//! it. The road model itself is `crate::model::road`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// ISO 8608 road class; the reference PSD G_d(n₀) at n₀ = 0.1 cycles/m is 16·10⁻⁶ · 4^i m³ for
/// class index i (ISO 8608:2016 Table 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
pub enum RoadClass {
    /// Very good: G_d(n₀) = 16·10⁻⁶ m³.
    #[schemars(title = "A (very good)")]
    A,
    /// Good: G_d(n₀) = 64·10⁻⁶ m³.
    #[schemars(title = "B (good)")]
    B,
    /// Average: G_d(n₀) = 256·10⁻⁶ m³.
    #[schemars(title = "C (average)")]
    C,
    /// Poor: G_d(n₀) = 1 024·10⁻⁶ m³.
    #[schemars(title = "D (poor)")]
    D,
    /// Very poor: G_d(n₀) = 4 096·10⁻⁶ m³.
    #[schemars(title = "E (very poor)")]
    E,
    /// G_d(n₀) = 16 384·10⁻⁶ m³.
    #[schemars(title = "F (G_d(n₀) = 16 384·10⁻⁶ m³)")]
    F,
    /// G_d(n₀) = 65 536·10⁻⁶ m³.
    #[schemars(title = "G (G_d(n₀) = 65 536·10⁻⁶ m³)")]
    G,
    /// G_d(n₀) = 262 144·10⁻⁶ m³.
    #[schemars(title = "H (G_d(n₀) = 262 144·10⁻⁶ m³)")]
    H,
}

impl RoadClass {
    pub const ALL: [RoadClass; 8] = [Self::A, Self::B, Self::C, Self::D, Self::E, Self::F, Self::G, Self::H];
    /// Class index, 0 for A.
    pub fn index(self) -> usize {
        self as usize
    }
    pub fn letter(self) -> char {
        (b'A' + self as u8) as char
    }
}

/// How the random road is generated (spec §6.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum RoadGenerator {
    /// First-order filtered white noise, generated along distance.
    #[schemars(title = "Filtered white noise")]
    FilteredNoise,
    /// Sum of cosines with random phases over the ISO band.
    #[schemars(title = "Sum of cosines")]
    Harmonic,
    /// A perfectly flat road (q ≡ 0): isolates the motor's own excitation.
    #[schemars(title = "Flat road")]
    Flat,
}

/// How the tyre sees the road profile (tyre enveloping, `core/src/model/tyre_enveloping.rs`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum RoadEnveloping {
    /// The tyre follows the profile point by point (run-spec version 1).
    #[schemars(title = "None (point follower)")]
    None,
    /// Moving average of the profile over the contact length 2a (vehicle.contact_half_length_m):
    /// wavelengths of the contact length and shorter are bridged, as a real tyre does.
    #[schemars(title = "Average over the contact length")]
    ContactAverage,
}
