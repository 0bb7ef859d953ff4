//! Reading a run spec from its sources and writing its link: share-link and query pairs
//! (`v` first, then the fields that differ from that version's defaults), the CLI's
//! `name=value` pairs, and JSON objects by dotted names or nested groups. Every source goes
//! through one path ([`RunSpec::from_given_over`]): each value typed by its field, set over the
//! base, then the spec validated.

use serde_json::Value;

use super::field_rules::shown;
use super::field_table::{FieldInfo, FieldKind, field, fields};
use super::validation::integer_out_of_range;
use super::versions::{VERSION_PARAM, VERSIONS, Version, link_defaults_in, newest_in, parse_version_in};
use super::{MAX_SPEC_BYTES, RunSpec, SpecError};

impl RunSpec {
    /// Parses a JSON run spec over today's defaults (see [`Self::from_json_str_over`]).
    pub fn from_json_str(text: &str) -> Result<Self, SpecError> {
        Self::from_json_str_over(&RunSpec::default(), text)
    }

    /// Parses a JSON run spec: fields missing from it keep `base`'s values; unknown fields,
    /// wrong types and out-of-range values are refused with the field named, and text that is
    /// not JSON with the line and column where the parser stopped. The object's members are
    /// read as [`Self::from_json_value_over`] reads them.
    pub fn from_json_str_over(base: &RunSpec, text: &str) -> Result<Self, SpecError> {
        if text.len() > MAX_SPEC_BYTES {
            return Err(SpecError::invalid(
                "(request)",
                format!("{} bytes", text.len()),
                format!("at most {MAX_SPEC_BYTES} bytes"),
                "the run spec is too large",
            ));
        }
        let value: Value = serde_json::from_str(text).map_err(|e| SpecError::malformed_json(text, &e))?;
        Self::from_json_value_over(base, &value)
    }

    /// Reads a spec from a JSON value over today's defaults (see [`Self::from_json_value_over`]).
    pub fn from_json_value(value: Value) -> Result<Self, SpecError> {
        Self::from_json_value_over(&RunSpec::default(), &value)
    }

    /// Reads a spec from a JSON object over `base` (today's defaults, or a run-spec version's):
    /// each member is a field by its dotted name (`"vehicle.sprung_mass_kg": 300`) or a group
    /// of fields nested as the spec nests them (`"vehicle": {"sprung_mass_kg": 300}`), in any
    /// mix; a field given twice (dotted and nested) is refused. Every value is typed by its
    /// field exactly as a share link's text is (see [`Self::from_pairs_over`]): the errors
    /// carry the value and the allowed range in the same words. `null` is the empty spec.
    pub fn from_json_value_over(base: &RunSpec, value: &Value) -> Result<Self, SpecError> {
        let mut leaves: Vec<(String, &Value)> = Vec::new();
        match value {
            Value::Null => {}
            Value::Object(members) => collect_members("", members, &mut leaves)?,
            other => {
                return Err(SpecError::invalid(
                    "(spec)",
                    shown(other),
                    "a JSON object of run-spec fields",
                    format!("a run spec is a JSON object of fields, not {}", json_kind(other)),
                ));
            }
        }
        for (i, (name, v)) in leaves.iter().enumerate() {
            if let Some((_, again)) = leaves[..i].iter().find(|(n, _)| n == name) {
                return Err(SpecError::invalid(
                    name,
                    format!("{}, {}", shown(again), shown(v)),
                    "one value per field",
                    format!("the spec gives `{name}` twice, by its dotted name and nested in its group; give it once"),
                ));
            }
        }
        Self::from_given_over(base, leaves.iter().map(|(name, v)| (name.as_str(), Given::Json(v))))
    }

    /// Builds a spec from `name=value` pairs over today's defaults (CLI flags, `--set`). Names
    /// are the dotted field paths of the JSON form; values are text and typed by the field; a
    /// later pair for the same name wins.
    pub fn from_pairs<'a>(pairs: impl IntoIterator<Item = (&'a str, &'a str)>) -> Result<Self, SpecError> {
        Self::from_pairs_over(&RunSpec::default(), pairs)
    }

    /// Builds a spec from the pairs of a share link or query string: `v` names the version
    /// whose defaults the other pairs apply to (none: version 1, see [`super::versions`]).
    /// Unlike [`from_pairs`](Self::from_pairs) (the CLI's `--set`, where a later pair wins), a
    /// link that gives a field twice is refused, naming the field: which value it meant is
    /// unknown.
    pub fn from_link_pairs<'a>(pairs: impl IntoIterator<Item = (&'a str, &'a str)>) -> Result<Self, SpecError> {
        Self::from_link_pairs_in(VERSIONS, pairs)
    }

    /// [`from_link_pairs`](Self::from_link_pairs) in the run-spec versions of `table` (this
    /// build's, or a test's with a version more): the pairs read over the defaults of the
    /// version `v` names, migrated to the table's newest.
    pub fn from_link_pairs_in<'a>(
        table: &[Version],
        pairs: impl IntoIterator<Item = (&'a str, &'a str)>,
    ) -> Result<Self, SpecError> {
        let pairs: Vec<(&str, &str)> = pairs.into_iter().collect();
        for (i, (name, _)) in pairs.iter().enumerate() {
            if *name == VERSION_PARAM {
                continue;
            }
            let values: Vec<&str> = pairs[i..].iter().filter(|(k, _)| k == name).map(|(_, v)| *v).collect();
            if values.len() > 1 && !pairs[..i].iter().any(|(k, _)| k == name) {
                return Err(SpecError::invalid(
                    shown_name(name),
                    values.join(", "),
                    "one value per field",
                    format!("the link gives `{name}` {} times ({}); give it once", values.len(), values.join(", ")),
                ));
            }
        }
        let mut versions = pairs.iter().filter(|(k, _)| *k == VERSION_PARAM);
        let raw = versions.next().map(|(_, v)| *v);
        if let Some((_, again)) = versions.next() {
            return Err(SpecError::invalid(
                VERSION_PARAM,
                *again,
                "one `v` per link",
                "the link names its version twice",
            ));
        }
        let version = parse_version_in(table, raw)?;
        let base = link_defaults_in(table, version).expect("parse_version_in returns known versions");
        Self::from_pairs_over(&base, pairs.into_iter().filter(|(k, _)| *k != VERSION_PARAM))
    }

    /// [`from_pairs`](Self::from_pairs) over the given defaults instead of today's (a later
    /// pair wins): the CLI's `--set` over a run-spec version's frozen defaults.
    pub fn from_pairs_over<'a>(
        base: &RunSpec,
        pairs: impl IntoIterator<Item = (&'a str, &'a str)>,
    ) -> Result<Self, SpecError> {
        Self::from_given_over(base, pairs.into_iter().map(|(name, raw)| (name, Given::Text(raw))))
    }

    /// The one path every source of a spec goes through: each named value typed by its field
    /// ([`typed`]) and set over `base` (a later one wins), then the ranges and the rules
    /// between fields checked, an error naming the field the source gave.
    fn from_given_over<'a>(
        base: &RunSpec,
        given: impl IntoIterator<Item = (&'a str, Given<'a>)>,
    ) -> Result<Self, SpecError> {
        let mut root = serde_json::to_value(base).expect("spec serialises");
        let mut names: Vec<&str> = Vec::new();
        for (name, value) in given {
            let info = field(name).ok_or_else(|| unknown_field(name, &value.shown()))?;
            let slot = lookup_mut(&mut root, name).expect("every field of the table is a leaf of the spec");
            *slot = typed(info, &value)?;
            names.push(name);
        }
        // Every value has its field's type now, so serde can only refuse a defect here.
        let spec: RunSpec = serde_path_to_error::deserialize(root).map_err(path_error)?;
        spec.validate_given(&|f| names.contains(&f))?;
        Ok(spec)
    }

    /// The fields that differ from the defaults, as dotted `name=value` pairs in declaration
    /// order.
    pub fn to_pairs_diff(&self) -> Vec<(String, String)> {
        self.to_pairs_diff_over(&RunSpec::default())
    }

    /// The fields that differ from `base`, as dotted `name=value` pairs in declaration order.
    pub fn to_pairs_diff_over(&self, base: &RunSpec) -> Vec<(String, String)> {
        let mine = serde_json::to_value(self).expect("spec serialises");
        let base = serde_json::to_value(base).expect("spec serialises");
        let mut out = Vec::new();
        diff_pairs("", &mine, &base, &mut out);
        out
    }

    /// The canonical content of a share link: `v` (this build's version), then the fields that
    /// differ from its defaults.
    pub fn to_link_pairs(&self) -> Vec<(String, String)> {
        self.to_link_pairs_in(VERSIONS)
    }

    /// [`to_link_pairs`](Self::to_link_pairs) in the run-spec versions of `table`: `v` its
    /// newest version, then the fields that differ from that version's defaults.
    pub fn to_link_pairs_in(&self, table: &[Version]) -> Vec<(String, String)> {
        let newest = newest_in(table);
        let base = link_defaults_in(table, newest).expect("the table has its newest version");
        std::iter::once((VERSION_PARAM.to_string(), newest.to_string())).chain(self.to_pairs_diff_over(&base)).collect()
    }
}

fn path_error(err: serde_path_to_error::Error<serde_json::Error>) -> SpecError {
    let field = err.path().to_string();
    let inner = err.into_inner();
    let field = if field == "." || field.is_empty() { "(spec)".to_string() } else { field };
    let allowed =
        super::field_table::field(&field).map_or_else(|| "a field of the run spec".to_string(), |f| f.allowed());
    SpecError::invalid(&field, "", allowed, inner.to_string())
}

/// A parameter name as an error names it: an empty one (`=x` in a link) as `(empty name)`.
fn shown_name(name: &str) -> &str {
    if name.is_empty() { "(empty name)" } else { name }
}

/// Whether `name` is a group of fields (`vehicle`, `motor`), not a field itself.
fn is_group(name: &str) -> bool {
    fields().iter().any(|f| f.name.strip_prefix(name).is_some_and(|rest| rest.starts_with('.')))
}

/// The refusal of a name that is no field: a group given one value, or an unknown name.
fn unknown_field(name: &str, shown_value: &str) -> SpecError {
    if is_group(name) {
        let example = fields().iter().find(|f| f.name.starts_with(&format!("{name}."))).map(|f| f.name.as_str());
        return SpecError::invalid(
            name,
            shown_value,
            format!("an object of its fields, or each field by its dotted name, e.g. {}", example.unwrap_or(name)),
            format!("`{name}` is a group of fields: a whole group cannot be set from one value"),
        );
    }
    SpecError::invalid(shown_name(name), shown_value, "a field of the run spec", format!("unknown field `{name}`"))
}

/// The members of a JSON spec object as (dotted field name, value), groups opened.
fn collect_members<'a>(
    prefix: &str,
    members: &'a serde_json::Map<String, Value>,
    out: &mut Vec<(String, &'a Value)>,
) -> Result<(), SpecError> {
    for (key, v) in members {
        let name = if prefix.is_empty() { key.clone() } else { format!("{prefix}.{key}") };
        match v {
            Value::Object(inner) if field(&name).is_none() && is_group(&name) => collect_members(&name, inner, out)?,
            _ if field(&name).is_some() => out.push((name, v)),
            _ => return Err(unknown_field(&name, &shown(v))),
        }
    }
    Ok(())
}

/// "an object", "a number", … for a message.
fn json_kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "true or false",
        Value::Number(_) => "a number",
        Value::String(_) => "text",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

fn lookup_mut<'a>(root: &'a mut Value, dotted: &str) -> Option<&'a mut Value> {
    let mut v = root;
    for key in dotted.split('.') {
        v = v.as_object_mut()?.get_mut(key)?;
    }
    // Whole sub-objects cannot be set from one value.
    if v.is_object() { None } else { Some(v) }
}

/// One value for one field as its source gives it: text (a share link's or the CLI's) or JSON
/// (a spec object's member).
#[derive(Debug, Clone, Copy)]
enum Given<'a> {
    Text(&'a str),
    Json(&'a Value),
}

impl Given<'_> {
    /// The value as an error shows it: text as it is (trimmed), a JSON string without its
    /// quotes, other JSON in its compact form.
    fn shown(&self) -> String {
        match self {
            Given::Text(raw) => raw.trim().to_string(),
            Given::Json(v) => shown(v),
        }
    }
}

/// The JSON value a given value stands for in `info`'s field, or the refusal naming the field,
/// the value and what is allowed. Text and JSON meet the same words: "`abc` is not a number",
/// allowed "a number in 200 to 10000 N·s/m". The range itself is checked with the rest of the
/// spec ([`RunSpec::validate_given`]), except for whole numbers outside `u64`.
fn typed(info: &FieldInfo, given: &Given) -> Result<Value, SpecError> {
    let name = info.name.as_str();
    let raw = given.shown();
    let refuse = |kind: &str, what: &str| {
        SpecError::invalid(name, raw.clone(), allowed_text(info, kind), format!("`{raw}` is not {what}"))
    };
    match &info.kind {
        FieldKind::Number { .. } => {
            let v = match given {
                Given::Text(t) => t.trim().parse::<f64>().map_err(|_| refuse("a number", "a number"))?,
                Given::Json(Value::Number(n)) => n.as_f64().ok_or_else(|| refuse("a number", "a number"))?,
                Given::Json(_) => return Err(refuse("a number", "a number")),
            };
            serde_json::Number::from_f64(v)
                .map(Value::Number)
                .ok_or_else(|| refuse("a finite number", "a finite number"))
        }
        FieldKind::Integer { .. } => {
            let whole: Option<i128> = match given {
                Given::Text(t) => t.trim().parse::<i128>().ok(),
                Given::Json(Value::Number(n)) => n
                    .as_u64()
                    .map(i128::from)
                    .or_else(|| n.as_i64().map(i128::from))
                    // JSON's 5.0 is the whole number 5 (as JSON Schema's `integer` reads it).
                    .or_else(|| n.as_f64().filter(|x| x.fract() == 0.0 && x.abs() <= 2f64.powi(63)).map(|x| x as i128)),
                Given::Json(_) => None,
            };
            let whole = whole.ok_or_else(|| refuse("a whole number", "a whole number"))?;
            u64::try_from(whole).map(Value::from).map_err(|_| integer_out_of_range(info, &raw))
        }
        FieldKind::Choice { options, .. } => {
            let choice = match given {
                Given::Text(t) => Some(t.trim()),
                Given::Json(v) => v.as_str(),
            };
            match choice {
                Some(c) if options.iter().any(|o| o == c) => Ok(Value::String(c.to_string())),
                _ => Err(SpecError::invalid(
                    name,
                    raw.clone(),
                    info.allowed(),
                    format!("`{raw}` is not a choice of {name} ({})", info.allowed()),
                )),
            }
        }
        FieldKind::Boolean => match given {
            Given::Text("true" | "1") | Given::Json(Value::Bool(true)) => Ok(Value::Bool(true)),
            Given::Text("false" | "0") | Given::Json(Value::Bool(false)) => Ok(Value::Bool(false)),
            _ => Err(SpecError::invalid(name, raw.clone(), info.allowed(), format!("`{raw}` is not true or false"))),
        },
    }
}

/// "a number in 200 to 10000 N·s/m": the kind of value and, where the field has one, its range.
fn allowed_text(info: &FieldInfo, kind: &str) -> String {
    match info.kind {
        FieldKind::Number { .. } | FieldKind::Integer { .. } => format!("{kind} in {}", info.allowed()),
        _ => kind.to_string(),
    }
}

fn diff_pairs(prefix: &str, mine: &Value, base: &Value, out: &mut Vec<(String, String)>) {
    match (mine, base) {
        (Value::Object(m), Value::Object(b)) => {
            for (key, v) in m {
                let name = if prefix.is_empty() { key.clone() } else { format!("{prefix}.{key}") };
                diff_pairs(&name, v, b.get(key).unwrap_or(&Value::Null), out);
            }
        }
        _ if mine != base => {
            let text = match mine {
                Value::String(s) => s.clone(),
                // Rust's float Display is the shortest text that parses back to the same bits,
                // and writes 3600.0 as "3600", as a browser's String(x) does.
                Value::Number(n) if n.is_f64() => format!("{}", n.as_f64().unwrap_or(f64::NAN)),
                other => other.to_string(),
            };
            out.push((prefix.to_string(), text));
        }
        _ => {}
    }
}
