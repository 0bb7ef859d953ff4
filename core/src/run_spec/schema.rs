//! `/api/schema`: the JSON Schema (draft 2020-12) of the run spec as it is published for
//! generic tools (validators such as Ajv, form builders such as react-jsonschema-form), built
//! from the schema schemars derives from the fields' declarations
//! ([`super::field_table::declared_schema`]) and from the rules between fields
//! ([`super::field_rules::RULES`]):
//!
//! - every property has a `title` (its label) and a `description` (its help text, ending with
//!   its unit), every choice a `title` and a `description`, every choice type a `type`;
//! - schemars' `format`s for Rust's number types (`double`, `uint32`, …), which are no
//!   standard format and which strict validators refuse, are left out (`type`, `minimum` and
//!   `maximum` say all they said);
//! - the extension keywords (`x-…`) are declared at the top, in `x-keywords`, each with the
//!   JSON Schema of its value, so that a validator can be told them (Ajv's `addKeyword`);
//! - `x-rules` states every rule between fields in the words the server's errors repeat, and
//!   `allOf` holds, for each rule and each of its fields, the bound the rule puts on that field
//!   when the rule's other fields are left out (so take their `default`): `{"duration_s": 1}`
//!   is refused by the schema itself, since the default `transient_s` of 2 s needs at least
//!   2.5 s. A spec that gives the other fields too is held to the rule by the server only.

use std::sync::LazyLock;

use serde_json::{Map, Value, json};

use super::RunSpec;
use super::field_rules::{FieldRule, RULES};
use super::field_table::{FieldInfo, FieldKind, declared_schema, field};

/// The published schema (built once).
pub fn json_schema() -> &'static Value {
    static SCHEMA: LazyLock<Value> = LazyLock::new(build);
    &SCHEMA
}

/// schemars' formats for Rust's number types: not formats of the JSON Schema standard.
const RUST_NUMBER_FORMATS: &[&str] =
    &["double", "float", "int8", "int16", "int32", "int64", "uint", "uint8", "uint16", "uint32", "uint64"];

fn build() -> Value {
    let mut schema = declared_schema().clone();
    drop_rust_formats(&mut schema);
    unwrap_descriptions(&mut schema);
    let defs = schema["$defs"].as_object().cloned().unwrap_or_default();
    // Choice types: a `type` beside their `oneOf`, and every choice titled.
    for (name, def) in schema["$defs"].as_object_mut().expect("the schema has $defs") {
        if let Some(variants) = def.get_mut("oneOf").and_then(Value::as_array_mut) {
            for v in variants.iter_mut() {
                assert!(v.get("title").is_some(), "a choice of {name} has no title: {v}");
            }
            def["type"] = Value::from("string");
        }
        if def.get("properties").is_some() {
            title_properties(def, &defs);
        }
    }
    title_properties(&mut schema, &defs);
    let root = schema.as_object_mut().expect("the schema is an object");
    root.insert("title".into(), Value::from("HDD-AS Lab run spec"));
    root.insert("x-version".into(), Value::from(super::SPEC_VERSION));
    root.insert("x-keywords".into(), keywords());
    root.insert("x-rules".into(), serde_json::to_value(RULES).expect("rules serialise"));
    root.insert("allOf".into(), Value::Array(rule_conditions()));
    schema
}

fn drop_rust_formats(node: &mut Value) {
    match node {
        Value::Object(map) => {
            if map.get("format").and_then(Value::as_str).is_some_and(|f| RUST_NUMBER_FORMATS.contains(&f)) {
                map.remove("format");
            }
            map.values_mut().for_each(drop_rust_formats);
        }
        Value::Array(items) => items.iter_mut().for_each(drop_rust_formats),
        _ => {}
    }
}

/// Doc comments wrap their lines; a form shows a description as one paragraph, so a single
/// line break becomes a space (a blank line stays a paragraph break).
fn unwrap_descriptions(node: &mut Value) {
    match node {
        Value::Object(map) => {
            if let Some(Value::String(text)) = map.get_mut("description") {
                *text = text
                    .split("\n\n")
                    .map(|p| p.split('\n').map(str::trim).collect::<Vec<_>>().join(" "))
                    .collect::<Vec<_>>()
                    .join("\n\n");
            }
            map.values_mut().for_each(unwrap_descriptions);
        }
        Value::Array(items) => items.iter_mut().for_each(unwrap_descriptions),
        _ => {}
    }
}

/// `title` and `description` (with the unit) on every property of an object schema.
fn title_properties(object: &mut Value, defs: &Map<String, Value>) {
    let Some(properties) = object.get_mut("properties").and_then(Value::as_object_mut) else { return };
    for (key, property) in properties.iter_mut() {
        let target = match property.get("$ref").and_then(Value::as_str).and_then(|r| r.strip_prefix("#/$defs/")) {
            Some(def) => &defs[def],
            None => &*property,
        };
        let label = property.get("x-label").and_then(Value::as_str).unwrap_or_else(|| panic!("`{key}` has no x-label"));
        let mut description = property
            .get("description")
            .or_else(|| target.get("description"))
            .and_then(Value::as_str)
            .unwrap_or_else(|| panic!("`{key}` has no description"))
            .trim()
            .to_string();
        let unit = property.get("x-unit").and_then(Value::as_str).unwrap_or("");
        if !unit.is_empty() && !description.contains(&format!("({unit})")) {
            description.push_str(&format!(" Unit: {unit}."));
        }
        property["title"] = Value::from(label);
        property["description"] = Value::from(description);
    }
}

/// The extension keywords this schema uses, each with the JSON Schema of its value.
fn keywords() -> Value {
    json!({
        "x-keywords": {
            "description": "The extension keywords of this schema, each with the JSON Schema of its value (for a validator's list of known keywords, e.g. Ajv's addKeyword).",
            "type": "object",
            "additionalProperties": {"type": "object"}
        },
        "x-version": {
            "description": "The run-spec version whose defaults this schema states (share links carry it as `v`).",
            "type": "integer",
            "minimum": 1
        },
        "x-label": {"description": "The field's short label, as the dashboard shows it (also its `title`).", "type": "string"},
        "x-unit": {"description": "The field's unit; empty for a count or a dimensionless number.", "type": "string"},
        "x-control": {"description": "The dashboard sidebar's control for the field.", "enum": ["slider", "select"]},
        "x-suggestions": {
            "description": "Round values a select offers for a numeric field; any other allowed value can be set too. None of them is refused with the other fields at their defaults.",
            "type": "array",
            "items": {"type": "number"}
        },
        "x-rules": {
            "description": "The rules between fields, which the server enforces: a spec that breaks one is refused with `rule` set to its id and a message that repeats its text.",
            "type": "array",
            "items": {
                "type": "object",
                "required": ["id", "fields", "text"],
                "properties": {
                    "id": {"type": "string"},
                    "fields": {"type": "array", "items": {"type": "string"}},
                    "text": {"type": "string"}
                },
                "additionalProperties": false
            }
        },
        "x-rule": {
            "description": "On an entry of the top-level allOf: the id of the x-rules entry it comes from.",
            "type": "string"
        }
    })
}

/// What one field may be under one rule with every other field at its default.
#[derive(Debug, Clone, PartialEq)]
enum Bound {
    /// Numbers (or whole numbers) from `min` to `max`, both allowed.
    Interval { min: f64, max: f64 },
    /// Only these values (whole numbers or choices).
    Values(Vec<Value>),
}

/// The spec of today's defaults with `name` set to `value`, if it reads (unchecked).
fn with_value(defaults: &Value, name: &str, value: Value) -> Option<RunSpec> {
    let mut root = defaults.clone();
    let slot = name.split('.').try_fold(&mut root, |v, key| v.get_mut(key))?;
    *slot = value;
    serde_json::from_value(root).ok()
}

/// The bound `rule` puts on `info`'s field when every other field is at its default; `None`
/// when it puts none, or when the values it allows are not an interval (or a short list) that
/// a check over the whole range confirms.
fn bound_of(rule: &FieldRule, info: &FieldInfo, defaults: &Value) -> Option<Bound> {
    let holds = |value: Value| with_value(defaults, &info.name, value).is_some_and(|s| rule.holds(&s));
    match &info.kind {
        FieldKind::Number { min, max } => {
            let (min, max) = (*min, *max);
            let at = |x: f64| holds(Value::from(x));
            let default = info.default.as_f64()?;
            if !at(default) {
                return None;
            }
            let lo = if at(min) { min } else { bisect(min, default, &at) };
            let hi = if at(max) { max } else { bisect(max, default, &at) };
            if lo == min && hi == max {
                return None;
            }
            // Confirm that the allowed values are the interval, at 400 points over the range
            // (and as many spread logarithmically, for ranges of positive numbers).
            let mut probes: Vec<f64> = (0..=400).map(|k| min + (max - min) * f64::from(k) / 400.0).collect();
            if min > 0.0 {
                probes.extend((0..=400).map(|k| min * (max / min).powf(f64::from(k) / 400.0)));
            }
            probes.iter().all(|&x| at(x) == (lo <= x && x <= hi)).then_some(Bound::Interval { min: lo, max: hi })
        }
        FieldKind::Integer { min, max } => {
            if max - min > 10_000 {
                return None;
            }
            let allowed: Vec<u64> = (*min..=*max).filter(|&n| holds(Value::from(n))).collect();
            if allowed.len() as u64 == max - min + 1 || allowed.is_empty() {
                return None;
            }
            let (first, last) = (allowed[0], allowed[allowed.len() - 1]);
            if last - first + 1 == allowed.len() as u64 {
                Some(Bound::Interval { min: first as f64, max: last as f64 })
            } else if allowed.len() <= 100 {
                Some(Bound::Values(allowed.into_iter().map(Value::from).collect()))
            } else {
                None
            }
        }
        FieldKind::Choice { options, .. } => {
            let allowed: Vec<Value> =
                options.iter().filter(|o| holds(Value::from(o.as_str()))).map(|o| Value::from(o.as_str())).collect();
            (allowed.len() < options.len() && !allowed.is_empty()).then_some(Bound::Values(allowed))
        }
        FieldKind::Boolean => None,
    }
}

/// The last allowed value on the way from `refused` to `allowed` (adjacent doubles apart).
fn bisect(mut refused: f64, mut allowed: f64, at: &dyn Fn(f64) -> bool) -> f64 {
    for _ in 0..2000 {
        let mid = refused + (allowed - refused) / 2.0;
        if mid == refused || mid == allowed {
            break;
        }
        if at(mid) { allowed = mid } else { refused = mid }
    }
    allowed
}

/// A schema that holds of a spec object when it names `dotted` (nested).
fn presence(dotted: &str) -> Value {
    let mut keys: Vec<&str> = dotted.split('.').collect();
    let leaf = keys.pop().expect("a name has a key");
    let mut node = json!({"type": "object", "required": [leaf], "properties": {leaf: true}});
    while let Some(key) = keys.pop() {
        node = json!({"type": "object", "required": [key], "properties": {key: node}});
    }
    node
}

/// A schema that puts `leaf` on the field `dotted` (nested), wherever it is given.
fn at_path(dotted: &str, leaf: Value) -> Value {
    dotted.rsplit('.').fold(leaf, |inner, key| json!({"type": "object", "properties": {key: inner}}))
}

/// The `allOf` entries: each rule's bound on each of its fields, for specs that leave the
/// rule's other fields out.
fn rule_conditions() -> Vec<Value> {
    let defaults = serde_json::to_value(RunSpec::default()).expect("default spec serialises");
    let mut out = Vec::new();
    for rule in RULES.iter().filter(|r| r.bounds_in_schema) {
        for &name in rule.fields {
            let info = field(name).expect("rules name fields");
            let Some(bound) = bound_of(rule, info, &defaults) else { continue };
            let others: Vec<&str> = rule.fields.iter().copied().filter(|f| *f != name).collect();
            let (leaf, words) = match &bound {
                Bound::Interval { min, max } => {
                    let (own_min, own_max) = match info.kind {
                        FieldKind::Number { min, max } => (min, max),
                        FieldKind::Integer { min, max } => (min as f64, max as f64),
                        _ => continue,
                    };
                    let mut leaf = Map::new();
                    leaf.insert("type".into(), Value::from(if info.kind.is_integer() { "integer" } else { "number" }));
                    let mut words = Vec::new();
                    if *min > own_min {
                        leaf.insert("minimum".into(), number(*min, info));
                        words.push(format!("at least {}", shown_number(*min)));
                    }
                    if *max < own_max {
                        leaf.insert("maximum".into(), number(*max, info));
                        words.push(format!("at most {}", shown_number(*max)));
                    }
                    (Value::Object(leaf), words.join(" and "))
                }
                Bound::Values(values) => {
                    let kind = if info.kind.is_integer() { "integer" } else { "string" };
                    let list = values.iter().map(super::field_rules::shown).collect::<Vec<_>>().join(", ");
                    (json!({"type": kind, "enum": values}), format!("one of {list}"))
                }
            };
            let unit = if info.unit.is_empty() || matches!(bound, Bound::Values(_)) {
                String::new()
            } else {
                format!(" {}", info.unit)
            };
            let at_defaults = others
                .iter()
                .map(|f| format!("{f} = {}", super::field_rules::shown(&lookup(&defaults, f))))
                .collect::<Vec<_>>()
                .join(", ");
            let absent = if others.len() == 1 {
                presence(others[0])
            } else {
                json!({"anyOf": others.iter().map(|f| presence(f)).collect::<Vec<_>>()})
            };
            out.push(json!({
                "x-rule": rule.id,
                "description": format!(
                    "With {} left at the default ({at_defaults}), {name} is {words}{unit}: {}.",
                    others.join(", "),
                    rule.text
                ),
                "if": {"not": absent},
                "then": at_path(name, leaf),
            }));
        }
    }
    out
}

fn lookup(root: &Value, dotted: &str) -> Value {
    dotted.split('.').try_fold(root, |v, key| v.get(key)).cloned().unwrap_or(Value::Null)
}

/// A bound as a JSON number of the field's type.
fn number(x: f64, info: &FieldInfo) -> Value {
    if info.kind.is_integer() { Value::from(x as u64) } else { Value::from(x) }
}

fn shown_number(x: f64) -> String {
    format!("{x}")
}

impl FieldKind {
    fn is_integer(&self) -> bool {
        matches!(self, FieldKind::Integer { .. })
    }
}

#[cfg(test)]
mod tests {
    use super::super::field_table::fields;
    use super::*;

    /// Every property of every object in the schema, with its resolved target.
    fn properties(schema: &Value) -> Vec<(String, Value, Value)> {
        let mut out = Vec::new();
        let mut objects = vec![("".to_string(), schema.clone())];
        for (name, def) in schema["$defs"].as_object().unwrap() {
            objects.push((name.clone(), def.clone()));
        }
        for (owner, object) in objects {
            for (key, p) in object["properties"].as_object().into_iter().flatten() {
                let target = match p.get("$ref").and_then(Value::as_str) {
                    Some(r) => schema["$defs"][r.strip_prefix("#/$defs/").unwrap()].clone(),
                    None => p.clone(),
                };
                out.push((format!("{owner}.{key}"), p.clone(), target));
            }
        }
        out
    }

    #[test]
    fn every_property_and_choice_has_a_title_a_description_with_its_unit_and_a_type() {
        let schema = json_schema();
        let all = properties(schema);
        assert!(all.len() > fields().len(), "{} properties", all.len());
        for (name, p, target) in &all {
            assert!(p["title"].as_str().is_some_and(|t| !t.is_empty()), "{name}: no title");
            let description = p["description"].as_str().unwrap_or_else(|| panic!("{name}: no description"));
            if let Some(unit) = p["x-unit"].as_str().filter(|u| !u.is_empty()) {
                assert!(description.contains(unit), "{name}: the description does not name {unit}: {description}");
            }
            assert!(target["type"].is_string(), "{name}: no type");
            for choice in target["oneOf"].as_array().into_iter().flatten() {
                assert!(choice["title"].is_string() && choice["description"].is_string(), "{name}: {choice}");
            }
        }
        assert_eq!(schema["properties"]["damping_ns_per_m"]["title"], "Damping c");
        assert!(schema["properties"]["damping_ns_per_m"]["description"].as_str().unwrap().ends_with("Unit: N·s/m."));
        assert!(!schema.to_string().contains("\"format\""), "no Rust number formats");
        let duration = schema["properties"]["duration_s"]["description"].as_str().unwrap();
        assert!(!duration.contains('\n') && duration.contains("over what follows"), "{duration}");
    }

    #[test]
    fn every_extension_keyword_used_is_declared() {
        let schema = json_schema();
        let declared: Vec<&String> = schema["x-keywords"].as_object().unwrap().keys().collect();
        fn used(v: &Value, out: &mut std::collections::BTreeSet<String>) {
            match v {
                Value::Object(m) => {
                    for (k, x) in m {
                        if k.starts_with("x-") {
                            out.insert(k.clone());
                        }
                        // The keywords' own declarations are values, not schemas.
                        if k != "x-keywords" && k != "x-rules" && k != "x-suggestions" {
                            used(x, out);
                        }
                    }
                }
                Value::Array(items) => items.iter().for_each(|x| used(x, out)),
                _ => {}
            }
        }
        let mut found = std::collections::BTreeSet::new();
        used(schema, &mut found);
        for k in &found {
            assert!(declared.contains(&k), "{k} is used but not declared in x-keywords");
        }
    }

    /// The five single-field specs the schema used to accept and the server refused: each is
    /// now refused by one of the schema's conditions, which comes from the rule whose words
    /// the server's error repeats.
    #[test]
    fn the_single_field_specs_the_rules_refuse_are_bounded_by_the_conditions() {
        let conditions = rule_conditions();
        let cases = [
            ("duration_s", 0.5, "transient-ends-before-the-run"),
            ("transient_s", 30.0, "transient-ends-before-the-run"),
            ("dynamic_eccentricity_mm", 0.5, "eccentricities-within-quarter-gap"),
            ("motor.coil_pitch_slots", 60.0, "coil-pitch-within-the-slots"),
            ("motor.air_gap_m", 0.0002, "eccentricity-within-quarter-gap"),
        ];
        for (name, value, rule) in cases {
            let condition = conditions
                .iter()
                .find(|c| c["x-rule"] == rule && c["description"].as_str().unwrap().contains(&format!(", {name} is")))
                .unwrap_or_else(|| panic!("no condition of {rule} on {name}"));
            let leaf = name.split('.').fold(&condition["then"], |v, k| &v["properties"][k]);
            let (lo, hi) = (leaf["minimum"].as_f64().unwrap_or(f64::MIN), leaf["maximum"].as_f64().unwrap_or(f64::MAX));
            assert!(!(lo <= value && value <= hi), "{name} = {value} within {lo}..{hi}");
            // The server refuses the spec for that rule, and the bound lets the nearest allowed
            // value through.
            let spec = |v: f64| {
                let json = name.rsplit('.').fold(Value::from(v), |inner, k| json!({k: inner}));
                RunSpec::from_json_value(json)
            };
            let err = spec(value).unwrap_err();
            assert_eq!(err.rule.as_deref(), Some(rule), "{err:?}");
            assert_eq!(err.field, name);
            let edge = if value < lo { lo } else { hi };
            spec(edge).unwrap_or_else(|e| panic!("{name} = {edge}, the bound, is refused: {e}"));
        }
        let duration = conditions.iter().find(|c| c["then"]["properties"]["duration_s"].is_object()).unwrap();
        assert_eq!(duration["then"]["properties"]["duration_s"]["minimum"], 2.5);
    }

    #[test]
    fn suggestions_are_allowed_with_the_other_fields_at_their_defaults() {
        for f in fields() {
            for s in f.suggestions.iter().flatten() {
                let json = f.name.rsplit('.').fold(s.clone(), |inner, k| json!({k: inner}));
                RunSpec::from_json_value(json).unwrap_or_else(|e| panic!("{} suggests {s}: {e}", f.name));
            }
        }
    }
}
