//! The speed target: a 10 s ISO-B run at 700 rpm, c = 2300 N·s/m, e₀ = 0.1 mm with the
//! full coupled model (real-time UMP), on one core: the defaults (version 4: the 1/3000 s step
//! and the quadratic current-zero search), version 3's four regula-falsi trials at the same
//! step, and the 0.2 ms step of versions 1 and 2, where the bit-identical optimisations of the
//! solver show alone. Compare the cases of one run with each other, not across days.

use criterion::{Criterion, criterion_group, criterion_main};
use hddas_core::spec::{CurrentZeroSearch, RoadClass, RunSpec};

fn coupled_run(c: &mut Criterion) {
    let spec = RunSpec {
        speed_rpm: 700.0,
        damping_ns_per_m: 2300.0,
        eccentricity_mm: 0.1,
        road_class: RoadClass::B,
        duration_s: 10.0,
        ..RunSpec::default()
    };
    let v2_step = RunSpec { time_step_s: 2.0e-4, ..spec.clone() };
    let v3_search = RunSpec { current_zero_search: CurrentZeroSearch::FourSecantTrials, ..spec.clone() };
    let mut group = c.benchmark_group("coupled");
    group.sample_size(20);
    group
        .bench_function("hdd-as 10 s ISO-B 700 rpm", |b| b.iter(|| hddas_core::simulate(&spec, &mut ()).expect("run")));
    group.bench_function("hdd-as 10 s ISO-B 700 rpm, four regula-falsi trials (v3)", |b| {
        b.iter(|| hddas_core::simulate(&v3_search, &mut ()).expect("run"))
    });
    group.bench_function("hdd-as 10 s ISO-B 700 rpm, 0.2 ms step (v2)", |b| {
        b.iter(|| hddas_core::simulate(&v2_step, &mut ()).expect("run"))
    });
    group.finish();
}

criterion_group!(benches, coupled_run);
criterion_main!(benches);
