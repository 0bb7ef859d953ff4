//! What the studies share in reducing and summarising cells: a run error as a cell carries it,
//! an index study's grid point over its seeds, and cells grouped by grid point.

use serde_json::{Map, Value, json};

use super::spread;
use crate::solver::SimError;

/// A run error as a cell carries it: the error's JSON (`kind` and its fields) with `message`.
pub fn error_json(err: &SimError) -> Value {
    let mut v = serde_json::to_value(err).unwrap_or_else(|_| json!({ "kind": "internal" }));
    if let Value::Object(map) = &mut v {
        map.insert("message".into(), Value::String(err.to_string()));
    }
    v
}

/// One grid point of an index study over its seeds, as its summary shows it: how many runs
/// finished, every index's spread over them (`{name: Spread}`, report order), and the seeds that
/// stopped with their errors. `group` yields each seed's (seed, indices if finished, error).
pub(crate) fn index_point_summary<'a>(
    group: impl IntoIterator<Item = (u64, Option<&'a crate::analysis::indices::Indices>, Option<&'a Value>)>,
) -> (usize, Map<String, Value>, Vec<Value>) {
    let mut finished = Vec::new();
    let mut stopped = Vec::new();
    for (seed, indices, error) in group {
        match indices {
            Some(ix) => finished.push(*ix),
            None => stopped.push(json!({ "seed": seed, "error": error })),
        }
    }
    let spreads = crate::analysis::indices::INDEX_INFO
        .iter()
        .enumerate()
        .map(|(k, info)| {
            let values: Vec<f64> = finished.iter().map(|ix| ix.entries()[k].1).collect();
            (info.name.to_string(), json!(spread::Spread::of(&values)))
        })
        .collect();
    (finished.len(), spreads, stopped)
}

/// Indices of the finished values among `cells` grouped by grid point: `cells` in grid order with
/// `seeds` cells per grid point; `pick` gives a finished cell's value.
pub fn per_point<C, T>(cells: &[C], seeds: usize, pick: impl Fn(&C) -> Option<T>) -> Vec<Vec<T>> {
    cells.chunks(seeds.max(1)).map(|group| group.iter().filter_map(&pick).collect()).collect()
}
