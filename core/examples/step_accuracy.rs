//! How far each index moves from a fine reference step, and what a run costs, for a list of
//! RK4 steps: the measurement behind `time_step_s`'s default (`docs/parameters.md`).
//!
//! ```sh
//! cargo run --release -p hddas-core --example step_accuracy -- 50,100,500,700,1000 0.000333333,0.0005,0.001
//! ```
//! First argument: speeds (rpm); second: values of `time_step_s` (s; the default slip-limited
//! rule may shorten them, and the printed h is the step taken); then, optional, the
//! `current_zero_search`, the `index_averaging` and the road class (defaults: today's, ISO B).
//! The reference is a 25 µs step. Prints, per speed and step, the largest relative change over
//! the six indices (and which index), and the run's thread CPU time (ms,
//! `CLOCK_THREAD_CPUTIME_ID`, one run).

use hddas_core::analysis::indices::Indices;
use hddas_core::run_spec::{CurrentZeroSearch, IndexAveraging, RoadClass, RunSpec};

fn thread_cpu_s() -> f64 {
    let mut ts = libc_timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes one timespec into the pointer it is given.
    unsafe { clock_gettime(3, &mut ts) }; // 3 = CLOCK_THREAD_CPUTIME_ID on Linux
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

#[repr(C)]
struct libc_timespec {
    tv_sec: i64,
    tv_nsec: i64,
}

unsafe extern "C" {
    fn clock_gettime(clock: i32, ts: *mut libc_timespec) -> i32;
}

fn list(arg: Option<String>, default: &str) -> Vec<f64> {
    arg.unwrap_or_else(|| default.to_string()).split(',').map(|s| s.trim().parse().expect("a number")).collect()
}

fn main() {
    let mut args = std::env::args().skip(1);
    let speeds = list(args.next(), "50,100,500,700,1000");
    let steps = list(args.next(), "0.000333333333333,0.0005");
    let search: CurrentZeroSearch = match args.next() {
        Some(name) => serde_json::from_value(serde_json::Value::from(name)).expect("a current_zero_search name"),
        None => RunSpec::default().current_zero_search,
    };
    let averaging: IndexAveraging = match args.next() {
        Some(name) => serde_json::from_value(serde_json::Value::from(name)).expect("an index_averaging name"),
        None => RunSpec::default().index_averaging,
    };
    let road: RoadClass = match args.next() {
        Some(name) => serde_json::from_value(serde_json::Value::from(name)).expect("a road class"),
        None => RoadClass::B,
    };
    for rpm in speeds {
        let base = RunSpec {
            speed_rpm: rpm,
            road_class: road,
            current_zero_search: search,
            index_averaging: averaging,
            ..RunSpec::default()
        };
        let reference =
            Indices::of_run(&hddas_core::simulate(&RunSpec { time_step_s: 25e-6, ..base.clone() }, &mut ()).unwrap());
        for &h in &steps {
            let spec = RunSpec { time_step_s: h, ..base.clone() };
            let t0 = thread_cpu_s();
            let r = hddas_core::simulate(&spec, &mut ()).unwrap_or_else(|e| panic!("{rpm} rpm, h = {h}: {e}"));
            let ms = (thread_cpu_s() - t0) * 1e3;
            let got = Indices::of_run(&r);
            let (mut worst, mut which) = (0.0f64, "");
            let mut all = String::new();
            for ((name, x), (_, y)) in got.entries().into_iter().zip(reference.entries()) {
                let d = (x - y) / y.abs().max(1e-300);
                all.push_str(&format!(" {name}={:+.3}%", d * 100.0));
                if d.abs() > worst {
                    worst = d.abs();
                    which = name;
                }
            }
            println!(
                "{rpm:6} rpm  h={:.3} ms  {ms:7.2} ms cpu  worst {:.3} % ({which}) |{all}",
                spec.effective_time_step_s() * 1e3,
                worst * 100.0
            );
        }
    }
}
