//! The share-link query string of a spec: the fields that differ from the defaults, as
//! `name=value` pairs joined by `&`, so `/?<query>` reproduces the run.

use hddas_core::RunSpec;

/// `damping_ns_per_m=3600&seed=7` for a spec that differs from the defaults in those two
/// fields; empty for the default spec.
pub fn share_query(spec: &RunSpec) -> String {
    spec.to_pairs_diff()
        .iter()
        .map(|(name, value)| format!("{}={}", percent_encode(name), percent_encode(value)))
        .collect::<Vec<_>>()
        .join("&")
}

/// Percent-encodes every byte outside the RFC 3986 unreserved set, so that the query is
/// read back identically by any URL parser (`+` would otherwise turn into a space).
pub fn percent_encode(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for b in text.bytes() {
        if b.is_ascii_alphanumeric() || matches!(b, b'-' | b'_' | b'.' | b'~') {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_spec_has_empty_query() {
        assert_eq!(share_query(&RunSpec::default()), "");
    }

    #[test]
    fn changed_fields_round_trip_through_from_pairs() {
        let spec = RunSpec { damping_ns_per_m: 3600.0, seed: 7, ..RunSpec::default() };
        let q = share_query(&spec);
        assert!(q.contains("damping_ns_per_m=3600"), "{q}");
        assert!(q.contains("seed=7"), "{q}");
        let pairs: Vec<(&str, &str)> = q.split('&').filter_map(|p| p.split_once('=')).collect();
        assert_eq!(RunSpec::from_pairs(pairs).unwrap(), spec);
    }

    #[test]
    fn reserved_bytes_are_escaped() {
        assert_eq!(percent_encode("a+b c&d=é"), "a%2Bb%20c%26d%3D%C3%A9");
    }
}
