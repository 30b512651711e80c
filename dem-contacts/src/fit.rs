//! The inverse of a damped binary collision: the dashpot constant that makes a pair rebound with
//! a given restitution `e` at a given speed `v`.
//!
//! A damped power-law collision depends on one number only, the dashpot's constant `c` of the
//! scaled collision ([`scaled_power_collision`]; see the [`crate::Damped`] documentation):
//! Tsuji's `α` (free of the speed) or Kuwabara–Kono's `β = n A (k/m*) δ₀^{n−1} T` (Hertz:
//! `β = (3/2) A (k/m*)^{2/5} v^{1/5}`). So the fit is a root of `e(c) = e_target` on that one
//! simulated collision, found by bracketing (doubling from `c = 0.1`, where `e = 1` at `c = 0`)
//! and bisection to [`FIT_TOLERANCE`] in `e`, and then turned into the pair's constant: for
//! Kuwabara–Kono `A = β / (n (k/m*) δ₀^{n−1} T)` at the pair's `k`, `m*` and `v`.
//!
//! `e(c)` falls monotonically from 1 (at `c = 0`) towards 0; a restitution that needs `c` beyond
//! [`MAX_SCALED_CONSTANT`] has no bracket and is refused (`None`), rather than answered with a
//! constant that rebounds with something else.
use crate::damped::{SCALED_STEP, scaled_power_collision, tsuji_shape_exponent};

/// The fit's tolerance on the restitution: `|e(c) − e| <` this, or the bracket has shrunk to
/// the rounding of `c` (then `e(c)` is within the scaled collision's own convergence, 1e-12).
pub const FIT_TOLERANCE: f64 = 1e-11;

/// The largest scaled constant the bracket may grow to (`e` there is below 1e-3 for Tsuji and
/// Kuwabara–Kono on Hertz); a restitution not reached by then is refused.
pub const MAX_SCALED_CONSTANT: f64 = 1e4;

/// The scaled constant `c` whose collision `ξ'' = −max(0, ξ^n + c ξ^q ξ')` rebounds with `e`
/// in (0, 1] (0 for `e = 1`), by bracketing and bisection to [`FIT_TOLERANCE`]; `None` when
/// `e` is outside (0, 1] or needs `c >` [`MAX_SCALED_CONSTANT`] (no bracket).
///
/// # Panics
/// When `n < 1` or `q < 0` (as [`scaled_power_collision`]).
pub fn scaled_constant_for(e: f64, n: f64, q: f64) -> Option<f64> {
    if !(e > 0.0 && e <= 1.0) {
        return None;
    }
    if e == 1.0 {
        return Some(0.0);
    }
    let rebound = |c: f64| scaled_power_collision(n, c, q, SCALED_STEP).restitution;
    let mut hi = 0.1;
    while rebound(hi) > e {
        hi *= 2.0;
        if hi > MAX_SCALED_CONSTANT {
            return None;
        }
    }
    let mut lo = if hi > 0.1 { 0.5 * hi } else { 0.0 };
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        let got = rebound(mid);
        if (got - e).abs() < FIT_TOLERANCE {
            return Some(mid);
        }
        if got > e {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 2.0 * f64::EPSILON * hi {
            break;
        }
    }
    Some(0.5 * (lo + hi))
}

/// Tsuji's `α` for a law of exponent `n` rebounding with `e`, by [`scaled_constant_for`] (the
/// same root as [`crate::tsuji_alpha_for`], found by the fit's own bracket).
pub fn tsuji_alpha_fit(e: f64, n: f64) -> Option<f64> {
    scaled_constant_for(e, n, tsuji_shape_exponent(n))
}

/// The Kuwabara–Kono damping time `A` (s) that makes a pair of law `F = k δ^n` (`k` in N/m^n)
/// and reduced mass `m*` (kg) meeting at `speed` (m/s) rebound with `e`; `None` when `e` is
/// outside (0, 1], has no bracket ([`scaled_constant_for`]), or the constants are not finite
/// and positive. 0 for `e = 1`.
pub fn kuwabara_kono_damping_time(
    e: f64,
    n: f64,
    k: f64,
    reduced_mass: f64,
    speed: f64,
) -> Option<f64> {
    let positive = |x: f64| x.is_finite() && x > 0.0;
    if !(positive(k) && positive(reduced_mass) && positive(speed) && n >= 1.0 && n.is_finite()) {
        return None;
    }
    let beta = scaled_constant_for(e, n, n - 1.0)?;
    let t = (reduced_mass / k).powf(1.0 / (n + 1.0)) * speed.powf((1.0 - n) / (n + 1.0));
    let per_second = n * (k / reduced_mass) * (speed * t).powf(n - 1.0) * t;
    Some(beta / per_second)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::damped::{
        HERTZ_EXPONENT, kuwabara_kono_restitution, kuwabara_kono_restitution_for, tsuji_alpha,
    };

    /// The fit's α is the existing solver's α (both are roots of the same scaled collision, found
    /// by different brackets), to the bisection's resolution.
    #[test]
    fn tsuji_fit_matches_the_closed_solver() {
        for e in [0.99, 0.93, 0.8, 0.65, 0.3] {
            let fit = tsuji_alpha_fit(e, HERTZ_EXPONENT).unwrap();
            let closed = tsuji_alpha(e);
            assert!(
                (fit / closed - 1.0).abs() < 1e-8,
                "e {e}: {fit} vs {closed}"
            );
        }
        assert_eq!(tsuji_alpha_fit(1.0, 1.5), Some(0.0));
    }

    /// Fit, then forward: the fitted `A` rebounds with `e` at `v` (the scaled collision, through
    /// the existing forward function), for Hertz and another exponent.
    #[test]
    fn kuwabara_kono_fit_then_forward() {
        let (k, m) = (8.0e9, 0.012);
        for (e, v) in [(0.93, 0.73), (0.8, 0.2), (0.65, 3.0), (0.999, 1.0)] {
            let a = kuwabara_kono_damping_time(e, 1.5, k, m, v).unwrap();
            let got = kuwabara_kono_restitution(a, k, m, v);
            assert!((got - e).abs() < 1e-10, "e {e} v {v}: A {a} gives {got}");
            let got = kuwabara_kono_restitution_for(1.5, a, k, m, v);
            assert!((got - e).abs() < 1e-10, "general form: {got}");
        }
        let a = kuwabara_kono_damping_time(0.7, 2.0, 1e7, 0.01, 0.5).unwrap();
        let got = kuwabara_kono_restitution_for(2.0, a, 1e7, 0.01, 0.5);
        assert!((got - 0.7).abs() < 1e-10, "{got}");
    }

    /// For small β, `e = 1 − 1.15344 β + 0.79826 β²` (Schwager & Pöschel 2008, the series of
    /// the viscoelastic Hertz collision): the fitted β at e = 0.999 is that series' root to
    /// the next term's size (≈ 0.3 β^{5/2} ≈ 1e-8 in e).
    #[test]
    fn kuwabara_kono_fit_matches_the_small_damping_series() {
        let e: f64 = 0.999;
        let beta = scaled_constant_for(e, 1.5, 0.5).unwrap();
        // Root of 1 − 1.15344 β + 0.79826 β² = e.
        let (a2, a1, a0) = (0.79826, -1.15344, 1.0 - e);
        let series = (-a1 - (a1 * a1 - 4.0 * a2 * a0).sqrt()) / (2.0 * a2);
        assert!((beta / series - 1.0).abs() < 1e-4, "{beta} vs {series}");
    }

    /// A larger restitution takes a smaller constant; `e` outside (0, 1], no bracket, or a bad
    /// pair give `None`.
    #[test]
    fn fit_refusals() {
        let a = scaled_constant_for(0.9, 1.5, 0.5).unwrap();
        let b = scaled_constant_for(0.8, 1.5, 0.5).unwrap();
        assert!(a < b);
        for e in [0.0, -0.1, 1.0 + 1e-9, f64::NAN] {
            assert_eq!(scaled_constant_for(e, 1.5, 0.5), None, "{e}");
        }
        assert_eq!(scaled_constant_for(1e-9, 1.5, 0.5), None);
        assert_eq!(kuwabara_kono_damping_time(0.9, 1.5, 1e9, 0.01, 0.0), None);
        assert_eq!(
            kuwabara_kono_damping_time(0.9, 1.5, f64::NAN, 0.01, 1.0),
            None
        );
    }
}
