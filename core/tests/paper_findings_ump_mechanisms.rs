//! What the two UMP mechanisms that are run-spec options do to the paper's unexplained findings
//! 5, 6, 8 and 9 (`docs/paper-comparison.md`, "Mechanisms tried as options"): stator slot
//! openings (`motor.slotting = slot-openings`) and a rotor-fixed eccentricity
//! (`dynamic_eccentricity_mm = 0.1`). Neither makes the paper's 700 rpm peak or 200 rpm minimum
//! of the longitudinal indices, nor its +25 dB F_x/UMP; each moves σ F_x and σ T_L by well under
//! 1 %. Every case runs over run-spec version 2's frozen defaults, as the document's commands do
//! (`--spec-version 2`); `-- --nocapture` prints the numbers it quotes.

use hddas_core::analysis::indices::Indices;
use hddas_core::analysis::parallel::run_all;
use hddas_core::analysis::transfer_estimate::{Estimator, Excitation, run_transmissibility};
use hddas_core::params::Slotting;
use hddas_core::run_spec::versions::defaults_of;
use hddas_core::{ModelVariant, Preset, RunSpec, Signal, simulate};

/// The speeds of the document's finding-5 table for the mechanisms (rpm).
const SPEEDS_RPM: [f64; 8] = [50.0, 100.0, 125.0, 200.0, 300.0, 500.0, 700.0, 1000.0];

fn v2() -> RunSpec {
    defaults_of(2).expect("version 2 is published")
}

/// The three variants: today's model, with slot openings, with a 0.1 mm rotor-fixed eccentricity.
fn variants() -> [(&'static str, RunSpec); 3] {
    let base = v2();
    let mut slotted = base.clone();
    slotted.motor.slotting = Slotting::SlotOpenings;
    let runout = RunSpec { dynamic_eccentricity_mm: 0.1, ..base.clone() };
    [("smooth, e_d = 0", base), ("slot openings", slotted), ("e_d = 0.1 mm", runout)]
}

fn at_speeds(base: &RunSpec) -> Vec<Indices> {
    let specs: Vec<RunSpec> = SPEEDS_RPM.iter().map(|&speed_rpm| RunSpec { speed_rpm, ..base.clone() }).collect();
    run_all(&specs).into_iter().map(|r| r.expect("ISO B at the defaults does not touch")).collect()
}

/// Finding 5 with each mechanism: σ F_x and σ T_L still peak once at 100–125 rpm, the 700 rpm
/// σ F_x stays below the 500 rpm one (no second peak) and the 200 rpm one above the 300 rpm one
/// (no minimum there), and neither index moves by more than 0.5 % at any speed.
#[test]
fn neither_slot_openings_nor_a_rotating_eccentricity_makes_the_700_rpm_peak_or_the_200_rpm_minimum() {
    let [(_, base), with @ ..] = variants();
    let reference = at_speeds(&base);
    for (name, spec) in with {
        let got = at_speeds(&spec);
        let fx: Vec<f64> = got.iter().map(|i| i.driving_force_std_n).collect();
        let tl: Vec<f64> = got.iter().map(|i| i.load_torque_std_nm).collect();
        println!("{name}: σ F_x {fx:.3?} N, σ T_L {tl:.4?} N·m at {SPEEDS_RPM:?} rpm");
        let peak = |xs: &[f64]| (0..xs.len()).max_by(|&a, &b| xs[a].total_cmp(&xs[b])).unwrap();
        assert!(matches!(SPEEDS_RPM[peak(&fx)], 100.0 | 125.0), "{name}: σ F_x peaks at {}", SPEEDS_RPM[peak(&fx)]);
        assert!(matches!(SPEEDS_RPM[peak(&tl)], 100.0 | 125.0), "{name}: σ T_L peaks at {}", SPEEDS_RPM[peak(&tl)]);
        assert!(fx[6] < fx[5], "{name}: σ F_x at 700 rpm {} vs 500 rpm {}", fx[6], fx[5]);
        assert!(fx[3] > fx[4], "{name}: σ F_x at 200 rpm {} vs 300 rpm {}", fx[3], fx[4]);
        for (k, r) in reference.iter().enumerate() {
            assert!((fx[k] / r.driving_force_std_n - 1.0).abs() < 0.005, "{name} at {} rpm: σ F_x", SPEEDS_RPM[k]);
            assert!((tl[k] / r.load_torque_std_nm - 1.0).abs() < 0.005, "{name} at {} rpm: σ T_L", SPEEDS_RPM[k]);
        }
    }
}

/// Finding 9 with each mechanism: the F_x / UMP transmissibility of the Fig. 15 run stays far
/// below the paper's +25 dB over 35–45 Hz (below −10 dB by H1 and by the ratio of spectra).
#[test]
fn neither_mechanism_lifts_the_driving_force_over_ump_near_40_hz() {
    for (name, spec) in variants() {
        let run = simulate(&Preset::Fig15.spec_over(spec), &mut ()).expect("the Fig. 15 run finishes");
        for estimator in [Estimator::H1, Estimator::SpectrumRatio] {
            let t = run_transmissibility(&run, Excitation::Ump, Signal::DrivingForce, estimator, 4.0);
            let top = t.largest_db_between(35.0, 45.0);
            println!("{name}: F_x / UMP, {estimator:?}, largest over 35–45 Hz: {top:.1} dB");
            assert!(top < -10.0, "{name}, {estimator:?}: {top} dB");
        }
    }
}

/// Finding 6 with each mechanism, at 100 and 700 rpm over 1200–3600 N·s/m: RMS e still first
/// falls then rises (reproduced), σ T_L still moves by < 2 % (reproduced), and σ F_x still has
/// its minimum at 2300 N·s/m and rises again to 3600 (the paper's steady fall is still not
/// reproduced).
#[test]
fn with_either_mechanism_the_damping_trends_of_finding_6_keep_their_shape() {
    const DAMPINGS: [f64; 7] = [1200.0, 1600.0, 2000.0, 2300.0, 2800.0, 3200.0, 3600.0];
    let argmin = |xs: &[f64]| (0..xs.len()).min_by(|&a, &b| xs[a].total_cmp(&xs[b])).unwrap();
    let [_, with @ ..] = variants();
    for (name, spec) in with {
        for speed_rpm in [100.0, 700.0] {
            let specs: Vec<RunSpec> = DAMPINGS
                .iter()
                .map(|&damping_ns_per_m| RunSpec { speed_rpm, damping_ns_per_m, ..spec.clone() })
                .collect();
            let runs: Vec<Indices> = run_all(&specs).into_iter().map(|r| r.expect("ISO B runs finish")).collect();
            let e: Vec<f64> = runs.iter().map(|i| i.eccentricity_rms_m).collect();
            let fx: Vec<f64> = runs.iter().map(|i| i.driving_force_std_n).collect();
            let tl: Vec<f64> = runs.iter().map(|i| i.load_torque_std_nm).collect();
            let e_mm: Vec<f64> = e.iter().map(|x| x * 1e3).collect();
            println!("{name}, {speed_rpm} rpm: RMS e {e_mm:.4?} mm, σ F_x {fx:.3?} N, σ T_L {tl:.4?} N·m");
            let k = argmin(&e);
            assert!(k > 0 && k < e.len() - 1, "{name}, {speed_rpm} rpm: RMS e {e:?}");
            let (lo, hi) = tl.iter().fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
            assert!((hi - lo) / lo < 0.02, "{name}, {speed_rpm} rpm: σ T_L {tl:?}");
            assert_eq!(DAMPINGS[argmin(&fx)], 2300.0, "{name}, {speed_rpm} rpm: σ F_x {fx:?}");
            assert!(fx[6] > fx[3], "{name}, {speed_rpm} rpm: σ F_x rises again to 3600 N·s/m: {fx:?}");
        }
    }
}

/// Finding 8 with each mechanism (500 rpm, 2300 N·s/m): the 2-DOF model's σ F_x ratio is still
/// the larger (reproduced) and its σ T_L ratio still below 1 and below the 3-DOF's (the paper's
/// larger σ T_L ratio is still not reproduced). The rotating eccentricity acts on the 2-DOF
/// model's single unsprung mass directly and raises its σ F_x ratio from 1.042 to 1.057 and its
/// tyre-load ratio from 1.099 to 1.123, still its worst vertical ratio.
#[test]
fn with_either_mechanism_the_traditional_model_ratios_of_finding_8_keep_their_order() {
    for (name, spec) in variants() {
        let specs: Vec<RunSpec> = ModelVariant::ALL.iter().map(|&model| RunSpec { model, ..spec.clone() }).collect();
        let runs: Vec<Indices> = run_all(&specs).into_iter().map(|r| r.expect("default runs finish")).collect();
        let (hdd, three, two) = (&runs[0], &runs[1], &runs[2]);
        let ratio = |t: &Indices, f: fn(&Indices) -> f64| f(t) / f(hdd);
        let fx = |i: &Indices| i.driving_force_std_n;
        let tl = |i: &Indices| i.load_torque_std_nm;
        let fd = |i: &Indices| i.tire_dynamic_load_rms_n;
        println!(
            "{name}: σ F_x {:.4} / {:.4}, σ T_L {:.4} / {:.4}, F_d {:.4} / {:.4} (3-DOF / 2-DOF over HDD-AS)",
            ratio(three, fx),
            ratio(two, fx),
            ratio(three, tl),
            ratio(two, tl),
            ratio(three, fd),
            ratio(two, fd)
        );
        assert!(ratio(two, fx) > ratio(three, fx), "{name}");
        assert!(ratio(two, tl) < 1.0 && ratio(two, tl) < ratio(three, tl), "{name}");
        let others = [|i: &Indices| i.suspension_deflection_rms_m, |i: &Indices| i.sprung_accel_rms_mps2];
        assert!(others.iter().all(|f| (ratio(two, fd) - 1.0).abs() > (ratio(two, *f) - 1.0).abs()), "{name}");
        if spec.dynamic_eccentricity_mm > 0.0 {
            assert!(ratio(two, fx) > 1.05 && ratio(two, fd) > 1.11, "{name}");
        }
    }
}
