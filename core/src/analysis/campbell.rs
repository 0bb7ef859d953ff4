//! The Campbell diagram: a fine speed sweep × road seeds, each run's amplitude spectral density
//! of e, the vertical UMP, F_x and T_L, read as frequency × speed against the linear model's
//! natural frequencies and the rotor orders (1×, p×, 6p×, slot order).
//!
//! Each cell (speed, seed) is an ordinary run; its spectra are Welch ASDs (√PSD, unit/√Hz) over
//! the index window with [`CAMPBELL_SEGMENT_S`] segments. Cells run in parallel (`run_each`),
//! each independent of the others, so the result is the same for any number of threads and for
//! any sharding of the grid.

use serde::{Deserialize, Serialize};

use super::linear_model::LinearModel;
use super::parallel::run_each;
use super::spectrum::welch_psd;
use crate::run_spec::RunSpec;
use crate::solver::{Signal, simulate};

/// The signals of the diagram, in table order.
pub const CAMPBELL_SIGNALS: [Signal; 4] =
    [Signal::Eccentricity, Signal::UmpFy, Signal::DrivingForce, Signal::LoadTorque];

/// Welch segment length (s): 1 Hz bins, fine enough to separate the wheel-hop and rotor–stator
/// modes and the orders at 50 rpm steps, with ~15 averages in the default 8 s window.
pub const CAMPBELL_SEGMENT_S: f64 = 1.0;

/// One cell's spectra: `asd[s][k]` of signal `CAMPBELL_SIGNALS[s]` at frequency bin k (unit/√Hz),
/// or why its run stopped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CampbellCell {
    pub speed_rpm: f64,
    pub seed: u64,
    /// The spectra, or the run's error message.
    pub asd: Result<Vec<Vec<f64>>, String>,
}

/// The frequency bins of every cell's spectra (Hz), from 0 to the Nyquist frequency.
pub fn campbell_frequencies_hz(spec: &RunSpec) -> Vec<f64> {
    let segment = segment_len(spec);
    (0..=segment / 2).map(|k| k as f64 * spec.output_rate_hz / segment as f64).collect()
}

fn segment_len(spec: &RunSpec) -> usize {
    ((CAMPBELL_SEGMENT_S * spec.output_rate_hz).round() as usize).max(2)
}

/// Runs the given cells of the speeds × seeds grid (cell i is speed i / S, seed i mod S for S
/// seeds), in the order given.
pub fn campbell_cells(base: &RunSpec, speeds_rpm: &[f64], seeds: &[u64], cells: &[usize]) -> Vec<CampbellCell> {
    let s = seeds.len();
    let specs: Vec<RunSpec> =
        cells.iter().map(|&i| RunSpec { speed_rpm: speeds_rpm[i / s], seed: seeds[i % s], ..base.clone() }).collect();
    run_each(&specs, |spec| {
        let asd = simulate(spec, &mut ()).map_err(|e| e.to_string()).map(|run| campbell_asd(&run));
        CampbellCell { speed_rpm: spec.speed_rpm, seed: spec.seed, asd }
    })
}

/// A finished run's spectra: `asd[s][k]` of signal `CAMPBELL_SIGNALS[s]` at bin k (unit/√Hz).
pub fn campbell_asd(run: &crate::solver::RunResult) -> Vec<Vec<f64>> {
    let spec = &run.spec;
    let fs = run.histories.sample_rate_hz;
    CAMPBELL_SIGNALS
        .iter()
        .map(|&signal| {
            let x = run.histories.after(signal, spec.transient_s);
            welch_psd(x, fs, segment_len(spec)).values.iter().map(|p| p.sqrt()).collect()
        })
        .collect()
}

/// The rotor orders at `speed_rpm` (Hz): 1× the rotation frequency n/60, p× (the electrical
/// frequency), 6p× (the torque ripple of a three-phase machine) and the slot order Q×.
pub fn rotor_orders_hz(spec: &RunSpec, speed_rpm: f64) -> [(String, f64); 4] {
    let f = speed_rpm / 60.0;
    let (p, q) = (spec.motor.pole_pairs as f64, spec.motor.slots as f64);
    [
        ("1×".into(), f),
        (format!("p× ({p})"), p * f),
        (format!("6p× ({})", 6.0 * p), 6.0 * p * f),
        (format!("slot order ({q}×)"), q * f),
    ]
}

/// An order the runs show that [`rotor_orders_hz`] does not name: 12× the rotation frequency
/// (3p× at the default p = 4). The driving force and the load torque carry it (measured at
/// 64, 91 and 118 Hz at 321, 457 and 593 rpm); it is drawn only where [`order_seen`] finds it
/// in the data, not assumed.
pub const EXTRA_ORDER: f64 = 12.0;

/// How far (dB) the ASD at an order's frequency must stand above its column's median for the
/// order to count as seen at that speed (10 dB: a line that stands out of the broadband
/// response by a factor of about 3 in amplitude).
pub const ORDER_SEEN_DB: f64 = 10.0;

/// Whether order `k` (× the rotation frequency n/60) stands out of one signal's Campbell map
/// `asd_by_speed[j][b]` (speed j, frequency bin b at `freqs_hz[b]`): at half or more of the
/// speeds whose column has at least 5 finite bins and reaches the order's frequency, the
/// largest of the three bins nearest k·n/60 is [`ORDER_SEEN_DB`] above the column's median
/// (in dB, so the median of the amplitudes), over at least two such columns. The page's
/// Campbell figure applies the same rule to the maps it shows.
pub fn order_seen(asd_by_speed: &[Vec<f64>], freqs_hz: &[f64], speeds_rpm: &[f64], k: f64) -> bool {
    let Some(&top_hz) = freqs_hz.last() else { return false };
    let (mut columns, mut seen) = (0usize, 0usize);
    for (col, &n) in asd_by_speed.iter().zip(speeds_rpm) {
        let f = k * n / 60.0;
        let mut finite: Vec<f64> = col.iter().copied().filter(|v| v.is_finite() && *v > 0.0).collect();
        if finite.len() < 5 || f > top_hz {
            continue;
        }
        columns += 1;
        finite.sort_by(f64::total_cmp);
        let median = finite[finite.len() / 2];
        let bin = (0..freqs_hz.len().min(col.len()))
            .min_by(|&a, &b| (freqs_hz[a] - f).abs().total_cmp(&(freqs_hz[b] - f).abs()))
            .unwrap_or(0);
        let near = col[bin.saturating_sub(1)..(bin + 2).min(col.len())]
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(f64::NEG_INFINITY, f64::max);
        if near > 0.0 && 20.0 * (near / median).log10() >= ORDER_SEEN_DB {
            seen += 1;
        }
    }
    columns >= 2 && 2 * seen >= columns
}

/// The linear model's natural frequencies at `speed_rpm` (Hz), by mode name.
pub fn natural_frequencies_hz(spec: &RunSpec, speed_rpm: f64) -> Vec<(String, f64)> {
    let at = RunSpec { speed_rpm, ..spec.clone() };
    LinearModel::for_spec(&at).modes().into_iter().map(|m| (m.name, m.natural_frequency_hz)).collect()
}

/// Mean over the finished seeds of each speed: `table[s][j][k]` for signal s, speed j, bin k
/// (NaN where no seed finished), and the count of finished seeds per speed. `cells` in grid order.
pub fn mean_over_seeds(cells: &[CampbellCell], speeds: usize, bins: usize) -> (Vec<Vec<Vec<f64>>>, Vec<usize>) {
    let per_speed = cells.len() / speeds.max(1);
    let mut table = vec![vec![vec![0.0; bins]; speeds]; CAMPBELL_SIGNALS.len()];
    let mut finished = vec![0; speeds];
    for (i, cell) in cells.iter().enumerate() {
        let j = i / per_speed.max(1);
        if let Ok(asd) = &cell.asd {
            finished[j] += 1;
            for (s, spectrum) in asd.iter().enumerate() {
                for (k, v) in spectrum.iter().enumerate().take(bins) {
                    table[s][j][k] += v;
                }
            }
        }
    }
    for signal in &mut table {
        for (j, row) in signal.iter_mut().enumerate() {
            for v in row.iter_mut() {
                *v = if finished[j] == 0 { f64::NAN } else { *v / finished[j] as f64 };
            }
        }
    }
    (table, finished)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_order_is_seen_where_its_line_stands_out_of_the_columns() {
        let freqs: Vec<f64> = (0..=200).map(f64::from).collect();
        let speeds = [300.0, 400.0, 500.0, 600.0];
        // A flat map with a line 20 dB (×10) up at 12 n/60 Hz: seen; at 12 dB up only on one
        // column of four: not seen; a flat map: not seen.
        let map = |gain: &dyn Fn(usize) -> f64| -> Vec<Vec<f64>> {
            speeds
                .iter()
                .enumerate()
                .map(|(j, n)| {
                    let at = (EXTRA_ORDER * n / 60.0).round() as usize;
                    freqs.iter().map(|&f| if f as usize == at { gain(j) } else { 1.0 }).collect()
                })
                .collect()
        };
        assert!(order_seen(&map(&|_| 10.0), &freqs, &speeds, EXTRA_ORDER));
        assert!(!order_seen(&map(&|j| if j == 0 { 4.0 } else { 1.0 }), &freqs, &speeds, EXTRA_ORDER));
        assert!(!order_seen(&map(&|_| 1.0), &freqs, &speeds, EXTRA_ORDER));
        // Just under and just over the 10 dB threshold.
        assert!(!order_seen(&map(&|_| 10f64.powf(9.9 / 20.0)), &freqs, &speeds, EXTRA_ORDER));
        assert!(order_seen(&map(&|_| 10f64.powf(10.1 / 20.0)), &freqs, &speeds, EXTRA_ORDER));
    }

    /// A cell's spectra do not depend on the other cells it ran with (so neither on the thread
    /// count nor on the shard), and the table is the mean of the seeds' spectra.
    #[test]
    fn a_cell_is_the_same_alone_or_in_a_grid() {
        let base = RunSpec { duration_s: 3.0, ..RunSpec::default() };
        let speeds = [200.0, 600.0];
        let seeds = [1, 2];
        let all = campbell_cells(&base, &speeds, &seeds, &[0, 1, 2, 3]);
        let alone = campbell_cells(&base, &speeds, &seeds, &[3]);
        assert_eq!(all[3], alone[0]);
        assert_eq!((all[3].speed_rpm, all[3].seed), (600.0, 2));
        let bins = campbell_frequencies_hz(&base);
        assert_eq!(all[0].asd.as_ref().unwrap()[0].len(), bins.len());
        let (table, finished) = mean_over_seeds(&all, 2, bins.len());
        assert_eq!(finished, vec![2, 2]);
        let a = all[0].asd.as_ref().unwrap()[3][10];
        let b = all[1].asd.as_ref().unwrap()[3][10];
        assert_eq!(table[3][0][10], (a + b) / 2.0);
    }
}
