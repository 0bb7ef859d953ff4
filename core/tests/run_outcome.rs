//! The outcome table's labels and units (`OUTCOME_INFO`, sent in `hello.outcome`) name every
//! field of the serialised `RunOutcome`, each with the unit its name ends in.

use hddas_core::solver::OUTCOME_INFO;
use hddas_core::{RunSpec, simulate};

#[test]
fn outcome_info_names_every_outcome_field_with_its_unit() {
    let spec = RunSpec { duration_s: 1.0, transient_s: 0.5, ..RunSpec::default() };
    let run = simulate(&spec, &mut ()).expect("a short default run");
    let value = serde_json::to_value(&run.outcome).unwrap();
    // serde_json keeps the order of the struct (preserve_order), which the page's table follows.
    let fields: Vec<&str> = value.as_object().unwrap().keys().map(String::as_str).collect();
    let named: Vec<&str> = OUTCOME_INFO.iter().map(|i| i.name).collect();
    assert_eq!(fields, named, "OUTCOME_INFO and RunOutcome list different fields, or in another order");
    for info in OUTCOME_INFO {
        let suffix = match info.unit {
            "" => None,
            "m" => Some("_m"),
            "rpm" => Some("_rpm"),
            "J" => Some("_j"),
            other => panic!("{}: a unit this test does not know: {other}", info.name),
        };
        match suffix {
            Some(s) => {
                assert!(info.name.ends_with(s), "{} is in {} but its name does not end in {s}", info.name, info.unit)
            }
            None => assert!(
                value[info.name].is_boolean() || value[info.name].is_u64(),
                "{} has no unit but is not a count or a yes/no",
                info.name
            ),
        }
        assert!(!info.label.contains('_'), "{}: the label is words, not an id", info.name);
    }
}
