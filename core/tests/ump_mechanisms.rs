//! The two UMP mechanisms that are run-spec options: stator slot openings in the relative
//! permeance (`motor.slotting = slot-openings`) and a rotor-fixed (dynamic) eccentricity
//! (`dynamic_eccentricity_mm`). Each is checked against a closed form: the fast model against the
//! Maxwell-stress quadrature with the same permeance, the slot order of the pull against its
//! harmonic decomposition, and the rotating pull against k_ump·e_d turning at the rotor speed.

use std::f64::consts::PI;

use num_complex::Complex64;

use hddas_core::analysis::linear_model::{FrfInput, FrfOutput, LinearModel};
use hddas_core::model::maxwell_stress::MaxwellReference;
use hddas_core::model::pm_field::pm_gap_field;
use hddas_core::model::slot_permeance::{SLOT_HARMONICS, SlotPermeance};
use hddas_core::model::ump_model::UmpModel;
use hddas_core::params::{MU0_H_PER_M, MotorParams, Slotting};
use hddas_core::run_spec::RoadGenerator;
use hddas_core::run_spec::versions::defaults_of;
use hddas_core::{RunSpec, Signal, simulate};

fn slotted() -> MotorParams {
    MotorParams { slotting: Slotting::SlotOpenings, ..MotorParams::default() }
}

/// Six-step currents for electrical angle θ_e (rad), DC current I (A), as in `electromagnetics.rs`.
fn six_step_currents(theta_e: f64, current_a: f64) -> [f64; 3] {
    const STATES: [[f64; 3]; 6] =
        [[1.0, -1.0, 0.0], [1.0, 0.0, -1.0], [0.0, 1.0, -1.0], [-1.0, 1.0, 0.0], [-1.0, 0.0, 1.0], [0.0, -1.0, 1.0]];
    let s = (((theta_e - PI / 6.0).rem_euclid(2.0 * PI)) / (PI / 3.0)).floor() as usize % 6;
    STATES[s].map(|x| x * current_a)
}

/// The fast model (table of slotted means, leading permeance terms, offset in any direction)
/// against the quadrature of the slotted, eccentric field, λ = λ_s(θ)/(1 − ε_x cos θ − ε_y sin θ).
#[test]
fn slotted_fast_forces_match_the_quadrature_for_offsets_in_any_direction() {
    let motor = slotted();
    let fast = UmpModel::new(&motor);
    assert!(fast.is_fast() && fast.is_slotted());
    let reference = MaxwellReference::new(&motor);
    let n = reference.recommended_points();
    let d = motor.effective_gap_m();
    let p = f64::from(motor.pole_pairs);
    let off = motor.commutation_offset_deg.to_radians();
    let (mut worst_f, mut worst_t): (f64, f64) = (0.0, 0.0);
    for (k, &eps) in [0.0, 0.02, 0.1, 0.2, 0.3].iter().enumerate() {
        for j in 0..5 {
            let direction = 0.9 * f64::from(j) + 0.3 * k as f64;
            let (ex, ey) = (eps * d * direction.cos(), eps * d * direction.sin());
            let theta_m = -1.1 + 0.613 * f64::from(j) + 0.017 * k as f64;
            let theta_e = p * theta_m + off;
            for currents in [[0.0; 3], six_step_currents(theta_e, 40.0), [17.0, -41.0, 24.0]] {
                let a = fast.forces_offset(ex, ey, theta_m, currents);
                let b = reference.forces_offset(ex, ey, theta_m, currents, n);
                let df = (a.fx_n - b.fx_n).hypot(a.fy_n - b.fy_n);
                worst_f = worst_f.max(df / (b.fx_n.hypot(b.fy_n) + 1.0));
                worst_t = worst_t
                    .max((a.torque_on_stator_nm - b.torque_on_stator_nm).abs() / (b.torque_on_stator_nm.abs() + 1.0));
            }
        }
    }
    println!("slotted fast vs quadrature: force {worst_f:.2e}, torque {worst_t:.2e}");
    assert!(worst_f < 1e-4, "force error {worst_f:e}");
    assert!(worst_t < 1e-4, "torque error {worst_t:e}");
    // Along +y, `forces` and `forces_offset` are the same model.
    let a = fast.forces(1e-4, 0.4, [10.0, -10.0, 0.0]);
    let b = fast.forces_offset(0.0, 1e-4, 0.4, [10.0, -10.0, 0.0]);
    assert!((a.fy_n - b.fy_n).abs() < 1e-12 * a.fy_n.abs() && (a.fx_n - b.fx_n).abs() < 1e-9);
}

/// At zero current the vertical pull of a stator offset e along +y is, to leading order,
/// F_y(θ_r) = K c_1 ⟨λ_s²(θ) S(θ − θ_r)⟩ with K = πLr/(2μ0), S = B_r² − B_θ² of the magnets. With
/// λ_s² = Σ d_ν cos(νQθ) and S = S_0 + Σ s_k cos kθ (the magnets are symmetric about their
/// d-axis), F_y(θ_r) = K c_1 [d_0 S_0 + ½ Σ_ν d_ν s_νQ cos(νQ θ_r)]: the pull gains the slot
/// order Q per revolution of the rotor, of amplitude K c_1 d_1 s_Q/2, and it vanishes with the
/// eccentricity (c_1 = 0) or with the opening (d_1 = 0).
#[test]
fn the_slot_order_of_the_pull_matches_its_harmonic_closed_form_and_vanishes_without_eccentricity_or_opening() {
    let motor = slotted();
    let q = motor.slots;
    let lam = SlotPermeance::new(&motor);
    // d_1 of λ_s² from the Λ_μ: 2Λ_0Λ_1 + Σ_μ Λ_μ Λ_μ+1.
    let d1 = 2.0 * lam.coefficient(0) * lam.coefficient(1)
        + (1..SLOT_HARMONICS).map(|mu| lam.coefficient(mu) * lam.coefficient(mu + 1)).sum::<f64>();
    // s_Q of the magnets' S(θ) by sampling (rotor d-axis at θ = 0).
    let r = motor.mid_gap_radius_m();
    let pm = pm_gap_field(&motor, r);
    let n = 8192;
    let (br, bt) = pm.sample(n);
    let s_q: f64 = (0..n)
        .map(|i| (br[i] * br[i] - bt[i] * bt[i]) * (f64::from(q) * 2.0 * PI * i as f64 / n as f64).cos())
        .sum::<f64>()
        * 2.0
        / n as f64;
    let e = 1e-4;
    let eps = e / motor.effective_gap_m();
    let c1 = 2.0 * eps / (1.0 - eps * eps).powf(1.5);
    let k = PI * motor.stack_length_m * r / (2.0 * MU0_H_PER_M);
    let expected = 0.5 * k * c1 * d1 * s_q;

    // The order-Q content of F_y(θ_r) over one slot pitch of rotor travel, from the fast model.
    let line = |model: &UmpModel, e_m: f64| {
        let m = 256;
        let pitch = 2.0 * PI / f64::from(q);
        let (mut c, mut s) = (0.0, 0.0);
        for i in 0..m {
            let theta_r = pitch * i as f64 / m as f64;
            let fy = model.forces(e_m, theta_r, [0.0; 3]).fy_n;
            c += fy * (f64::from(q) * theta_r).cos();
            s += fy * (f64::from(q) * theta_r).sin();
        }
        (2.0 * c / m as f64, 2.0 * s / m as f64)
    };
    let model = UmpModel::new(&motor);
    let (c, s) = line(&model, e);
    println!("slot order of F_y at e = 0.1 mm: {c:.4} N (closed form {expected:.4} N), quadrature part {s:.1e} N");
    assert!(expected.abs() > 0.05, "the default motor's slot order is not negligible: {expected} N");
    assert!((c - expected).abs() < 1e-3 * expected.abs(), "{c} vs {expected}");
    assert!(s.abs() < 1e-6 * expected.abs(), "no sine part for symmetric magnets: {s}");
    // Zero eccentricity: no pull at all; zero opening: no slot order (and the smooth pull).
    let (c0, s0) = line(&model, 0.0);
    assert!(c0 == 0.0 && s0 == 0.0);
    let closed = UmpModel::new(&MotorParams { slot_opening_m: 0.0, ..slotted() });
    let (c_closed, s_closed) = line(&closed, e);
    assert!(c_closed.abs() < 1e-9 && s_closed.abs() < 1e-9, "{c_closed} {s_closed}");
    let smooth = UmpModel::new(&MotorParams::default());
    let (a, b) = (closed.forces(e, 0.3, [0.0; 3]).fy_n, smooth.forces(e, 0.3, [0.0; 3]).fy_n);
    assert!((a - b).abs() < 1e-9 * b, "{a} vs {b}");
    // The slotted stiffness is the smooth one times ⟨λ_s²⟩-weighted means: a little lower.
    assert!(model.stiffness_n_per_m() < smooth.stiffness_n_per_m());
}

/// A pure rotating eccentricity e_d (stator centred on the rotor's axis, rotor centre e_d off
/// it, turning with θ_m) pulls the stator with a force of constant magnitude k_ump·e_d·c_0(ε_d)
/// (c_0 − 1 = 4.5·10⁻⁴ here) turning with the rotor: F = −k_ump e_d (cos θ_m, sin θ_m).
#[test]
fn a_rotating_eccentricity_pulls_with_constant_magnitude_k_ump_e_d_turning_with_the_rotor() {
    let motor = MotorParams::default();
    let model = UmpModel::new(&motor);
    let k_ump = model.stiffness_n_per_m();
    let e_d = 1e-4;
    let eps = e_d / motor.effective_gap_m();
    let c0 = 1.0 / (1.0 - eps * eps).powf(1.5);
    for i in 0..36 {
        let theta = 2.0 * PI * f64::from(i) / 36.0;
        let f = model.forces_offset(-e_d * theta.cos(), -e_d * theta.sin(), theta, [0.0; 3]);
        let expected = k_ump * e_d * c0;
        assert!((f.fx_n.hypot(f.fy_n) - expected).abs() < 1e-9 * expected, "|F| at θ = {theta}");
        assert!((f.fx_n + expected * theta.cos()).abs() < 1e-9 * expected, "F_x at θ = {theta}");
        assert!((f.fy_n + expected * theta.sin()).abs() < 1e-9 * expected, "F_y at θ = {theta}");
    }
}

/// Complex amplitude (N) of the line at `freq_hz` in `x` sampled at `fs_hz` from time `t0_s`:
/// x ≈ mean + Re(A e^{i2πf t}), by least squares over a whole number of periods.
fn line(x: &[f64], fs_hz: f64, t0_s: f64, freq_hz: f64) -> Complex64 {
    let periods = (x.len() as f64 / fs_hz * freq_hz).floor();
    let n = (periods * fs_hz / freq_hz).round() as usize;
    let mean = x[..n].iter().sum::<f64>() / n as f64;
    let sum: Complex64 = x[..n]
        .iter()
        .enumerate()
        .map(|(i, v)| (v - mean) * Complex64::from_polar(1.0, -2.0 * PI * freq_hz * (t0_s + i as f64 / fs_hz)))
        .sum();
    2.0 * sum / n as f64
}

fn line_amplitude(x: &[f64], fs_hz: f64, freq_hz: f64) -> f64 {
    line(x, fs_hz, 0.0, freq_hz).norm()
}

/// In a run on a flat road with no static eccentricity, the rotor-fixed eccentricity alone puts
/// a once-per-revolution vertical pull on the stator. Held still, the stator would feel
/// k·e_d·cos(Ωt + φ); in the run the pull also moves the stator against the rotor, by the
/// linear model's e/UMP receptance H(Ω), and that motion pulls in turn (the negative stiffness):
/// the line at Ω/2π = n/60 Hz has the amplitude k·e_d·|1 + k H(Ω)|. Here k is the UMP stiffness
/// at the run's operating point, F̄_y/ē of the same run with a static e₀ instead (the load
/// current's armature field raises it a few per cent over the zero-current k_ump). Without e_d
/// the line is absent; with it, it is the strongest line of the pull below 20 Hz.
#[test]
fn a_run_with_a_rotating_eccentricity_has_the_once_per_revolution_pull_of_the_closed_form() {
    let base = RunSpec {
        road_generator: RoadGenerator::Flat,
        eccentricity_mm: 0.0,
        speed_rpm: 300.0,
        duration_s: 4.0,
        transient_s: 1.0,
        ..defaults_of(2).unwrap()
    };
    let k_ump = UmpModel::new(&base.motor).stiffness_n_per_m();
    let mean_after = |run: &hddas_core::RunResult, s: Signal| {
        let x = run.histories.after(s, base.transient_s);
        x.iter().sum::<f64>() / x.len() as f64
    };
    let statically = simulate(&RunSpec { eccentricity_mm: 0.1, ..base.clone() }, &mut ()).expect("flat-road run");
    let k = mean_after(&statically, Signal::UmpFy) / mean_after(&statically, Signal::Eccentricity);
    assert!((k / k_ump - 1.0).abs() < 0.06, "operating-point stiffness {k} vs k_ump {k_ump}");
    let f_rot = base.speed_rpm / 60.0;
    let with = RunSpec { dynamic_eccentricity_mm: 0.1, ..base.clone() };
    let h = LinearModel::new(&with, k).frequency_response(FrfInput::Ump, FrfOutput::Eccentricity, &[f_rot])[0];
    let e_d = with.dynamic_eccentricity_m();
    let expected = k * e_d * (Complex64::new(1.0, 0.0) + k * h).norm();
    let run = simulate(&with, &mut ()).expect("the flat-road run finishes");
    let x = run.histories.after(Signal::UmpFy, with.transient_s);
    let fs = run.histories.sample_rate_hz;
    let a = line_amplitude(x, fs, f_rot);
    println!(
        "1× vertical pull: {a:.2} N; held stator k_ump·e_d = {:.2} N (k = {k:.4e} N/m: {:.2} N), with the linear response {expected:.2} N",
        k_ump * e_d,
        k * e_d
    );
    assert!((a / expected - 1.0).abs() < 0.02, "{a} vs {expected}");
    // The line sits at the rotor frequency: the strongest over 0.5–20 Hz (0.01 Hz steps).
    let peak_hz = (50..2000)
        .map(|i| f64::from(i) * 0.01)
        .max_by(|&f, &g| line_amplitude(x, fs, f).total_cmp(&line_amplitude(x, fs, g)));
    assert!((peak_hz.unwrap() - f_rot).abs() < 0.015, "strongest line at {peak_hz:?} Hz, rotor at {f_rot} Hz");
    let run = simulate(&base, &mut ()).expect("the flat-road run finishes");
    let without = line_amplitude(run.histories.after(Signal::UmpFy, base.transient_s), fs, f_rot);
    assert!(without < 1e-3 * expected, "no e_d, no 1× pull: {without}");
}

/// With Q = 24 slots and p = 4 the slot order coincides with the commutation order 6p, which
/// the smooth model already has; the slots add to it the term of the closed form above,
/// K c_1(ē) (d_1 s_Q/2) cos(Q θ_r) at the run's mean eccentricity ē (θ_r = Ωt: the run starts at
/// θ_r = 0, so the term is real in a line referred to t = 0). The load current's armature field
/// has slot terms of its own, which the magnet-only closed form leaves out (at the 21 A load
/// current of this run they add 27 %: −0.362 − 0.060i N against −0.307 N): the tolerance is 35 %. The mean pull per mean eccentricity falls by the ratio of the slotted to the smooth
/// UMP stiffness.
#[test]
fn a_slotted_run_adds_the_slot_term_at_the_slot_passing_frequency() {
    let base = RunSpec {
        road_generator: RoadGenerator::Flat,
        speed_rpm: 300.0,
        duration_s: 4.0,
        transient_s: 1.0,
        ..defaults_of(2).unwrap()
    };
    let slotted_spec = RunSpec { motor: slotted(), ..base.clone() };
    let q = base.motor.slots;
    let f_slot = f64::from(q) * base.speed_rpm / 60.0;
    let lines = |spec: &RunSpec| {
        let run = simulate(spec, &mut ()).expect("the flat-road run finishes");
        let h = &run.histories;
        let x = h.after(Signal::UmpFy, spec.transient_s);
        let e = h.after(Signal::Eccentricity, spec.transient_s);
        let t0 = h.after(Signal::Time, spec.transient_s)[0];
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        (line(x, h.sample_rate_hz, t0, f_slot), mean(x), mean(e))
    };
    let (smooth_line, smooth_mean, smooth_e) = lines(&base);
    let (slot_line, slot_mean, e_mean) = lines(&slotted_spec);
    // The closed form of the test above at ē.
    let motor = slotted();
    let lam = SlotPermeance::new(&motor);
    let d1 = 2.0 * lam.coefficient(0) * lam.coefficient(1)
        + (1..SLOT_HARMONICS).map(|mu| lam.coefficient(mu) * lam.coefficient(mu + 1)).sum::<f64>();
    let r = motor.mid_gap_radius_m();
    let (br, bt) = pm_gap_field(&motor, r).sample(8192);
    let s_q: f64 = (0..8192)
        .map(|i| (br[i] * br[i] - bt[i] * bt[i]) * (f64::from(q) * 2.0 * PI * i as f64 / 8192.0).cos())
        .sum::<f64>()
        * 2.0
        / 8192.0;
    let eps = e_mean / motor.effective_gap_m();
    let c1 = 2.0 * eps / (1.0 - eps * eps).powf(1.5);
    let slot_term = 0.5 * PI * motor.stack_length_m * r / (2.0 * MU0_H_PER_M) * c1 * d1 * s_q;
    let added = slot_line - smooth_line;
    let stiffness_ratio =
        UmpModel::new(&slotted_spec.motor).stiffness_n_per_m() / UmpModel::new(&base.motor).stiffness_n_per_m();
    let pull_ratio = (slot_mean / e_mean) / (smooth_mean / smooth_e);
    println!(
        "UMP at {f_slot} Hz: smooth {smooth_line:.3} N, slotted {slot_line:.3} N, added {added:.3} N against the \
         magnets' slot term {slot_term:.3} N at ē = {:.4} mm; F̄/ē ratio {pull_ratio:.5}, k_ump ratio {stiffness_ratio:.5}",
        e_mean * 1e3
    );
    assert!((added - slot_term).norm() < 0.35 * slot_term.abs(), "{added} vs {slot_term}");
    assert!((pull_ratio / stiffness_ratio - 1.0).abs() < 0.005, "{pull_ratio} vs {stiffness_ratio}");
}

/// The static and the rotating eccentricity line up once per turn: their sum is held to the
/// quarter-gap limit e₀ already has, and a too-wide slot opening is refused, each error naming
/// its field and the range left.
#[test]
fn the_combined_eccentricity_and_the_slot_opening_are_refused_past_their_limits_naming_the_field() {
    let ok = RunSpec { eccentricity_mm: 0.1, dynamic_eccentricity_mm: 0.4, ..RunSpec::default() };
    ok.validate().expect("e₀ + e_d = g/4 is allowed");
    let err = RunSpec { dynamic_eccentricity_mm: 0.41, ..ok.clone() }.validate().unwrap_err();
    assert_eq!(err.field, "dynamic_eccentricity_mm");
    assert_eq!(err.allowed, "0 to 0.4 mm (a quarter of the air gap, 0.5 mm, less e₀ = 0.1 mm)");
    assert!(err.message.contains("0.51 mm"), "{}", err.message);
    let wide = RunSpec { motor: MotorParams { slot_opening_m: 0.02, ..slotted() }, ..RunSpec::default() };
    let err = wide.validate().unwrap_err();
    assert_eq!(err.field, "motor.slot_opening_m");
    // 1.6 b₀ fits in the 30.1 mm slot pitch up to b₀ = 18.8 mm.
    assert!(err.allowed.starts_with("0 to 0.0188"), "{}", err.allowed);
    RunSpec { motor: MotorParams { slot_opening_m: 0.018, ..slotted() }, ..RunSpec::default() }.validate().unwrap();
    // A smooth stator does not use the opening in the permeance: no such limit.
    RunSpec { motor: MotorParams { slot_opening_m: 0.02, ..MotorParams::default() }, ..RunSpec::default() }
        .validate()
        .unwrap();
}
