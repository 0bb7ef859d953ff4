//! What the core's test files share.

use serde_json::Value;

/// Writes `top`'s members over `base`'s, object by object (a golden case's spec over its
/// version's defaults): a member `top` names replaces `base`'s, the rest of `base` stays.
pub fn overlay(base: &mut Value, top: &Value) {
    match (base, top) {
        (Value::Object(b), Value::Object(t)) => {
            for (k, v) in t {
                match b.get_mut(k) {
                    Some(slot) => overlay(slot, v),
                    None => {
                        b.insert(k.clone(), v.clone());
                    }
                }
            }
        }
        (b, t) => *b = t.clone(),
    }
}
