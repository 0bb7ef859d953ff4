//! Tyre mechanisms tried as options against the paper's unexplained findings 5, 6, 8 and 9
//! (`docs/paper-comparison.md`, "Mechanisms tried as options"): each test asserts the statement
//! the document makes about the mechanism's effect, over run-spec version 2's frozen defaults
//! (the document's `--spec-version 2`) plus the option.
//! `cargo test -p hddas-core --test tyre_mechanisms -- --nocapture` prints the numbers.

use hddas_core::analysis::indices::Indices;
use hddas_core::analysis::parallel::run_all;
use hddas_core::analysis::transfer_estimate::{Estimator, Excitation, run_transmissibility};
use hddas_core::params::{ContactLength, TyreModel};
use hddas_core::run_spec::versions::defaults_of;
use hddas_core::run_spec::{LongitudinalModel, TimeStepRule};
use hddas_core::{ModelVariant, RunSpec, Signal, simulate};

fn v2() -> RunSpec {
    defaults_of(2).expect("version 2 is published")
}

/// Version 2's defaults with the contact length and the longitudinal model set.
fn with(contact_length: ContactLength, longitudinal: LongitudinalModel) -> RunSpec {
    let mut spec = RunSpec { longitudinal, ..v2() };
    spec.vehicle.contact_length = contact_length;
    spec
}

/// The largest |F_x / F_ump| over 35–45 Hz (dB), by H1 and by the ratio of spectra, of the
/// Fig. 15 case (500 rpm, 2300 N·s/m, ISO B: version 2's defaults), 4 s Welch segments.
fn driving_force_over_ump_peak_db(spec: &RunSpec) -> [f64; 2] {
    let run = simulate(spec, &mut ()).expect("the Fig. 15 run finishes");
    [Estimator::H1, Estimator::SpectrumRatio].map(|estimator| {
        run_transmissibility(&run, Excitation::Ump, Signal::DrivingForce, estimator, 4.0).largest_db_between(35.0, 45.0)
    })
}

/// Indices at each speed (2300 N·s/m), in order.
fn along_speed(base: &RunSpec, speeds_rpm: &[f64]) -> Vec<Indices> {
    let specs: Vec<RunSpec> = speeds_rpm.iter().map(|&speed_rpm| RunSpec { speed_rpm, ..base.clone() }).collect();
    run_all(&specs).into_iter().map(|r| r.expect("ISO B at the defaults does not touch")).collect()
}

const FINDING5_SPEEDS_RPM: [f64; 8] = [50.0, 100.0, 125.0, 200.0, 300.0, 500.0, 700.0, 1000.0];

/// A contact length growing with the load does not make finding 5 or 9: at the speeds of the
/// finding-5 table σ F_x moves by less than 1 %, its one peak stays at 100–150 rpm, the 700 rpm
/// value stays below the 100 rpm one, with the speed prescribed and with the vehicle DOF alike;
/// and F_x / UMP over 35–45 Hz stays below −10 dB (the paper: ≈ +25 dB). The reason is the
/// size of the mean slip: the tyre carries only the quarter car's drag (21 N at 500 rpm, 0.6 % of
/// F_z), so F_x follows F_z with a gain of 0.006, and no slip can make it more than μ (F_x ≤ μ F_z):
/// |F_x / UMP| ≤ μ |F_z / UMP|, and |F_z / UMP| is −1.7 dB at 40 Hz: never +25 dB.
#[test]
fn a_load_dependent_contact_length_leaves_the_driving_force_peaks_where_they_were() {
    for longitudinal in [LongitudinalModel::PrescribedSpeed, LongitudinalModel::VehicleDof] {
        let fixed = along_speed(&with(ContactLength::Fixed, longitudinal), &FINDING5_SPEEDS_RPM);
        let grown = along_speed(&with(ContactLength::LoadDependent, longitudinal), &FINDING5_SPEEDS_RPM);
        let fx = |g: &[Indices]| g.iter().map(|i| i.driving_force_std_n).collect::<Vec<_>>();
        let tl = |g: &[Indices]| g.iter().map(|i| i.load_torque_std_nm).collect::<Vec<_>>();
        let (fx0, fx1) = (fx(&fixed), fx(&grown));
        println!("{longitudinal:?}: σ F_x fixed {fx0:.3?} N, load-dependent {fx1:.3?} N");
        println!("{longitudinal:?}: σ T_L fixed {:.4?} N·m, load-dependent {:.4?} N·m", tl(&fixed), tl(&grown));
        for (k, (a, b)) in fx0.iter().zip(&fx1).enumerate() {
            assert!((b / a - 1.0).abs() < 0.01, "{longitudinal:?} {} rpm: σ F_x {a} → {b}", FINDING5_SPEEDS_RPM[k]);
        }
        let peak = (0..fx1.len()).max_by(|&a, &b| fx1[a].total_cmp(&fx1[b])).unwrap();
        // With the vehicle DOF the 1000 rpm value jumps (not explained yet, finding 5); the peak
        // over the paper's 50–700 rpm is the one that counts.
        let peak_to_700 = (0..7).max_by(|&a, &b| fx1[a].total_cmp(&fx1[b])).unwrap();
        println!(
            "{longitudinal:?}: σ F_x peaks at {} rpm (to 700 rpm: {})",
            FINDING5_SPEEDS_RPM[peak], FINDING5_SPEEDS_RPM[peak_to_700]
        );
        assert!((100.0..=150.0).contains(&FINDING5_SPEEDS_RPM[peak_to_700]), "{longitudinal:?}: {fx1:?}");
        assert!(fx1[6] < fx1[1], "{longitudinal:?}: σ F_x at 700 rpm {} vs 100 rpm {}", fx1[6], fx1[1]);

        let [h1, ratio] = driving_force_over_ump_peak_db(&with(ContactLength::LoadDependent, longitudinal));
        println!(
            "{longitudinal:?}, load-dependent: F_x / UMP over 35–45 Hz: H1 {h1:.1} dB, ratio of spectra {ratio:.1} dB"
        );
        assert!(h1 < -10.0 && ratio < -10.0, "{longitudinal:?}: {h1} / {ratio} dB");
    }
}

/// Version 2's defaults with the rigid-ring tyre, at a step of 10⁻⁴ s (the ring's coupling to the
/// road needs at most 1.94·10⁻⁴ s at 50 rpm; the indices agree to four digits with 5·10⁻⁵ s).
fn rigid_ring(longitudinal: LongitudinalModel) -> RunSpec {
    let mut spec = RunSpec { longitudinal, time_step_s: 1.0e-4, ..v2() };
    spec.vehicle.tyre_model = TyreModel::RigidRing;
    spec
}

const RING_SPEEDS_RPM: [f64; 14] =
    [50.0, 70.0, 80.0, 90.0, 100.0, 125.0, 200.0, 250.0, 300.0, 500.0, 600.0, 700.0, 800.0, 1000.0];

/// The rigid-ring tyre moves finding 5's peak but does not make the paper's second one: σ F_x
/// peaks sharply at 80 rpm, where the 24th (commutation) order, 32 Hz, meets the rim's rotation
/// against the ring that the road holds (28 Hz for a ring held fixed, √(k_θ/J_wheel)/2π), falls to
/// a minimum at 200–300 rpm and then rises steadily to 1000 rpm, with no peak at 700 rpm. A stiffer
/// ring (k_θ = 19 000 N·m/rad, 40 Hz for the held ring) moves the peak to 110 rpm, near the paper's
/// 100 rpm, and still makes none at 700 rpm: the p-th order, which crosses 40 Hz at 600 rpm, does
/// not reach the rotation. F_x / UMP
/// over 35–45 Hz stays below −10 dB (the paper: ≈ +25 dB): the ring adds a rotational mode, but the
/// vertical UMP still reaches F_x only through F_z. And with the speed prescribed, the 2-DOF
/// model's σ T_L ratio rises above 1 (finding 8's "larger for the 2-DOF model").
#[test]
fn a_rigid_ring_tyre_moves_the_driving_force_peak_to_80_rpm_and_makes_none_at_700() {
    let g = along_speed(&rigid_ring(LongitudinalModel::PrescribedSpeed), &RING_SPEEDS_RPM);
    let fx: Vec<f64> = g.iter().map(|i| i.driving_force_std_n).collect();
    println!("rigid ring: σ F_x {fx:.3?} N at {RING_SPEEDS_RPM:?} rpm");
    let at = |n: f64| RING_SPEEDS_RPM.iter().position(|&s| s == n).unwrap();
    let peak = (0..fx.len()).max_by(|&a, &b| fx[a].total_cmp(&fx[b])).unwrap();
    assert_eq!(RING_SPEEDS_RPM[peak], 80.0, "{fx:?}");
    assert!(fx[at(80.0)] > 2.0 * fx[at(70.0)] && fx[at(80.0)] > 2.0 * fx[at(90.0)], "a sharp peak: {fx:?}");
    let low = (at(125.0)..fx.len()).min_by(|&a, &b| fx[a].total_cmp(&fx[b])).unwrap();
    assert!((200.0..=300.0).contains(&RING_SPEEDS_RPM[low]), "minimum at {} rpm: {fx:?}", RING_SPEEDS_RPM[low]);
    assert!(fx[at(300.0)..].windows(2).all(|w| w[1] > w[0]), "rising from 300 rpm, no 700 rpm peak: {fx:?}");

    let mut stiff = rigid_ring(LongitudinalModel::PrescribedSpeed);
    stiff.vehicle.tread_ring_stiffness_n_m_per_rad = 19_000.0;
    let speeds = [100.0, 110.0, 125.0, 600.0, 700.0, 800.0];
    let fx_stiff: Vec<f64> = along_speed(&stiff, &speeds).iter().map(|i| i.driving_force_std_n).collect();
    println!("rigid ring, k_θ = 19 000 N·m/rad: σ F_x {fx_stiff:.3?} N at {speeds:?} rpm");
    assert!(fx_stiff[1] > fx_stiff[0] && fx_stiff[1] > fx_stiff[2], "peak at 110 rpm: {fx_stiff:?}");
    assert!(fx_stiff[3] < fx_stiff[4] && fx_stiff[4] < fx_stiff[5], "no peak at 700 rpm: {fx_stiff:?}");

    for longitudinal in [LongitudinalModel::PrescribedSpeed, LongitudinalModel::VehicleDof] {
        let spec = RunSpec { time_step_s: v2().time_step_s, ..rigid_ring(longitudinal) };
        let [h1, ratio] = driving_force_over_ump_peak_db(&spec);
        println!(
            "{longitudinal:?}, rigid ring: F_x / UMP over 35–45 Hz: H1 {h1:.1} dB, ratio of spectra {ratio:.1} dB"
        );
        assert!(h1 < -10.0 && ratio < -10.0, "{longitudinal:?}: {h1} / {ratio} dB");
    }

    // Finding 6: σ T_L rises with damping at 700 rpm and is insensitive to it at 100 rpm.
    let spec = RunSpec { time_step_s: v2().time_step_s, ..rigid_ring(LongitudinalModel::PrescribedSpeed) };
    let dampings = [1600.0, 2300.0, 3600.0];
    for (n, rising) in [(700.0, true), (100.0, false)] {
        let specs: Vec<RunSpec> = dampings
            .iter()
            .map(|&damping_ns_per_m| RunSpec { speed_rpm: n, damping_ns_per_m, ..spec.clone() })
            .collect();
        let tl: Vec<f64> = run_all(&specs).into_iter().map(|r| r.expect("runs finish").load_torque_std_nm).collect();
        println!("rigid ring, {n} rpm: σ T_L {tl:.4?} N·m at {dampings:?} N·s/m");
        if rising {
            assert!(tl[0] < tl[1] && tl[1] < tl[2] && tl[2] > 1.1 * tl[0], "{n} rpm: {tl:?}");
        } else {
            assert!(tl.iter().all(|x| (x / tl[0] - 1.0).abs() < 1e-3), "{n} rpm: {tl:?}");
        }
    }

    let models = [ModelVariant::HddAs, ModelVariant::Traditional3Dof, ModelVariant::Traditional2Dof];
    let specs: Vec<RunSpec> = models.iter().map(|&model| RunSpec { model, ..spec.clone() }).collect();
    let runs: Vec<Indices> = run_all(&specs).into_iter().map(|r| r.expect("runs finish")).collect();
    let tl = |k: usize| runs[k].load_torque_std_nm / runs[0].load_torque_std_nm;
    let fx = |k: usize| runs[k].driving_force_std_n / runs[0].driving_force_std_n;
    println!("rigid ring: σ F_x ratios {:.4} / {:.4}, σ T_L ratios {:.4} / {:.4}", fx(1), fx(2), tl(1), tl(2));
    assert!(fx(2) > fx(1) && fx(1) > 1.0, "σ F_x ratios");
    assert!(tl(2) > 1.0 && tl(2) > tl(1), "σ T_L ratio of the 2-DOF model above 1 and the 3-DOF one");
}

/// The rigid-ring tyre's own rules refuse a spec clearly, naming the field and what is allowed:
/// a step too long for the ring's coupling to the road (2 J_ring v / (C_s r²) = 1.94·10⁻⁴ s at
/// 50 rpm with the defaults), and a ring heavier than the wheel it belongs to. The brush tyre
/// ignores the ring's fields. (A fixed step, as in versions 1–4: the slip-limited rule of
/// version 5 shortens its step for the ring by itself, which the last lines check.)
#[test]
fn the_rigid_ring_refuses_a_step_it_cannot_resolve_and_a_ring_heavier_than_the_wheel() {
    let mut spec = RunSpec {
        speed_rpm: 50.0,
        time_step_s: 2.0e-4,
        time_step_rule: TimeStepRule::Fixed,
        output_rate_hz: 1000.0,
        ..RunSpec::default()
    };
    spec.vehicle.tyre_model = TyreModel::RigidRing;
    let e = spec.validate().unwrap_err();
    assert_eq!(e.field, "time_step_s");
    assert!(e.allowed.contains("1.939e-4 s"), "{}", e.allowed);
    assert!(RunSpec { time_step_s: 1.0e-4, ..spec.clone() }.validate().is_ok());
    let mut heavy = RunSpec { time_step_s: 1.0e-4, ..spec.clone() };
    heavy.vehicle.tread_ring_inertia_kg_m2 = heavy.motor.inertia_kg_m2;
    assert_eq!(heavy.validate().unwrap_err().field, "vehicle.tread_ring_inertia_kg_m2");
    heavy.vehicle.tyre_model = TyreModel::Brush;
    heavy.time_step_s = 2.0e-4;
    assert!(heavy.validate().is_ok(), "the brush tyre does not read the ring's fields");
    // From the CLI's and the links' text form too.
    let e = RunSpec::from_pairs([
        ("vehicle.tyre_model", "rigid-ring"),
        ("speed_rpm", "50"),
        ("time_step_s", "0.0002"),
        ("time_step_rule", "fixed"),
    ])
    .unwrap_err();
    assert_eq!(e.field, "time_step_s");
    // Slip-limited, the same spec takes the longest fraction of 1 ms below 1.939e-4 s: 1/6 ms.
    let limited = RunSpec { time_step_rule: TimeStepRule::SlipLimited, ..spec.clone() };
    assert!(limited.validate().is_ok());
    assert_eq!(limited.effective_time_step_s(), 1e-3 / 6.0);
    let e = RunSpec::from_pairs([("vehicle.tyre_model", "rigid")]).unwrap_err();
    assert!(e.field.contains("tyre_model"), "{}", e.field);
}
