//! ISO 8608 road generators against the class line and table, and the spectral estimators
//! against closed forms.

use std::f64::consts::PI;

use hddas_core::analysis::spectrum::{amplitude_spectrum, to_db, transfer_h1, welch_cross_spectrum, welch_psd};
use hddas_core::model::road::{
    REFERENCE_SPATIAL_FREQUENCY_CYCLES_PER_M, RoadProfile, filtered_noise_band_variance_m2, filtered_noise_variance_m2,
    iso8608_band_rms_m, iso8608_psd_m3, iso8608_reference_psd_m3,
};
use hddas_core::run_spec::{RoadClass, RoadGenerator};
use num_complex::Complex64;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;
use realfft::RealFftPlanner;

const ISO_LO: f64 = 0.011;
const ISO_HI: f64 = 2.83;

/// Grid samples q(k Δx), k < count, read through the public interpolant.
fn grid_samples(road: &RoadProfile, count: usize) -> Vec<f64> {
    let dx = road.grid_spacing_m();
    (0..count).map(|k| road.height_m(k as f64 * dx)).collect()
}

/// Variance inside [lo, hi] cycles/m of a record by Parseval on its full-length FFT (m²).
fn band_variance_fft(q: &[f64], dx: f64, lo: f64, hi: f64) -> f64 {
    let n = q.len();
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
    let mut input = q.to_vec();
    let mut out = fft.make_output_vec();
    fft.process(&mut input, &mut out).unwrap();
    let dn = 1.0 / (n as f64 * dx);
    out.iter()
        .enumerate()
        .filter(|(k, _)| {
            let f = *k as f64 * dn;
            f >= lo && f <= hi
        })
        .map(|(_, c)| 2.0 * c.norm_sqr() / (n as f64 * n as f64))
        .sum()
}

fn normal(rng: &mut Pcg64) -> f64 {
    StandardNormal.sample(rng)
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

#[test]
fn iso_constants_match_the_table() {
    let table_mm = [3.81, 7.61, 15.23, 30.45, 60.90, 121.8, 243.6, 487.2];
    assert_eq!(REFERENCE_SPATIAL_FREQUENCY_CYCLES_PER_M, 0.1);
    assert!((iso8608_reference_psd_m3(RoadClass::A) - 16e-6).abs() < 1e-18);
    assert!((iso8608_reference_psd_m3(RoadClass::B) - 64e-6).abs() < 1e-18);
    assert!((iso8608_reference_psd_m3(RoadClass::H) - 262_144e-6).abs() < 1e-12);
    for (class, want) in RoadClass::ALL.into_iter().zip(table_mm) {
        let got = iso8608_band_rms_m(class, ISO_LO, ISO_HI) * 1e3;
        assert!((got - want).abs() / want < 2e-3, "{class:?}: {got} mm vs {want} mm");
        // The class line passes through G_d(n₀) at n₀ and falls 12 dB per octave... in PSD, ×1/4.
        let g0 = iso8608_reference_psd_m3(class);
        assert!((iso8608_psd_m3(class, 0.1) - g0).abs() < 1e-12 * g0);
        assert!((iso8608_psd_m3(class, 0.2) - g0 / 4.0).abs() < 1e-12 * g0);
    }
}

/// Welch PSD of a 20 km road, averaged in log-spaced bands over 0.05–2 cycles/m, divided by the
/// ISO line averaged the same way; returns the ratios per band.
fn band_ratios_to_iso(class: RoadClass, generator: RoadGenerator, seed: u64) -> Vec<f64> {
    let road = RoadProfile::generate(class, generator, 0.011, seed, 20_000.0);
    let dx = road.grid_spacing_m();
    // Off-grid positions exercise the interpolant, not just the stored samples.
    let count = (20_000.0 / dx) as usize;
    let q: Vec<f64> = (0..count).map(|k| road.height_m((k as f64 + 0.37) * dx)).collect();
    let psd = welch_psd(&q, 1.0 / dx, 1 << 14);
    let edges: Vec<f64> = (0..=8).map(|i| 0.05 * (40f64).powf(i as f64 / 8.0)).collect();
    edges
        .windows(2)
        .map(|e| {
            let (mut est, mut line) = (0.0, 0.0);
            for (&n, &p) in psd.frequency_hz.iter().zip(&psd.values) {
                if n >= e[0] && n < e[1] {
                    est += p;
                    line += iso8608_psd_m3(class, n);
                }
            }
            est / line
        })
        .collect()
}

#[test]
fn filtered_noise_psd_follows_the_class_line() {
    for class in [RoadClass::A, RoadClass::B] {
        let ratios = band_ratios_to_iso(class, RoadGenerator::FilteredNoise, 7);
        eprintln!("filtered noise {class:?}: {ratios:.3?}");
        for r in ratios {
            assert!((r - 1.0).abs() < 0.15, "{class:?} band ratio {r}");
        }
    }
}

#[test]
fn harmonic_psd_follows_the_class_line() {
    for class in [RoadClass::A, RoadClass::B] {
        let ratios = band_ratios_to_iso(class, RoadGenerator::Harmonic, 11);
        eprintln!("harmonic {class:?}: {ratios:.3?}");
        for r in ratios {
            assert!((r - 1.0).abs() < 0.15, "{class:?} band ratio {r}");
        }
    }
}

#[test]
fn harmonic_rms_matches_the_iso_table() {
    let table_mm = [(RoadClass::A, 3.81), (RoadClass::B, 7.61), (RoadClass::C, 15.23)];
    for (class, want_mm) in table_mm {
        // Over one full period (2²¹ samples) the phases cancel out of the variance.
        let road = RoadProfile::generate(class, RoadGenerator::Harmonic, ISO_LO, 3, 20_000.0);
        let q = grid_samples(&road, 1 << 21);
        let got_mm = rms(&q) * 1e3;
        eprintln!("harmonic {class:?} full-period rms {got_mm:.4} mm");
        assert!((got_mm - want_mm).abs() / want_mm < 0.05, "{class:?}: {got_mm} mm");
        // Over the first 2.5 km of a normal-length road (not a whole period) it is still close.
        let short = RoadProfile::generate(class, RoadGenerator::Harmonic, ISO_LO, 3, 2_500.0);
        let q_short = grid_samples(&short, 250_000);
        let got_short_mm = rms(&q_short) * 1e3;
        eprintln!("harmonic {class:?} 2.5 km rms {got_short_mm:.4} mm");
        assert!((got_short_mm - want_mm).abs() / want_mm < 0.10, "{class:?} 2.5 km: {got_short_mm} mm");
    }
}

#[test]
fn filtered_noise_band_rms_matches_the_iso_table() {
    let dx = 0.01;
    let n = 1 << 21;
    for (class, want_mm) in [(RoadClass::A, 3.81), (RoadClass::B, 7.61)] {
        // With n₀₀ far below the band the in-band part is the ISO line: the table value.
        // With n₀₀ = 0.011 the filter has already halved the PSD at the band edge, and the
        // in-band variance is G₀n₀²/n₀₀ (atan(2.83/0.011) − π/4), 0.886² of the table's.
        for (cutoff, expected_mm) in
            [(0.001, want_mm), (0.011, filtered_noise_band_variance_m2(class, 0.011, ISO_LO, ISO_HI).sqrt() * 1e3)]
        {
            let (mut band, mut raw) = (0.0, 0.0);
            let seeds = [21u64, 22, 23, 24];
            for seed in seeds {
                let road = RoadProfile::generate(class, RoadGenerator::FilteredNoise, cutoff, seed, n as f64 * dx);
                let q = grid_samples(&road, n);
                band += band_variance_fft(&q, dx, ISO_LO, ISO_HI);
                raw += q.iter().map(|v| v * v).sum::<f64>() / n as f64;
            }
            let band_mm = (band / seeds.len() as f64).sqrt() * 1e3;
            let raw_mm = (raw / seeds.len() as f64).sqrt() * 1e3;
            let stationary_mm = filtered_noise_variance_m2(class, cutoff).sqrt() * 1e3;
            eprintln!(
                "filtered noise {class:?} n00={cutoff}: band {band_mm:.3} mm (expect {expected_mm:.3}), \
                 raw {raw_mm:.3} mm (stationary {stationary_mm:.3})"
            );
            assert!((band_mm - expected_mm).abs() / expected_mm < 0.05, "band rms {band_mm} mm");
            // Energy below the band and above 2.83 cycles/m makes the raw RMS larger.
            assert!(raw_mm > 1.1 * band_mm, "raw {raw_mm} vs band {band_mm}");
            if cutoff == 0.011 {
                // 84 km at a 14.5 m correlation length: enough for the raw variance too.
                assert!((raw_mm - stationary_mm).abs() / stationary_mm < 0.05, "raw rms {raw_mm} mm");
            }
        }
        // The closed-form shortfall at the default cut-off is what the doc states.
        let ratio = filtered_noise_band_variance_m2(class, 0.011, ISO_LO, ISO_HI).sqrt()
            / iso8608_band_rms_m(class, ISO_LO, ISO_HI);
        assert!((ratio - 0.886).abs() < 1e-3, "ratio {ratio}");
    }
}

#[test]
fn filtered_noise_starts_stationary() {
    // If the process started at q = 0 the first height would have no spread at all.
    let cutoff = 0.011;
    let heights: Vec<f64> = (0..3000u64)
        .map(|seed| RoadProfile::generate(RoadClass::B, RoadGenerator::FilteredNoise, cutoff, seed, 1.0).height_m(0.0))
        .collect();
    let var = heights.iter().map(|h| h * h).sum::<f64>() / heights.len() as f64;
    let want = filtered_noise_variance_m2(RoadClass::B, cutoff);
    eprintln!("var q(0) over seeds {var:.4e} vs {want:.4e}");
    // Sampling std of a variance from 3000 normals is 2.6 %.
    assert!((var / want - 1.0).abs() < 0.12, "ratio {}", var / want);
}

#[test]
fn same_seed_is_bit_identical_and_seeds_differ() {
    for generator in [RoadGenerator::FilteredNoise, RoadGenerator::Harmonic] {
        let a = RoadProfile::generate(RoadClass::B, generator, 0.011, 42, 300.0);
        let b = RoadProfile::generate(RoadClass::B, generator, 0.011, 42, 300.0);
        let c = RoadProfile::generate(RoadClass::B, generator, 0.011, 43, 300.0);
        let xs: Vec<f64> = (0..30_000).map(|i| i as f64 * 0.0099731).collect();
        assert!(xs.iter().all(|&x| a.height_m(x).to_bits() == b.height_m(x).to_bits()));
        assert!(xs.iter().all(|&x| a.slope(x).to_bits() == b.slope(x).to_bits()));
        let differ = xs.iter().filter(|&&x| a.height_m(x) != c.height_m(x)).count();
        assert!(differ > xs.len() * 99 / 100, "{generator:?}: only {differ} differ");
        // Different roads, not a scaled or shifted copy: their correlation is small.
        let qa: Vec<f64> = xs.iter().map(|&x| a.height_m(x)).collect();
        let qc: Vec<f64> = xs.iter().map(|&x| c.height_m(x)).collect();
        let corr = qa.iter().zip(&qc).map(|(p, q)| p * q).sum::<f64>() / (rms(&qa) * rms(&qc) * xs.len() as f64);
        assert!(corr.abs() < 0.9, "{generator:?}: correlation {corr}");
    }
}

#[test]
fn profile_does_not_depend_on_requested_length() {
    // Filtered noise: for any length. Harmonic: for every length up to 2621.41 m.
    for (generator, long) in [(RoadGenerator::FilteredNoise, 30_000.0), (RoadGenerator::Harmonic, 2_621.0)] {
        let short = RoadProfile::generate(RoadClass::C, generator, 0.011, 5, 50.0);
        let mid = RoadProfile::generate(RoadClass::C, generator, 0.011, 5, 2_500.0);
        let long = RoadProfile::generate(RoadClass::C, generator, 0.011, 5, long);
        assert_eq!(short.length_m(), 50.0);
        for i in 0..5_000 {
            let x = i as f64 * 0.01;
            let h = short.height_m(x).to_bits();
            assert_eq!(h, mid.height_m(x).to_bits(), "{generator:?} x = {x}");
            assert_eq!(h, long.height_m(x).to_bits(), "{generator:?} x = {x}");
        }
    }
}

#[test]
fn road_seen_in_time_has_the_speed_scaled_psd() {
    // One road, driven at two speeds: the time PSD is G_q(f) = G_d(f / v) / v, because the
    // profile lives on distance and the speed only maps x = v t.
    let road = RoadProfile::generate(RoadClass::B, RoadGenerator::Harmonic, 0.011, 17, 20_000.0);
    let fs = 100.0;
    for v in [5.0, 20.0] {
        let count = (20_000.0 / v * fs) as usize;
        let q: Vec<f64> = (0..count).map(|k| road.height_m(v * k as f64 / fs)).collect();
        let psd = welch_psd(&q, fs, 1 << 14);
        let edges: Vec<f64> = (0..=4).map(|i| 0.1 * 10f64.powf(i as f64 / 4.0)).collect();
        for e in edges.windows(2) {
            let (mut est, mut line) = (0.0, 0.0);
            for (&f, &p) in psd.frequency_hz.iter().zip(&psd.values) {
                let n = f / v;
                if n >= e[0] && n < e[1] {
                    est += p * v;
                    line += iso8608_psd_m3(RoadClass::B, n);
                }
            }
            let r = est / line;
            eprintln!("v = {v} m/s, n in [{:.3}, {:.3}): v·G_q / G_d = {r:.3}", e[0], e[1]);
            assert!((r - 1.0).abs() < 0.15, "v = {v}: ratio {r}");
        }
    }
}

#[test]
fn height_is_continuous_and_slope_is_its_derivative() {
    for generator in [RoadGenerator::FilteredNoise, RoadGenerator::Harmonic] {
        let road = RoadProfile::generate(RoadClass::D, generator, 0.011, 13, 100.0);
        let dx = road.grid_spacing_m();
        let nodes: Vec<f64> = (1..5_000).map(|k| k as f64 * dx).collect();
        let q_rms = rms(&nodes.iter().map(|&x| road.height_m(x)).collect::<Vec<_>>());
        let s_rms = rms(&nodes.iter().map(|&x| road.slope(x)).collect::<Vec<_>>());
        for &node in &nodes {
            // A jump would be of the order of the RMS itself; a continuous function moves by
            // (derivative) · 2ε, about 10⁻⁸ of the RMS here.
            let eps = 1e-10;
            let jump = (road.height_m(node + eps) - road.height_m(node - eps)).abs();
            assert!(jump < 1e-6 * q_rms, "{generator:?} height jump {jump} at {node}");
            let sjump = (road.slope(node + eps) - road.slope(node - eps)).abs();
            assert!(sjump < 1e-5 * s_rms, "{generator:?} slope jump {sjump} at {node} (rms {s_rms})");
            // Central difference of the height inside a cell.
            let x = node + 0.31 * dx;
            let h = 1e-6 * dx;
            let fd = (road.height_m(x + h) - road.height_m(x - h)) / (2.0 * h);
            let s = road.slope(x);
            assert!((fd - s).abs() < 1e-5 * s_rms, "{generator:?} slope {s} vs fd {fd} at {x}");
        }
    }
}

#[test]
fn flat_road_is_zero() {
    let road = RoadProfile::generate(RoadClass::H, RoadGenerator::Flat, 0.011, 1, 100.0);
    for i in 0..2_000 {
        let x = i as f64 * 0.0537;
        assert_eq!((road.height_m(x), road.slope(x)), (0.0, 0.0));
    }
}

#[test]
fn road_profile_is_send_and_sync() {
    fn check<T: Send + Sync + Clone>() {}
    check::<RoadProfile>();
}

#[test]
fn amplitude_spectrum_shows_the_sine_amplitude() {
    let fs = 1000.0;
    let n = 8000;
    // 12.5 Hz sits on a bin (Δf = 0.125 Hz); add an offset that the mean removal must hide.
    let (a, f) = (0.7, 12.5);
    let x: Vec<f64> = (0..n).map(|k| 3.0 + a * (2.0 * PI * f * k as f64 / fs + 0.4).sin()).collect();
    let s = amplitude_spectrum(&x, fs);
    let (i, &peak) = s.values.iter().enumerate().max_by(|p, q| p.1.total_cmp(q.1)).unwrap();
    assert!((s.frequency_hz[i] - f).abs() < 1e-9, "peak at {} Hz", s.frequency_hz[i]);
    assert!((peak - a).abs() < 1e-6 * a, "peak {peak}");
    assert!(s.values[0] < 1e-9, "mean not removed: {}", s.values[0]);
    assert_eq!(s.frequency_hz.len(), n / 2 + 1);
    // Half-way between bins the Hann scalloping loss is 1.42 dB (factor 0.849).
    let f2 = 12.5625;
    let x2: Vec<f64> = (0..n).map(|k| a * (2.0 * PI * f2 * k as f64 / fs).sin()).collect();
    let s2 = amplitude_spectrum(&x2, fs);
    let peak2 = s2.values.iter().cloned().fold(0.0, f64::max);
    assert!((peak2 / a - 0.8488).abs() < 0.01, "mid-bin peak ratio {}", peak2 / a);
}

#[test]
fn welch_psd_of_white_noise_integrates_to_its_variance() {
    let sigma = 2.5;
    let fs = 200.0;
    let mut rng = Pcg64::seed_from_u64(77);
    let x: Vec<f64> = (0..1 << 18).map(|_| sigma * normal(&mut rng)).collect();
    let psd = welch_psd(&x, fs, 1024);
    let df = psd.frequency_hz[1] - psd.frequency_hz[0];
    let total: f64 = psd.values.iter().sum::<f64>() * df;
    eprintln!("∫PSD = {total:.4} vs σ² = {}", sigma * sigma);
    assert!((total / (sigma * sigma) - 1.0).abs() < 0.02, "integral {total}");
    // White: flat at 2σ²/f_s everywhere away from DC.
    let level = 2.0 * sigma * sigma / fs;
    let mean_mid: f64 = psd.values[10..500].iter().sum::<f64>() / 490.0;
    assert!((mean_mid / level - 1.0).abs() < 0.02, "level {mean_mid} vs {level}");
    // A signal's cross spectrum with itself is its PSD.
    let (f, sxx) = welch_cross_spectrum(&x, &x, fs, 1024);
    assert_eq!(f, psd.frequency_hz);
    for (c, p) in sxx.iter().zip(&psd.values) {
        assert!((c.re - p).abs() <= 1e-12 * p.abs().max(1e-30) && c.im.abs() <= 1e-12 * p.abs().max(1e-30));
    }
}

#[test]
fn welch_psd_of_a_sine_holds_its_power() {
    let (a, f, fs) = (1.5, 37.0, 1000.0);
    let x: Vec<f64> = (0..100_000).map(|k| a * (2.0 * PI * f * k as f64 / fs).cos()).collect();
    let psd = welch_psd(&x, fs, 2000);
    let df = psd.frequency_hz[1];
    let total: f64 = psd.values.iter().sum::<f64>() * df;
    assert!((total / (a * a / 2.0) - 1.0).abs() < 0.01, "power {total}");
}

#[test]
fn h1_recovers_fir_and_first_order_filters() {
    let fs = 500.0;
    let mut rng = Pcg64::seed_from_u64(5);
    let u: Vec<f64> = (0..1 << 17).map(|_| normal(&mut rng)).collect();
    let seg = 1024;

    // FIR: y_k = 0.5 u_k + 0.3 u_{k−1} + 0.2 u_{k−2}.
    let b = [0.5, 0.3, 0.2];
    let y_fir: Vec<f64> = (0..u.len()).map(|k| (0..3).filter(|&m| k >= m).map(|m| b[m] * u[k - m]).sum()).collect();
    let fir = |f: f64| -> Complex64 {
        (0..3).map(|m| b[m] * Complex64::from_polar(1.0, -2.0 * PI * f * m as f64 / fs)).sum()
    };
    // First order: y_k = a y_{k−1} + (1 − a) u_k, H = (1 − a) / (1 − a e^(−iω/f_s)).
    let a = 0.9;
    let mut y_iir = vec![0.0; u.len()];
    for k in 0..u.len() {
        let prev = if k > 0 { y_iir[k - 1] } else { 0.0 };
        y_iir[k] = a * prev + (1.0 - a) * u[k];
    }
    let iir = |f: f64| -> Complex64 {
        Complex64::new(1.0 - a, 0.0) / (Complex64::new(1.0, 0.0) - a * Complex64::from_polar(1.0, -2.0 * PI * f / fs))
    };

    for (name, y, h) in [("fir", &y_fir, &fir as &dyn Fn(f64) -> Complex64), ("first-order", &y_iir, &iir)] {
        let est = transfer_h1(&u, y, fs, seg);
        let mut worst_mag: f64 = 0.0;
        let mut worst_phase: f64 = 0.0;
        let mut worst_coh: f64 = 1.0;
        for (i, &f) in est.frequency_hz.iter().enumerate() {
            // Skip DC (removed by the per-segment mean) and the FIR's deep notch near Nyquist.
            if !(f > 2.0 && f < 0.45 * fs) {
                continue;
            }
            let want = h(f);
            worst_mag = worst_mag.max((est.magnitude[i] / want.norm() - 1.0).abs());
            let dphi = (est.phase_rad[i] - want.arg() + PI).rem_euclid(2.0 * PI) - PI;
            worst_phase = worst_phase.max(dphi.abs());
            worst_coh = worst_coh.min(est.coherence[i]);
        }
        eprintln!("{name}: worst |H| error {worst_mag:.4}, phase {worst_phase:.4} rad, min γ² {worst_coh:.4}");
        assert!(worst_mag < 0.03, "{name}: magnitude error {worst_mag}");
        assert!(worst_phase < 0.03, "{name}: phase error {worst_phase}");
        assert!(worst_coh > 0.98, "{name}: coherence {worst_coh}");
    }
    // With independent noise added to the output, H1 stays unbiased while γ² drops.
    let mut rng2 = Pcg64::seed_from_u64(6);
    let y_noisy: Vec<f64> = y_fir.iter().map(|v| v + 0.3 * normal(&mut rng2)).collect();
    let est = transfer_h1(&u, &y_noisy, fs, seg);
    let i = est.frequency_hz.iter().position(|&f| f >= 50.0).unwrap();
    let f = est.frequency_hz[i];
    let (hm, noise_psd, u_psd) = (fir(f).norm(), 0.09, 1.0);
    let want_coh = hm * hm * u_psd / (hm * hm * u_psd + noise_psd);
    let band = i - 20..i + 20;
    let mean_mag: f64 = est.magnitude[band.clone()].iter().sum::<f64>() / 40.0;
    let mean_coh: f64 = est.coherence[band].iter().sum::<f64>() / 40.0;
    assert!((mean_mag / hm - 1.0).abs() < 0.05, "noisy |H1| {mean_mag} vs {hm}");
    assert!((mean_coh - want_coh).abs() < 0.05, "noisy γ² {mean_coh} vs {want_coh}");
}

#[test]
fn decibels() {
    assert!((to_db(10.0) - 20.0).abs() < 1e-12);
    assert!((to_db(0.5) + 6.0206).abs() < 1e-4);
    assert_eq!(to_db(1.0), 0.0);
}
