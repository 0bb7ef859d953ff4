//! The study speed targets, on all cores (`run_each`): the paper's 7 × 7 speed × damping
//! grid of 10 s runs (`speed_damping_sweep`) and the default Campbell diagram, 61 speeds × 5 road
//! seeds of 10 s runs (`campbell_cells`, as `hddas campbell` runs it), at today's defaults
//! (run-spec version 5) and at version 4's (the fixed 1/3000 s step, the quadratic current-zero
//! search, the indices sampled at the steps) for the ratio. Ten samples each keep the whole
//! bench near three minutes on a 2-core machine.

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use hddas_core::analysis::campbell::campbell_cells;
use hddas_core::analysis::study::sweep::speed_damping_sweep;
use hddas_core::run_spec::RunSpec;
use hddas_core::run_spec::versions::defaults_of;

/// Today's defaults and version 4's, with the name suffix of each.
fn versions() -> [(&'static str, RunSpec); 2] {
    [("", RunSpec::default()), (", version 4", defaults_of(4).expect("version 4"))]
}

fn sweep_7x7(c: &mut Criterion) {
    let speeds_rpm: Vec<f64> = (1..=7).map(|k| 100.0 * k as f64).collect();
    let dampings_ns_per_m: Vec<f64> = (0..7).map(|k| 1200.0 + 400.0 * k as f64).collect();
    let mut group = c.benchmark_group("studies");
    group.sample_size(10).measurement_time(Duration::from_secs(8));
    for (suffix, defaults) in versions() {
        let base = RunSpec { duration_s: 10.0, ..defaults };
        group.bench_function(format!("sweep 7 x 7 speeds 100-700 rpm x dampings 1200-3600, 10 s runs{suffix}"), |b| {
            b.iter(|| {
                let points = speed_damping_sweep(&base, &speeds_rpm, &dampings_ns_per_m);
                assert_eq!(points.len(), 49);
                points
            })
        });
    }
    group.finish();
}

fn campbell_61x5(c: &mut Criterion) {
    // `hddas campbell` defaults: 61 speeds evenly from 50 to 1000 rpm, seeds 1-5, 10 s runs.
    let speeds_rpm: Vec<f64> = (0..61).map(|k| 50.0 + 950.0 * k as f64 / 60.0).collect();
    let seeds: Vec<u64> = (1..=5).collect();
    let cells: Vec<usize> = (0..speeds_rpm.len() * seeds.len()).collect();
    let mut group = c.benchmark_group("studies");
    group.sample_size(10).measurement_time(Duration::from_secs(40));
    for (suffix, base) in versions() {
        group.bench_function(format!("campbell 61 speeds 50-1000 rpm x 5 seeds, 10 s runs{suffix}"), |b| {
            b.iter(|| {
                let out = campbell_cells(&base, &speeds_rpm, &seeds, &cells);
                assert_eq!(out.len(), 305);
                out
            })
        });
    }
    group.finish();
}

criterion_group!(benches, sweep_7x7, campbell_61x5);
criterion_main!(benches);
