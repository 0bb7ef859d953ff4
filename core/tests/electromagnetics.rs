//! Air-gap field, Maxwell-stress UMP and field-derived motor constants, checked against closed
//! forms, against each other (fast model vs brute-force quadrature, torque vs EMF power) and
//! against the default motor's published-reconstruction numbers.

use std::f64::consts::PI;

use hddas_core::model::gap_field::{FieldHarmonic, GapField};
use hddas_core::model::maxwell_stress::{MaxwellReference, PermeanceForm, eccentric_field_forces};
use hddas_core::model::motor_constants::{
    FieldEmf, air_gap_inductance_matrix_at_radius_h, air_gap_inductances_h, calibrated_commutation_offset_deg,
    flat_top_emf_constant_v_s_per_rad, flat_top_width_deg, phase_emf_constants_v_s_per_rad,
};
use hddas_core::model::permeance::permeance_squared_coefficient;
use hddas_core::model::pm_field::pm_gap_field;
use hddas_core::model::ump_model::UmpModel;
use hddas_core::params::{MU0_H_PER_M, MotorParams};

const N_REF: usize = 4096;

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// Six-step (120° conduction) phase currents for electrical angle θ_e (rad) and DC current I (A):
/// sector S = floor(((θ_e − π/6) mod 2π)/(π/3)), states (+,−,0), (+,0,−), (0,+,−), (−,+,0), (−,0,+), (0,−,+).
fn six_step_currents(theta_e: f64, current_a: f64) -> [f64; 3] {
    const STATES: [[f64; 3]; 6] =
        [[1.0, -1.0, 0.0], [1.0, 0.0, -1.0], [0.0, 1.0, -1.0], [-1.0, 1.0, 0.0], [-1.0, 0.0, 1.0], [0.0, -1.0, 1.0]];
    let s = (((theta_e - PI / 6.0).rem_euclid(2.0 * PI)) / (PI / 3.0)).floor() as usize % 6;
    STATES[s].map(|x| x * current_a)
}

fn pure_harmonic(order: u32, b0_t: f64) -> GapField {
    GapField::from_harmonics(vec![FieldHarmonic { order, br_cos_t: b0_t, ..FieldHarmonic::default() }])
}

#[test]
fn pure_harmonic_ump_matches_the_closed_form_for_linear_and_exact_permeance() {
    let (r, l, b0) = (0.116, 0.03, 0.8);
    for p in [2u32, 3, 4, 7] {
        for eps in [0.02, 0.1, 0.2, 0.3] {
            let field = pure_harmonic(p, b0);
            let closed = PI * r * l * b0 * b0 * eps / (2.0 * MU0_H_PER_M);
            // Linear permeance 1 + ε sin θ: exact for p ≥ 2.
            let lin = eccentric_field_forces(&field, eps, PermeanceForm::Linear, r, l, 2048);
            assert!(rel(lin.fy_n, closed) < 1e-12, "p={p} ε={eps}: {} vs {closed}", lin.fy_n);
            assert!(lin.fx_n.abs() < 1e-9 * closed);
            // Exact permeance: the leading term is closed/(1 − ε²)^{3/2}; the rest couples the
            // 2p-th harmonic of B² through c_{2p±1} and is of relative size ≈ ρ^{2p−2}.
            let exact = eccentric_field_forces(&field, eps, PermeanceForm::Exact, r, l, 2048);
            let leading = closed / (1.0 - eps * eps).powf(1.5);
            let c = |m| permeance_squared_coefficient(eps, m);
            let sign = if p % 2 == 0 { 1.0 } else { -1.0 };
            let full = leading * (1.0 + sign * (c(2 * p + 1) + c(2 * p - 1)) / (2.0 * c(1)));
            assert!(rel(exact.fy_n, full) < 1e-11, "p={p} ε={eps}: {} vs {full}", exact.fy_n);
            let rho = eps / (1.0 + (1.0 - eps * eps).sqrt());
            let bound = (2.0 * f64::from(p) * rho.powi(2 * p as i32 - 2)).max(1e-12);
            assert!(rel(exact.fy_n, leading) < bound, "p={p} ε={eps}");
            if p >= 4 {
                assert!(rel(exact.fy_n, leading) < 1e-4);
            }
        }
    }
}

#[test]
fn zero_eccentricity_gives_zero_ump_for_any_current_and_angle() {
    let motor = MotorParams::default();
    let fast = UmpModel::new(&motor);
    let reference = MaxwellReference::new(&motor);
    for (k, theta_m) in [0.0, 0.13, 1.7, -2.9, 40.0].into_iter().enumerate() {
        let currents = [[0.0; 3], [30.0, -30.0, 0.0], [12.0, 33.0, -7.0], [-50.0, 20.0, 30.0], [5.0, 5.0, 5.0]][k];
        let f = fast.forces(0.0, theta_m, currents);
        assert_eq!((f.fx_n, f.fy_n), (0.0, 0.0));
        let q = reference.forces(0.0, theta_m, currents, N_REF);
        assert!(q.fx_n.abs() < 1e-9 && q.fy_n.abs() < 1e-9, "{q:?}");
    }
}

#[test]
fn magnet_tangential_field_vanishes_on_the_stator_iron() {
    let motor = MotorParams::default();
    let on_iron = pm_gap_field(&motor, motor.stator_outer_radius_m);
    let mid = pm_gap_field(&motor, motor.mid_gap_radius_m());
    let mut worst_mid: f64 = 0.0;
    for i in 0..360 {
        let th = f64::from(i).to_radians();
        assert!(on_iron.tangential_t(th).abs() < 1e-12);
        worst_mid = worst_mid.max(mid.tangential_t(th).abs());
    }
    // At mid-gap the fringing field near the magnet edges is not small.
    assert!(worst_mid > 0.05, "{worst_mid}");
}

#[test]
fn maxwell_torque_equals_emf_power_for_six_step_currents() {
    let motor = MotorParams::default();
    let reference = MaxwellReference::new(&motor);
    let emf = FieldEmf::new(&motor);
    let p = f64::from(motor.pole_pairs);
    let off = motor.commutation_offset_deg.to_radians();
    let current = 30.0;
    let mut worst: f64 = 0.0;
    for i in 0..24 {
        // θ_e across all six sectors, away from the switching instants.
        let theta_e = PI / 6.0 + (f64::from(i) + 0.5) * PI / 12.0;
        let theta_m = (theta_e - off) / p;
        let currents = six_step_currents(theta_e, current);
        let k = emf.constants(theta_m);
        let t_emf: f64 = (0..3).map(|x| k[x] * currents[x]).sum();
        let t_maxwell = -reference.forces(0.0, theta_m, currents, N_REF).torque_on_stator_nm;
        worst = worst.max(rel(t_maxwell, t_emf));
        assert!(t_emf > 0.0, "motoring torque expected at θ_e = {theta_e}");
    }
    // Reciprocity makes this an identity of the model, up to rounding.
    assert!(worst < 1e-9, "Maxwell torque vs Σ e i/ω: {worst:e}");
    // Sector centre (θ_e = 60°: phases +a, −b, both on their flat tops).
    let theta_m = (60f64.to_radians() - off) / p;
    let t = -reference.forces(0.0, theta_m, six_step_currents(60f64.to_radians(), current), N_REF).torque_on_stator_nm;
    assert!(rel(t, 18.69) < 0.01, "torque at 30 A: {t}");
    assert!(rel(t, 2.0 * motor.emf_constant_v_s_per_rad * current) < 0.01, "{t}");
}

#[test]
fn default_motor_numbers() {
    let motor = MotorParams::default();
    let r = motor.mid_gap_radius_m();
    let mid = pm_gap_field(&motor, r);
    assert!(rel(mid.harmonics[0].br_cos_t, 0.845) < 0.02, "B1 {}", mid.harmonics[0].br_cos_t);
    assert!(rel(mid.radial_t(0.0), 0.70) < 0.02, "flat top {}", mid.radial_t(0.0));

    let ump = UmpModel::new(&motor);
    assert!(ump.is_fast());
    let f = MaxwellReference::new(&motor).forces(1e-4, 0.0, [0.0; 3], N_REF);
    assert!(rel(f.fy_n, 56.5) < 0.02, "UMP(0.1 mm) {}", f.fy_n);
    let k = ump.stiffness_n_per_m();
    assert!(rel(k, 5.65e5) < 0.02, "k_ump {k}");
    // k_ump from the harmonic closed form π R L Σ(B_rn² − B_θn²)/(2μ0 δ_eff).
    let sum: f64 = mid.harmonics.iter().map(|h| h.br_cos_t.powi(2) - h.bt_sin_t.powi(2)).sum();
    let closed = PI * r * motor.stack_length_m * sum / (2.0 * MU0_H_PER_M * motor.effective_gap_m());
    assert!(rel(k, closed) < 1e-12);
    // and from a finite difference of the quadrature.
    let h = 1e-6;
    let reference = MaxwellReference::new(&motor);
    let fd =
        (reference.forces(h, 0.3, [0.0; 3], N_REF).fy_n - reference.forces(-h, 0.3, [0.0; 3], N_REF).fy_n) / (2.0 * h);
    assert!(rel(fd, k) < 1e-6, "{fd} vs {k}");

    let ke = flat_top_emf_constant_v_s_per_rad(&motor);
    assert!(rel(ke, 0.313) < 0.02, "k_e {ke}");
    let width = flat_top_width_deg(&motor, 0.02);
    assert!(width > 110.0 && width < 140.0, "flat top {width}°");
    let (laa, mab) = air_gap_inductances_h(&motor);
    assert!(rel(laa, 0.307e-3) < 0.02, "L_aa {laa}");
    assert!(rel(mab, -0.099e-3) < 0.02, "M_ab {mab}");
    // The full matrix is symmetric and phase-balanced.
    let m = air_gap_inductance_matrix_at_radius_h(&motor, r);
    assert!(rel(m[1][1], m[0][0]) < 1e-9 && rel(m[1][2], m[0][1]) < 1e-9 && rel(m[2][0], m[0][2]) < 1e-9);
}

#[test]
fn phase_a_flat_top_is_centred_at_ninety_electrical_degrees() {
    let motor = MotorParams::default();
    assert!((calibrated_commutation_offset_deg(&motor) - motor.commutation_offset_deg).abs() < 1e-9);
    let p = f64::from(motor.pole_pairs);
    let off = motor.commutation_offset_deg.to_radians();
    let k_a = |theta_e: f64| phase_emf_constants_v_s_per_rad(&motor, (theta_e - off) / p)[0];
    let centre = k_a(PI / 2.0);
    for d in [5.0f64, 20.0, 45.0, 70.0, 100.0] {
        let d = d.to_radians();
        assert!((k_a(PI / 2.0 + d) - k_a(PI / 2.0 - d)).abs() < 1e-12 * centre, "symmetric about 90°");
    }
    let max = (0..3600).map(|i| k_a(f64::from(i) * PI / 1800.0)).fold(f64::MIN, f64::max);
    assert!(centre > 0.999 * max, "{centre} vs {max}");
    // Phases b and c lag by 120° and 240° electrical.
    let k = |theta_e: f64| phase_emf_constants_v_s_per_rad(&motor, (theta_e - off) / p);
    let shift = 2.0 * PI / 3.0;
    assert!((k(1.0)[1] - k(1.0 - shift)[0]).abs() < 1e-12);
    assert!((k(1.0)[2] - k(1.0 + shift)[0]).abs() < 1e-12);
}

/// Runs the fast model against the quadrature over a spread of ε, angles and currents and
/// returns the worst errors (force relative to |F| + 1 N, torque relative to |T| + 1 N·m).
fn fast_vs_quadrature(motor: &MotorParams) -> (f64, f64) {
    let fast = UmpModel::new(motor);
    let reference = MaxwellReference::new(motor);
    let d = motor.effective_gap_m();
    let p = f64::from(motor.pole_pairs);
    let off = motor.commutation_offset_deg.to_radians();
    let (mut worst_f, mut worst_t): (f64, f64) = (0.0, 0.0);
    for &eps in &[0.0, 0.01, -0.05, 0.1, 0.17, -0.2, 0.25, 0.3] {
        for j in 0..7 {
            let theta_m = -1.3 + 0.731 * f64::from(j) + 0.05 * eps;
            let theta_e = p * theta_m + off;
            let cases = [
                [0.0; 3],
                six_step_currents(theta_e, 30.0),
                six_step_currents(theta_e, 50.0),
                [17.0, -41.0, 24.0],
                [
                    40.0 * theta_e.cos(),
                    40.0 * (theta_e - 2.0 * PI / 3.0).cos(),
                    40.0 * (theta_e + 2.0 * PI / 3.0).cos(),
                ],
            ];
            for currents in cases {
                let a = fast.forces(eps * d, theta_m, currents);
                let b = reference.forces(eps * d, theta_m, currents, N_REF);
                let df = ((a.fx_n - b.fx_n).powi(2) + (a.fy_n - b.fy_n).powi(2)).sqrt();
                worst_f = worst_f.max(df / (b.fx_n.hypot(b.fy_n) + 1.0));
                worst_t = worst_t
                    .max((a.torque_on_stator_nm - b.torque_on_stator_nm).abs() / (b.torque_on_stator_nm.abs() + 1.0));
            }
        }
    }
    (worst_f, worst_t)
}

#[test]
fn fast_forces_match_the_maxwell_stress_quadrature() {
    let (worst_f, worst_t) = fast_vs_quadrature(&MotorParams::default());
    println!("fast vs quadrature, default motor: force {worst_f:.2e}, torque {worst_t:.2e}");
    assert!(worst_f < 1e-4, "force error {worst_f:e}");
    assert!(worst_t < 1e-4, "torque error {worst_t:e}");
}

#[test]
fn fast_forces_hold_for_a_distributed_winding_too() {
    // 48 slots, 8 poles, q = 2, full pitch: still pole-symmetric, with its own commutation offset.
    let mut motor = MotorParams { slots: 48, coil_pitch_slots: 6, turns_per_coil: 4, ..MotorParams::default() };
    motor.commutation_offset_deg = calibrated_commutation_offset_deg(&motor);
    assert!(UmpModel::new(&motor).is_fast());
    let (worst_f, worst_t) = fast_vs_quadrature(&motor);
    println!("fast vs quadrature, 48/8 winding: force {worst_f:.2e}, torque {worst_t:.2e}");
    assert!(worst_f < 1e-4 && worst_t < 1e-4, "{worst_f:e} {worst_t:e}");
}

#[test]
fn fractional_slot_winding_falls_back_to_the_exact_quadrature() {
    let motor =
        MotorParams { slots: 12, pole_pairs: 5, coil_pitch_slots: 1, field_harmonics: 21, ..MotorParams::default() };
    let fast = UmpModel::new(&motor);
    assert!(!fast.is_fast());
    let reference = MaxwellReference::new(&motor);
    let e = 0.1 * motor.effective_gap_m();
    let a = fast.forces(e, 0.4, [20.0, -10.0, -10.0]);
    let b = reference.forces(e, 0.4, [20.0, -10.0, -10.0], reference.recommended_points());
    assert!((a.fy_n - b.fy_n).abs() < 1e-9 * b.fy_n.abs());
}

#[test]
fn six_step_ump_ripple_repeats_every_sixty_electrical_degrees() {
    let motor = MotorParams::default();
    let ump = UmpModel::new(&motor);
    let p = f64::from(motor.pole_pairs);
    let off = motor.commutation_offset_deg.to_radians();
    let n = 720;
    // ⟨S⟩ over one electrical period with the six-step pattern following the rotor.
    let mean_s: Vec<f64> = (0..n)
        .map(|i| {
            let theta_e = 2.0 * PI * (i as f64 + 0.5) / n as f64;
            ump.mean_stress_t2((theta_e - off) / p, six_step_currents(theta_e, 30.0)).0
        })
        .collect();
    let dc = mean_s.iter().sum::<f64>() / n as f64;
    let harmonic = |h: usize| {
        let (mut c, mut s) = (0.0, 0.0);
        for (i, v) in mean_s.iter().enumerate() {
            let a = 2.0 * PI * (h * i) as f64 / n as f64;
            c += (v - dc) * a.cos();
            s += (v - dc) * a.sin();
        }
        2.0 * c.hypot(s) / n as f64
    };
    let sixth = harmonic(6);
    println!("⟨S⟩ = {dc:.5} T², 6th harmonic {sixth:.3e} T², 12th {:.3e}", harmonic(12));
    assert!(sixth > 1e-4 * dc, "ripple at 6 f_e expected");
    for h in (1..30).filter(|h| h % 6 != 0) {
        assert!(harmonic(h) < 1e-6 * sixth, "harmonic {h}: {:e}", harmonic(h));
    }
    for i in 0..n {
        assert!((mean_s[i] - mean_s[(i + n / 6) % n]).abs() < 1e-7 * dc);
    }
    // The UMP itself therefore ripples at 6 f_e around its mean.
    let e = 1e-4;
    let f_mean = ump.forces(e, (PI / 3.0 - off) / p, six_step_currents(PI / 3.0, 30.0)).fy_n;
    assert!(f_mean > 56.5, "{f_mean}");
}
