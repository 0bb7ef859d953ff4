//! The contact map: one ordinary run per speed × road class cell, reduced to its contact time.

use std::time::Instant;

use hddas_core::analysis::contact_map::{CONTACT_MAP_SPEEDS_RPM, contact_map, contact_map_base};
use hddas_core::run_spec::RoadClass;
use hddas_core::{RunSpec, SimError, simulate};

#[test]
fn the_map_of_the_defaults_marks_rough_roads_and_matches_single_runs() {
    let spec = RunSpec::default();
    let started = Instant::now();
    let map = contact_map(&spec).unwrap();
    eprintln!(
        "contact map: {} runs of {} s in {:.2} s",
        map.cells.len(),
        map.duration_s,
        started.elapsed().as_secs_f64()
    );
    assert_eq!(map.cells.len(), CONTACT_MAP_SPEEDS_RPM.len() * 8);
    assert_eq!(map.road_classes, RoadClass::ALL.to_vec());
    let cell = |rpm: f64, c: RoadClass| map.cells.iter().find(|x| x.speed_rpm == rpm && x.road_class == c).unwrap();
    // The defaults' own road (B) and A run clear at every speed; H touches at every speed.
    for &n in &CONTACT_MAP_SPEEDS_RPM {
        assert_eq!(cell(n, RoadClass::A).contact_time_s, None, "A at {n} rpm");
        assert_eq!(cell(n, RoadClass::B).contact_time_s, None, "B at {n} rpm");
        assert!(cell(n, RoadClass::H).contact_time_s.is_some(), "H at {n} rpm");
    }
    // Every cell is the run of its settings.
    for (n, c) in [(1000.0, RoadClass::E), (300.0, RoadClass::C), (50.0, RoadClass::G)] {
        let run = simulate(&RunSpec { speed_rpm: n, road_class: c, ..map.held_fixed.clone() }, &mut ());
        let t = match run {
            Err(SimError::RotorStatorContact { time_s, .. }) => Some(time_s),
            Ok(_) => None,
            Err(e) => panic!("{e}"),
        };
        assert_eq!(cell(n, c).contact_time_s, t, "{c:?} at {n} rpm");
    }
}

#[test]
fn the_map_does_not_depend_on_the_speed_or_road_class_of_the_run() {
    let a = contact_map_base(&RunSpec::default());
    let b = contact_map_base(&RunSpec { speed_rpm: 777.0, road_class: RoadClass::F, ..RunSpec::default() });
    assert_eq!(a, b);
    let c = contact_map_base(&RunSpec { damping_ns_per_m: 5000.0, ..RunSpec::default() });
    assert_ne!(a, c);
    // A long run is swept over its first 10 s, with its ramp and transient fitted.
    let long = contact_map_base(&RunSpec { duration_s: 60.0, transient_s: 10.0, ..RunSpec::default() });
    assert_eq!((long.duration_s, long.transient_s, long.effective_startup_ramp_s()), (10.0, 9.5, 1.0));
    long.validate().unwrap();
}
