//! Six-step (120° conduction) commutation.
//!
//! The sector S = ⌊((θ_e − π/6) mod 2π) / (π/3)⌋ selects which phase is switched to the
//! positive rail (+1), which to the negative rail (−1), and which floats (0), so that each
//! phase's positive current sits on its positive EMF flat top:
//!
//! | S | 0 | 1 | 2 | 3 | 4 | 5 |
//! |---|---|---|---|---|---|---|
//! | a b c | + − 0 | + 0 − | 0 + − | − + 0 | − 0 + | 0 − + |

use std::f64::consts::{FRAC_PI_3, FRAC_PI_6};

/// Switching states per sector, (S_a, S_b, S_c) ∈ {+1, 0, −1}.
pub const SWITCHING_TABLE: [[i8; 3]; 6] = [[1, -1, 0], [1, 0, -1], [0, 1, -1], [-1, 1, 0], [-1, 0, 1], [0, -1, 1]];

/// Number of whole sectors between θ_e = π/6 and `theta_e_rad` (unwrapped, may be negative).
/// Sector index and next boundary both derive from this one count, so that rounding can never
/// put an angle in one sector and its "next" boundary behind it.
#[inline]
fn sector_count(theta_e_rad: f64) -> f64 {
    crate::numeric::floor_fast((theta_e_rad - FRAC_PI_6) / FRAC_PI_3)
}

/// Sector index 0..=5 of an electrical angle (rad).
#[inline]
pub fn sector(theta_e_rad: f64) -> usize {
    (sector_count(theta_e_rad) as i64).rem_euclid(6) as usize
}

/// Electrical angle (rad) at which the sector after the one containing `theta_e_rad` begins,
/// unwrapped so that it lies ahead of `theta_e_rad` by at most 60° el.
#[inline]
pub fn next_boundary_rad(theta_e_rad: f64) -> f64 {
    FRAC_PI_6 + (sector_count(theta_e_rad) + 1.0) * FRAC_PI_3
}

/// (high, low, floating) phase of each sector, read off [`SWITCHING_TABLE`] at compile time:
/// the solver asks for it at every (sub)step, where searching the row took 0.4 % of the
/// `coupled_run` bench case's instructions (callgrind).
const SECTOR_PHASES: [(usize, usize, usize); 6] = {
    let mut out = [(0, 0, 0); 6];
    let mut s = 0;
    while s < 6 {
        let (mut high, mut low, mut x) = (3, 3, 0);
        while x < 3 {
            match SWITCHING_TABLE[s][x] {
                1 => high = x,
                -1 => low = x,
                _ => {}
            }
            x += 1;
        }
        assert!(high < 3 && low < 3, "every sector has one high and one low phase");
        out[s] = (high, low, 3 - high - low);
        s += 1;
    }
    out
};

/// Phase driven high, phase driven low and the floating phase in a sector.
#[inline]
pub fn sector_phases(s: usize) -> (usize, usize, usize) {
    SECTOR_PHASES[s]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::back_emf::phase_emf_constants;

    #[test]
    fn positive_current_sits_on_positive_flat_top() {
        for s in 0..6 {
            let mid = FRAC_PI_6 + (s as f64 + 0.5) * FRAC_PI_3;
            assert_eq!(sector(mid), s);
            let k = phase_emf_constants(1.0, mid);
            let (hi, lo, _) = sector_phases(s);
            assert_eq!(k[hi], 1.0, "sector {s}");
            assert_eq!(k[lo], -1.0, "sector {s}");
        }
    }

    #[test]
    fn boundary_is_ahead_within_one_sector() {
        for k in 0..1000 {
            let th = -10.0 + k as f64 * 0.0371;
            let b = next_boundary_rad(th);
            assert!(b > th && b - th <= FRAC_PI_3 + 1e-12);
            assert_ne!(sector(b + 1e-9), sector(th), "{th}");
        }
    }
}
