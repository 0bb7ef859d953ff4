use serde::Serialize;

/// A run spec that was refused: which field, what value, what is allowed.
#[derive(Debug, Clone, PartialEq, Serialize, thiserror::Error)]
#[error("{field}: {message}")]
pub struct SpecError {
    /// Dotted path of the offending field, e.g. `damping_ns_per_m` or `vehicle.sprung_mass_kg`.
    pub field: String,
    /// The value as given, rendered as text.
    pub value: String,
    /// The allowed range or set, e.g. `200 to 10000 N·s/m`.
    pub allowed: String,
    /// A sentence for a person.
    pub message: String,
}

/// An allowed range in words, as every error and help text writes it: `200 to 10000 N·s/m`.
pub fn range_text(min: impl std::fmt::Display, max: impl std::fmt::Display, unit: &str) -> String {
    if unit.is_empty() { format!("{min} to {max}") } else { format!("{min} to {max} {unit}") }
}

impl SpecError {
    pub fn out_of_range(field: &str, value: f64, min: f64, max: f64, unit: &str) -> Self {
        let allowed = range_text(min, max, unit);
        let shown = if value.is_finite() { format!("{value}") } else { format!("{value} (not a finite number)") };
        Self {
            field: field.to_string(),
            value: format!("{value}"),
            message: format!("{shown} is outside the allowed range {allowed}"),
            allowed,
        }
    }

    pub fn invalid(
        field: &str,
        value: impl Into<String>,
        allowed: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Self { field: field.to_string(), value: value.into(), allowed: allowed.into(), message: message.into() }
    }
}
