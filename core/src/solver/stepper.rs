//! Time stepping: classical RK4 at a fixed step, split exactly at commutation instants and
//! where a free-wheeling diode's current reaches zero.

use super::plant::{BOUNDARY_TOLERANCE_RAD, DriveMode, IA, N, OMEGA, Plant, RING_TWIST, State, VEH_V};
use crate::model::commutation::next_boundary_rad;

impl Plant {
    /// One classical RK4 step of length `h` from (t, y) with the first stage `k1` given.
    #[inline]
    fn rk4(&self, t: f64, y: &State, h: f64, k1: &State, mode: &DriveMode) -> State {
        // Without the longitudinal DOF the vehicle speed and distance, and without the rigid-ring
        // tyre the ring's twist and speed, have zero rates, y + a·0 = y, so the combinations skip
        // them: the same state, their work saved (the vehicle's 2 of 17 components were 2.8 % of
        // the bench case's instructions, callgrind).
        match (self.vehicle_dof, self.ring.is_some()) {
            (false, false) => self.rk4_parts::<VEH_V, N>(t, y, h, k1, mode),
            (true, false) => self.rk4_parts::<RING_TWIST, N>(t, y, h, k1, mode),
            (false, true) => self.rk4_parts::<VEH_V, RING_TWIST>(t, y, h, k1, mode),
            (true, true) => self.rk4_parts::<N, N>(t, y, h, k1, mode),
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
        out
    }

    /// Advances `y` from `t` over one solver step `h`, splitting the step at commutation
    /// instants and where a free-wheeling current reaches zero, so that no switching event is
    /// smeared over a step (this keeps the result converging as the step is refined).
    pub(super) fn advance(&self, t0: f64, y: &mut State, h: f64, k1_at_t0: State) {
        let t_end = t0 + h;
        let mut t = t0;
        let mut k1 = Some(k1_at_t0);
        let mut mode = self.mode_for(y);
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
            let mut next = self.rk4(t, y, sub, &k1_now, &mode);
            if mode.freewheel_terminal_v.is_some() {
                let f = IA + mode.floating;
                if next[f] == 0.0 || next[f].signum() != y[f].signum() {
                    let (s, trial) = if self.quadratic_zero_search {
                        self.current_zero_quadratic(t, y, sub, &k1_now, &mode, f, next[f])
                    } else {
                        self.current_zero_four_trials(t, y, (sub, h), &k1_now, &mode, f, next)
                    };
                    next = trial;
                    // Land exactly on zero; keep Σ i = 0 by splitting the residue over the pair.
                    let residue = next[f];
                    next[f] = 0.0;
                    next[IA + mode.high] += 0.5 * residue;
                    next[IA + mode.low] += 0.5 * residue;
                    sub = s;
                    commutates = false;
                }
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
    ) -> (f64, State) {
        let (mut lo, mut hi) = (0.0, sub);
        let (mut i_lo, mut i_hi) = (y[f], next[f]);
        let mut s = sub;
        for _ in 0..4 {
            s = lo + (hi - lo) * i_lo / (i_lo - i_hi);
            let trial = self.rk4(t, y, s, k1_now, mode);
            if trial[f] != 0.0 && trial[f].signum() == y[f].signum() {
                lo = s;
                i_lo = trial[f];
            } else {
                hi = s;
                i_hi = trial[f];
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
        let mut trial = self.rk4(t, y, s, k1_now, mode);
        for _ in 1..MAX_TRIALS {
            if trial[f].abs() <= tolerance {
                break;
            }
            if trial[f].signum() == i0.signum() {
                (lo, i_lo) = (s, trial[f]);
                if moved == -1 {
                    i_hi *= 0.5;
                }
                moved = -1;
            } else {
                (hi, i_hi) = (s, trial[f]);
                if moved == 1 {
                    i_lo *= 0.5;
                }
                moved = 1;
            }
            s = secant(lo, hi, i_lo, i_hi);
            trial = self.rk4(t, y, s, k1_now, mode);
        }
        (s, trial)
    }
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
    use super::quadratic_root;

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
