//! Linearised quarter-car models: natural frequencies, damping, mode shapes and frequency
//! responses against closed forms and an independent direct solve.

use hddas_core::analysis::linear_model::{
    FrfInput, FrfOutput, LinearModel, MERGED_SHARE, Mode, ModeKind, decibels, log_frequencies_hz,
};
use hddas_core::params::VehicleParams;
use hddas_core::{ModelVariant, Preset, RunSpec};
use num_complex::Complex64;

/// UMP stiffness of the default motor (N/m).
const K_UMP: f64 = 5.65e5;

fn spec(model: ModelVariant, damping_ns_per_m: f64) -> RunSpec {
    RunSpec { model, damping_ns_per_m, ..RunSpec::default() }
}

fn assert_close(what: &str, got: f64, want: f64, rel: f64) {
    assert!((got - want).abs() <= rel * want.abs(), "{what}: got {got}, want {want} ± {:.1} %", rel * 100.0);
}

fn mode<'a>(modes: &'a [Mode], name: &str) -> &'a Mode {
    modes.iter().find(|m| m.name == name).unwrap_or_else(|| panic!("no mode named {name}: {modes:?}"))
}

/// Air-spring linear stiffness written out here, independent of the library:
/// k = κ (P₀ + P_a) A₀ β / V₀ + P₀ α with P₀ = m_s g / A₀ (N/m).
fn air_spring_k(v: &VehicleParams) -> f64 {
    let p0 = v.sprung_mass_kg * v.gravity_mps2 / v.air_spring_area_m2;
    v.polytropic_exponent * (p0 + v.atmospheric_pressure_pa) * v.air_spring_area_m2 * v.air_spring_volume_rate_m2
        / v.air_spring_volume_m3
        + p0 * v.air_spring_area_rate_m
}

/// (M, C, K, road stiffness input, road damping input, UMP input) built by hand for each variant.
type Matrices = (Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<f64>, Vec<f64>, Vec<f64>);

fn hand_matrices(s: &RunSpec, k_ump: f64) -> Matrices {
    let v = &s.vehicle;
    let (k, c, kt, ct) = (air_spring_k(v), s.damping_ns_per_m, v.tire_stiffness_n_per_m, v.tire_damping_ns_per_m);
    match s.model {
        ModelVariant::Traditional2Dof => (
            vec![vec![v.sprung_mass_kg, 0.0], vec![0.0, v.stator_mass_kg + v.rotor_mass_kg]],
            vec![vec![c, -c], vec![-c, c + ct]],
            vec![vec![k, -k], vec![-k, k + kt]],
            vec![0.0, kt],
            vec![0.0, ct],
            vec![0.0, 1.0],
        ),
        _ => {
            let kb = v.bearing_stiffness_n_per_m - if s.model == ModelVariant::HddAs { k_ump } else { 0.0 };
            (
                vec![
                    vec![v.sprung_mass_kg, 0.0, 0.0],
                    vec![0.0, v.stator_mass_kg, 0.0],
                    vec![0.0, 0.0, v.rotor_mass_kg],
                ],
                vec![vec![c, -c, 0.0], vec![-c, c, 0.0], vec![0.0, 0.0, ct]],
                vec![vec![k, -k, 0.0], vec![-k, k + kb, -kb], vec![0.0, -kb, kb + kt]],
                vec![0.0, 0.0, kt],
                vec![0.0, 0.0, ct],
                vec![0.0, 1.0, -1.0],
            )
        }
    }
}

/// Gaussian elimination with partial pivoting on a small complex system.
fn solve(mut a: Vec<Vec<Complex64>>, mut b: Vec<Complex64>) -> Vec<Complex64> {
    let n = b.len();
    for col in 0..n {
        let pivot = (col..n).max_by(|&i, &j| a[i][col].norm().total_cmp(&a[j][col].norm())).unwrap();
        a.swap(col, pivot);
        b.swap(col, pivot);
        let pivot_row = a[col].clone();
        for row in col + 1..n {
            let f = a[row][col] / pivot_row[col];
            for (target, p) in a[row].iter_mut().zip(&pivot_row).skip(col) {
                *target -= f * p;
            }
            let sub = f * b[col];
            b[row] -= sub;
        }
    }
    let mut x = vec![Complex64::new(0.0, 0.0); n];
    for row in (0..n).rev() {
        let s: Complex64 = (row + 1..n).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - s) / a[row][row];
    }
    x
}

/// Determinant of a 2×2 or 3×3 complex matrix by cofactors.
fn det(a: &[Vec<Complex64>]) -> Complex64 {
    match a.len() {
        2 => a[0][0] * a[1][1] - a[0][1] * a[1][0],
        3 => {
            a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
        }
        n => panic!("det of {n}×{n} not needed"),
    }
}

/// λ²M + λC + K for a hand-built model.
fn pencil(m: &Matrices, lambda: Complex64) -> Vec<Vec<Complex64>> {
    let n = m.0.len();
    (0..n).map(|r| (0..n).map(|c| lambda * lambda * m.0[r][c] + lambda * m.1[r][c] + m.2[r][c]).collect()).collect()
}

#[test]
fn default_hdd_as_undamped_frequencies_are_near_1_1_8_4_and_40_hz() {
    let modes = LinearModel::new(&spec(ModelVariant::HddAs, 2300.0), K_UMP).modes();
    let names: Vec<&str> = modes.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["body", "wheel hop", "rotor–stator"]);
    assert_close("body", modes[0].natural_frequency_hz, 1.12, 0.02);
    assert_close("wheel hop", modes[1].natural_frequency_hz, 8.35, 0.02);
    assert_close("rotor–stator", modes[2].natural_frequency_hz, 39.9, 0.02);
    // The coupled third mode sits close to the uncoupled estimate √((k_b − k_ump)(1/m_st + 1/m_r))/2π.
    let v = VehicleParams::default();
    let uncoupled = ((v.bearing_stiffness_n_per_m - K_UMP) * (1.0 / v.stator_mass_kg + 1.0 / v.rotor_mass_kg)).sqrt()
        / (2.0 * std::f64::consts::PI);
    assert_close("uncoupled rotor–stator", modes[2].natural_frequency_hz, uncoupled, 0.03);
    // Shapes: body mode led by m_s; wheel hop has stator and rotor in phase; rotor–stator against.
    assert_eq!(modes[0].shape[0], 1.0);
    assert!(modes[1].shape[1] * modes[1].shape[2] > 0.0);
    assert!(modes[2].shape[1] * modes[2].shape[2] < 0.0);
    assert_eq!(modes[0].dofs, ["sprung", "stator", "rotor"]);
}

#[test]
fn traditional_3dof_third_mode_is_stiffer_without_ump_feedback() {
    let modes = LinearModel::new(&spec(ModelVariant::Traditional3Dof, 2300.0), K_UMP).modes();
    assert_close("body", modes[0].natural_frequency_hz, 1.12, 0.02);
    assert_close("wheel hop", modes[1].natural_frequency_hz, 8.38, 0.02);
    assert_close("rotor–stator", modes[2].natural_frequency_hz, 50.8, 0.02);
    // k_ump does not enter the traditional model, and HDD-AS with k_ump = 0 is the same model.
    let other = LinearModel::new(&spec(ModelVariant::Traditional3Dof, 2300.0), 0.0).modes();
    let no_feedback = LinearModel::new(&spec(ModelVariant::HddAs, 2300.0), 0.0).modes();
    for ((a, b), c) in modes.iter().zip(&other).zip(&no_feedback) {
        assert_eq!(a, b);
        assert_close(&c.name, c.natural_frequency_hz, a.natural_frequency_hz, 1e-9);
    }
}

#[test]
fn traditional_2dof_has_two_modes_at_1_13_and_8_43_hz() {
    let lm = LinearModel::new(&spec(ModelVariant::Traditional2Dof, 2300.0), K_UMP);
    assert_eq!(lm.dof_names(), ["sprung", "unsprung"]);
    let modes = lm.modes();
    assert_eq!(modes.len(), 2);
    assert_eq!((modes[0].name.as_str(), modes[1].name.as_str()), ("body", "wheel hop"));
    assert_close("body", modes[0].natural_frequency_hz, 1.13, 0.02);
    assert_close("wheel hop", modes[1].natural_frequency_hz, 8.43, 0.02);
    // Closed form for two masses: ω² roots of m_s m_u ω⁴ − (k m_u + (k + k_t) m_s) ω² + k k_t = 0.
    let v = VehicleParams::default();
    let (k, kt, ms, mu) =
        (air_spring_k(&v), v.tire_stiffness_n_per_m, v.sprung_mass_kg, v.stator_mass_kg + v.rotor_mass_kg);
    let (a, b, c) = (ms * mu, -(k * mu + (k + kt) * ms), k * kt);
    let disc = (b * b - 4.0 * a * c).sqrt();
    let hz = |w2: f64| w2.sqrt() / (2.0 * std::f64::consts::PI);
    assert_close("body closed form", modes[0].natural_frequency_hz, hz((-b - disc) / (2.0 * a)), 1e-9);
    assert_close("wheel hop closed form", modes[1].natural_frequency_hz, hz((-b + disc) / (2.0 * a)), 1e-9);
}

#[test]
fn bench_case_body_mode_is_1_24_hz() {
    let bench = Preset::Rig.spec();
    assert_close("bench m_s", bench.vehicle.sprung_mass_kg, 258.6, 1e-12);
    let lm = LinearModel::new(&bench, K_UMP);
    assert_close("bench k", lm.air_spring_stiffness_n_per_m, 18_000.0, 1e-6);
    let modes = lm.modes();
    assert_close("bench body", mode(&modes, "body").natural_frequency_hz, 1.24, 0.02);
    assert_close("bench wheel hop", mode(&modes, "wheel hop").natural_frequency_hz, 8.36, 0.02);
    assert_close("bench rotor–stator", mode(&modes, "rotor–stator").natural_frequency_hz, 39.9, 0.02);
}

#[test]
fn damped_hdd_as_at_2300_matches_frequencies_and_damping_ratios() {
    let s = spec(ModelVariant::HddAs, 2300.0);
    let modes = LinearModel::new(&s, K_UMP).modes();
    let expected = [("body", 1.18, 0.41), ("wheel hop", 8.10, 0.43), ("rotor–stator", 39.1, 0.10)];
    for (m, (name, f, zeta)) in modes.iter().zip(expected) {
        assert_eq!(m.name, name);
        assert!(m.stable, "{name} must decay");
        assert_close(&format!("{name} |λ|/2π"), m.damped_natural_frequency_hz, f, 0.02);
        assert_close(&format!("{name} ζ"), m.damping_ratio, zeta, 0.04);
        // ω_d = ω_n √(1 − ζ²) for an underdamped root.
        assert_close(
            &format!("{name} ω_d"),
            m.damped_frequency_hz.expect("underdamped"),
            m.damped_natural_frequency_hz * (1.0 - m.damping_ratio.powi(2)).sqrt(),
            1e-9,
        );
    }
    // Each reported root λ = −ζω_n + iω_d is a root of det(λ²M + λC + K), built here by hand.
    let hand = hand_matrices(&s, K_UMP);
    let scale = det(&pencil(&hand, Complex64::new(0.0, 0.0))).norm();
    for m in &modes {
        let w = 2.0 * std::f64::consts::PI * m.damped_natural_frequency_hz;
        let lambda = Complex64::new(
            -m.damping_ratio * w,
            2.0 * std::f64::consts::PI * m.damped_frequency_hz.expect("underdamped"),
        );
        let residual = det(&pencil(&hand, lambda)).norm();
        let size = det(&pencil(&hand, Complex64::new(0.0, lambda.norm()))).norm().max(scale);
        assert!(residual < 1e-8 * size, "{}: |det| = {residual:e} vs {size:e}", m.name);
    }
}

#[test]
fn damping_range_spans_nominal_ratio_0_25_to_0_75_and_body_zeta_rises() {
    let low = LinearModel::new(&spec(ModelVariant::HddAs, 1200.0), K_UMP);
    let high = LinearModel::new(&spec(ModelVariant::HddAs, 3600.0), K_UMP);
    assert_close("ζ₀(1200)", low.nominal_damping_ratio(), 0.25, 0.005);
    assert_close("ζ₀(3600)", high.nominal_damping_ratio(), 0.75, 0.005);
    let mut last = 0.0;
    for c in (1200..=3600).step_by(100) {
        let zeta = mode(&LinearModel::new(&spec(ModelVariant::HddAs, c as f64), K_UMP).modes(), "body").damping_ratio;
        assert!(zeta > last, "body ζ must rise with c: {zeta} at c = {c} after {last}");
        last = zeta;
    }
    // The table's end points: c = 1200 → 1.13 Hz, c = 3600 → 1.32 Hz for the body.
    assert_close("body |λ| at 1200", mode(&low.modes(), "body").damped_natural_frequency_hz, 1.13, 0.02);
    assert_close("body |λ| at 3600", mode(&high.modes(), "body").damped_natural_frequency_hz, 1.32, 0.02);
}

#[test]
fn mode_shapes_are_mass_orthogonal() {
    for model in ModelVariant::ALL {
        let s = spec(model, 2300.0);
        let modes = LinearModel::new(&s, K_UMP).modes();
        let (m, ..) = hand_matrices(&s, K_UMP);
        let dot = |a: &[f64], b: &[f64]| (0..a.len()).map(|i| a[i] * m[i][i] * b[i]).sum::<f64>();
        for i in 0..modes.len() {
            assert!(modes[i].shape.iter().all(|x| x.abs() <= 1.0 + 1e-12));
            assert!(modes[i].shape.contains(&1.0), "largest entry scaled to 1");
            for j in 0..i {
                let (a, b) = (&modes[i].shape, &modes[j].shape);
                let cosine = dot(a, b) / (dot(a, a) * dot(b, b)).sqrt();
                assert!(cosine.abs() < 1e-10, "{model:?}: modes {i}, {j} have φᵢᵀMφⱼ cosine {cosine:e}");
            }
            // And they are eigenvectors: K φ = ω² M φ.
            let k = hand_matrices(&s, K_UMP).2;
            let w2 = (2.0 * std::f64::consts::PI * modes[i].natural_frequency_hz).powi(2);
            let phi = &modes[i].shape;
            for r in 0..phi.len() {
                let kphi: f64 = (0..phi.len()).map(|c| k[r][c] * phi[c]).sum();
                assert!((kphi - w2 * m[r][r] * phi[r]).abs() < 1e-8 * k[r][r], "{model:?} mode {i} row {r}");
            }
        }
    }
}

#[test]
fn road_input_static_limit_moves_everything_with_the_road() {
    for model in ModelVariant::ALL {
        let mut s = spec(model, 2300.0);
        s.vehicle.tire_damping_ns_per_m = 200.0;
        let lm = LinearModel::new(&s, K_UMP);
        for f in [0.0, 1e-4] {
            let d = lm.frequency_response(FrfInput::Road, FrfOutput::SuspensionDeflection, &[f])[0];
            let load = lm.frequency_response(FrfInput::Road, FrfOutput::TyreDynamicLoad, &[f])[0];
            let e = lm.frequency_response(FrfInput::Road, FrfOutput::Eccentricity, &[f])[0];
            assert!(d.norm() < 1e-6, "{model:?} deflection/q at {f} Hz = {d}");
            assert!(load.norm() < 1e-2, "{model:?} tyre load/q at {f} Hz = {load} N/m");
            assert!(e.norm() < 1e-9, "{model:?} e/q at {f} Hz = {e}");
        }
    }
}

#[test]
fn ump_input_static_limit_compresses_only_the_bearing() {
    for (model, k_net) in [
        (ModelVariant::HddAs, VehicleParams::default().bearing_stiffness_n_per_m - K_UMP),
        (ModelVariant::Traditional3Dof, VehicleParams::default().bearing_stiffness_n_per_m),
    ] {
        let lm = LinearModel::new(&spec(model, 2300.0), K_UMP);
        // Statically the pair is internal: no net force on the tyre or the body, so the air
        // spring and tyre are unloaded and only the bearing deflects by 1/(k_b − k_ump) per newton.
        let f = [0.0, 1e-3];
        let e = lm.frequency_response(FrfInput::Ump, FrfOutput::Eccentricity, &f);
        let load = lm.frequency_response(FrfInput::Ump, FrfOutput::TyreDynamicLoad, &f);
        let d = lm.frequency_response(FrfInput::Ump, FrfOutput::SuspensionDeflection, &f);
        for j in 0..2 {
            assert_close(&format!("{model:?} e/F"), e[j].re, 1.0 / k_net, 1e-6);
            assert!(e[j].im.abs() < 1e-6 / k_net);
            assert!(load[j].norm() < 1e-6, "{model:?} tyre load per N of pair {}", load[j]);
            // Statically the body rides on the stator (x_s = x_st = 1/k_net, x_r = 0); at low f its
            // inertia makes the air spring deflect by d = ω² m_s x_s / (k + iωc).
            let w = 2.0 * std::f64::consts::PI * f[j];
            let k = air_spring_k(&VehicleParams::default());
            let want = Complex64::new(w * w * VehicleParams::default().sprung_mass_kg / k_net, 0.0)
                / Complex64::new(k, w * 2300.0);
            assert!(
                (d[j] - want).norm() <= 0.01 * want.norm() + 1e-15 / k_net,
                "{model:?} deflection per N at {} Hz: {} vs {want}",
                f[j],
                d[j]
            );
        }
    }
    // 2-DOF: the force acts on the unsprung mass alone and there is no bearing.
    let lm = LinearModel::new(&spec(ModelVariant::Traditional2Dof, 2300.0), K_UMP);
    let load = lm.frequency_response(FrfInput::Ump, FrfOutput::TyreDynamicLoad, &[0.0])[0];
    assert_close("2-DOF static tyre load per N", load.re, 1.0, 1e-9);
    assert_eq!(
        lm.frequency_response(FrfInput::Ump, FrfOutput::Eccentricity, &[0.0, 10.0, 40.0]),
        vec![Complex64::new(0.0, 0.0); 3]
    );
}

#[test]
fn eccentricity_per_ump_peaks_at_the_rotor_stator_mode() {
    let lm = LinearModel::new(&spec(ModelVariant::HddAs, 2300.0), K_UMP);
    let rs = mode(&lm.modes(), "rotor–stator").clone();
    let f = log_frequencies_hz(1.0, 200.0, 4000);
    let h = lm.frequency_response(FrfInput::Ump, FrfOutput::Eccentricity, &f);
    let (peak, _) = h.iter().enumerate().max_by(|a, b| a.1.norm().total_cmp(&b.1.norm())).unwrap();
    assert_close("peak frequency of |e/UMP|", f[peak], rs.natural_frequency_hz, 0.05);
    // Amplification near 1/(2ζ) over the static value for a lightly damped mode.
    let static_e = 1.0 / (VehicleParams::default().bearing_stiffness_n_per_m - K_UMP);
    let gain = h[peak].norm() / static_e;
    assert!(
        gain > 0.6 / (2.0 * rs.damping_ratio) && gain < 1.5 / (2.0 * rs.damping_ratio),
        "gain {gain}, ζ {}",
        rs.damping_ratio
    );
    // Far above the mode the mass line takes over: |e/F| → (1/m_st + 1/m_r)/ω².
    let v = VehicleParams::default();
    let w = 2.0 * std::f64::consts::PI * 2000.0;
    let far = lm.frequency_response(FrfInput::Ump, FrfOutput::Eccentricity, &[2000.0])[0].norm();
    assert_close("mass line", far, (1.0 / v.stator_mass_kg + 1.0 / v.rotor_mass_kg) / (w * w), 0.02);
}

/// The force the bearing passes on per newton of UMP (the paper's finding 9 read as a force at
/// the bearing, `docs/paper-comparison.md` §9): statically −k_b/(k_b − k_ump) (the bearing
/// holds the stator back against the pull: the pair is internal and only the bearing, with the
/// pull's negative stiffness beside it, deflects); at the rotor–stator mode that times about
/// 1/(2ζ), a resonant peak of +18 dB at 39 Hz with the defaults; the traditional 3-DOF model
/// (no pull feedback) statically passes on exactly the pull; the 2-DOF model has no bearing.
#[test]
fn bearing_force_per_ump_is_k_b_over_k_b_minus_k_ump_statically_and_peaks_at_the_rotor_stator_mode() {
    let kb = VehicleParams::default().bearing_stiffness_n_per_m;
    let hdd = LinearModel::new(&spec(ModelVariant::HddAs, 2300.0), K_UMP);
    let stat = hdd.frequency_response(FrfInput::Ump, FrfOutput::BearingForce, &[0.0])[0];
    assert_close("static F_b/UMP, HDD-AS", stat.re, -kb / (kb - K_UMP), 1e-9);
    let trad = LinearModel::new(&spec(ModelVariant::Traditional3Dof, 2300.0), K_UMP);
    assert_close(
        "static F_b/UMP, traditional 3-DOF",
        trad.frequency_response(FrfInput::Ump, FrfOutput::BearingForce, &[0.0])[0].re,
        -1.0,
        1e-9,
    );
    let two = LinearModel::new(&spec(ModelVariant::Traditional2Dof, 2300.0), K_UMP);
    assert_eq!(
        two.frequency_response(FrfInput::Ump, FrfOutput::BearingForce, &[0.0, 40.0]),
        vec![Complex64::new(0.0, 0.0); 2]
    );

    // The peak against the suspension damping, which is most of the rotor–stator mode's damping
    // (through the stator): it falls as c rises. Printed with --nocapture for the document.
    let f = log_frequencies_hz(1.0, 200.0, 4000);
    let mut last_db = f64::INFINITY;
    for c in [1200.0, 2300.0, 3600.0] {
        let lm = LinearModel::new(&spec(ModelVariant::HddAs, c), K_UMP);
        let rs = mode(&lm.modes(), "rotor–stator").clone();
        let h = lm.frequency_response(FrfInput::Ump, FrfOutput::BearingForce, &f);
        let (peak, _) = h.iter().enumerate().max_by(|a, b| a.1.norm().total_cmp(&b.1.norm())).unwrap();
        // Within 10 %: the heavier damping of c = 3600 N·s/m (ζ = 0.15) draws the peak 7 % down.
        assert_close("peak frequency of |F_b/UMP|", f[peak], rs.natural_frequency_hz, 0.1);
        let gain = h[peak].norm() / stat.norm();
        let zeta = rs.damping_ratio;
        assert!(gain > 0.6 / (2.0 * zeta) && gain < 1.5 / (2.0 * zeta), "c = {c}: gain {gain}, ζ {zeta}");
        let peak_db = 20.0 * h[peak].norm().log10();
        eprintln!(
            "c = {c} N·s/m: |F_b/UMP| peaks at {peak_db:.2} dB at {:.2} Hz (rotor–stator ζ = {zeta:.4}); static {:.2} dB",
            f[peak],
            20.0 * stat.norm().log10()
        );
        assert!(peak_db > 15.0 && peak_db < 25.0, "c = {c}: {peak_db} dB");
        assert!(peak_db < last_db, "c = {c}: the peak falls as the damping rises");
        last_db = peak_db;
    }
}

#[test]
fn frequency_response_agrees_with_a_direct_complex_solve() {
    let outputs = [
        FrfOutput::SuspensionDeflection,
        FrfOutput::TyreDynamicLoad,
        FrfOutput::SprungAccel,
        FrfOutput::Eccentricity,
        FrfOutput::BearingForce,
    ];
    for model in ModelVariant::ALL {
        let mut s = spec(model, 1800.0);
        s.vehicle.tire_damping_ns_per_m = 150.0;
        let lm = LinearModel::new(&s, K_UMP);
        let (m, c, k, bq, bqd, bu) = hand_matrices(&s, K_UMP);
        let n = m.len();
        let freqs = [0.3, 1.2, 8.0, 39.0, 120.0];
        for input in [FrfInput::Road, FrfInput::Ump] {
            for output in outputs {
                let got = lm.frequency_response(input, output, &freqs);
                for (j, &f) in freqs.iter().enumerate() {
                    let w = 2.0 * std::f64::consts::PI * f;
                    let iw = Complex64::new(0.0, w);
                    let z =
                        (0..n).map(|r| (0..n).map(|q| k[r][q] - w * w * m[r][q] + iw * c[r][q]).collect()).collect();
                    let (rhs, road): (Vec<Complex64>, f64) = match input {
                        FrfInput::Road => ((0..n).map(|r| bq[r] + iw * bqd[r]).collect(), 1.0),
                        FrfInput::Ump => (bu.iter().map(|&x| Complex64::new(x, 0.0)).collect(), 0.0),
                    };
                    let x = solve(z, rhs);
                    let want = match output {
                        FrfOutput::SuspensionDeflection => x[0] - x[1],
                        FrfOutput::TyreDynamicLoad => {
                            (s.vehicle.tire_stiffness_n_per_m + iw * s.vehicle.tire_damping_ns_per_m)
                                * (x[n - 1] - road)
                        }
                        FrfOutput::SprungAccel => -w * w * x[0],
                        FrfOutput::Eccentricity if n == 3 => x[1] - x[2],
                        FrfOutput::BearingForce if n == 3 => s.vehicle.bearing_stiffness_n_per_m * (x[2] - x[1]),
                        FrfOutput::Eccentricity | FrfOutput::BearingForce => Complex64::new(0.0, 0.0),
                    };
                    let err = (got[j] - want).norm();
                    assert!(
                        err <= 1e-9 * want.norm() + 1e-300,
                        "{model:?} {input:?}→{output:?} at {f} Hz: {} vs {want}",
                        got[j]
                    );
                }
            }
        }
    }
}

#[test]
fn sprung_acceleration_per_road_height_tends_to_minus_omega_squared_at_low_frequency() {
    let lm = LinearModel::new(&spec(ModelVariant::HddAs, 2300.0), K_UMP);
    let f = 0.01;
    let w = 2.0 * std::f64::consts::PI * f;
    let a = lm.frequency_response(FrfInput::Road, FrfOutput::SprungAccel, &[f])[0];
    assert_close("a/q", a.re, -w * w, 1e-3);
}

#[test]
fn modes_stay_finite_for_no_damping_heavy_damping_and_no_ump() {
    // c = 0: roots on the imaginary axis, so ζ = 0 and damped = undamped frequencies.
    let undamped = LinearModel::new(&spec(ModelVariant::HddAs, 0.0), K_UMP);
    assert!(undamped.is_stable());
    for m in undamped.modes() {
        assert!(m.stable && m.damping_ratio == 0.0, "{m:?}");
        assert_eq!(m.kind, ModeKind::Underdamped);
        assert_close(&m.name, m.damped_frequency_hz.expect("underdamped"), m.natural_frequency_hz, 1e-9);
    }
    // Very heavy damping: some roots become real, and each mode still gets one unit.
    for c in [10_000.0, 1.0e5] {
        let modes = LinearModel::new(&spec(ModelVariant::HddAs, c), K_UMP).modes();
        assert_eq!(modes.len(), 3);
        let mut names: Vec<&str> = modes.iter().map(|m| m.name.as_str()).collect();
        names.sort();
        assert_eq!(names, ["body", "rotor–stator", "wheel hop"]);
        assert!(
            modes
                .iter()
                .any(|m| m.kind == ModeKind::Overdamped && m.damped_frequency_hz.is_none() && m.damping_ratio > 1.0),
            "c = {c}: {modes:?}"
        );
        assert!(modes.iter().all(|m| m.stable && m.damping_ratio.is_finite() && m.damped_natural_frequency_hz > 0.0));
    }
    // k_ump above k_b: the bearing mode diverges and is reported as such.
    let diverging = LinearModel::new(&spec(ModelVariant::HddAs, 2300.0), 2.0e6);
    assert!(!diverging.is_stable());
    let rs = mode(&diverging.modes(), "rotor–stator").clone();
    assert!(!rs.stable && rs.natural_frequency_hz < 0.0, "{rs:?}");
}

#[test]
fn log_frequencies_are_geometric_and_decibels_are_20_log10() {
    let f = log_frequencies_hz(0.5, 500.0, 31);
    assert_eq!(f.len(), 31);
    assert_close("first", f[0], 0.5, 1e-12);
    assert_close("last", f[30], 500.0, 1e-12);
    let ratio = 1000f64.powf(1.0 / 30.0);
    assert!(f.windows(2).all(|p| (p[1] / p[0] - ratio).abs() < 1e-9));
    assert!(log_frequencies_hz(0.0, 10.0, 5).is_empty());
    assert_eq!(log_frequencies_hz(2.0, 10.0, 1), vec![2.0]);
    assert_close("dB of 10", decibels(10.0), 20.0, 1e-12);
    assert_close("dB of 0.5", decibels(0.5), -6.0206, 1e-4);
}

#[test]
fn zero_sprung_mass_gives_undefined_modes_instead_of_a_panic_or_a_hang() {
    let mut s = spec(ModelVariant::HddAs, 2300.0);
    s.vehicle.sprung_mass_kg = 0.0;
    let lm = LinearModel::new(&s, K_UMP);
    assert!(!lm.is_well_posed() && !lm.is_stable());
    let modes = lm.modes();
    assert_eq!(modes.len(), 3);
    assert!(modes.iter().all(|m| m.natural_frequency_hz.is_nan() && !m.stable));
    assert!(LinearModel::new(&spec(ModelVariant::HddAs, 2300.0), K_UMP).is_well_posed());
}

#[test]
fn overdamped_and_merged_modes_at_8040_are_reported_as_such() {
    // c = 8040 N·s/m: the wheel-hop pair turns into two real roots and the damper locks body and
    // wheel together, so the "body" pair oscillates above the body's undamped frequency.
    for model in [ModelVariant::HddAs, ModelVariant::Traditional3Dof, ModelVariant::Traditional2Dof] {
        let modes = LinearModel::new(&spec(model, 8040.0), K_UMP).modes();
        let hop = mode(&modes, "wheel hop");
        assert_eq!(hop.kind, ModeKind::Overdamped, "{model:?}: {hop:?}");
        assert_eq!(hop.damped_frequency_hz, None);
        let [t1, t2] = hop.time_constants_s.expect("overdamped modes carry their time constants");
        assert!(0.0 < t1 && t1 < t2, "{model:?}: τ = {t1}, {t2}");
        // λᵢ = −1/τᵢ: λ₁λ₂ = ω_n² and λ₁ + λ₂ = −2ζω_n.
        let w = 2.0 * std::f64::consts::PI * hop.damped_natural_frequency_hz;
        assert_close("1/(τ₁τ₂)", 1.0 / (t1 * t2), w * w, 1e-9);
        assert_close("1/τ₁ + 1/τ₂", 1.0 / t1 + 1.0 / t2, 2.0 * hop.damping_ratio * w, 1e-9);
        let body = mode(&modes, "body");
        assert_eq!(body.kind, ModeKind::Underdamped);
        assert!(body.damped_frequency_hz.unwrap() > body.natural_frequency_hz, "{body:?}");
        assert!(body.merged_with.iter().any(|n| n == "wheel hop"), "{model:?}: {body:?}");
        assert!(hop.merged_with.iter().any(|n| n == "body"), "{model:?}: {hop:?}");
        assert!(hop.damped_motion_text().starts_with("overdamped (τ₁ = "), "{}", hop.damped_motion_text());
    }
    // At the default damping every mode oscillates as its own undamped shape.
    for model in [ModelVariant::HddAs, ModelVariant::Traditional3Dof, ModelVariant::Traditional2Dof] {
        for m in LinearModel::new(&spec(model, 2300.0), K_UMP).modes() {
            assert_eq!((m.kind, m.time_constants_s), (ModeKind::Underdamped, None), "{m:?}");
            assert!(m.merged_with.is_empty(), "{m:?} (merge threshold {MERGED_SHARE})");
        }
    }
}

fn rigid_ring(spec: RunSpec) -> RunSpec {
    let mut spec = spec;
    spec.vehicle.tyre_model = hddas_core::params::TyreModel::RigidRing;
    spec
}

/// The tread ring's mode is in the list exactly when the rigid-ring tyre is: after the vertical
/// modes, which it leaves as they were (the rotation does not act back on them), in every
/// model variant.
#[test]
fn the_tread_ring_mode_is_listed_only_with_the_rigid_ring_tyre() {
    use hddas_core::analysis::linear_model::TREAD_RING;
    for model in [ModelVariant::HddAs, ModelVariant::Traditional3Dof, ModelVariant::Traditional2Dof] {
        let brush = LinearModel::new(&spec(model, 2300.0), K_UMP).modes();
        assert!(brush.iter().all(|m| m.name != TREAD_RING), "{model:?}: {brush:?}");
        let ring = LinearModel::new(&rigid_ring(spec(model, 2300.0)), K_UMP).modes();
        assert_eq!(ring.len(), brush.len() + 1, "{model:?}");
        assert_eq!(&ring[..brush.len()], &brush[..], "{model:?}: the vertical modes unchanged");
        let m = ring.last().unwrap();
        assert_eq!(m.name, TREAD_RING);
        assert_eq!(m.dofs, ["rim", "tread ring"]);
        assert_eq!(m.kind, ModeKind::Underdamped);
        assert!(m.stable && m.damping_ratio > 0.0 && m.damping_ratio < 0.3, "{m:?}");
        // Between the ring held (28.3 Hz) and the free two-inertia mode (40.05 Hz).
        assert!((28.0..40.0).contains(&m.natural_frequency_hz), "{m:?}");
    }
}

/// With the road's hold (c_t), the motor and the loop removed, the ring mode is the free
/// two-inertia mode of `TreadRing`: (1/2π)√(k_θ(1/J_ring + 1/J_wheel)) and c_θ/(2√(k_θ J_eff));
/// with the ring held by the road (c_t → ∞) and the motor removed, (1/2π)√(k_θ/J_wheel) and
/// c_θ/(2√(k_θ J_wheel)), the rim on the spring alone.
#[test]
fn the_tread_ring_mode_reduces_to_the_closed_forms_of_its_spring_and_inertias() {
    use hddas_core::analysis::linear_model::RingRotation;
    use hddas_core::model::tread_ring::TreadRing;
    let s = rigid_ring(RunSpec::default());
    let base = RingRotation::for_spec(&s).unwrap();
    let motorless = RingRotation {
        emf_constant_v_s_per_rad: 0.0,
        speed_kp_v_s_per_rad: 0.0,
        speed_ki_v_per_rad: 0.0,
        friction_n_m_s_per_rad: 0.0,
        ..base.clone()
    };
    let free = RingRotation { road_damping_n_m_s_per_rad: 0.0, ..motorless.clone() }.mode();
    let ring = TreadRing::new(&s.vehicle, s.motor.inertia_kg_m2);
    assert_close("free f_n", free.natural_frequency_hz, ring.free_mode_hz(), 1e-9);
    assert_close("free ζ", free.damping_ratio, ring.free_mode_damping_ratio(), 1e-9);
    assert_close("free f_n at the defaults", free.natural_frequency_hz, 40.05, 1e-3);
    // The free mode turns rim and ring against each other in the ratio of their inertias.
    assert_close(
        "free shape",
        -free.shape[1] / free.shape[0],
        ring.wheel_inertia_kg_m2 / ring.ring_inertia_kg_m2,
        1e-6,
    );
    let held = RingRotation { road_damping_n_m_s_per_rad: 1.0e9, ..motorless }.mode();
    let (k, c, jw) = (ring.stiffness_n_m_per_rad, ring.damping_n_m_s_per_rad, ring.wheel_inertia_kg_m2);
    let closed = (k / jw).sqrt() / (2.0 * std::f64::consts::PI);
    assert_close("held f_n", held.natural_frequency_hz, closed, 1e-6);
    assert_close("held f_n at the defaults", held.natural_frequency_hz, 28.3, 1e-3);
    assert_close("held ζ", held.damping_ratio, c / (2.0 * (k * jw).sqrt()), 1e-5);
    assert!(held.shape[1].abs() < 1e-6, "the ring stands still: {:?}", held.shape);
}

/// The motor and its speed loop stiffen the rim: at the defaults the ring mode is at 32 Hz,
/// above the 28.3 Hz of the rim on k_θ alone (29 Hz with the loop's gains at zero, where the
/// back-EMF only damps); the loop's share falls to nothing as its gains go to zero, and a
/// saturated loop (at 1000 rpm on a 40 V link) has none.
#[test]
fn the_speed_loop_raises_the_tread_ring_mode_and_its_share_vanishes_with_the_gains() {
    use hddas_core::analysis::linear_model::RingRotation;
    let s = rigid_ring(RunSpec::default());
    let with = RingRotation::for_spec(&s).unwrap();
    let f = |r: &RingRotation| r.mode().natural_frequency_hz;
    let open = RingRotation { speed_kp_v_s_per_rad: 0.0, speed_ki_v_per_rad: 0.0, ..with.clone() };
    assert!((31.5..32.5).contains(&f(&with)), "with the loop: {}", f(&with));
    assert!((28.5..29.5).contains(&f(&open)), "without: {}", f(&open));
    let mut last = f(&with);
    for scale in [0.1, 0.01, 0.001] {
        let weak = RingRotation {
            speed_kp_v_s_per_rad: scale * with.speed_kp_v_s_per_rad,
            speed_ki_v_per_rad: scale * with.speed_ki_v_per_rad,
            ..with.clone()
        };
        let fw = f(&weak);
        assert!(fw < last && fw > f(&open), "gains × {scale}: {fw}");
        last = fw;
    }
    assert_close("gains × 0.001", last, f(&open), 1e-3);
    let mut saturated = RunSpec { speed_rpm: 1000.0, ..s.clone() };
    saturated.motor.dc_link_voltage_v = 40.0;
    let sat = RingRotation::for_spec(&saturated).unwrap();
    assert_eq!((sat.speed_kp_v_s_per_rad, sat.speed_ki_v_per_rad), (0.0, 0.0));
}
