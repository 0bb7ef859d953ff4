//! Small numeric helpers for the solver's inner loop.

/// ⌊x⌋ for |x| < 2⁶³ without a libm call: the baseline x86-64 target has no rounding
/// instruction, so `f64::floor` is a function call, and the solver takes it millions of times.
#[inline(always)]
pub fn floor_fast(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t > x { t - 1.0 } else { t }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_floor() {
        for k in -10_000..10_000 {
            let x = k as f64 * 0.173_205 + 1e-9 * k as f64;
            assert_eq!(floor_fast(x), x.floor(), "{x}");
        }
        for x in [-1.0, -0.0, 0.0, 1.0, -1e-300, 1e-300, 2.5e15, -2.5e15, -3.0, 3.0] {
            assert_eq!(floor_fast(x), x.floor(), "{x}");
        }
    }
}
