//! Coupled-solver behaviour: equilibrium, convergence, determinism, speed control, energy,
//! and the paper's Fig. 11 trends.

use hddas_core::analysis::indices::Indices;
use hddas_core::run_spec::versions::defaults_of;
use hddas_core::run_spec::{
    CurrentZeroSearch, IndexAveraging, ModelVariant, RoadClass, RoadGenerator, RunSpec, TimeStepRule,
};
use hddas_core::{Signal, SimError, simulate};

fn run(spec: &RunSpec) -> hddas_core::RunResult {
    simulate(spec, &mut ()).unwrap_or_else(|e| panic!("run failed: {e}"))
}

fn relative_change(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs())
}

/// Asserts every index of `a` within the relative `tolerance` of `b`'s, naming `what`.
fn assert_indices_within(a: &Indices, b: &Indices, tolerance: f64, what: &str) {
    for ((name, x), (_, y)) in a.entries().into_iter().zip(b.entries()) {
        let d = relative_change(x, y);
        assert!(d < tolerance, "{what}: {name} {x} vs {y} ({:.4} %)", d * 100.0);
    }
}

/// How far the run's energy balance is from closing, |E_dc − E_cu − ΔE_mag − W_em| / |E_dc| (-).
fn energy_balance_error(o: &hddas_core::RunOutcome) -> f64 {
    (o.dc_link_energy_j - o.copper_loss_j - o.magnetic_energy_change_j - o.electromagnetic_work_j).abs()
        / o.dc_link_energy_j.abs()
}

#[test]
fn flat_road_without_eccentricity_stays_at_equilibrium() {
    for model in ModelVariant::ALL {
        let spec = RunSpec {
            road_generator: RoadGenerator::Flat,
            eccentricity_mm: 0.0,
            duration_s: 3.0,
            model,
            ..RunSpec::default()
        };
        let r = run(&spec);
        for s in [Signal::SprungDisplacement, Signal::StatorDisplacement, Signal::RotorDisplacement] {
            let worst = r.histories.column(s).iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(worst < 1e-9, "{model:?} {s:?} moved {worst} m");
        }
    }
}

#[test]
fn halving_the_time_step_changes_every_index_by_less_than_half_a_percent() {
    // 900 rpm on road A is where the default step is furthest from a 25 µs one (0.41 %,
    // `docs/parameters.md`).
    for (rpm, road_class) in [(100.0, RoadClass::B), (500.0, RoadClass::B), (900.0, RoadClass::A)] {
        let coarse = RunSpec { speed_rpm: rpm, road_class, ..RunSpec::default() };
        // Halve the step the run takes (the slip-limited rule may already have shortened it).
        let fine = RunSpec { time_step_s: coarse.effective_time_step_s() / 2.0, ..coarse.clone() };
        assert_eq!(fine.effective_time_step_s(), coarse.effective_time_step_s() / 2.0, "{rpm} rpm");
        let (a, b) = (Indices::of_run(&run(&coarse)), Indices::of_run(&run(&fine)));
        assert_indices_within(&a, &b, 0.005, &format!("{rpm} rpm"));
    }
}

/// The default step (slip-limited, at most 1 ms, since run-spec version 5) against one eight
/// times finer, from the lowest speed (where the tyre's slip time constant is shortest and the
/// rule takes 1/3 ms) to the highest: every index within the 0.5 % of the halving test
/// (`docs/parameters.md` has the fine grid against a 25 µs step: ≤ 0.23 % on road B, ≤ 0.41 %
/// on road A).
#[test]
fn the_default_step_is_within_half_a_percent_of_a_step_eight_times_finer() {
    for rpm in [50.0, 100.0, 500.0, 1000.0] {
        let default = RunSpec { speed_rpm: rpm, ..RunSpec::default() };
        let fine = RunSpec {
            time_step_s: default.effective_time_step_s() / 8.0,
            time_step_rule: TimeStepRule::Fixed,
            ..default.clone()
        };
        let (a, b) = (Indices::of_run(&run(&default)), Indices::of_run(&run(&fine)));
        assert_indices_within(&a, &b, 0.005, &format!("{rpm} rpm"));
    }
}

/// Version 4's current-zero search (a quadratic first trial, one RK4 trial per free-wheel end
/// in these runs) against versions 1–3's four regula-falsi trials: the same indices to far
/// inside the convergence tests' 0.5 %, at the slowest, the commutation-resonant and the
/// fastest speeds, and the energy balance closing as tightly. Measured: ≤ 10⁻⁵ relative.
#[test]
fn the_quadratic_current_zero_search_gives_the_indices_of_the_four_trials() {
    for rpm in [50.0, 100.0, 700.0, 1000.0] {
        let quadratic =
            RunSpec { speed_rpm: rpm, current_zero_search: CurrentZeroSearch::Quadratic, ..defaults_of(4).unwrap() };
        let four = RunSpec { current_zero_search: CurrentZeroSearch::FourSecantTrials, ..quadratic.clone() };
        let (a, b) = (run(&quadratic), run(&four));
        assert_ne!(a.integrals, b.integrals, "{rpm} rpm: the two searches are different arithmetic");
        assert_indices_within(&Indices::of_run(&a), &Indices::of_run(&b), 1e-4, &format!("{rpm} rpm"));
        let err = energy_balance_error(&a.outcome);
        assert!(err < 0.01, "{rpm} rpm: energy balance off by {:.4} %", err * 100.0);
    }
}

/// Version 5 reads each free-wheel end from the dense output of the step that went past it,
/// with no trial step. At version 5's step (slip-limited: 1 ms, 0.5 ms at 100 rpm, 1/3 ms at
/// 50 rpm) it stays, like version 4's quadratic trial, within 0.3 % of a 25 µs step, and the
/// energy balance closes as tightly. Measured (worst index, dense output / quadratic trial):
/// 50 rpm 0.025 / 0.003 %, 100 rpm 0.017 / 0.013 %, 700 rpm 0.12 / 0.06 %, 1000 rpm 0.13 / 0.12 %.
#[test]
fn the_dense_output_current_zero_stays_as_accurate_as_the_quadratic_trial() {
    for rpm in [50.0, 100.0, 700.0, 1000.0] {
        let dense = RunSpec { speed_rpm: rpm, ..RunSpec::default() };
        assert_eq!(dense.current_zero_search, CurrentZeroSearch::DenseOutput);
        let quadratic = RunSpec { current_zero_search: CurrentZeroSearch::Quadratic, ..dense.clone() };
        let reference = Indices::of_run(&run(&RunSpec {
            time_step_s: 25e-6,
            time_step_rule: TimeStepRule::Fixed,
            ..dense.clone()
        }));
        let (a, b) = (run(&dense), run(&quadratic));
        for (search, r) in [("dense output", &a), ("quadratic", &b)] {
            assert_indices_within(
                &Indices::of_run(r),
                &reference,
                3e-3,
                &format!("{rpm} rpm, {search}, against 25 µs"),
            );
        }
        let err = energy_balance_error(&a.outcome);
        assert!(err < 0.01, "{rpm} rpm: energy balance off by {:.4} %", err * 100.0);
    }
}

/// At 500 rpm the commutation ripple (6p × 8.33 Hz = 200 Hz, p = 4) repeats every ten 0.5 ms
/// steps, so samples at the step starts see the same ten phases of it in every period and its
/// harmonics fold onto the mean square: σT_L 0.48 % and σF_x 0.22 % off a 25 µs step, as far as
/// the exact solution sampled at 2 kHz is (measured). Version 5's time averages of the dense
/// output do not sample the ripple at fixed phases: every index within 0.02 % (measured
/// 0.001 %). This is what lets the step grow from 1/3000 s to 1 ms.
#[test]
fn time_averages_do_not_fold_the_commutation_ripple_onto_the_indices() {
    let averaged =
        RunSpec { speed_rpm: 500.0, time_step_s: 5e-4, time_step_rule: TimeStepRule::Fixed, ..RunSpec::default() };
    assert_eq!(averaged.index_averaging, IndexAveraging::DenseOutputGauss);
    let sampled = RunSpec { index_averaging: IndexAveraging::StepSamples, ..averaged.clone() };
    let reference = Indices::of_run(&run(&RunSpec { time_step_s: 25e-6, ..averaged.clone() }));
    let (a, s) = (Indices::of_run(&run(&averaged)), Indices::of_run(&run(&sampled)));
    let folded = relative_change(s.load_torque_std_nm, reference.load_torque_std_nm);
    assert!(folded > 3e-3, "the step samples fold the ripple: σT_L {:.3} % off", folded * 100.0);
    assert_indices_within(&a, &reference, 2e-4, "time averages against 25 µs");
    // The window's weights add up to its length: the averages are over [transient_s, duration_s).
    let w = run(&averaged).integrals;
    assert!((w.window_s - (averaged.duration_s - averaged.transient_s)).abs() < 1e-9, "{}", w.window_s);
}

#[test]
fn same_spec_gives_bit_identical_results() {
    let spec = RunSpec { duration_s: 4.0, ..RunSpec::default() };
    let (a, b) = (run(&spec), run(&spec));
    assert_eq!(a.integrals, b.integrals);
    assert_eq!(a.histories, b.histories);
    let other = run(&RunSpec { seed: 2, ..spec });
    assert_ne!(Indices::of_run(&a), Indices::of_run(&other), "a different seed must give a different road");
}

#[test]
fn motor_holds_the_commanded_speed() {
    for rpm in [100.0, 400.0, 700.0] {
        let spec = RunSpec { speed_rpm: rpm, ..RunSpec::default() };
        let r = run(&spec);
        let after = r.histories.after(Signal::RotorSpeed, spec.transient_s);
        let worst = after.iter().fold(0.0f64, |m, v| m.max((v - rpm).abs() / rpm));
        assert!(worst < 0.01, "{rpm} rpm: speed strays {:.3} %", worst * 100.0);
        assert!((r.outcome.rotor_speed_mean_rpm - rpm).abs() / rpm < 1e-3);
    }
}

#[test]
fn drive_energy_balance_closes() {
    for model in ModelVariant::ALL {
        let spec = RunSpec { model, duration_s: 5.0, ..RunSpec::default() };
        let o = run(&spec).outcome;
        let accounted = o.copper_loss_j + o.magnetic_energy_change_j + o.electromagnetic_work_j;
        let err = (o.dc_link_energy_j - accounted).abs() / o.dc_link_energy_j.abs();
        assert!(o.dc_link_energy_j > 0.0);
        assert!(err < 0.01, "{model:?}: DC {} J vs {} J ({:.4} %)", o.dc_link_energy_j, accounted, err * 100.0);
    }
}

fn grid(rpm: f64, c: f64) -> Indices {
    Indices::of_run(&run(&RunSpec {
        speed_rpm: rpm,
        damping_ns_per_m: c,
        road_class: RoadClass::B,
        ..RunSpec::default()
    }))
}

#[test]
fn fig11_vertical_indices_rise_with_speed() {
    for c in [1200.0, 3600.0] {
        let (slow, fast) = (grid(100.0, c), grid(700.0, c));
        assert!(fast.suspension_deflection_rms_m > slow.suspension_deflection_rms_m, "c={c}");
        assert!(fast.tire_dynamic_load_rms_n > slow.tire_dynamic_load_rms_n, "c={c}");
        assert!(fast.sprung_accel_rms_mps2 > slow.sprung_accel_rms_mps2, "c={c}");
    }
}

#[test]
fn fig11_damping_lowers_deflection_and_raises_body_acceleration() {
    for rpm in [100.0, 700.0] {
        let (soft, hard) = (grid(rpm, 1200.0), grid(rpm, 3600.0));
        assert!(hard.suspension_deflection_rms_m < soft.suspension_deflection_rms_m, "{rpm} rpm");
        assert!(hard.sprung_accel_rms_mps2 > soft.sprung_accel_rms_mps2, "{rpm} rpm");
    }
}

#[test]
fn rotor_touching_the_stator_stops_the_run_with_a_clear_error() {
    let spec = RunSpec { road_class: RoadClass::H, speed_rpm: 700.0, eccentricity_mm: 0.5, ..RunSpec::default() };
    match simulate(&spec, &mut ()) {
        Err(e @ SimError::RotorStatorContact { .. }) => {
            let text = e.to_string();
            assert!(text.contains("air gap") && text.contains("2.000 mm"), "{text}");
        }
        other => panic!("expected contact, got {:?}", other.map(|r| Indices::of_run(&r))),
    }
}

#[test]
fn traditional_models_feed_no_eccentricity_back() {
    let base = RunSpec { duration_s: 4.0, ..RunSpec::default() };
    let two = run(&RunSpec { model: ModelVariant::Traditional2Dof, ..base.clone() });
    let e = two.histories.column(Signal::Eccentricity);
    assert!(e.iter().all(|&v| v == base.eccentricity_m()), "2-DOF has rigid stator–rotor: e = e₀");
    // Without feedback the UMP at e₀ just pre-loads the bearing: ē = e₀ (1 + κ) with
    // κ = k_ump,eff/k_b. With feedback the negative stiffness divides instead: ē = e₀/(1 − κ).
    // The armature field raises k_ump,eff above its no-load value, so κ is read off the
    // traditional run and the HDD-AS run must match the prediction.
    let hdd = run(&base);
    let three = run(&RunSpec { model: ModelVariant::Traditional3Dof, ..base.clone() });
    let ratio_hdd = hdd.outcome.eccentricity_mean_m / base.eccentricity_m();
    let ratio_trad = three.outcome.eccentricity_mean_m / base.eccentricity_m();
    let kappa = ratio_trad - 1.0;
    let no_load_kappa = hddas_core::model::ump_model::UmpModel::new(&base.motor).stiffness_n_per_m()
        / base.vehicle.bearing_stiffness_n_per_m;
    assert!(kappa > no_load_kappa && kappa < 1.3 * no_load_kappa, "κ = {kappa}, no-load {no_load_kappa}");
    let predicted = 1.0 / (1.0 - kappa);
    assert!((ratio_hdd - predicted).abs() < 0.05 * predicted, "HDD-AS ē/e₀ = {ratio_hdd}, predicted {predicted}");
}

#[test]
fn chunks_arrive_in_order_and_cancellation_stops_the_run() {
    use std::ops::ControlFlow;
    struct Collect(Vec<(usize, usize)>, usize);
    impl hddas_core::RunObserver for Collect {
        fn on_chunk(&mut self, c: &hddas_core::SignalChunk, _f: f64) -> ControlFlow<()> {
            self.0.push((c.first_sample, c.len()));
            if self.0.len() >= self.1 { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
        }
    }
    let spec = RunSpec { duration_s: 2.0, transient_s: 0.5, ..RunSpec::default() };
    let mut all = Collect(Vec::new(), usize::MAX);
    let r = simulate(&spec, &mut all).unwrap();
    let mut next = 0;
    for &(first, len) in &all.0 {
        assert_eq!(first, next);
        next += len;
    }
    assert_eq!(next, r.histories.len());
    assert_eq!(next, 2000);
    let mut stop = Collect(Vec::new(), 2);
    assert!(matches!(simulate(&spec, &mut stop), Err(SimError::Cancelled { .. })));
}

#[test]
fn road_transmissibility_of_a_run_matches_the_linear_model_where_the_road_dominates() {
    use hddas_core::analysis::linear_model::{FrfInput, FrfOutput, LinearModel};
    use hddas_core::analysis::transfer_estimate::{Estimator, Excitation, run_transmissibility};
    let spec = RunSpec { duration_s: 60.0, eccentricity_mm: 0.0, ..RunSpec::default() };
    let r = run(&spec);
    let est = run_transmissibility(&r, Excitation::Road, Signal::SuspensionDeflection, Estimator::H1, 8.0);
    let lin = LinearModel::for_spec(&spec);
    // Around the body and wheel-hop modes the road is the only strong input: H1 must agree with
    // the linearised model's FRF within 15 % where the coherence is high.
    let mut checked = 0;
    for (k, &f) in est.frequency_hz.iter().enumerate() {
        if !(0.5..=12.0).contains(&f) || est.coherence[k] < 0.95 {
            continue;
        }
        let h = lin.frequency_response(FrfInput::Road, FrfOutput::SuspensionDeflection, &[f])[0].norm();
        let ratio = est.magnitude[k] / h;
        assert!((ratio - 1.0).abs() < 0.15, "f = {f:.3} Hz: run {:.4} vs linear {h:.4}", est.magnitude[k]);
        checked += 1;
    }
    assert!(checked > 20, "only {checked} bins had coherence ≥ 0.95");
}

#[test]
fn studies_give_the_same_indices_as_single_runs() {
    use hddas_core::analysis::study::{compare::compare_models, sweep::speed_damping_sweep};
    let base = RunSpec { duration_s: 4.0, ..RunSpec::default() };
    let grid = speed_damping_sweep(&base, &[200.0, 600.0], &[1200.0, 3600.0]);
    assert_eq!(grid.len(), 4);
    for p in &grid {
        let single = Indices::of_run(&run(&RunSpec {
            speed_rpm: p.speed_rpm,
            damping_ns_per_m: p.damping_ns_per_m,
            ..base.clone()
        }));
        assert_eq!(p.indices.as_ref().unwrap(), &single, "{} rpm {} N·s/m", p.speed_rpm, p.damping_ns_per_m);
    }
    let cmp = compare_models(&base).unwrap();
    // Paper Fig. 14: the vertical indices barely differ between the models.
    for (name, r3, _) in &cmp.ratios[..3] {
        assert!((r3 - 1.0).abs() < 0.1, "{name}: traditional-3dof / hdd-as = {r3}");
    }
}

#[test]
fn with_a_longitudinal_dof_the_tyre_carries_the_drag() {
    use hddas_core::run_spec::LongitudinalModel;
    let spec = RunSpec { longitudinal: LongitudinalModel::VehicleDof, ..RunSpec::default() };
    let r = run(&spec);
    let v = r.histories.after(Signal::VehicleSpeed, spec.transient_s);
    let fx = r.histories.after(Signal::DrivingForce, spec.transient_s);
    let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    let v_mean = mean(v);
    assert!((v_mean - spec.vehicle_speed_mps()).abs() < 0.01 * spec.vehicle_speed_mps(), "v = {v_mean}");
    // Steady state: F_x balances the quarter's aerodynamic drag ½ρC_dA v²/4.
    let drag = spec.vehicle.quarter_drag_n(v_mean);
    assert!((mean(fx) - drag).abs() < 0.05 * drag, "mean F_x {} vs drag {drag}", mean(fx));
    let prescribed = run(&RunSpec { longitudinal: LongitudinalModel::PrescribedSpeed, ..spec.clone() });
    let fx0 = prescribed.histories.after(Signal::DrivingForce, spec.transient_s);
    assert!(mean(fx0).abs() < 0.1 * drag, "with v held, the mean driving force is ≈ 0: {}", mean(fx0));
    let o = r.outcome;
    let accounted = o.copper_loss_j + o.magnetic_energy_change_j + o.electromagnetic_work_j;
    assert!((o.dc_link_energy_j - accounted).abs() < 0.01 * o.dc_link_energy_j);
}

/// Why σF_x and σT_L jump at 1000 rpm with the vehicle DOF (`docs/paper-comparison.md` §5):
/// the drive runs out of voltage. Its steady voltage is more than the ideal DC-motor
/// u = 2R i + 2k_e ω (the current needs time to build up after each commutation through L₁,
/// which costs torque per ampere as the sectors get shorter), so with the drag of the vehicle
/// DOF the controller's command sits at the DC link from about 900 rpm: at 1000 rpm the wheel
/// cannot hold the reference and the vehicle slows through the run. At 800 rpm it follows.
#[test]
fn with_the_vehicle_dof_the_drive_runs_out_of_voltage_at_1000_rpm() {
    use hddas_core::run_spec::LongitudinalModel;
    let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    let base = RunSpec { longitudinal: LongitudinalModel::VehicleDof, damping_ns_per_m: 2300.0, ..RunSpec::default() };
    let u_dc = base.motor.dc_link_voltage_v;
    for (rpm, limited) in [(800.0, false), (1000.0, true)] {
        let spec = RunSpec { speed_rpm: rpm, ..base.clone() };
        let r = run(&spec);
        let u = r.histories.after(Signal::VoltageCommand, spec.transient_s);
        let at_limit = u.iter().filter(|&&x| x >= u_dc).count() as f64 / u.len() as f64;
        let shortfall = 1.0 - r.outcome.rotor_speed_mean_rpm / rpm;
        // The ideal DC motor's voltage for the steady torque (drag, rolling resistance,
        // friction) at the reference: a lower bound on what the six-step drive needs.
        let m = &spec.motor;
        let v = spec.vehicle_speed_mps();
        let omega = v / spec.vehicle.rolling_radius_m;
        let torque = (spec.vehicle.quarter_drag_n(v)
            + spec.vehicle.rolling_resistance_coeff * spec.vehicle.static_tyre_load_n())
            * spec.vehicle.rolling_radius_m
            + m.friction_n_m_s_per_rad * omega;
        let ideal = 2.0 * m.phase_resistance_ohm * torque / (2.0 * m.emf_constant_v_s_per_rad)
            + 2.0 * m.emf_constant_v_s_per_rad * omega;
        assert!(ideal < u_dc, "{rpm} rpm: the ideal motor would need only {ideal:.1} V of {u_dc} V");
        if limited {
            assert!(
                at_limit > 0.9,
                "{rpm} rpm: the command at the DC link in {:.0} % of the samples",
                at_limit * 100.0
            );
            assert!(shortfall > 0.02, "{rpm} rpm: mean speed {:.1} rpm", r.outcome.rotor_speed_mean_rpm);
        } else {
            assert_eq!(at_limit, 0.0, "{rpm} rpm: the command never reaches the DC link");
            assert!(shortfall.abs() < 1e-3, "{rpm} rpm: mean speed {:.2} rpm", r.outcome.rotor_speed_mean_rpm);
            assert!(mean(u) > 1.05 * ideal, "{rpm} rpm: mean command {:.1} V against the ideal {ideal:.1} V", mean(u));
        }
    }
}
