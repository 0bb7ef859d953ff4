//! The run spec's field table: every leaf field of [`RunSpec`] with its unit, label, help text,
//! range or choices, default and dashboard control, read once from the declarations on the
//! fields themselves (the `#[schemars(...)]` attributes and doc comments, through the JSON
//! Schema that schemars derives). Validation, `/api/schema`, the CLI flags and the page's
//! controls all read this table; nothing else lists the fields.

use std::sync::LazyLock;

use serde::Serialize;
use serde_json::{Map, Value};

use super::RunSpec;
use super::spec_error::range_text;
use super::versions::{SPEC_VERSION, defaults_of, known_versions};

/// What values a field takes.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum FieldKind {
    /// A finite f64 in `min ..= max`.
    Number { min: f64, max: f64 },
    /// A whole number in `min ..= max`.
    Integer { min: u64, max: u64 },
    /// One of the listed names (a unit enum).
    Choice {
        options: Vec<String>,
        /// Help text of each option, by name (the variant's doc comment).
        option_descriptions: Map<String, Value>,
        /// Short label of each option, by name (the variant's declared title).
        option_labels: Map<String, Value>,
    },
    /// `true` or `false`.
    Boolean,
}

/// One leaf field of the run spec.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FieldInfo {
    /// Dotted path of the JSON form: `damping_ns_per_m`, `vehicle.sprung_mass_kg`.
    pub name: String,
    #[serde(flatten)]
    pub kind: FieldKind,
    /// Short label for a person: "Damping c".
    pub label: String,
    /// Unit as text ("" for a dimensionless number or a choice).
    pub unit: String,
    /// The field's doc comment.
    pub description: String,
    /// Today's default, in its JSON form.
    pub default: Value,
    /// Control in the dashboard's sidebar (`slider` or `select`), if the field has one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub control: Option<String>,
    /// Values a select offers for a numeric field (any other allowed value can still be set).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub suggestions: Option<Vec<Value>>,
}

impl FieldInfo {
    /// The allowed range or set as text, e.g. `200 to 10000 N·s/m`.
    pub fn allowed(&self) -> String {
        match &self.kind {
            FieldKind::Number { min, max } => range_text(min, max, &self.unit),
            FieldKind::Integer { min, max } => range_text(min, max, &self.unit),
            FieldKind::Choice { options, .. } => format!("one of {}", options.join(", ")),
            FieldKind::Boolean => "true or false".to_string(),
        }
    }
}

/// The JSON Schema (draft 2020-12) of [`RunSpec`] as `/api/schema` publishes it (see
/// [`super::schema`]).
pub fn json_schema() -> &'static Value {
    super::schema::json_schema()
}

/// The JSON Schema of [`RunSpec`] as schemars derives it from the fields' declarations, which
/// the field table reads.
pub(super) fn declared_schema() -> &'static Value {
    static SCHEMA: LazyLock<Value> =
        LazyLock::new(|| serde_json::to_value(schemars::schema_for!(RunSpec)).expect("schema serialises"));
    &SCHEMA
}

/// Every leaf field, in declaration order.
pub fn fields() -> &'static [FieldInfo] {
    static FIELDS: LazyLock<Vec<FieldInfo>> = LazyLock::new(|| {
        let schema = declared_schema();
        let defaults = serde_json::to_value(RunSpec::default()).expect("default spec serialises");
        let mut out = Vec::new();
        collect(schema, schema, "", &defaults, &mut out);
        out
    });
    &FIELDS
}

/// The field named by its dotted path.
pub fn field(name: &str) -> Option<&'static FieldInfo> {
    fields().iter().find(|f| f.name == name)
}

fn resolve<'a>(root: &'a Value, node: &'a Value) -> &'a Value {
    match node.get("$ref").and_then(Value::as_str).and_then(|r| r.strip_prefix("#/$defs/")) {
        Some(name) => &root["$defs"][name],
        None => node,
    }
}

fn collect(root: &Value, object: &Value, prefix: &str, defaults: &Value, out: &mut Vec<FieldInfo>) {
    let Some(properties) = resolve(root, object).get("properties").and_then(Value::as_object) else {
        return;
    };
    for (key, property) in properties {
        let name = if prefix.is_empty() { key.clone() } else { format!("{prefix}.{key}") };
        let target = resolve(root, property);
        let default = defaults.get(key).cloned().unwrap_or(Value::Null);
        if target.get("properties").is_some() {
            collect(root, target, &name, &default, out);
            continue;
        }
        let text = |k: &str| property.get(k).and_then(Value::as_str).map(str::to_string);
        let description =
            text("description").or_else(|| target.get("description").and_then(Value::as_str).map(str::to_string));
        let kind = kind_of(property, target)
            .unwrap_or_else(|| panic!("run-spec field `{name}`: no type, range or choices declared"));
        out.push(FieldInfo {
            label: text("x-label").unwrap_or_else(|| panic!("run-spec field `{name}` declares no x-label")),
            unit: text("x-unit").unwrap_or_default(),
            description: description.unwrap_or_default(),
            default,
            control: text("x-control"),
            suggestions: property.get("x-suggestions").and_then(Value::as_array).cloned(),
            kind,
            name,
        });
    }
}

fn kind_of(property: &Value, target: &Value) -> Option<FieldKind> {
    if let Some(variants) = target.get("oneOf").and_then(Value::as_array) {
        let mut options = Vec::new();
        let mut option_descriptions = Map::new();
        let mut option_labels = Map::new();
        for v in variants {
            let value = v.get("const").or_else(|| v.get("enum").and_then(|e| e.get(0)))?.as_str()?.to_string();
            if let Some(d) = v.get("description") {
                option_descriptions.insert(value.clone(), d.clone());
            }
            if let Some(t) = v.get("title") {
                option_labels.insert(value.clone(), t.clone());
            }
            options.push(value);
        }
        return Some(FieldKind::Choice { options, option_descriptions, option_labels });
    }
    if let Some(values) = target.get("enum").and_then(Value::as_array) {
        let options = values.iter().map(|v| v.as_str().map(str::to_string)).collect::<Option<_>>()?;
        return Some(FieldKind::Choice { options, option_descriptions: Map::new(), option_labels: Map::new() });
    }
    let bound = |k: &str| property.get(k).and_then(Value::as_f64);
    match property.get("type").and_then(Value::as_str)? {
        "number" => Some(FieldKind::Number { min: bound("minimum")?, max: bound("maximum")? }),
        "integer" => Some(FieldKind::Integer {
            min: property.get("minimum").and_then(Value::as_u64)?,
            max: property.get("maximum").and_then(Value::as_u64)?,
        }),
        "boolean" => Some(FieldKind::Boolean),
        _ => None,
    }
}

impl RunSpec {
    /// The field table as JSON for the page (`hello.schema`): this build's version and
    /// defaults, every leaf field (see [`super::field_table::FieldInfo`]), and the defaults of every version a link
    /// may name, so the page can read an older link itself.
    pub fn field_table_json() -> Value {
        let versions: Vec<Value> = known_versions()
            .into_iter()
            .map(|v| serde_json::json!({ "version": v, "defaults": defaults_of(v) }))
            .collect();
        serde_json::json!({
            "version": SPEC_VERSION,
            "defaults": RunSpec::default(),
            "fields": fields(),
            "rules": super::field_rules::RULES,
            "versions": versions,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_leaf_field_is_described_once_with_a_label_and_a_range_or_choices() {
        let all = fields();
        let defaults = serde_json::to_value(RunSpec::default()).unwrap();
        let mut leaves = 0;
        fn count(v: &Value, n: &mut usize) {
            match v {
                Value::Object(m) => m.values().for_each(|x| count(x, n)),
                _ => *n += 1,
            }
        }
        count(&defaults, &mut leaves);
        assert_eq!(all.len(), leaves, "one table entry per leaf of the spec");
        for f in all {
            assert!(!f.label.is_empty() && !f.description.is_empty(), "{}", f.name);
            match &f.kind {
                FieldKind::Number { min, max } => {
                    assert!(min < max, "{}", f.name);
                    let d = f.default.as_f64().unwrap();
                    assert!(*min <= d && d <= *max, "{}: default {d} outside {}", f.name, f.allowed());
                }
                FieldKind::Integer { min, max } => {
                    let d = f.default.as_u64().unwrap();
                    assert!(min <= max && *min <= d && d <= *max, "{}", f.name);
                }
                FieldKind::Choice { options, .. } => {
                    assert!(options.iter().any(|o| Value::String(o.clone()) == f.default), "{}", f.name)
                }
                FieldKind::Boolean => assert!(f.default.is_boolean()),
            }
        }
        let names: std::collections::HashSet<_> = all.iter().map(|f| &f.name).collect();
        assert_eq!(names.len(), all.len(), "no field twice");
    }

    #[test]
    fn choices_come_from_the_enums_with_their_doc_comments() {
        let model = field("model").unwrap();
        let FieldKind::Choice { options, option_descriptions, option_labels } = &model.kind else {
            panic!("model is a choice")
        };
        assert_eq!(options, &["hdd-as", "traditional-3dof", "traditional-2dof"]);
        assert!(option_descriptions["hdd-as"].as_str().unwrap().contains("fed back"));
        assert_eq!(option_labels["hdd-as"], "HDD-AS (UMP fed back)");
        // Every choice of every field has a label.
        for f in fields() {
            if let FieldKind::Choice { options, option_labels, .. } = &f.kind {
                assert!(options.iter().all(|o| option_labels.contains_key(o)), "{}: {option_labels:?}", f.name);
            }
        }
        let road = field("road_class").unwrap();
        assert!(matches!(&road.kind, FieldKind::Choice { options, .. } if options.len() == 8 && options[7] == "H"));
        assert!(
            matches!(&field("motor.inverter").unwrap().kind, FieldKind::Choice { options, .. } if options == &["three-phase", "two-phase"])
        );
    }

    #[test]
    fn units_labels_and_controls_are_read_from_the_declarations() {
        let c = field("damping_ns_per_m").unwrap();
        assert_eq!((c.label.as_str(), c.unit.as_str(), c.control.as_deref()), ("Damping c", "N·s/m", Some("slider")));
        assert_eq!(c.kind, FieldKind::Number { min: 200.0, max: 10_000.0 });
        assert_eq!(c.allowed(), "200 to 10000 N·s/m");
        let seed = field("seed").unwrap();
        assert_eq!(seed.kind, FieldKind::Integer { min: 0, max: super::super::MAX_SEED });
        assert_eq!(seed.suggestions.as_ref().unwrap().len(), 11);
        let m = field("vehicle.sprung_mass_kg").unwrap();
        assert_eq!((m.unit.as_str(), m.control.as_deref()), ("kg", None));
        assert_eq!(json_schema()["properties"]["speed_rpm"]["x-unit"], "rpm");
        assert_eq!(json_schema()["properties"]["speed_rpm"]["title"], "Motor speed n");
    }
}
