use hddas_core::spec::{CurrentZeroSearch, IndexAveraging, RoadClass, RunSpec};
fn cpu() -> f64 {
    let mut ts = [0i64; 2];
    unsafe extern "C" { fn clock_gettime(c: i32, ts: *mut [i64; 2]) -> i32; }
    unsafe { clock_gettime(3, &mut ts) };
    ts[0] as f64 + ts[1] as f64 * 1e-9
}
fn main() {
    let rpm: f64 = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(700.0);
    let base = RunSpec { speed_rpm: rpm, damping_ns_per_m: 2300.0, eccentricity_mm: 0.1, road_class: RoadClass::B, duration_s: 10.0, ..RunSpec::default() };
    let v4 = base.clone();
    let mk = |h: f64, z, a| RunSpec { time_step_s: h, current_zero_search: z, index_averaging: a, ..base.clone() };
    let cases = [("v4 1/3000 quad samples", v4),
        ("1ms quad samples", mk(1e-3, CurrentZeroSearch::Quadratic, IndexAveraging::StepSamples)),
        ("1ms dense samples", mk(1e-3, CurrentZeroSearch::DenseOutput, IndexAveraging::StepSamples)),
        ("1ms dense gauss", mk(1e-3, CurrentZeroSearch::DenseOutput, IndexAveraging::DenseOutputGauss)),
        ("0.5ms dense gauss", mk(5e-4, CurrentZeroSearch::DenseOutput, IndexAveraging::DenseOutputGauss))];
    let only: Option<usize> = std::env::args().nth(2).map(|s| s.parse().unwrap());
    let mut best = vec![f64::INFINITY; cases.len()];
    for _ in 0..15 {
        for (k, (_, s)) in cases.iter().enumerate() {
            if only.is_some_and(|o| o != k) { continue; }
            let t0 = cpu();
            std::hint::black_box(hddas_core::simulate(s, &mut ()).unwrap());
            best[k] = best[k].min(cpu() - t0);
        }
    }
    for (k, (n, _)) in cases.iter().enumerate() { println!("{n:28} {:.2} ms", best[k] * 1e3); }
}
