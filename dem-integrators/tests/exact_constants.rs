//! Yoshida4's substep weights against their closed form, to the last bit.
//!
//! `w₁ = 1/(2 − 2^{1/3})`, `w₀ = 1 − 2w₁ = −2^{1/3}/(2 − 2^{1/3})`. The order conditions of the
//! symmetric triple jump are `w₀ + 2w₁ = 1` (consistency) and `w₀³ + 2w₁³ = 0` (third order).
use dem_integrators::{YOSHIDA_W0, YOSHIDA_W1};

/// `a³` as 192-bit little-endian limbs (exact for `a < 2^54`).
fn cube(a: u64) -> [u64; 3] {
    let sq = a as u128 * a as u128; // < 2^108
    let lo = (sq as u64) as u128 * a as u128;
    let hi = (sq >> 64) * a as u128 + (lo >> 64);
    [lo as u64, hi as u64, (hi >> 64) as u64]
}

/// `2x` for 192-bit limbs.
fn double(x: [u64; 3]) -> [u64; 3] {
    [
        x[0] << 1,
        (x[1] << 1) | (x[0] >> 63),
        (x[2] << 1) | (x[1] >> 63),
    ]
}

/// Sign of `g(x) = (2x − 1)³ − 2x³` at `x = n / 2^53`, in exact integer arithmetic:
/// `g = ((2n − 2^53)³ − 2n³) / 2^159`. `w₁` is the root of `g` (`(2 − 1/w)³ = 2`), and `g`
/// increases through it.
fn sign_of_g(n: u64) -> std::cmp::Ordering {
    let a = 2 * n - (1u64 << 53);
    let (lhs, rhs) = (cube(a), double(cube(n)));
    lhs.iter().rev().cmp(rhs.iter().rev())
}

/// `YOSHIDA_W1` is the correctly rounded `1/(2 − 2^{1/3})`: the exact root lies within half an
/// ulp of it, on both sides.
#[test]
fn yoshida_w1_is_the_correctly_rounded_closed_form() {
    assert!((1.0..2.0).contains(&YOSHIDA_W1));
    // In [1, 2) an ulp is 2^-52: W1 = m / 2^52, so W1 ± ulp/2 = (2m ± 1) / 2^53.
    let m = (YOSHIDA_W1 * (1u64 << 52) as f64) as u64;
    assert_eq!(m as f64 / (1u64 << 52) as f64, YOSHIDA_W1);
    use std::cmp::Ordering::*;
    assert_eq!(sign_of_g(2 * m - 1), Less, "the root is below W1 − ulp/2");
    assert_eq!(
        sign_of_g(2 * m + 1),
        Greater,
        "the root is above W1 + ulp/2"
    );
    // The f64 evaluation of the closed form agrees to a couple of ulps.
    let closed = 1.0 / (2.0 - 2f64.cbrt());
    assert!(
        (closed - YOSHIDA_W1).abs() <= 2.0 * f64::EPSILON,
        "{closed}"
    );
}

#[test]
fn yoshida_weights_satisfy_the_order_conditions() {
    assert_eq!(YOSHIDA_W0 + 2.0 * YOSHIDA_W1, 1.0);
    let third = YOSHIDA_W0.powi(3) + 2.0 * YOSHIDA_W1.powi(3);
    // Each cube is about 5, so rounding leaves a few 1e-15.
    assert!(third.abs() < 1e-14, "w0³ + 2w1³ = {third:e}");
    let w0 = -(2f64.cbrt()) / (2.0 - 2f64.cbrt());
    assert!(
        (YOSHIDA_W0 - w0).abs() <= 4.0 * f64::EPSILON,
        "{YOSHIDA_W0} vs {w0}"
    );
}
