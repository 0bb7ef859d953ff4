//! Run-spec version 2's start-up ramp and the tyre-enveloping option: a run starts settled
//! instead of being thrown against the stator by the road's first step; the default indices
//! of ISO A–B runs stay within 1 % of version 1's; the contact-patch average removes what a
//! tyre of contact length L bridges, |H(n)| = |sin(πnL)/(πnL)|, with its slope the derivative
//! of its height, the same bits for the same seed.

use std::ops::ControlFlow;

use hddas_core::analysis::indices::Indices;
use hddas_core::analysis::spectrum::welch_psd;
use hddas_core::model::road::RoadProfile;
use hddas_core::model::tyre_enveloping::ContactPatchAverage;
use hddas_core::run_spec::versions::defaults_of;
use hddas_core::run_spec::{RoadClass, RoadEnveloping, RoadGenerator};
use hddas_core::{RunObserver, RunSpec, Signal, SignalChunk, SimError, simulate};

/// Keeps the eccentricity of every chunk, so a run that fails still shows its first moments.
#[derive(Default)]
struct Eccentricity(Vec<(f64, f64)>);

impl RunObserver for Eccentricity {
    fn on_chunk(&mut self, chunk: &SignalChunk, _: f64) -> ControlFlow<()> {
        let t = &chunk.columns[Signal::Time.index()];
        let e = &chunk.columns[Signal::Eccentricity.index()];
        self.0.extend(t.iter().copied().zip(e.iter().copied()));
        ControlFlow::Continue(())
    }
}

fn road_h_at_50_rpm(base: RunSpec) -> RunSpec {
    RunSpec { road_class: RoadClass::H, speed_rpm: 50.0, eccentricity_mm: 0.0, damping_ns_per_m: 10_000.0, ..base }
}

#[test]
fn road_h_at_50_rpm_no_longer_touches_from_the_initial_step() {
    // Version 1: the whole road at once under a car at rest; contact in 9 ms.
    let v1 = road_h_at_50_rpm(defaults_of(1).unwrap());
    match simulate(&v1, &mut ()) {
        Err(SimError::RotorStatorContact { time_s, .. }) => assert!(time_s < 0.02, "v1 touched at {time_s} s"),
        other => panic!("version 1 was expected to touch at once: {:?}", other.map(|r| r.outcome)),
    }
    // Version 2: the road fades in over 1 s; in the first 0.1 s |e| stays under a quarter of the gap.
    let v2 = road_h_at_50_rpm(defaults_of(2).unwrap());
    assert_eq!(v2.startup_ramp_s, 1.0);
    let mut seen = Eccentricity::default();
    let result = simulate(&v2, &mut seen);
    let early: f64 = seen.0.iter().filter(|(t, _)| *t <= 0.1).map(|(_, e)| e.abs()).fold(0.0, f64::max);
    assert!(seen.0.iter().any(|(t, _)| *t >= 0.1), "the run got past 0.1 s");
    let gap = v2.motor.air_gap_m;
    assert!(early < 0.25 * gap, "|e| in the first 0.1 s: {early} m (gap {gap} m)");
    // Road H is rough enough to touch by driving on it: when it does, the faded-in road is
    // already rougher than class E (⅛ of H's height), and not in the first moments.
    if let Err(SimError::RotorStatorContact { time_s, .. }) = result {
        let s = time_s / v2.startup_ramp_s;
        let w = if s >= 1.0 { 1.0 } else { s * s * (3.0 - 2.0 * s) };
        assert!(time_s > 0.2 && w > 0.125, "touched at {time_s} s with {w} of the road on");
    }
}

fn relative_change(a: f64, b: f64) -> f64 {
    (b - a).abs() / a.abs()
}

#[test]
fn the_default_indices_of_iso_a_and_b_runs_move_by_less_than_one_percent() {
    for class in [RoadClass::A, RoadClass::B] {
        for speed_rpm in [100.0, 500.0, 1000.0] {
            let v1 = RunSpec { road_class: class, speed_rpm, ..defaults_of(1).unwrap() };
            let v2 = RunSpec { road_class: class, speed_rpm, ..defaults_of(2).unwrap() };
            let i1 = Indices::of_run(&simulate(&v1, &mut ()).unwrap());
            let i2 = Indices::of_run(&simulate(&v2, &mut ()).unwrap());
            for ((name, a), (_, b)) in i1.entries().iter().zip(i2.entries()) {
                let d = relative_change(*a, b);
                assert!(d < 0.01, "{class:?} {speed_rpm} rpm {name}: v1 {a}, v2 {b} ({:.3} %)", 100.0 * d);
            }
        }
    }
}

#[test]
fn a_zero_ramp_is_version_one_bit_for_bit() {
    let v1 = defaults_of(1).unwrap();
    let same = RunSpec { startup_ramp_s: 0.0, road_enveloping: RoadEnveloping::None, ..defaults_of(2).unwrap() };
    let (a, b) = (simulate(&v1, &mut ()).unwrap(), simulate(&same, &mut ()).unwrap());
    for &s in Signal::ALL.iter() {
        let (x, y) = (a.histories.column(s), b.histories.column(s));
        assert!(x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits()), "{}", s.name());
    }
}

#[test]
fn the_run_starts_at_rest_on_a_flat_road_and_the_road_enters_without_a_kink() {
    let spec = defaults_of(2).unwrap();
    let run = simulate(&spec, &mut ()).unwrap();
    let q = run.histories.column(Signal::Road);
    let dt = 1.0 / run.histories.sample_rate_hz;
    // At t = 0 the road is at the height under the tyre and flat: the first steps barely move it.
    let rate0 = (q[1] - q[0]) / dt;
    let rate_full = q.windows(2).skip(1500).map(|w| ((w[1] - w[0]) / dt).abs()).fold(0.0, f64::max);
    assert!(rate0.abs() < 1e-3 * rate_full, "road rate at t = 0: {rate0} m/s (later up to {rate_full})");
    // After the window the road is the profile itself.
    let road =
        RoadProfile::generate(spec.road_class, spec.road_generator, spec.road_cutoff_cycles_per_m, spec.seed, 200.0);
    let v = spec.vehicle_speed_mps();
    for k in [1000, 1001, 4000, 9999] {
        let t = k as f64 * dt;
        assert_eq!(q[k].to_bits(), road.height_m(v * t).to_bits(), "sample {k}");
    }
    let sprung = run.histories.column(Signal::SprungDisplacement);
    assert_eq!(sprung[0], q[0], "the car starts on the road's initial height");
}

#[test]
fn a_start_up_ramp_ends_with_the_transient_at_the_latest() {
    let short = RunSpec { startup_ramp_s: 0.5, transient_s: 0.5, duration_s: 2.0, ..RunSpec::default() };
    let long = RunSpec { startup_ramp_s: 3.0, ..short.clone() };
    long.validate().unwrap();
    assert_eq!(long.effective_startup_ramp_s(), 0.5);
    let (a, b) = (simulate(&short, &mut ()).unwrap(), simulate(&long, &mut ()).unwrap());
    assert_eq!(a.outcome, b.outcome);
    assert_eq!(Indices::of_run(&a), Indices::of_run(&b));
    let err = RunSpec { startup_ramp_s: 11.0, transient_s: 20.0, duration_s: 30.0, ..RunSpec::default() }.validate();
    let err = err.unwrap_err();
    assert_eq!(err.field, "startup_ramp_s");
    assert_eq!(err.allowed, "0 to 10 s");
}

/// Contact length L of the default tyre (2a), m.
const L: f64 = 0.1;

#[test]
fn the_contact_average_removes_a_sinusoid_of_wavelength_l_and_keeps_long_waves() {
    // Averaged over L, every wave of the road shrinks by sin(πnL)/(πnL): measured as the PSD
    // ratio of the enveloped and the raw road in bands, on a filtered-noise road (which has
    // power up to the 50 cycles/m grid limit), "frequency" in cycles/m.
    let road = RoadProfile::generate(RoadClass::B, RoadGenerator::FilteredNoise, 0.011, 3, 4000.0);
    let env = ContactPatchAverage::new(&road, L);
    let dx = 0.01;
    let n = 390_000;
    let raw: Vec<f64> = (0..n).map(|k| road.height_m(k as f64 * dx)).collect();
    let avg: Vec<f64> = (0..n).map(|k| env.height_m(&road, k as f64 * dx)).collect();
    let fs = 1.0 / dx;
    let seg = 4096;
    let raw_psd = welch_psd(&raw, fs, seg);
    let avg_psd = welch_psd(&avg, fs, seg);
    let (f, p_raw, p_avg) = (&raw_psd.frequency_hz, &raw_psd.values, &avg_psd.values);
    for (lo, hi) in [(0.2, 0.4), (1.0, 1.5), (2.5, 3.0), (4.0, 5.0), (7.0, 8.0), (14.0, 16.0)] {
        let (mut num, mut den, mut model) = (0.0, 0.0, 0.0);
        let mut count = 0.0;
        for k in 0..f.len() {
            if f[k] >= lo && f[k] < hi {
                num += p_avg[k];
                den += p_raw[k];
                model += env.gain(f[k]).powi(2);
                count += 1.0;
            }
        }
        let (measured, expected) = (num / den, model / count);
        assert!(
            (measured - expected).abs() < 0.03 * expected.max(0.02),
            "{lo}–{hi} cycles/m: |H|² measured {measured}, sinc² {expected}"
        );
    }
    // A sinusoid of wavelength L is removed exactly: its average over one period is zero.
    assert!(env.gain(1.0 / L) < 1e-15);
}

#[test]
fn the_enveloped_slope_is_the_derivative_of_the_enveloped_height_and_repeats_per_seed() {
    for generator in [RoadGenerator::FilteredNoise, RoadGenerator::Harmonic] {
        let road = RoadProfile::generate(RoadClass::D, generator, 0.011, 7, 300.0);
        let env = ContactPatchAverage::new(&road, L);
        let h = 1e-6;
        for x in [-0.3, 0.0, 0.004, 0.05, 1.234_567, 57.0, 299.99, 301.0] {
            let fd = (env.height_m(&road, x + h) - env.height_m(&road, x - h)) / (2.0 * h);
            let slope = env.slope(&road, x);
            assert!((fd - slope).abs() < 1e-6 * (1.0 + slope.abs()), "{generator:?} x = {x}: {fd} vs {slope}");
        }
        // The average of a cubic piece is continuous across grid nodes.
        let node = 12.0;
        let (a, b) = (env.height_m(&road, node - 1e-12), env.height_m(&road, node + 1e-12));
        assert!((a - b).abs() < 1e-12, "{a} {b}");
        let again = ContactPatchAverage::new(&RoadProfile::generate(RoadClass::D, generator, 0.011, 7, 300.0), L);
        for x in [0.0, 3.3, 200.0] {
            assert_eq!(env.height_m(&road, x).to_bits(), again.height_m(&road, x).to_bits());
            assert_eq!(env.slope(&road, x).to_bits(), again.slope(&road, x).to_bits());
        }
    }
}

#[test]
fn an_enveloped_run_is_bit_identical_per_seed() {
    let spec = RunSpec {
        road_enveloping: RoadEnveloping::ContactAverage,
        road_class: RoadClass::C,
        duration_s: 3.0,
        transient_s: 1.0,
        ..RunSpec::default()
    };
    let (a, b) = (simulate(&spec, &mut ()).unwrap(), simulate(&spec, &mut ()).unwrap());
    assert_eq!(a.outcome, b.outcome);
    let other = simulate(&RunSpec { seed: 2, ..spec }, &mut ()).unwrap();
    assert_ne!(a.outcome, other.outcome);
}
