//! Rotor–stator contact located inside the step (run-spec version 6, `contact_search =
//! dense-output`): the run stops at the instant |e| reaches the air gap, read from the step's
//! dense output, where versions 1–5 stopped at the first step start in contact.

use hddas_core::run_spec::{ContactSearch, RoadClass};
use hddas_core::{RunSpec, SimError, simulate};

/// (time (s), offset (m)) at which `spec` touches; panics if it does not.
fn contact(spec: &RunSpec) -> (f64, f64) {
    match simulate(spec, &mut ()) {
        Err(SimError::RotorStatorContact { time_s, eccentricity_mm, air_gap_mm }) => {
            assert_eq!(air_gap_mm, spec.motor.air_gap_m * 1e3);
            (time_s, eccentricity_mm * 1e-3)
        }
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("no contact: {:?}", spec.to_link_pairs()),
    }
}

/// Specs that touch (the contact map's rough roads, a large static eccentricity, a rotor-fixed
/// runout, a small air gap), each with a name.
fn touching() -> Vec<(&'static str, RunSpec)> {
    let h = |rpm: f64| RunSpec { road_class: RoadClass::H, speed_rpm: rpm, ..RunSpec::default() };
    let mut small_gap = RunSpec { road_class: RoadClass::E, speed_rpm: 700.0, ..RunSpec::default() };
    small_gap.motor.air_gap_m = 0.0015;
    vec![
        ("H 100 rpm", h(100.0)),
        ("H 300 rpm", h(300.0)),
        ("H 500 rpm", h(500.0)),
        ("H 1000 rpm", h(1000.0)),
        (
            "G 700 rpm e0 0.5 mm",
            RunSpec { road_class: RoadClass::G, speed_rpm: 700.0, eccentricity_mm: 0.5, ..RunSpec::default() },
        ),
        ("H 500 rpm runout 0.2 mm", RunSpec { dynamic_eccentricity_mm: 0.2, ..h(500.0) }),
        ("E 700 rpm gap 1.5 mm", small_gap),
    ]
}

/// At every touching spec the run stops where |e| (the offset, with a runout) is the gap: to
/// 10⁻⁹ of g, far inside the 1 %, where the step-start search overshot by up to 8 %;
/// and inside the step whose end the step-start search stopped at.
#[test]
fn contact_stops_the_run_where_the_offset_reaches_the_gap() {
    for (name, spec) in touching() {
        let gap = spec.motor.air_gap_m;
        let h = spec.effective_time_step_s();
        let (t, offset) = contact(&spec);
        assert!((offset - gap).abs() <= 1e-9 * gap, "{name}: |e| = {offset} m at contact, g = {gap} m");
        assert!((offset - gap).abs() <= 0.01 * gap, "{name}");
        let old = RunSpec { contact_search: ContactSearch::StepStart, ..spec.clone() };
        let (t_old, offset_old) = contact(&old);
        assert!(t <= t_old && t > t_old - h, "{name}: located {t} s, step start {t_old} s, step {h} s");
        assert!(offset_old >= gap, "{name}: the step start is past the gap ({offset_old} m)");
    }
}

/// The located instant converges with the step: the 1 ms step's and the 0.5 ms step's agree
/// to a tenth of a step (measured: ≤ 0.09 h, at 1000 rpm), and the 0.5 ms step is within 2 %
/// of a step of a step eight times finer (measured ≤ 1·10⁻⁵ s); the step-start search can only
/// say which step, and moves by up to a whole step.
#[test]
fn the_contact_instant_is_consistent_when_the_step_is_halved() {
    for (name, spec) in touching() {
        let h = spec.effective_time_step_s();
        let at = |divisor: f64| contact(&RunSpec { time_step_s: spec.time_step_s / divisor, ..spec.clone() }).0;
        let (full, half, fine) = (at(1.0), at(2.0), at(8.0));
        assert!((full - half).abs() <= 0.1 * h, "{name}: {full} s at h = {h} s, {half} s at h/2");
        assert!((half - fine).abs() <= 0.02 * h, "{name}: {half} s at h/2, {fine} s at h/8");
    }
}

/// A run that does not touch computes the same with either search: the check is one
/// comparison per sub-step that never fires.
#[test]
fn a_run_without_contact_is_the_same_with_either_search() {
    use hddas_core::analysis::indices::Indices;
    let spec = RunSpec { duration_s: 3.0, transient_s: 1.0, dynamic_eccentricity_mm: 0.05, ..RunSpec::default() };
    let new = simulate(&spec, &mut ()).unwrap();
    let old = simulate(&RunSpec { contact_search: ContactSearch::StepStart, ..spec.clone() }, &mut ()).unwrap();
    assert_eq!(
        serde_json::to_value(Indices::of_run(&new)).unwrap(),
        serde_json::to_value(Indices::of_run(&old)).unwrap()
    );
    assert_eq!(new.outcome, old.outcome);
    assert_eq!(new.histories.columns, old.histories.columns);
}
