//! The paper's qualitative findings, one test per statement that `docs/paper-comparison.md`
//! says the defaults reproduce, plus the shape of each that they do not (so the document
//! cannot drift from the code). Every case runs over run-spec version 2's frozen defaults
//! (`core/spec-versions/v2.json` with the fields added since at version 2's values), the spec
//! the document's commands name with `--spec-version 2`: the statements hold for those numbers
//! whatever later versions change.

use hddas_core::analysis::indices::Indices;
use hddas_core::analysis::linear_model::{FrfInput, FrfOutput, LinearModel};
use hddas_core::analysis::parallel::run_all;
use hddas_core::analysis::rig::{RIG_DEFAULT_DURATION_S, rig_report};
use hddas_core::analysis::transfer_estimate::{Estimator, Excitation, run_transmissibility};
use hddas_core::run_spec::versions::defaults_of;
use hddas_core::{ModelVariant, Preset, RoadClass, RunSpec, Signal, simulate};

/// The paper's Fig. 11–12 grid: ISO B, 100–700 rpm in 100 rpm steps.
const PAPER_SPEEDS_RPM: [f64; 7] = [100.0, 200.0, 300.0, 400.0, 500.0, 600.0, 700.0];
/// Its three dampings, and four more between them to see the shape of each curve (N·s/m).
const DAMPINGS_NS_PER_M: [f64; 7] = [1200.0, 1600.0, 2000.0, 2300.0, 2800.0, 3200.0, 3600.0];

fn v2() -> RunSpec {
    defaults_of(2).expect("version 2 is published")
}

/// Indices of `base` at every (speed, damping), speeds outer; panics on a run that stops.
fn grid(speeds_rpm: &[f64], dampings_ns_per_m: &[f64]) -> Vec<Vec<Indices>> {
    let base = RunSpec { road_class: RoadClass::B, ..v2() };
    let specs: Vec<RunSpec> = speeds_rpm
        .iter()
        .flat_map(|&speed_rpm| {
            let base = base.clone();
            dampings_ns_per_m.iter().map(move |&damping_ns_per_m| RunSpec {
                speed_rpm,
                damping_ns_per_m,
                ..base.clone()
            })
        })
        .collect();
    let mut runs = run_all(&specs).into_iter().map(|r| r.expect("ISO B at the defaults does not touch"));
    speeds_rpm.iter().map(|_| dampings_ns_per_m.iter().map(|_| runs.next().unwrap()).collect()).collect()
}

fn strictly_rising(xs: &[f64]) -> bool {
    xs.windows(2).all(|w| w[1] > w[0])
}

fn strictly_falling(xs: &[f64]) -> bool {
    xs.windows(2).all(|w| w[1] < w[0])
}

/// Index of the smallest value; the curve "first falls, then rises" when it is neither end.
fn argmin(xs: &[f64]) -> usize {
    (0..xs.len()).min_by(|&a, &b| xs[a].total_cmp(&xs[b])).unwrap()
}

#[test]
fn fig11_all_three_vertical_indices_rise_with_motor_speed_at_every_damping() {
    let g = grid(&PAPER_SPEEDS_RPM, &[1200.0, 2300.0, 3600.0]);
    for (j, c) in [1200.0, 2300.0, 3600.0].iter().enumerate() {
        let along = |f: fn(&Indices) -> f64| g.iter().map(|row| f(&row[j])).collect::<Vec<_>>();
        for (name, xs) in [("F_d", along(|i| i.tire_dynamic_load_rms_n)), ("z̈_s", along(|i| i.sprung_accel_rms_mps2))]
        {
            assert!(strictly_rising(&xs), "RMS {name} at c = {c} against speed: {xs:?}");
        }
        // The deflection rises steadily at 2300 and 3600 N·s/m; at 1200 it dips 1.1 % from 300
        // to 400 rpm on this road (the document says so), and still more than doubles overall.
        let f_d = along(|i| i.suspension_deflection_rms_m);
        if *c == 1200.0 {
            assert!(f_d.windows(2).all(|w| w[1] > 0.98 * w[0]) && f_d[6] > 2.0 * f_d[0], "RMS f_d at c = {c}: {f_d:?}");
        } else {
            assert!(strictly_rising(&f_d), "RMS f_d at c = {c} against speed: {f_d:?}");
        }
    }
}

#[test]
fn fig11_more_damping_lowers_the_deflection_and_raises_the_body_acceleration_at_every_speed() {
    let g = grid(&PAPER_SPEEDS_RPM, &DAMPINGS_NS_PER_M);
    for (row, n) in g.iter().zip(PAPER_SPEEDS_RPM) {
        let f_d: Vec<f64> = row.iter().map(|i| i.suspension_deflection_rms_m).collect();
        let a_s: Vec<f64> = row.iter().map(|i| i.sprung_accel_rms_mps2).collect();
        assert!(strictly_falling(&f_d), "RMS f_d at {n} rpm against damping: {f_d:?}");
        assert!(strictly_rising(&a_s), "RMS z̈_s at {n} rpm against damping: {a_s:?}");
    }
}

/// Not reproduced: the paper has the tyre load falling steadily with damping; the defaults
/// have a minimum inside 1200–3600 N·s/m at every speed of the grid (the road-holding optimum
/// of a quarter car, see the document).
#[test]
fn fig11_tyre_load_has_its_minimum_inside_the_damping_range_not_at_its_top() {
    let g = grid(&[100.0, 400.0, 700.0], &DAMPINGS_NS_PER_M);
    for (row, n) in g.iter().zip([100.0, 400.0, 700.0]) {
        let f_t: Vec<f64> = row.iter().map(|i| i.tire_dynamic_load_rms_n).collect();
        let k = argmin(&f_t);
        assert!(k > 0 && k < f_t.len() - 1, "RMS F_d at {n} rpm against damping: {f_t:?}");
    }
}

#[test]
fn fig12_eccentricity_first_falls_then_rises_with_damping_and_load_torque_is_insensitive_to_it() {
    let g = grid(&[100.0, 400.0, 700.0], &DAMPINGS_NS_PER_M);
    for (row, n) in g.iter().zip([100.0, 400.0, 700.0]) {
        let e: Vec<f64> = row.iter().map(|i| i.eccentricity_rms_m).collect();
        let k = argmin(&e);
        assert!(k > 0 && k < e.len() - 1, "RMS e at {n} rpm against damping: {e:?}");
        let t_l: Vec<f64> = row.iter().map(|i| i.load_torque_std_nm).collect();
        let (lo, hi) = t_l.iter().fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        assert!((hi - lo) / lo < 0.02, "σ T_L at {n} rpm moves more than 2 % with damping: {t_l:?}");
    }
}

/// Not reproduced: the paper's longitudinal indices peak at 100 and 700 rpm with a minimum at
/// 200 rpm. The defaults have one peak of σ F_x and σ T_L between 100 and 150 rpm and none at
/// 700 rpm; the RMS of e rises steadily.
#[test]
fn fig12_longitudinal_indices_peak_once_near_125_rpm_and_not_at_700() {
    let speeds = [50.0, 100.0, 125.0, 150.0, 200.0, 300.0, 500.0, 600.0, 700.0, 800.0];
    let g = grid(&speeds, &[2300.0]);
    let along = |f: fn(&Indices) -> f64| g.iter().map(|row| f(&row[0])).collect::<Vec<_>>();
    for (name, xs) in [("σ F_x", along(|i| i.driving_force_std_n)), ("σ T_L", along(|i| i.load_torque_std_nm))] {
        let peak = (0..xs.len()).max_by(|&a, &b| xs[a].total_cmp(&xs[b])).unwrap();
        assert!((100.0..=150.0).contains(&speeds[peak]), "{name} peaks at {} rpm: {xs:?}", speeds[peak]);
        let at_700 = speeds.iter().position(|&s| s == 700.0).unwrap();
        assert!(!(xs[at_700] > xs[at_700 - 1] && xs[at_700] > xs[at_700 + 1]), "{name} peaks at 700 rpm: {xs:?}");
    }
    assert!(strictly_rising(&along(|i| i.eccentricity_rms_m)), "RMS e against speed");
}

#[test]
fn fig14_vertical_ratios_are_near_one_and_the_two_dof_model_misses_most_in_tyre_load_and_driving_force() {
    let specs: Vec<RunSpec> = ModelVariant::ALL.iter().map(|&model| RunSpec { model, ..v2() }).collect();
    let runs: Vec<Indices> = run_all(&specs).into_iter().map(|r| r.expect("default runs finish")).collect();
    let (hdd, three, two) = (&runs[0], &runs[1], &runs[2]);
    assert_eq!(ModelVariant::ALL[0], ModelVariant::HddAs);
    let ratio = |t: &Indices, f: fn(&Indices) -> f64| f(t) / f(hdd);
    let vertical: [fn(&Indices) -> f64; 3] =
        [|i| i.suspension_deflection_rms_m, |i| i.tire_dynamic_load_rms_n, |i| i.sprung_accel_rms_mps2];
    for t in [three, two] {
        for f in vertical {
            let r = ratio(t, f);
            assert!((r - 1.0).abs() < 0.10, "vertical ratio {r}");
        }
    }
    // The tyre load is the 2-DOF model's worst vertical ratio, and worse than the 3-DOF's.
    let two_tyre = ratio(two, |i| i.tire_dynamic_load_rms_n);
    assert!(two_tyre > ratio(three, |i| i.tire_dynamic_load_rms_n));
    for f in [vertical[0], vertical[2]] {
        assert!((two_tyre - 1.0).abs() > (ratio(two, f) - 1.0).abs());
    }
    // σ F_x: the 2-DOF ratio is the larger, as the paper says (σ T_L is not: see the document).
    assert!(ratio(two, |i| i.driving_force_std_n) > ratio(three, |i| i.driving_force_std_n));
    assert!(ratio(two, |i| i.load_torque_std_nm) < ratio(three, |i| i.load_torque_std_nm));
}

/// The bench (Figs. 9–10): of the paper's three peaks, the ≈ 8 Hz (here 9–10 Hz, the wheel
/// hop) and the ≈ 40 Hz (rotor–stator) ones are found; nothing stands out at 5 Hz.
#[test]
fn fig9_bench_spectrum_peaks_at_the_wheel_hop_and_the_rotor_stator_mode_and_not_at_5_hz() {
    let spec = RunSpec { duration_s: RIG_DEFAULT_DURATION_S, ..Preset::Rig.spec_over(v2()) };
    let run = simulate(&spec, &mut ()).expect("the bench run finishes");
    let peaks: Vec<f64> = rig_report(&run, 2.0).peaks.iter().map(|p| p.x).collect();
    assert!(peaks.iter().any(|f| (8.0..=10.0).contains(f)), "no wheel-hop peak in {peaks:?}");
    assert!(peaks.iter().any(|f| (f - 40.0).abs() <= 1.5), "no rotor–stator peak in {peaks:?}");
    assert!(!peaks.iter().any(|f| (3.5..=6.5).contains(f)), "a peak near 5 Hz in {peaks:?}");
}

/// Fig. 16 on the linearised model (road input, 500 rpm): more damping lowers the body
/// acceleration at the body mode but raises it between 2 and 8 Hz, lowers the tyre load at the
/// wheel hop and the deflection at both vertical modes.
#[test]
fn fig16_damping_trades_body_resonance_for_2_to_8_hz_acceleration() {
    let at = |c: f64, out: FrfOutput, f: f64| {
        let m = LinearModel::for_spec(&RunSpec { damping_ns_per_m: c, ..v2() });
        m.frequency_response(FrfInput::Road, out, &[f])[0].norm()
    };
    let (body_hz, hop_hz) = (1.24, 8.4);
    assert!(at(3600.0, FrfOutput::SprungAccel, body_hz) < at(1200.0, FrfOutput::SprungAccel, body_hz));
    for f in [3.0, 5.0, 7.0] {
        assert!(at(3600.0, FrfOutput::SprungAccel, f) > at(1200.0, FrfOutput::SprungAccel, f), "z̈_s/q at {f} Hz");
    }
    assert!(at(3600.0, FrfOutput::TyreDynamicLoad, hop_hz) < at(1200.0, FrfOutput::TyreDynamicLoad, hop_hz));
    for f in [body_hz, hop_hz] {
        let (lo, hi) = (at(3600.0, FrfOutput::SuspensionDeflection, f), at(1200.0, FrfOutput::SuspensionDeflection, f));
        assert!(lo < hi, "f_d/q at {f} Hz");
    }
}

/// Not reproduced: the paper's F_x / UMP transmissibility is ≈ +25 dB near 40 Hz. In a run of
/// the defaults (500 rpm, c = 2300 N·s/m, ISO B: the Fig. 15 case) both readings are far below
/// 0 dB there. `-- --nocapture` prints the numbers the document quotes.
#[test]
fn fig15_driving_force_over_ump_is_far_below_plus_25_db_near_40_hz() {
    let run = simulate(&Preset::Fig15.spec_over(v2()), &mut ()).expect("the Fig. 15 run finishes");
    for estimator in [Estimator::H1, Estimator::SpectrumRatio] {
        let t = run_transmissibility(&run, Excitation::Ump, Signal::DrivingForce, estimator, 4.0);
        let top = t.largest_db_between(35.0, 45.0);
        println!("F_x / UMP, {estimator:?}, largest over 35–45 Hz: {top:.1} dB");
        assert!(top < -10.0, "{estimator:?}: {top} dB");
    }
}

/// Finding 9 with the vehicle's own speed (`--longitudinal vehicle-dof`): the tyre now carries
/// the drag, so F_x has a mean, but F_x / UMP over 35–45 Hz stays far below the paper's
/// ≈ +25 dB, by H1 and by the ratio of spectra alike (printed for the table of §9).
#[test]
fn fig15_driving_force_over_ump_stays_far_below_plus_25_db_with_the_vehicle_dof() {
    use hddas_core::run_spec::LongitudinalModel;
    let spec = RunSpec { longitudinal: LongitudinalModel::VehicleDof, ..Preset::Fig15.spec_over(v2()) };
    let run = simulate(&spec, &mut ()).expect("the Fig. 15 run finishes");
    for estimator in [Estimator::H1, Estimator::SpectrumRatio] {
        let t = run_transmissibility(&run, Excitation::Ump, Signal::DrivingForce, estimator, 4.0);
        let top = t.largest_db_between(35.0, 45.0);
        println!("vehicle DOF: F_x / UMP, {estimator:?}, largest over 35–45 Hz: {top:.1} dB");
        assert!(top < -10.0, "{estimator:?}: {top} dB");
    }
}

/// The mechanism behind the tyre-load minimum: a quarter car's road holding has an optimum
/// damping. The linearised model's tyre-load variance on the ISO B filtered-noise road,
/// σ² = ∫ |H_Fd/q(f)|² G_q(f) df with G_q(f) = G_d(f/v)/v (temporal one-sided PSD, m²/Hz),
/// has its minimum inside 1200–3600 N·s/m at the same speeds where the runs have theirs, and
/// its optimum damping within one grid step of the runs' one.
#[test]
fn fig11_the_linear_models_road_holding_optimum_predicts_the_tyre_load_minimum() {
    use hddas_core::analysis::linear_model::log_frequencies_hz;
    use hddas_core::model::road::filtered_noise_psd_m3;
    let f = log_frequencies_hz(0.05, 200.0, 4000);
    let g = grid(&[100.0, 400.0, 700.0], &DAMPINGS_NS_PER_M);
    for (row, n) in g.iter().zip([100.0, 400.0, 700.0]) {
        let sigma: Vec<f64> = DAMPINGS_NS_PER_M
            .iter()
            .map(|&c| {
                let spec = RunSpec { speed_rpm: n, damping_ns_per_m: c, road_class: RoadClass::B, ..v2() };
                let v = spec.vehicle_speed_mps();
                let h = LinearModel::for_spec(&spec).frequency_response(FrfInput::Road, FrfOutput::TyreDynamicLoad, &f);
                let psd = |k: usize| {
                    h[k].norm_sqr() * filtered_noise_psd_m3(RoadClass::B, spec.road_cutoff_cycles_per_m, f[k] / v) / v
                };
                // Trapezoids on the geometric grid.
                let var: f64 = (1..f.len()).map(|k| 0.5 * (psd(k) + psd(k - 1)) * (f[k] - f[k - 1])).sum();
                var.sqrt()
            })
            .collect();
        let runs: Vec<f64> = row.iter().map(|i| i.tire_dynamic_load_rms_n).collect();
        println!("{n} rpm: linear σ F_d {sigma:.1?} N, runs {runs:.1?} N");
        let (k_lin, k_run) = (argmin(&sigma), argmin(&runs));
        assert!(k_lin > 0 && k_lin < sigma.len() - 1, "linear σ F_d at {n} rpm: {sigma:?}");
        assert!(
            k_lin.abs_diff(k_run) <= 1,
            "optima at {n} rpm: linear {} vs runs {}",
            DAMPINGS_NS_PER_M[k_lin],
            DAMPINGS_NS_PER_M[k_run]
        );
    }
}
