//! Checking a run spec: every field against its declared range (`field_table.rs`) and the rules
//! that tie fields together (`field_rules.rs`).

use serde_json::Value;

use super::field_table::{FieldInfo, FieldKind, fields};
use super::{RunSpec, SpecError};

impl RunSpec {
    /// Checks every field against its declared range (see [`super::field_table`]) and the
    /// rules that tie fields together ([`super::field_rules`]); the first violation is
    /// returned, a rule's naming the rule's first field.
    pub fn validate(&self) -> Result<(), SpecError> {
        self.validate_given(&|_| false)
    }

    /// [`Self::validate`] for a spec whose source named the fields `given` says: a broken
    /// rule is reported on the first of its fields the source gave.
    pub fn validate_given(&self, given: &dyn Fn(&str) -> bool) -> Result<(), SpecError> {
        let value = serde_json::to_value(self).expect("spec serialises");
        for field in fields() {
            let v = lookup(&value, &field.name);
            match field.kind {
                FieldKind::Number { min, max } => {
                    // A non-finite number serialises to null, and so is reported here as NaN.
                    let v = v.and_then(Value::as_f64).unwrap_or(f64::NAN);
                    if !(v >= min && v <= max) {
                        return Err(SpecError::out_of_range(&field.name, v, min, max, &field.unit));
                    }
                }
                FieldKind::Integer { min, max } => {
                    let v = v.and_then(Value::as_u64).unwrap_or(u64::MAX);
                    if !(min..=max).contains(&v) {
                        return Err(integer_out_of_range(field, &v.to_string()));
                    }
                }
                // Their values were typed against the choices when the spec was read.
                FieldKind::Choice { .. } | FieldKind::Boolean => {}
            }
        }
        super::field_rules::check_all(self, given)
    }
}

fn lookup<'a>(root: &'a Value, dotted: &str) -> Option<&'a Value> {
    dotted.split('.').try_fold(root, |v, key| v.get(key))
}

/// A whole number outside its field's range.
pub(super) fn integer_out_of_range(info: &FieldInfo, shown_value: &str) -> SpecError {
    SpecError::invalid(
        &info.name,
        shown_value,
        info.allowed(),
        format!("{shown_value} is outside the allowed range {}", info.allowed()),
    )
}
