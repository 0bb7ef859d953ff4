//! Time stepping: classical RK4 at a fixed step, split exactly at commutation instants and
//! where a free-wheeling diode's current reaches zero.

use super::WindowIntegrals;
use super::plant::{
    BOUNDARY_TOLERANCE_RAD, DriveMode, IA, N, OMEGA, Plant, RING_OMEGA, RING_TWIST, State, THETA, VEH_V, VEH_X, VR, VS,
    VST, ZR, ZS, ZST, stator_offset_m,
};
use crate::model::commutation::next_boundary_rad;
use crate::run_spec::{ContactSearch, CurrentZeroSearch};

/// Where a step's dense output reached the air gap (run-spec version 6 on): the instant (s)
/// and the stator's offset from the rotor's magnetic centre there (m), the gap to rounding.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Contact {
    pub(super) time_s: f64,
    pub(super) offset_m: f64,
}

/// Stages k₂, k₃, k₄ of one RK4 step (k₁ is the caller's), for its dense output.
type Stages = [State; 3];

/// Two-point Gauss–Legendre nodes on [0, 1] and their weights (summing to 1): exact for
/// polynomials of degree 3. The nodes sit at ½ ∓ √3/6.
const GAUSS_NODES: [(f64, f64); 2] = [(0.5 - 0.288_675_134_594_812_9, 0.5), (0.5 + 0.288_675_134_594_812_9, 0.5)];

impl Plant {
    /// One classical RK4 step of length `h` from (t, y) with the first stage `k1` given.
    ///
    /// The stages k₂ … k₄ are written into `stages` (the caller keeps one buffer for every
    /// trial of a sub-step, so the accepted one's stages are the last written).
    #[inline]
    fn rk4(&self, t: f64, y: &State, h: f64, k1: &State, mode: &DriveMode, stages: &mut Stages) -> State {
        // Without the longitudinal DOF the vehicle speed and distance, and without the rigid-ring
        // tyre the ring's twist and speed, have zero rates, y + a·0 = y, so the combinations skip
        // them: the same state, their work saved (the vehicle's 2 of 17 components were 2.8 % of
        // the bench case's instructions, callgrind).
        match (self.vehicle_dof, self.ring.is_some()) {
            (false, false) => self.rk4_parts::<VEH_V, N>(t, y, h, k1, mode, stages),
            (true, false) => self.rk4_parts::<RING_TWIST, N>(t, y, h, k1, mode, stages),
            (false, true) => self.rk4_parts::<VEH_V, RING_TWIST>(t, y, h, k1, mode, stages),
            (true, true) => self.rk4_parts::<N, N>(t, y, h, k1, mode, stages),
        }
    }

    /// [`Self::rk4`] advancing the components `0..A` and `B..N`, the others kept.
    #[inline(always)]
    fn rk4_parts<const A: usize, const B: usize>(
        &self,
        t: f64,
        y: &State,
        h: f64,
        k1: &State,
        mode: &DriveMode,
        stages: &mut Stages,
    ) -> State {
        let stage = |base: &State, k: &State, a: f64| -> State {
            let mut out = *base;
            for j in 0..A {
                out[j] += a * k[j];
            }
            for j in B..N {
                out[j] += a * k[j];
            }
            out
        };
        let k2 = self.derivatives(t + 0.5 * h, &stage(y, k1, 0.5 * h), mode).0;
        let k3 = self.derivatives(t + 0.5 * h, &stage(y, &k2, 0.5 * h), mode).0;
        let k4 = self.derivatives(t + h, &stage(y, &k3, h), mode).0;
        let mut out = *y;
        for j in 0..A {
            out[j] += h / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]);
        }
        for j in B..N {
            out[j] += h / 6.0 * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]);
        }
        *stages = [k2, k3, k4];
        out
    }

    /// Adds [t, t + `span`] of a sub-step from `y` to the time-averaged indices: the index
    /// signals at the two Gauss nodes of that span, read from the dense output of the RK4
    /// step of length `len` ≥ `span` (k₁ and `stages`; [`dense_output`]). A sub-step never spans
    /// a switching event, so the solution is smooth over it and the quadrature converges fast.
    fn integrate_indices(
        &self,
        t: f64,
        y: &State,
        (len, span): (f64, f64),
        k1: &State,
        stages: &Stages,
        w: &mut WindowIntegrals,
    ) {
        let [k2, k3, k4] = stages;
        for (node, weight) in GAUSS_NODES {
            // The dense output of the components the index signals read (the vertical states, the
            // rotor's speed, the vehicle's and the ring's states), the others left at zero.
            let theta = node * span / len;
            let (b1, b2, b4) = dense_weights(theta);
            let (b1, b2, b4) = (len * b1, len * b2, len * b4);
            let mut at = [0.0; N];
            let mut put = |j: usize| at[j] = y[j] + b1 * k1[j] + b2 * (k2[j] + k3[j]) + b4 * k4[j];
            for j in [ZS, VS, ZST, VST, ZR, VR, OMEGA, VEH_V, VEH_X, RING_TWIST, RING_OMEGA] {
                put(j);
            }
            // z̈_s is the derivative of the interpolated v_s: Σ bᵢ′(θ) kᵢ, which spares the air
            // spring at the node.
            let (d1, d2, d4) = dense_slope_weights(theta);
            let accel = d1 * k1[VS] + d2 * (k2[VS] + k3[VS]) + d4 * k4[VS];
            w.push_weighted(weight * span, self.index_signals(t + node * span, &at, accel));
        }
    }

    /// Advances `y` from `t` over one solver step `h`, splitting the step at commutation
    /// instants and where a free-wheeling current reaches zero, so that no switching event is
    /// smeared over a step (this keeps the result converging as the step is refined).
    ///
    /// With `indices` given, every sub-step taken is added to those time-averaged indices.
    /// With `contact_search = dense-output`, a sub-step that ends with the rotor on or past the
    /// air gap ends the step: the instant the gap was reached is returned (`y` is then left
    /// at the sub-step's start) and the run stops there.
    pub(super) fn advance(
        &self,
        t0: f64,
        y: &mut State,
        h: f64,
        k1_at_t0: State,
        mut indices: Option<&mut WindowIntegrals>,
    ) -> Option<Contact> {
        let t_end = t0 + h;
        let mut t = t0;
        let mut k1 = Some(k1_at_t0);
        let mut mode = self.mode_for(y);
        // Every RK4 call writes its stages here; the sub-step's dense output reads the last.
        let mut stages = [[0.0; N]; 3];
        // A bound on sub-steps guards against a degenerate event loop.
        for _ in 0..64 {
            let remaining = t_end - t;
            if remaining <= 1e-12 * h {
                break;
            }
            let k1_now = k1.take().unwrap_or_else(|| self.derivatives(t, y, &mode).0);
            let mut sub = remaining;
            let mut commutates = false;
            let omega_e = self.pole_pairs * y[OMEGA];
            if omega_e > 0.0 {
                let theta = self.theta_e(y);
                let to_boundary = (next_boundary_rad(theta + BOUNDARY_TOLERANCE_RAD) - theta) / omega_e;
                if to_boundary < sub {
                    sub = to_boundary;
                    commutates = true;
                }
            }
            let mut next = self.rk4(t, y, sub, &k1_now, &mode, &mut stages);
            // The RK4 step whose dense output covers the sub-step taken, [t, t + sub].
            let mut step_len = sub;
            if mode.freewheel_terminal_v.is_some() {
                let f = IA + mode.floating;
                if next[f] == 0.0 || next[f].signum() != y[f].signum() {
                    let s = match self.zero_search {
                        CurrentZeroSearch::FourSecantTrials => {
                            let (s, trial) =
                                self.current_zero_four_trials(t, y, (sub, h), &k1_now, &mode, f, next, &mut stages);
                            (next, step_len) = (trial, s);
                            s
                        }
                        CurrentZeroSearch::Quadratic => {
                            let (s, trial) =
                                self.current_zero_quadratic(t, y, sub, &k1_now, &mode, f, next[f], &mut stages);
                            (next, step_len) = (trial, s);
                            s
                        }
                        CurrentZeroSearch::DenseOutput => {
                            let theta = dense_output_zero(y, sub, &k1_now, &stages, f);
                            next = dense_output(y, sub, theta, &k1_now, &stages);
                            theta * sub
                        }
                    };
                    // Land exactly on zero; keep Σ i = 0 by splitting the residue over the pair.
                    let residue = next[f];
                    next[f] = 0.0;
                    next[IA + mode.high] += 0.5 * residue;
                    next[IA + mode.low] += 0.5 * residue;
                    sub = s;
                    commutates = false;
                }
            }
            if self.contact_search == ContactSearch::DenseOutput
                && let Some(contact) = self.contact_in(t, y, (step_len, sub), &k1_now, &stages, &next)
            {
                return Some(contact);
            }
            if let Some(w) = indices.as_deref_mut() {
                self.integrate_indices(t, y, (step_len, sub), &k1_now, &stages, w);
            }
            t += sub;
            *y = next;
            if !self.three_phase_inverter && commutates {
                // Two-phase equivalent: the pair current moves to the new pair at once.
                let old = mode;
                let current = 0.5 * (y[IA + old.high] - y[IA + old.low]);
                let new = self.mode_for(y);
                y[IA..IA + 3].fill(0.0);
                y[IA + new.high] = current;
                y[IA + new.low] = -current;
            }
            mode = self.mode_for(y);
            if mode.freewheel_terminal_v.is_none() && y[IA + mode.high] < 0.0 {
                // RK4 may carry a blocked pair a hair below zero; the diodes do not allow it.
                y[IA + mode.high] = 0.0;
                y[IA + mode.low] = 0.0;
            }
        }
        None
    }

    /// The stator's offset from the rotor's magnetic centre (m) and its rate (m/s) at the
    /// vertical eccentricity e (m), its rate ė (m/s), the rotor angle θ_m (rad) and its rate
    /// ω (rad/s): |e| and sgn(e) ė, or with a rotor-fixed runout e_d the length of
    /// (−e_d cos θ_m, e − e_d sin θ_m) and its derivative.
    #[inline]
    fn offset_and_rate(&self, e: f64, e_rate: f64, angle: f64, omega: f64) -> (f64, f64) {
        match self.rotor_runout_m {
            None => (e.abs(), e_rate.copysign(e)),
            Some(e_d) => {
                let (x, y) = stator_offset_m(e, e_d, angle);
                let (s, c) = angle.sin_cos();
                let (dx, dy) = (e_d * s * omega, e_rate - e_d * c * omega);
                let r = x.hypot(y);
                (r, if r > 0.0 { (x * dx + y * dy) / r } else { 0.0 })
            }
        }
    }

    /// Run-spec version 6: whether the sub-step [t, t + `span`] from `y`, which ends at `next`,
    /// reaches the air gap g, and if so where. The end's offset is compared with g (with a
    /// runout, only once |e| + e_d reaches g: the offset is at most that), so a run that does
    /// not touch pays one comparison per sub-step (0.21 % of the instructions of the `coupled_run`
    /// bench case, 110.06 M → 110.29 M, callgrind on `examples/contact_cost.rs`). The instant is
    /// the first root in the span of
    /// offset(θ) − g on the dense output of the RK4 step of length `len` ≥ `span` (stages k₁ and
    /// `stages`): safeguarded Newton from the secant, a Newton step outside the bracket replaced
    /// by the midpoint, to 10⁻¹² in θ, as for the free-wheel ends ([`dense_output_zero`]); the
    /// cubic is third order in the step, so no trial step is taken.
    fn contact_in(
        &self,
        t: f64,
        y: &State,
        (len, span): (f64, f64),
        k1: &State,
        stages: &Stages,
        next: &State,
    ) -> Option<Contact> {
        let gap = self.air_gap_m;
        let e_end = self.e0_m + (next[ZST] - next[ZR]);
        let bound = e_end.abs() + self.rotor_runout_m.unwrap_or(0.0);
        if bound < gap {
            return None;
        }
        let [k2, k3, k4] = stages;
        // The dense output of e = e₀ + z_st − z_r, θ_m and ω at θ, and their rates d/dt.
        let cubic = |j: usize, theta: f64| {
            let (b1, b2, b4) = dense_weights(theta);
            y[j] + len * (b1 * k1[j] + b2 * (k2[j] + k3[j]) + b4 * k4[j])
        };
        let rate = |j: usize, theta: f64| {
            let (d1, d2, d4) = dense_slope_weights(theta);
            d1 * k1[j] + d2 * (k2[j] + k3[j]) + d4 * k4[j]
        };
        // g(θ) = offset(θ) − gap and dg/dθ.
        let excess = |theta: f64| {
            let e = self.e0_m + cubic(ZST, theta) - cubic(ZR, theta);
            let e_rate = rate(ZST, theta) - rate(ZR, theta);
            let (offset, offset_rate) = self.offset_and_rate(e, e_rate, cubic(THETA, theta), rate(THETA, theta));
            (offset - gap, offset_rate * len)
        };
        let end = span / len;
        let (g_end, _) = excess(end);
        if g_end < 0.0 {
            return None;
        }
        let (g0, _) = excess(0.0);
        // The sub-step starts clear of the gap (the step start was checked, and so was the end
        // of the sub-step before): [0, end] brackets the root.
        let start = if g_end > g0 { end * (-g0) / (g_end - g0) } else { end };
        let (theta, hi) = safeguarded_newton(start, (0.0, end), 60, |g| g < 0.0, excess);
        // The root may sit a rounding below the gap; report it from the bracket's closed side.
        let (g, _) = excess(theta);
        let theta = if g < 0.0 { hi } else { theta };
        Some(Contact { time_s: t + theta * len, offset_m: excess(theta).0 + gap })
    }

    /// Run-spec versions 1–3: the instant in (0, `sub`] where current `f` reaches zero, by
    /// regula-falsi trials from the bracket [0, sub] (each an RK4 step of the trial's length
    /// from `y`), four of them unless the bracket narrows below 10⁻⁶ of the solver step `h`
    /// (it rarely does: one end stays put), from the full trial step's state `next`; the last
    /// trial's instant and state.
    #[allow(clippy::too_many_arguments)]
    fn current_zero_four_trials(
        &self,
        t: f64,
        y: &State,
        (sub, h): (f64, f64),
        k1_now: &State,
        mode: &DriveMode,
        f: usize,
        mut next: State,
        stages: &mut Stages,
    ) -> (f64, State) {
        let (mut lo, mut hi) = (0.0, sub);
        let (mut i_lo, mut i_hi) = (y[f], next[f]);
        let mut s = sub;
        for _ in 0..4 {
            s = lo + (hi - lo) * i_lo / (i_lo - i_hi);
            let trial = self.rk4(t, y, s, k1_now, mode, stages);
            let i = trial[f];
            if i != 0.0 && i.signum() == y[f].signum() {
                lo = s;
                i_lo = i;
            } else {
                hi = s;
                i_hi = i;
            }
            next = trial;
            if (hi - lo) < 1e-6 * h {
                break;
            }
        }
        (s, next)
    }

    /// The instant in (0, `sub`] where current `f` reaches zero, and the state there, given the
    /// current's value `y[f]` and slope `k1_now[f]` at the start and its value `i_end` at the
    /// end of the full trial step. The first trial is the root of the quadratic through those
    /// three facts, i(s) = i₀ + i₀′s + c s² with c = (i_end − i₀ − i₀′·sub)/sub²: the current's
    /// path is smooth over a sub-step, so that root is within O(sub³) of the true one and its
    /// residue is usually below the tolerance at once. While it is not, Illinois regula falsi
    /// (Dowell & Jarratt 1971: the end that stays put twice has its value halved, so both ends
    /// move and convergence is superlinear) narrows the bracket, to at most eight trials.
    /// Tolerance: |i| ≤ 10⁻⁴·|i₀|, which the caller moves onto the conducting pair. Measured on
    /// the default spec (10 s, ISO B): one trial for every one of the 2 799 events at 700 rpm
    /// and the 399 at 100 rpm (10⁻⁵ needs 2.6 on average at 700 rpm), against four before, and
    /// every index as far from a 25 µs step as with the four trials, to the 0.001 %
    /// (`cargo run --release -p hddas-core --example step_accuracy`). A step's right-hand sides
    /// at 700 rpm: 176 000 → 151 000.
    #[allow(clippy::too_many_arguments)]
    fn current_zero_quadratic(
        &self,
        t: f64,
        y: &State,
        sub: f64,
        k1_now: &State,
        mode: &DriveMode,
        f: usize,
        i_end: f64,
        stages: &mut Stages,
    ) -> (f64, State) {
        const RELATIVE_TOLERANCE: f64 = 1e-4;
        const MAX_TRIALS: usize = 8;
        let (i0, slope) = (y[f], k1_now[f]);
        let tolerance = RELATIVE_TOLERANCE * i0.abs();
        let (mut lo, mut hi) = (0.0, sub);
        let (mut i_lo, mut i_hi) = (i0, i_end);
        let secant = |lo: f64, hi: f64, i_lo: f64, i_hi: f64| lo + (hi - lo) * i_lo / (i_lo - i_hi);
        let mut s = quadratic_root(i0, slope, (i_end - i0 - slope * sub) / (sub * sub), sub)
            .unwrap_or_else(|| secant(lo, hi, i_lo, i_hi));
        // Which end moved last: −1 the low end, +1 the high end, 0 none yet.
        let mut moved = 0;
        let mut trial = self.rk4(t, y, s, k1_now, mode, stages);
        for _ in 1..MAX_TRIALS {
            let i = trial[f];
            if i.abs() <= tolerance {
                break;
            }
            if i.signum() == i0.signum() {
                (lo, i_lo) = (s, i);
                if moved == -1 {
                    i_hi *= 0.5;
                }
                moved = -1;
            } else {
                (hi, i_hi) = (s, i);
                if moved == 1 {
                    i_lo *= 0.5;
                }
                moved = 1;
            }
            s = secant(lo, hi, i_lo, i_hi);
            trial = self.rk4(t, y, s, k1_now, mode, stages);
        }
        (s, trial)
    }
}

/// The state at t + θ·`len` inside the RK4 step of length `len` from `y` with stages k₁ and
/// `stages`, from the step's continuous extension
///
/// ```text
/// y(t + θ len) = y + len [b₁(θ) k₁ + b₂(θ) (k₂ + k₃) + b₄(θ) k₄]
/// b₁ = θ − 3θ²/2 + 2θ³/3,  b₂ = θ² − 2θ³/3,  b₄ = −θ²/2 + 2θ³/3
/// ```
///
/// the dense output of classical RK4, third order (Hairer, Nørsett & Wanner, *Solving ODEs I*,
/// §II.6), which at θ = 1 is the step's own result.
#[inline]
fn dense_output(y: &State, len: f64, theta: f64, k1: &State, stages: &Stages) -> State {
    let [k2, k3, k4] = stages;
    let (b1, b2, b4) = dense_weights(theta);
    let (b1, b2, b4) = (len * b1, len * b2, len * b4);
    let mut at = *y;
    for j in 0..N {
        at[j] += b1 * k1[j] + b2 * (k2[j] + k3[j]) + b4 * k4[j];
    }
    at
}

/// The weights (b₁, b₂ = b₃, b₄) of [`dense_output`] at θ.
#[inline]
fn dense_weights(theta: f64) -> (f64, f64, f64) {
    let (t2, t3) = (theta * theta, theta * theta * theta);
    (theta - 1.5 * t2 + t3 * (2.0 / 3.0), t2 - t3 * (2.0 / 3.0), t3 * (2.0 / 3.0) - 0.5 * t2)
}

/// The derivatives d/dθ of [`dense_weights`]: b₁′ = 1 − 3θ + 2θ², b₂′ = 2θ − 2θ², b₄′ = 2θ² − θ.
#[inline]
fn dense_slope_weights(theta: f64) -> (f64, f64, f64) {
    let t2 = theta * theta;
    (1.0 - 3.0 * theta + 2.0 * t2, 2.0 * theta - 2.0 * t2, 2.0 * t2 - theta)
}

/// The fraction θ ∈ (0, 1] of the RK4 step of length `len` at which component `f` of its dense
/// output ([`dense_output`]) is zero, given that the step's end has it at zero or past it:
/// safeguarded Newton on the cubic (a Newton step that leaves the bracket is replaced by the
/// bracket's midpoint), from the quadratic estimate, to 10⁻¹² in θ. The cubic is the current's
/// path to third order, so no trial step is spent on the search (run-spec version 5; versions
/// 1–4 take one or four RK4 trials instead).
fn dense_output_zero(y: &State, len: f64, k1: &State, stages: &Stages, f: usize) -> f64 {
    let [k2, k3, k4] = stages;
    let (i0, a, b, d) = (y[f], len * k1[f], len * (k2[f] + k3[f]), len * k4[f]);
    let current = |theta: f64| {
        let (b1, b2, b4) = dense_weights(theta);
        i0 + b1 * a + b2 * b + b4 * d
    };
    let slope = |theta: f64| {
        let (d1, d2, d4) = dense_slope_weights(theta);
        d1 * a + d2 * b + d4 * d
    };
    let i_end = current(1.0);
    // Start from version 4's quadratic through i₀, its slope and i_end (within O(Δ³) of the
    // root), else the secant: Newton then needs one or two steps.
    let start = quadratic_root(i0, a, i_end - i0 - a, 1.0).unwrap_or(if i0 != i_end { i0 / (i0 - i_end) } else { 1.0 });
    safeguarded_newton(start, (0.0, 1.0), 50, |i| i.signum() == i0.signum(), |theta| (current(theta), slope(theta))).0
}

/// The root of `f` (value and slope at θ) in the bracket `(lo, hi)`, from `theta`: safeguarded
/// Newton, a Newton step that leaves the bracket replaced by the bracket's midpoint, to 10⁻¹²
/// in θ or `max_iter` steps; `below(value)` says whether θ lies on the bracket's `lo` side. The
/// root and the bracket's `hi` end at the last step. Shared by the free-wheel ends and the
/// contact instant.
fn safeguarded_newton(
    mut theta: f64,
    (mut lo, mut hi): (f64, f64),
    max_iter: usize,
    below: impl Fn(f64) -> bool,
    f: impl Fn(f64) -> (f64, f64),
) -> (f64, f64) {
    for _ in 0..max_iter {
        let (value, slope) = f(theta);
        if value == 0.0 {
            return (theta, hi);
        }
        if below(value) {
            lo = theta;
        } else {
            hi = theta;
        }
        let newton = theta - value / slope;
        let next = if newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
        if (next - theta).abs() <= 1e-12 {
            return (next, hi);
        }
        theta = next;
    }
    (theta, hi)
}

/// The smallest root in (0, `sub`] of i₀ + b s + c s², if it has one (the two forms of the
/// quadratic formula that avoid cancellation).
fn quadratic_root(i0: f64, b: f64, c: f64, sub: f64) -> Option<f64> {
    let inside = |s: f64| s.is_finite() && s > 0.0 && s <= sub;
    if c.abs() * sub <= 1e-12 * b.abs() {
        let s = -i0 / b;
        return inside(s).then_some(s);
    }
    let disc = b * b - 4.0 * c * i0;
    if disc < 0.0 {
        return None;
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    let (r1, r2) = (q / c, i0 / q);
    [r1.min(r2), r1.max(r2)].into_iter().find(|&s| inside(s))
}

#[cfg(test)]
mod tests {
    use super::{N, State, dense_output, dense_output_zero, quadratic_root};

    /// One classical RK4 step of y′ = λy in component 0: the result and the stages.
    fn rk4_linear(y0: f64, lambda: f64, h: f64) -> (State, State, [State; 3], State) {
        let at = |v: f64| {
            let mut s = [0.0; N];
            s[0] = v;
            s
        };
        let k1 = lambda * y0;
        let k2 = lambda * (y0 + 0.5 * h * k1);
        let k3 = lambda * (y0 + 0.5 * h * k2);
        let k4 = lambda * (y0 + h * k3);
        let y1 = y0 + h / 6.0 * (k1 + 2.0 * (k2 + k3) + k4);
        (at(y0), at(k1), [at(k2), at(k3), at(k4)], at(y1))
    }

    /// The dense output ends on the step itself, and inside it is third order: its error at
    /// mid-step on y′ = −y shrinks by 2⁴ = 16 (a local error of O(h⁴)) when the step halves.
    #[test]
    fn the_dense_output_ends_on_the_step_and_is_third_order_inside_it() {
        let mid_error = |h: f64| {
            let (y, k1, stages, y1) = rk4_linear(1.0, -1.0, h);
            assert!((dense_output(&y, h, 1.0, &k1, &stages)[0] - y1[0]).abs() < 1e-16);
            assert_eq!(dense_output(&y, h, 0.0, &k1, &stages), y);
            (dense_output(&y, h, 0.5, &k1, &stages)[0] - (-0.5 * h).exp()).abs()
        };
        for h in [0.4, 0.2, 0.1] {
            let ratio = mid_error(h) / mid_error(h / 2.0);
            assert!((14.0..18.0).contains(&ratio), "h = {h}: error ratio {ratio}");
        }
    }

    /// The free-wheel end read from the dense output: on a straight decay i′ = −c the root is
    /// i₀/(c·len) exactly; on a curved path the cubic's value there is zero to rounding, and the
    /// root is the first one in the step.
    #[test]
    fn the_dense_output_zero_is_the_root_of_the_currents_cubic() {
        let mut y = [0.0; N];
        let f = 7;
        y[f] = 3.0;
        let constant = |v: f64| {
            let mut s = [0.0; N];
            s[f] = v;
            s
        };
        let k = constant(-10.0);
        let theta = dense_output_zero(&y, 0.5, &k, &[k, k, k], f);
        assert!((theta - 0.6).abs() < 1e-15, "{theta}");
        // A curving decay: stages −4, −6, −6, −9 over len 1 (the path of a growing slope).
        let (k1, stages) = (constant(-4.0), [constant(-6.0), constant(-6.0), constant(-9.0)]);
        y[f] = 2.5;
        let theta = dense_output_zero(&y, 1.0, &k1, &stages, f);
        let i = |t: f64| dense_output(&y, 1.0, t, &k1, &stages)[f];
        assert!(i(theta).abs() < 1e-14, "i(θ = {theta}) = {}", i(theta));
        assert!(theta > 0.0 && theta <= 1.0 && i(1.0) < 0.0);
        assert!((1..100).all(|j| i(theta * j as f64 / 100.0) > 0.0), "the first root");
    }

    #[test]
    fn the_quadratic_root_is_the_first_root_inside_the_sub_step() {
        // (s − 0.3)(s − 0.7) = s² − s + 0.21: both roots inside (0, 1], the first one wins.
        assert!((quadratic_root(0.21, -1.0, 1.0, 1.0).unwrap() - 0.3).abs() < 1e-15);
        // Only the larger root inside: (s + 0.5)(s − 0.4) = s² + 0.1 s − 0.2.
        assert!((quadratic_root(-0.2, 0.1, 1.0, 1.0).unwrap() - 0.4).abs() < 1e-15);
        // A straight line, c = 0: s = −i₀/b.
        assert_eq!(quadratic_root(2.0, -4.0, 0.0, 1.0), Some(0.5));
        // Both roots past the end, or none at all: no root, the caller falls back to the secant.
        assert_eq!(quadratic_root(2.0, -1.0, 0.0, 1.0), None);
        assert_eq!(quadratic_root(1.0, 0.0, 1.0, 1.0), None);
        // Tiny curvature against a large slope: no cancellation (i₀ = 1, b = −1e8, c = 1e-3).
        let s = quadratic_root(1.0, -1.0e8, 1.0e-3, 1.0).unwrap();
        assert!((s - 1.0e-8).abs() < 1e-22, "{s}");
    }
}
