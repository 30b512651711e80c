//! Hertz stiffness constants `k` of `F = k δ^{3/2}`.

/// Failure of the elliptic-integral evaluation (argument outside the library's domain).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("elliptic integral failed for parameter m = {m}: {message}")]
pub struct EllipticError {
    /// The parameter `m = e²`.
    pub m: f64,
    /// The library's message.
    pub message: String,
}

/// Complete elliptic integrals `K(e)` and `E(e)` for **modulus** `e`. `ellip` takes the
/// **parameter** `m = e²`: mixing the two up is the classic trap.
fn k_and_e(e: f64) -> Result<(f64, f64), EllipticError> {
    let m = e * e;
    let wrap = |r: Result<f64, _>| {
        r.map_err(|msg: &str| EllipticError {
            m,
            message: msg.to_string(),
        })
    };
    Ok((wrap(ellip::ellipk(m))?, wrap(ellip::ellipe(m))?))
}

/// Sphere–sphere Hertz constant, `(4/3) E* √(R₁R₂/(R₁+R₂))`, N/m^{3/2}.
pub fn k_sphere_sphere(effective_modulus: f64, r1: f64, r2: f64) -> f64 {
    4.0 / 3.0 * effective_modulus * (r1 * r2 / (r1 + r2)).sqrt()
}

/// Sphere on a flat surface, `(4/3) E* √R`, N/m^{3/2}.
pub fn k_sphere_flat(effective_modulus: f64, sphere_radius: f64) -> f64 {
    4.0 / 3.0 * effective_modulus * sphere_radius.sqrt()
}

/// Below this parameter `m = e²` the differences `K − E` and `E/(1 − m) − K` are taken from their
/// Maclaurin series: computed from `K` and `E` they cancel about `log10(1/m)` digits, while the
/// series truncated after `m⁴` is exact to `O(m⁴) < 1e-16` relative here.
const SERIES_BELOW_M: f64 = 1e-4;

/// `(K − E)/m` and `(E/(1 − m) − K)/m` from the series of `K` and `E` in `m`, divided by `π/2`:
/// `K = π/2 (1 + m/4 + 9m²/64 + 25m³/256 + 1225m⁴/16384 + …)`,
/// `E = π/2 (1 − m/4 − 3m²/64 − 5m³/256 − 175m⁴/16384 − …)`.
fn small_m_differences(m: f64) -> (f64, f64) {
    let k_minus_e = 0.5 + m * (3.0 / 16.0 + m * (15.0 / 128.0 + m * (175.0 / 2048.0)));
    let e_over_1m_minus_k = 0.5 + m * (9.0 / 16.0 + m * (75.0 / 128.0 + m * (1225.0 / 2048.0)));
    (k_minus_e, e_over_1m_minus_k)
}

/// The ratio of principal relative curvatures `B/A` as a function of the eccentricity `e` of the
/// contact ellipse (Johnson, *Contact Mechanics*, §4.2):
/// `[E(e)/(1 − e²) − K(e)] / [K(e) − E(e)]`.
fn curvature_ratio(e: f64) -> Result<f64, EllipticError> {
    let m = e * e;
    if m < SERIES_BELOW_M {
        let (den, num) = small_m_differences(m);
        return Ok(num / den);
    }
    let (k, ee) = k_and_e(e)?;
    Ok((ee / (1.0 - m) - k) / (k - ee))
}

/// Eccentricity of the contact ellipse of a sphere (radius `rs`) on the curved surface of a
/// cylinder (radius `rc`), axes crossed: `A = 1/(2 rs)`, `B = 1/(2 rs) + 1/(2 rc)`, so
/// `B/A = 1 + rs/rc`, and `e` solves `curvature_ratio(e) = B/A`.
///
/// The ratio grows monotonically from 1 (`e → 0`) to ∞ (`e → 1`), so the root is bracketed by
/// `(0, 1)`. A few halvings bring the bracket to where the ratio is nearly linear, then the
/// Illinois variant of regula falsi converges superlinearly while never leaving the bracket
/// (2.5–3× faster than bisection to machine precision, same root to 4e-16): this runs once per
/// contact at assembly, and disorder gives every contact its own `e`.
pub fn sphere_cylinder_eccentricity(rs: f64, rc: f64) -> Result<f64, EllipticError> {
    let target = 1.0 + rs / rc;
    // f(e) = ratio(e) − target; at e = 0 the ratio is 0/0 with limit 1.
    let f = |e: f64| -> Result<f64, EllipticError> {
        if e == 0.0 {
            Ok(1.0 - target)
        } else {
            Ok(curvature_ratio(e)? - target)
        }
    };
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    while hi - lo > 1e-2 {
        let mid = 0.5 * (lo + hi);
        if f(mid)? < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let (mut f_lo, mut f_hi) = (f(lo)?, f(hi)?);
    // Which end moved last: -1 low, +1 high (Illinois halves the stale end's value).
    let mut last = 0;
    for _ in 0..100 {
        let mut x = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
        if !(x > lo && x < hi) {
            x = 0.5 * (lo + hi);
        }
        let fx = f(x)?;
        if fx == 0.0 {
            return Ok(x);
        }
        if fx < 0.0 {
            lo = x;
            f_lo = fx;
            if last == -1 {
                f_hi *= 0.5;
            }
            last = -1;
        } else {
            hi = x;
            f_hi = fx;
            if last == 1 {
                f_lo *= 0.5;
            }
            last = 1;
        }
        if hi - lo <= 4.0 * f64::EPSILON * hi {
            break;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// Sphere–cylinder elliptic Hertz constant (eq. 2 of Leonard et al. 2012, curved surface):
/// `(2/3) π E* √(2 rs) · √((K − E)/e²) · K^{−3/2}`, with `K`, `E` of modulus `e`.
/// Tends to [`k_sphere_flat`] as `rc → ∞`.
pub fn k_sphere_cylinder(effective_modulus: f64, rs: f64, rc: f64) -> Result<f64, EllipticError> {
    let e = sphere_cylinder_eccentricity(rs, rc)?;
    let m = e * e;
    let (k, ee) = k_and_e(e)?;
    // (K − E)/e², from the series where the difference would cancel digits.
    let k_minus_e_over_m = if m < SERIES_BELOW_M {
        std::f64::consts::FRAC_PI_2 * small_m_differences(m).0
    } else {
        (k - ee) / m
    };
    Ok(2.0 / 3.0
        * std::f64::consts::PI
        * effective_modulus
        * (2.0 * rs).sqrt()
        * k_minus_e_over_m.sqrt()
        * k.powf(-1.5))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Around the switch the series and the direct differences agree to the digits the direct
    /// form keeps there (it cancels ~4 of them at m = 1e-4), and above it the series' truncation
    /// error, O(m⁴), stays below that too.
    #[test]
    fn series_matches_direct_differences_near_the_switch() {
        for m in [3e-5, 1e-4, 3e-4, 1e-3] {
            let e: f64 = f64::sqrt(m);
            let (k, ee) = k_and_e(e).unwrap();
            let half_pi = std::f64::consts::FRAC_PI_2;
            let (k_minus_e, e1_minus_k) = small_m_differences(m);
            let direct_kme = (k - ee) / m / half_pi;
            let direct_e1k = (ee / (1.0 - m) - k) / m / half_pi;
            let tol = 1e-15 / m + 2.0 * m.powi(4);
            assert!((k_minus_e / direct_kme - 1.0).abs() < tol, "m = {m}");
            assert!((e1_minus_k / direct_e1k - 1.0).abs() < tol, "m = {m}");
        }
    }
}
