//! The paper's parameter studies: the speed × damping grid (Figs. 11–12) and the comparison of
//! the traditional models with HDD-AS (Figs. 13–14). Each point is an ordinary run reduced to its
//! indices (no modes, no histories kept); points run in parallel on the available cores, and the
//! result does not depend on how many.

use serde::Serialize;

use super::indices::Indices;
use crate::run_spec::{ModelVariant, RunSpec};
use crate::solver::{SimError, simulate};

/// One grid point of a speed × damping study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepPoint {
    pub speed_rpm: f64,
    pub damping_ns_per_m: f64,
    /// The run's indices, or why it stopped (e.g. rotor–stator contact).
    pub indices: Result<Indices, SimError>,
}

/// Runs `base` at every (speed, damping) pair, speeds outer, dampings inner.
pub fn speed_damping_sweep(base: &RunSpec, speeds_rpm: &[f64], dampings_ns_per_m: &[f64]) -> Vec<SweepPoint> {
    let cells: Vec<usize> = (0..speeds_rpm.len() * dampings_ns_per_m.len()).collect();
    speed_damping_cells(base, speeds_rpm, dampings_ns_per_m, &cells)
}

/// Runs only the given cells of the speed × damping grid (cell i is speed i / D, damping i mod D
/// for D dampings), in the order given: one shard of [`speed_damping_sweep`], with the same
/// result for each cell.
pub fn speed_damping_cells(
    base: &RunSpec,
    speeds_rpm: &[f64],
    dampings_ns_per_m: &[f64],
    cells: &[usize],
) -> Vec<SweepPoint> {
    let d = dampings_ns_per_m.len();
    let specs: Vec<RunSpec> = cells
        .iter()
        .map(|&i| RunSpec { speed_rpm: speeds_rpm[i / d], damping_ns_per_m: dampings_ns_per_m[i % d], ..base.clone() })
        .collect();
    let results = run_all(&specs);
    specs
        .iter()
        .zip(results)
        .map(|(s, r)| SweepPoint { speed_rpm: s.speed_rpm, damping_ns_per_m: s.damping_ns_per_m, indices: r })
        .collect()
}

/// Index ratios traditional / HDD-AS under the same inputs (the paper's Fig. 14).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelComparison {
    pub hdd_as: Indices,
    pub traditional_3dof: Indices,
    pub traditional_2dof: Indices,
    /// (index name, traditional-3dof / hdd-as, traditional-2dof / hdd-as).
    pub ratios: Vec<(String, f64, f64)>,
}

/// Runs the three model variants on `base` and forms the ratios.
pub fn compare_models(base: &RunSpec) -> Result<ModelComparison, SimError> {
    let specs: Vec<RunSpec> = ModelVariant::ALL.iter().map(|&model| RunSpec { model, ..base.clone() }).collect();
    let mut out = run_all(&specs).into_iter();
    let (hdd, three, two) = (out.next().unwrap()?, out.next().unwrap()?, out.next().unwrap()?);
    Ok(ModelComparison::of(hdd, three, two))
}

impl ModelComparison {
    /// The comparison of the three models' indices: each traditional index over the HDD-AS one.
    pub fn of(hdd_as: Indices, traditional_3dof: Indices, traditional_2dof: Indices) -> Self {
        let ratios = hdd_as
            .entries()
            .iter()
            .zip(traditional_3dof.entries())
            .zip(traditional_2dof.entries())
            .map(|(((name, h), (_, t3)), (_, t2))| (name.to_string(), t3 / h, t2 / h))
            .collect();
        Self { hdd_as, traditional_3dof, traditional_2dof, ratios }
    }
}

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
