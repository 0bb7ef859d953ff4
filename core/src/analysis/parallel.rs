//! Runs on every core: a job over a list (specs, cell indices), results in input order, so a
//! study's result does not depend on how many cores ran it.

use crate::analysis::indices::Indices;
use crate::run_spec::RunSpec;
use crate::solver::{SimError, simulate};

/// Runs every spec and keeps its indices, spread over the available cores; results in input order.
pub fn run_all(specs: &[RunSpec]) -> Vec<Result<Indices, SimError>> {
    run_each(specs, |spec| simulate(spec, &mut ()).map(|r| Indices::of_run(&r)))
}

/// `job` on every spec, spread over the available cores; results in input order.
pub fn run_each<T: Send>(specs: &[RunSpec], job: impl Fn(&RunSpec) -> T + Sync) -> Vec<T> {
    run_each_index(specs, job)
}

/// `job` on every item, spread over the available cores; results in input order.
pub fn run_each_index<I: Sync, T: Send>(specs: &[I], job: impl Fn(&I) -> T + Sync) -> Vec<T> {
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get()).min(specs.len().max(1));
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut slots: Vec<Option<T>> = (0..specs.len()).map(|_| None).collect();
    let done = std::sync::Mutex::new(&mut slots);
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                loop {
                    let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(spec) = specs.get(k) else { break };
                    let result = job(spec);
                    done.lock().expect("no worker panics while holding the lock")[k] = Some(result);
                }
            });
        }
    });
    slots.into_iter().map(|r| r.expect("every spec ran")).collect()
}
