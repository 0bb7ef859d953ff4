//! The share-link query string of a spec: `v=<run-spec version>` and then the fields that
//! differ from that version's defaults, as `name=value` pairs joined by `&`, so `/?<query>`
//! reproduces the run today and after the defaults change (see `hddas_core::run_spec::versions`).

use hddas_core::RunSpec;
use percent_encoding::{AsciiSet, NON_ALPHANUMERIC, utf8_percent_encode};

/// Bytes escaped in a query name or value: everything outside the RFC 3986 unreserved set, so
/// that any URL parser reads the query back identically (`+` would otherwise turn into a space).
const QUERY_ESCAPED: &AsciiSet = &NON_ALPHANUMERIC.remove(b'-').remove(b'_').remove(b'.').remove(b'~');

/// `v=2&damping_ns_per_m=3600&seed=7` for a spec that differs from the defaults in those two
/// fields; `v=2` for the default spec (2 being the current [`hddas_core::run_spec::SPEC_VERSION`]).
pub fn share_query(spec: &RunSpec) -> String {
    spec.to_link_pairs()
        .iter()
        .map(|(name, value)| format!("{}={}", percent_encode(name), percent_encode(value)))
        .collect::<Vec<_>>()
        .join("&")
}

/// Percent-encodes every byte outside the RFC 3986 unreserved set.
pub fn percent_encode(text: &str) -> String {
    utf8_percent_encode(text, QUERY_ESCAPED).to_string()
}

/// The link to `spec` on a dashboard served at `base` (e.g. `http://127.0.0.1:8080/`).
pub fn share_link(base: &str, spec: &RunSpec) -> String {
    let base = base.trim_end_matches('?');
    format!("{base}?{}", share_query(spec))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_spec_has_only_the_version() {
        assert_eq!(share_query(&RunSpec::default()), format!("v={}", hddas_core::run_spec::SPEC_VERSION));
    }

    #[test]
    fn changed_fields_round_trip_through_from_link_pairs() {
        let spec = RunSpec { damping_ns_per_m: 3600.0, seed: 7, ..RunSpec::default() };
        let q = share_query(&spec);
        assert!(q.starts_with(&format!("v={}&", hddas_core::run_spec::SPEC_VERSION)), "{q}");
        assert!(q.contains("damping_ns_per_m=3600"), "{q}");
        assert!(q.contains("seed=7"), "{q}");
        let pairs: Vec<(&str, &str)> = q.split('&').filter_map(|p| p.split_once('=')).collect();
        assert_eq!(RunSpec::from_link_pairs(pairs).unwrap(), spec);
        assert_eq!(share_link("http://127.0.0.1:8080/", &spec), format!("http://127.0.0.1:8080/?{q}"));
    }

    #[test]
    fn reserved_bytes_are_escaped() {
        assert_eq!(percent_encode("a+b c&d=é-_.~"), "a%2Bb%20c%26d%3D%C3%A9-_.~");
    }
}
