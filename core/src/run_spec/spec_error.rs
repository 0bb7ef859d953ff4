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
    /// The rule between fields that the spec breaks: the `id` of its entry in
    /// [`super::field_rules::RULES`] (and in the schema's `x-rules`), whose words the message
    /// repeats. None for a single field's type or range.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rule: Option<String>,
    /// Line (from 1) of a malformed JSON spec where the parser stopped, as serde_json counts it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub line: Option<usize>,
    /// Column (from 1, in bytes) of that line where the parser stopped.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub column: Option<usize>,
}

/// An allowed range in words, as every error and help text writes it: `200 to 10000 N·s/m`.
pub fn range_text(min: impl std::fmt::Display, max: impl std::fmt::Display, unit: &str) -> String {
    if unit.is_empty() { format!("{min} to {max}") } else { format!("{min} to {max} {unit}") }
}

impl SpecError {
    pub fn out_of_range(field: &str, value: f64, min: f64, max: f64, unit: &str) -> Self {
        let allowed = range_text(min, max, unit);
        let shown = if value.is_finite() { format!("{value}") } else { format!("{value} (not a finite number)") };
        Self::invalid(
            field,
            format!("{value}"),
            allowed.clone(),
            format!("{shown} is outside the allowed range {allowed}"),
        )
    }

    pub fn invalid(
        field: &str,
        value: impl Into<String>,
        allowed: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Self {
            field: field.to_string(),
            value: value.into(),
            allowed: allowed.into(),
            message: message.into(),
            rule: None,
            line: None,
            column: None,
        }
    }

    /// A spec that is not JSON: serde_json's message (which ends "at line L column C") with
    /// the line and column as numbers, and the text around the place as the value.
    pub fn malformed_json(text: &str, err: &serde_json::Error) -> Self {
        let (line, column) = (err.line(), err.column());
        // The line's text up to 20 characters either side of the column, so that the value
        // shows where the parser stopped.
        let around = text.lines().nth(line.saturating_sub(1)).map(|l| {
            let at = l.char_indices().take_while(|(i, _)| *i < column.saturating_sub(1)).count();
            let from = at.saturating_sub(20);
            l.chars().skip(from).take(40).collect::<String>()
        });
        Self {
            line: (line > 0).then_some(line),
            column: (line > 0).then_some(column),
            ..Self::invalid(
                "(spec)",
                around.unwrap_or_default(),
                "a JSON object of run-spec fields",
                format!("the spec is not valid JSON: {err}"),
            )
        }
    }
}
