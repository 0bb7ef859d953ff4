//! The speed target: a 10 s ISO-B run at 700 rpm, c = 2300 N·s/m, e₀ = 0.1 mm with the
//! full coupled model (real-time UMP), on one core: the defaults (version 5: the slip-limited
//! 1 ms step, the free-wheel ends read from the dense output, the indices as time averages),
//! version 4 (the fixed 1/3000 s step, the quadratic current-zero search, the indices sampled at
//! the steps), and version 2's 0.2 ms step, where the bit-identical optimisations of the solver
//! show alone. Compare the cases of one run with each other, not across days.

use criterion::{Criterion, criterion_group, criterion_main};
use hddas_core::run_spec::versions::defaults_of;
use hddas_core::run_spec::{RoadClass, RunSpec};

fn coupled_run(c: &mut Criterion) {
    let case = |base: RunSpec| RunSpec {
        speed_rpm: 700.0,
        damping_ns_per_m: 2300.0,
        eccentricity_mm: 0.1,
        road_class: RoadClass::B,
        duration_s: 10.0,
        ..base
    };
    let spec = case(RunSpec::default());
    let v4 = case(defaults_of(4).expect("version 4"));
    let v2_step = RunSpec { time_step_s: 2.0e-4, ..v4.clone() };
    let mut group = c.benchmark_group("coupled");
    group.sample_size(20);
    group
        .bench_function("hdd-as 10 s ISO-B 700 rpm", |b| b.iter(|| hddas_core::simulate(&spec, &mut ()).expect("run")));
    group.bench_function("hdd-as 10 s ISO-B 700 rpm, version 4 (1/3000 s, step samples)", |b| {
        b.iter(|| hddas_core::simulate(&v4, &mut ()).expect("run"))
    });
    group.bench_function("hdd-as 10 s ISO-B 700 rpm, 0.2 ms step (v2)", |b| {
        b.iter(|| hddas_core::simulate(&v2_step, &mut ()).expect("run"))
    });
    group.finish();
}

criterion_group!(benches, coupled_run);
criterion_main!(benches);
