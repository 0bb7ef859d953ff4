//! Time stepping: classical RK4 at a fixed step, split exactly at commutation instants and
//! where a free-wheeling diode's current reaches zero.

use super::plant::{BOUNDARY_TOLERANCE_RAD, DriveMode, IA, N, OMEGA, Plant, State, VEH_V};
use crate::model::commutation::next_boundary_rad;

impl Plant {
    /// One classical RK4 step of length `h` from (t, y) with the first stage `k1` given.
    #[inline]
    fn rk4(&self, t: f64, y: &State, h: f64, k1: &State, mode: &DriveMode) -> State {
        // Without the longitudinal DOF the vehicle speed and distance (the last two components)
        // have zero rates, y + a·0 = y, so the combinations stop before them: the same state,
        // 2 of 17 components' work saved (2.8 % of the bench case's instructions, callgrind).
        if self.vehicle_dof {
            self.rk4_first::<N>(t, y, h, k1, mode)
        } else {
            self.rk4_first::<VEH_V>(t, y, h, k1, mode)
        }
    }

    /// [`Self::rk4`] advancing the first `M` components, the others kept.
    #[inline(always)]
    fn rk4_first<const M: usize>(&self, t: f64, y: &State, h: f64, k1: &State, mode: &DriveMode) -> State {
        let stage = |base: &State, k: &State, a: f64| -> State {
            let mut out = *base;
            for j in 0..M {
                out[j] += a * k[j];
            }
            out
        };
        let k2 = self.derivatives(t + 0.5 * h, &stage(y, k1, 0.5 * h), mode).0;
        let k3 = self.derivatives(t + 0.5 * h, &stage(y, &k2, 0.5 * h), mode).0;
        let k4 = self.derivatives(t + h, &stage(y, &k3, h), mode).0;
        let mut out = *y;
        for j in 0..M {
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
                    // Secant search for the instant the diode current reaches zero.
                    let (mut lo, mut hi) = (0.0, sub);
                    let (mut i_lo, mut i_hi) = (y[f], next[f]);
                    let mut s = sub;
                    for _ in 0..4 {
                        s = lo + (hi - lo) * i_lo / (i_lo - i_hi);
                        let trial = self.rk4(t, y, s, &k1_now, &mode);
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
}
