//! The plant: the state layout, the inverter mode and the right-hand side dy/dt of the coupled
//! motor–field–quarter-car–tyre–road system, with every constant resolved once from the spec.

use crate::model::back_emf::phase_emf_constants;
use crate::model::commutation::sector;
use crate::model::commutation::sector_phases;
use crate::model::gap_field::MagneticForces;
use crate::model::quarter_car::{QuarterCar, Topology, VerticalState};
use crate::model::road::RoadProfile;
use crate::model::speed_controller::SpeedController;
use crate::model::startup_ramp::StartupRamp;
use crate::model::tread_ring::TreadRing;
use crate::model::tyre::Tyre;
use crate::model::tyre_enveloping::ContactPatchAverage;
use crate::model::ump_model::{UmpModel, shared_ump_model};
use crate::params::{InverterModel, TyreModel, VehicleParams};
use crate::run_spec::{ContactSearch, CurrentZeroSearch, LongitudinalModel, ModelVariant, RoadEnveloping, RunSpec};

// State vector layout.
pub(super) const ZS: usize = 0;
pub(super) const VS: usize = 1;
pub(super) const ZST: usize = 2;
pub(super) const VST: usize = 3;
pub(super) const ZR: usize = 4;
pub(super) const VR: usize = 5;
/// Phase currents i_a, i_b, i_c occupy IA, IA + 1, IA + 2.
pub(super) const IA: usize = 6;
pub(super) const OMEGA: usize = 9;
pub(super) const THETA: usize = 10;
pub(super) const INTEGRAL: usize = 11;
pub(super) const E_DC: usize = 12;
pub(super) const E_CU: usize = 13;
pub(super) const E_EM: usize = 14;
/// Vehicle speed (m/s) and distance travelled (m): states only with the longitudinal DOF.
pub(super) const VEH_V: usize = 15;
pub(super) const VEH_X: usize = 16;
/// Rim-to-tread-ring twist φ = θ_rim − θ_ring (rad) and the ring's speed ω_ring (rad/s): states
/// only with the rigid-ring tyre.
pub(super) const RING_TWIST: usize = 17;
pub(super) const RING_OMEGA: usize = 18;
pub(super) const N: usize = 19;
pub(super) type State = [f64; N];

/// Electrical angle past a sector boundary at which the next sector is taken to have begun
/// (rad el.); it absorbs the rounding of the step that lands on the boundary.
pub(super) const BOUNDARY_TOLERANCE_RAD: f64 = 1e-9;

/// Which phases the inverter connects during a (sub)step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct DriveMode {
    pub(super) high: usize,
    pub(super) low: usize,
    pub(super) floating: usize,
    /// Terminal voltage (V) of the floating phase while its diode conducts, if it does.
    pub(super) freewheel_terminal_v: Option<f64>,
}

/// Algebraic quantities that come with a derivative evaluation.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Aux {
    pub(super) road_m: f64,
    pub(super) accel_mps2: [f64; 3],
    pub(super) tyre_vertical_force_n: f64,
    pub(super) eccentricity_m: f64,
    pub(super) ump: MagneticForces,
    pub(super) slip: f64,
    pub(super) driving_force_n: f64,
    pub(super) load_torque_nm: f64,
    pub(super) em_torque_nm: f64,
    pub(super) voltage_command_v: f64,
}

/// Everything a run needs, resolved once from the spec.
pub(super) struct Plant {
    pub(super) spec: RunSpec,
    pub(super) car: QuarterCar,
    pub(super) tyre: Tyre,
    pub(super) ump: std::sync::Arc<UmpModel>,
    pub(super) road: RoadProfile,
    /// The contact-patch average of the road, when the tyre envelopes it.
    pub(super) enveloping: Option<ContactPatchAverage>,
    /// The road's fade-in over the start-up window.
    pub(super) ramp: StartupRamp,
    /// Height (m) of the road the tyre sees at t = 0, x = 0: where the run starts at rest.
    pub(super) start_height_m: f64,
    pub(super) controller: SpeedController,
    /// UMP uses the instantaneous eccentricity (HDD-AS) or the static one (traditional).
    pub(super) ump_feedback: bool,
    pub(super) e0_m: f64,
    /// The rotor-fixed (dynamic) eccentricity e_d (m), `None` when it is zero: the rotor's
    /// magnetic centre sits e_d from its axis towards the rotor angle θ_m (the magnet d-axis).
    pub(super) rotor_runout_m: Option<f64>,
    pub(super) air_gap_m: f64,
    pub(super) pole_pairs: f64,
    pub(super) theta_offset_rad: f64,
    pub(super) emf_constant: f64,
    pub(super) resistance_ohm: f64,
    pub(super) inductance_h: f64,
    pub(super) dc_link_v: f64,
    /// 1/J and 1/L₁: the inner loop multiplies instead of dividing. With the rigid-ring tyre J is
    /// the rotor and rim's share, J − J_ring.
    pub(super) inv_inertia: f64,
    pub(super) inv_inductance: f64,
    pub(super) friction: f64,
    pub(super) vehicle_speed_mps: f64,
    pub(super) omega_ref_rad_s: f64,
    /// Vehicle speed is a state (true) or held at the reference (false).
    pub(super) vehicle_dof: bool,
    pub(super) vehicle: VehicleParams,
    pub(super) inv_quarter_mass: f64,
    pub(super) three_phase_inverter: bool,
    /// How the free-wheel end is found: four regula-falsi trials (run-spec versions 1–3), the
    /// quadratic first trial (version 4) or the step's dense output (version 5 on).
    pub(super) zero_search: CurrentZeroSearch,
    /// How rotor–stator contact is found: at the step starts (run-spec versions 1–5) or at the
    /// root of the step's dense output (version 6 on).
    pub(super) contact_search: ContactSearch,
    /// The tread ring, with the rigid-ring tyre; its 1/J_ring (1/(kg·m²)).
    pub(super) ring: Option<(TreadRing, f64)>,
    /// The last road evaluation at a prescribed vehicle speed: (t (s), height (m), rate (m/s)).
    /// The road under the tyre is then a function of time alone, and RK4 asks for it twice at
    /// t + h/2 (stages 2 and 3) and again at the next step's start when that equals the last
    /// stage's t + h: a quarter to a half of the road evaluations, bit for bit the same values.
    /// Saves 4.9 % of the instructions of the `coupled_run` bench case (counted with callgrind).
    road_cache: std::cell::Cell<(f64, f64, f64)>,
}

impl Plant {
    pub(super) fn new(spec: &RunSpec) -> Self {
        let topology = match spec.model {
            ModelVariant::Traditional2Dof => Topology::TwoMass,
            _ => Topology::ThreeMass,
        };
        let v = spec.vehicle_speed_mps();
        let m = &spec.motor;
        // With a longitudinal DOF the vehicle can run a little faster than V_ref; leave room.
        let road_length_m = 1.1 * v * spec.duration_s + 10.0;
        let road = RoadProfile::generate(
            spec.road_class,
            spec.road_generator,
            spec.road_cutoff_cycles_per_m,
            spec.seed,
            road_length_m,
        );
        let enveloping = match spec.road_enveloping {
            RoadEnveloping::None => None,
            RoadEnveloping::ContactAverage => {
                Some(ContactPatchAverage::new(&road, 2.0 * spec.vehicle.contact_half_length_m))
            }
        };
        let start_height_m = match &enveloping {
            None => road.height_m(0.0),
            Some(e) => e.height_m(&road, 0.0),
        };
        let ring = match spec.vehicle.tyre_model {
            TyreModel::Brush => None,
            TyreModel::RigidRing => Some(TreadRing::new(&spec.vehicle, m.inertia_kg_m2)),
        };
        Self {
            spec: spec.clone(),
            car: QuarterCar::new(&spec.vehicle, spec.damping_ns_per_m, topology),
            tyre: Tyre::new(&spec.vehicle),
            ump: shared_ump_model(m),
            road,
            enveloping,
            ramp: StartupRamp::new(spec.effective_startup_ramp_s()),
            start_height_m,
            controller: SpeedController {
                kp_v_s_per_rad: m.speed_kp_v_s_per_rad,
                ki_v_per_rad: m.speed_ki_v_per_rad,
                max_output_v: m.dc_link_voltage_v,
            },
            ump_feedback: spec.model == ModelVariant::HddAs,
            e0_m: spec.eccentricity_m(),
            rotor_runout_m: Some(spec.dynamic_eccentricity_m()).filter(|&e| e != 0.0),
            air_gap_m: m.air_gap_m,
            pole_pairs: m.pole_pairs as f64,
            theta_offset_rad: m.commutation_offset_deg.to_radians(),
            emf_constant: m.emf_constant_v_s_per_rad,
            resistance_ohm: m.phase_resistance_ohm,
            inductance_h: m.inductance_h,
            dc_link_v: m.dc_link_voltage_v,
            inv_inertia: 1.0 / ring.map_or(m.inertia_kg_m2, |r| r.wheel_inertia_kg_m2),
            inv_inductance: 1.0 / m.inductance_h,
            friction: m.friction_n_m_s_per_rad,
            vehicle_speed_mps: v,
            omega_ref_rad_s: v / spec.vehicle.rolling_radius_m,
            vehicle_dof: spec.longitudinal == LongitudinalModel::VehicleDof,
            vehicle: spec.vehicle.clone(),
            inv_quarter_mass: 1.0 / spec.vehicle.quarter_mass_kg(),
            three_phase_inverter: m.inverter == InverterModel::ThreePhase,
            zero_search: spec.current_zero_search,
            contact_search: spec.contact_search,
            ring: ring.map(|r| (r, 1.0 / r.ring_inertia_kg_m2)),
            road_cache: std::cell::Cell::new((f64::NAN, 0.0, 0.0)),
        }
    }

    #[inline]
    pub(super) fn theta_e(&self, y: &State) -> f64 {
        self.pole_pairs * y[THETA] + self.theta_offset_rad
    }

    /// The inverter state for the sector the rotor is in; a floating phase that still carries
    /// current free-wheels through the diode its current direction opens.
    pub(super) fn mode_for(&self, y: &State) -> DriveMode {
        let (high, low, floating) = sector_phases(sector(self.theta_e(y) + BOUNDARY_TOLERANCE_RAD));
        let i_f = y[IA + floating];
        let freewheel_terminal_v = if !self.three_phase_inverter || i_f == 0.0 {
            None
        } else if i_f > 0.0 {
            Some(0.0)
        } else {
            Some(self.dc_link_v)
        };
        DriveMode { high, low, floating, freewheel_terminal_v }
    }

    /// Start in the steady state of a flat road: masses at rest on the road height under the
    /// tyre, wheel at the reference speed, the conducting pair carrying the current that
    /// balances rolling resistance and friction, the integrator holding the voltage for it.
    pub(super) fn initial_state(&self) -> State {
        let mut y = [0.0; N];
        let q0 = self.start_height_m;
        for k in [ZS, ZST, ZR] {
            y[k] = q0;
        }
        y[OMEGA] = self.omega_ref_rad_s;
        y[VEH_V] = self.vehicle_speed_mps;
        let drag = if self.vehicle_dof { self.vehicle.quarter_drag_n(self.vehicle_speed_mps) } else { 0.0 };
        let tyre_torque = self.tyre.load_torque_nm(drag, self.tyre.static_load_n);
        let steady_torque = tyre_torque + self.friction * self.omega_ref_rad_s;
        if let Some((ring, _)) = &self.ring {
            // The ring turns with the rim, twisted by the torque it passes to the road.
            y[RING_OMEGA] = self.omega_ref_rad_s;
            y[RING_TWIST] = ring.static_twist_rad(tyre_torque);
        }
        let current = steady_torque / (2.0 * self.emf_constant);
        let mode = self.mode_for(&y);
        y[IA + mode.high] = current;
        y[IA + mode.low] = -current;
        let voltage = 2.0 * self.resistance_ohm * current + 2.0 * self.emf_constant * self.omega_ref_rad_s;
        y[INTEGRAL] = self.controller.integral_for_output(voltage.min(self.dc_link_v));
        y
    }

    /// Height (m) and rate of change (m/s) of the road the tyre sees at time `t_s` at distance
    /// `x_m`, driving at `speed_mps`: the profile (or its contact-patch average), faded in over
    /// the start-up window.
    #[inline(always)]
    pub(super) fn road_under_tyre(&self, t_s: f64, x_m: f64, speed_mps: f64) -> (f64, f64) {
        // The road's slope only matters through a tyre damper.
        let damper = self.tyre.vertical_damping_ns_per_m != 0.0;
        let (height, rate) = match &self.enveloping {
            None => (self.road.height_m(x_m), if damper { self.road.slope(x_m) * speed_mps } else { 0.0 }),
            Some(e) => (e.height_m(&self.road, x_m), if damper { e.slope(&self.road, x_m) * speed_mps } else { 0.0 }),
        };
        if self.ramp.active(t_s) { self.ramp.apply(t_s, height, rate, self.start_height_m) } else { (height, rate) }
    }

    /// Right-hand side dy/dt at time `t_s` under a fixed inverter mode.
    // Inlined into the four RK4 stages: as a call it returns ~300 bytes of state and
    // algebraic values through memory, which measurably slowed the inner loop.
    #[inline(always)]
    pub(super) fn derivatives(&self, t_s: f64, y: &State, mode: &DriveMode) -> (State, Aux) {
        let mut dy = [0.0; N];
        let (speed, x_m) = self.speed_and_distance(t_s, y);
        let (road_m, road_rate) = if self.vehicle_dof {
            self.road_under_tyre(t_s, x_m, speed)
        } else {
            // x and the speed follow from t: a repeated t is a repeated road (NaN never matches).
            let (t_cached, height, rate) = self.road_cache.get();
            if t_cached == t_s {
                (height, rate)
            } else {
                let (height, rate) = self.road_under_tyre(t_s, x_m, speed);
                self.road_cache.set((t_s, height, rate));
                (height, rate)
            }
        };
        let vertical = vertical_state(y);

        let eccentricity_m = self.e0_m + (y[ZST] - y[ZR]);
        let ump_eccentricity = if self.ump_feedback { eccentricity_m } else { self.e0_m };
        let currents = [y[IA], y[IA + 1], y[IA + 2]];
        let ump = match self.rotor_runout_m {
            None => self.ump.forces(ump_eccentricity, y[THETA], currents),
            Some(e_d) => {
                let (x, y_off) = stator_offset_m(ump_eccentricity, e_d, y[THETA]);
                self.ump.forces_offset(x, y_off, y[THETA], currents)
            }
        };

        let fz = self.tyre.vertical_force_n(road_m, road_rate, y[ZR], y[VR]);
        let accel = self.car.accelerations(&vertical, ump.fy_n, fz - self.tyre.static_load_n);
        dy[ZS] = y[VS];
        dy[VS] = accel[0];
        dy[ZST] = y[VST];
        dy[VST] = accel[1];
        dy[ZR] = y[VR];
        dy[VR] = accel[2];

        let omega = y[OMEGA];
        let TyreForces { slip, driving_force_n: fx, tyre_torque_nm: tyre_torque, load_torque_nm: load_torque } =
            self.tyre_forces(y, speed, fz);

        let k = phase_emf_constants(self.emf_constant, self.theta_e(y));
        let emf = k.map(|kx| kx * omega);
        let em_torque = k[0] * currents[0] + k[1] * currents[1] + k[2] * currents[2];

        let speed_error = self.omega_ref_rad_s - omega;
        let u_cmd = self.controller.output_v(speed_error, y[INTEGRAL]);
        dy[INTEGRAL] = self.controller.integral_rate(speed_error, y[INTEGRAL]);

        let r = self.resistance_ohm;
        let dc_power = match mode.freewheel_terminal_v {
            Some(u_f) => {
                // All three phases connected: u_xG = R i_x + L₁ di_x/dt + e_x + u_N, Σ i = 0.
                let mut u = [0.0; 3];
                u[mode.high] = u_cmd;
                u[mode.low] = 0.0;
                u[mode.floating] = u_f;
                let u_n = (u[0] + u[1] + u[2] - emf[0] - emf[1] - emf[2]) / 3.0;
                for x in 0..3 {
                    dy[IA + x] = (u[x] - r * currents[x] - emf[x] - u_n) * self.inv_inductance;
                }
                u[0] * currents[0] + u[1] * currents[1] + u[2] * currents[2]
            }
            None => {
                // Conducting pair in series: u* = 2R i + 2L₁ di/dt + (e_high − e_low).
                let i = currents[mode.high];
                let drive = u_cmd - 2.0 * r * i - (emf[mode.high] - emf[mode.low]);
                // The diodes block a reversal: at zero current the pair stays off.
                let di = if i <= 0.0 && drive < 0.0 { 0.0 } else { 0.5 * drive * self.inv_inductance };
                dy[IA + mode.high] = di;
                dy[IA + mode.low] = -di;
                u_cmd * i
            }
        };

        dy[OMEGA] = (em_torque - load_torque - self.friction * omega) * self.inv_inertia;
        if let Some((_, inv_ring_inertia)) = &self.ring {
            dy[RING_TWIST] = omega - y[RING_OMEGA];
            dy[RING_OMEGA] = (load_torque - tyre_torque) * inv_ring_inertia;
        }
        dy[THETA] = omega;
        dy[E_DC] = dc_power;
        dy[E_CU] = r * (currents[0] * currents[0] + currents[1] * currents[1] + currents[2] * currents[2]);
        dy[E_EM] = em_torque * omega;
        if self.vehicle_dof {
            dy[VEH_V] = (fx - self.vehicle.quarter_drag_n(speed)) * self.inv_quarter_mass;
            dy[VEH_X] = speed;
        }

        let aux = Aux {
            road_m,
            accel_mps2: accel,
            tyre_vertical_force_n: fz,
            eccentricity_m,
            ump,
            slip,
            driving_force_n: fx,
            load_torque_nm: load_torque,
            em_torque_nm: em_torque,
            voltage_command_v: u_cmd,
        };
        (dy, aux)
    }
}

impl Plant {
    /// Vehicle speed (m/s) and distance travelled (m) at time `t_s`: states with the
    /// longitudinal DOF, the prescribed speed and v·t without.
    #[inline(always)]
    fn speed_and_distance(&self, t_s: f64, y: &State) -> (f64, f64) {
        if self.vehicle_dof { (y[VEH_V], y[VEH_X]) } else { (self.vehicle_speed_mps, self.vehicle_speed_mps * t_s) }
    }

    /// The tyre's longitudinal response at state `y`, vehicle speed `speed_mps` and vertical
    /// load `fz_n`: slip s from the tread's speed (the rim's, or the ring's with the rigid-ring
    /// tyre), F_x(s, F_z) from the brush model, the tyre's moment (F_x + f F_z) r, and the load
    /// torque on the rotor (that moment, or the ring's twist torque k_θ φ + c_θ φ̇).
    #[inline(always)]
    fn tyre_forces(&self, y: &State, speed_mps: f64, fz_n: f64) -> TyreForces {
        let omega = y[OMEGA];
        // With the rigid ring the tyre's forces act on the ring; the rim feels the twist torque.
        let (tread_omega, ring_torque) = match &self.ring {
            None => (omega, 0.0),
            Some((ring, _)) => (y[RING_OMEGA], ring.coupling_torque_nm(y[RING_TWIST], omega - y[RING_OMEGA])),
        };
        let slip = self.tyre.slip_ratio(tread_omega, speed_mps);
        let fx = self.tyre.longitudinal_force_n(slip, fz_n);
        let tyre_torque = self.tyre.load_torque_nm(fx, fz_n);
        let load_torque = if self.ring.is_some() { ring_torque } else { tyre_torque };
        TyreForces { slip, driving_force_n: fx, tyre_torque_nm: tyre_torque, load_torque_nm: load_torque }
    }

    /// The six index signals at time `t_s` and state `y`, in [`WindowIntegrals::push`]'s order:
    /// z_s − z_st (m), F_t0 − F_z (N), z̈_s (m/s², given: the caller has it from the dense
    /// output's derivative), e (m), F_x (N), T_L (N·m). The same
    /// expressions as [`Self::derivatives`] without the motor, the field and the stages' road
    /// cache: what the time-averaged indices need at a quadrature node.
    ///
    /// [`WindowIntegrals::push`]: super::WindowIntegrals::push
    pub(super) fn index_signals(&self, t_s: f64, y: &State, sprung_accel_mps2: f64) -> [f64; 6] {
        let (speed, x_m) = self.speed_and_distance(t_s, y);
        let (road_m, road_rate) = self.road_under_tyre(t_s, x_m, speed);
        let fz = self.tyre.vertical_force_n(road_m, road_rate, y[ZR], y[VR]);
        let tyre = self.tyre_forces(y, speed, fz);
        [
            y[ZS] - y[ZST],
            self.tyre.static_load_n - fz,
            sprung_accel_mps2,
            self.e0_m + (y[ZST] - y[ZR]),
            tyre.driving_force_n,
            tyre.load_torque_nm,
        ]
    }
}

/// What [`Plant::tyre_forces`] gives.
struct TyreForces {
    slip: f64,
    /// F_x (N).
    driving_force_n: f64,
    /// (F_x + f F_z) r (N·m).
    tyre_torque_nm: f64,
    /// The torque the tyre (or the ring) puts on the rotor (N·m).
    load_torque_nm: f64,
}

/// The quarter car's vertical positions (m) and speeds (m/s) in `y`.
#[inline(always)]
fn vertical_state(y: &State) -> VerticalState {
    VerticalState { z_s: y[ZS], v_s: y[VS], z_st: y[ZST], v_st: y[VST], z_r: y[ZR], v_r: y[VR] }
}

/// The stator's offset (x, y) (m) from the rotor's magnetic centre, for the vertical
/// eccentricity `eccentricity_m` and a rotor-fixed runout `runout_m` at the rotor angle
/// `rotor_angle_rad`: the rotor's centre sits at e_d·(cos θ_m, sin θ_m) from its axis, so the
/// offset is (0, e) − e_d·(cos θ_m, sin θ_m).
#[inline(always)]
pub(super) fn stator_offset_m(eccentricity_m: f64, runout_m: f64, rotor_angle_rad: f64) -> (f64, f64) {
    let (s, c) = rotor_angle_rad.sin_cos();
    (-runout_m * c, eccentricity_m - runout_m * s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run_spec::RoadGenerator;

    fn rigid_ring_spec(longitudinal: LongitudinalModel) -> RunSpec {
        let mut spec = RunSpec { road_generator: RoadGenerator::Flat, longitudinal, ..RunSpec::default() };
        spec.vehicle.tyre_model = TyreModel::RigidRing;
        spec
    }

    /// On a flat road the run starts twisted by the tyre's steady torque: T = (F_x + f F_z0) r
    /// (F_x the drag with the vehicle DOF) at φ = T / k_θ, the rim feeling T; with the speed
    /// prescribed the ring is then in balance and the twist does not change.
    #[test]
    fn the_rigid_ring_starts_twisted_by_the_steady_torque_over_k() {
        for longitudinal in [LongitudinalModel::PrescribedSpeed, LongitudinalModel::VehicleDof] {
            let spec = rigid_ring_spec(longitudinal);
            let plant = Plant::new(&spec);
            let y = plant.initial_state();
            let v = &spec.vehicle;
            let drag = if longitudinal == LongitudinalModel::VehicleDof {
                v.quarter_drag_n(spec.vehicle_speed_mps())
            } else {
                0.0
            };
            let torque = (drag + v.rolling_resistance_coeff * v.static_tyre_load_n()) * v.rolling_radius_m;
            assert!((y[RING_TWIST] - torque / v.tread_ring_stiffness_n_m_per_rad).abs() < 1e-15, "{longitudinal:?}");
            let mode = plant.mode_for(&y);
            let (dy, aux) = plant.derivatives(0.0, &y, &mode);
            assert_eq!(dy[RING_TWIST], 0.0);
            assert!((aux.load_torque_nm - torque).abs() < 1e-12 * torque, "the rim feels the twist torque");
            if longitudinal == LongitudinalModel::PrescribedSpeed {
                // The ring's torque balance: k_θ φ against the rolling-resistance moment at zero
                // slip. (With the vehicle DOF the run starts at zero slip too, so the drag's share
                // of F_x builds up in the first milliseconds, for the brush tyre as well.)
                assert_eq!(aux.driving_force_n, 0.0);
                assert!(dy[RING_OMEGA].abs() < 1e-12 * torque / v.tread_ring_inertia_kg_m2, "{}", dy[RING_OMEGA]);
            }
        }
    }

    /// The tread ring's linear model (`LinearModel`'s ring mode) is the Jacobian of this
    /// right-hand side: at the steady start of a flat road (mid-sector, so the pair's back-EMF
    /// is on its flat top), central differences of the current, rim, twist, ring, integral (and
    /// vehicle-speed) rates give `RingRotation::state_matrix` entry by entry.
    #[test]
    fn the_ring_rotations_linear_model_is_the_jacobian_of_the_right_hand_side() {
        use crate::analysis::linear_model::RingRotation;
        for longitudinal in [LongitudinalModel::PrescribedSpeed, LongitudinalModel::VehicleDof] {
            let spec = rigid_ring_spec(longitudinal);
            let plant = Plant::new(&spec);
            let mut y0 = plant.initial_state();
            // θ_e mid-sector: π/2 + π/6, the middle of the sector that starts at π/2.
            y0[THETA] = (std::f64::consts::FRAC_PI_6) / plant.pole_pairs;
            let mode = plant.mode_for(&y0);
            let current = y0[IA..IA + 3].iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            y0[IA..IA + 3].fill(0.0);
            y0[IA + mode.high] = current;
            y0[IA + mode.low] = -current;
            assert_eq!(plant.mode_for(&y0), mode);
            let vehicle = longitudinal == LongitudinalModel::VehicleDof;
            let n = if vehicle { 6 } else { 5 };
            // Reduced state → full state, and the reduced rates of a full derivative.
            let put = |y: &mut State, j: usize, d: f64| match j {
                0 => {
                    y[IA + mode.high] += d;
                    y[IA + mode.low] -= d;
                }
                1 => y[OMEGA] += d,
                2 => y[RING_TWIST] += d,
                3 => y[RING_OMEGA] += d,
                4 => y[INTEGRAL] += d,
                _ => y[VEH_V] += d,
            };
            let rates = |dy: &State| {
                let all = [dy[IA + mode.high], dy[OMEGA], dy[RING_TWIST], dy[RING_OMEGA], dy[INTEGRAL], dy[VEH_V]];
                all[..n].to_vec()
            };
            let scale = [current, y0[OMEGA], y0[RING_TWIST], y0[RING_OMEGA], 1.0, y0[VEH_V]];
            let linear = RingRotation::for_spec(&spec).unwrap().state_matrix();
            for j in 0..n {
                let d = 1e-6 * scale[j];
                let (mut up, mut down) = (y0, y0);
                put(&mut up, j, d);
                put(&mut down, j, -d);
                let (r_up, r_down) =
                    (rates(&plant.derivatives(0.0, &up, &mode).0), rates(&plant.derivatives(0.0, &down, &mode).0));
                for i in 0..n {
                    let fd = (r_up[i] - r_down[i]) / (2.0 * d);
                    let want = linear[(i, j)];
                    // Entries are O(1) to O(10⁴) in SI units; rounding of the differences ~1e-9 of the row.
                    let row = (0..n).map(|c| linear[(i, c)].abs() * scale[c]).fold(0.0, f64::max) / scale[j];
                    assert!(
                        (fd - want).abs() <= 1e-5 * row.max(want.abs()),
                        "{longitudinal:?} A[{i}][{j}]: plant {fd}, linear model {want}"
                    );
                }
            }
        }
    }

    /// With the brush tyre the ring's states stay out of the run: zero, and zero rates.
    #[test]
    fn without_the_rigid_ring_its_states_are_zero() {
        let plant = Plant::new(&RunSpec::default());
        let y = plant.initial_state();
        let (dy, _) = plant.derivatives(0.0, &y, &plant.mode_for(&y));
        assert_eq!([y[RING_TWIST], y[RING_OMEGA], dy[RING_TWIST], dy[RING_OMEGA]], [0.0; 4]);
    }
}
