//! The cost of the contact search on a run that does not touch: the `coupled_run` bench case
//! (10 s, ISO B, 700 rpm, today's defaults) with `contact_search` as given (`dense-output`,
//! default, or `step-start`, versions 1–5). Count its instructions with callgrind:
//! `valgrind --tool=callgrind target/debug/examples/contact_cost step-start` and the same with
//! `dense-output`; it prints the run's indices so the two can be compared.

use hddas_core::run_spec::{ContactSearch, RoadClass, RunSpec};

fn main() {
    let search: ContactSearch = match std::env::args().nth(1) {
        Some(name) => serde_json::from_value(serde_json::Value::from(name)).expect("a contact_search name"),
        None => RunSpec::default().contact_search,
    };
    let spec = RunSpec {
        speed_rpm: 700.0,
        damping_ns_per_m: 2300.0,
        eccentricity_mm: 0.1,
        road_class: RoadClass::B,
        duration_s: 10.0,
        contact_search: search,
        ..RunSpec::default()
    };
    let run = hddas_core::simulate(&spec, &mut ()).expect("the bench case does not touch");
    let indices = hddas_core::analysis::indices::Indices::of_run(&run);
    println!("{search:?}: {}", serde_json::to_string(&indices).unwrap());
}
