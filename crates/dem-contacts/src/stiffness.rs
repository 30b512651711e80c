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

/// The ratio of principal relative curvatures `B/A` as a function of the eccentricity `e` of the
/// contact ellipse (Johnson, *Contact Mechanics*, §4.2):
/// `[E(e)/(1 − e²) − K(e)] / [K(e) − E(e)]`.
fn curvature_ratio(e: f64) -> Result<f64, EllipticError> {
    let (k, ee) = k_and_e(e)?;
    Ok((ee / (1.0 - e * e) - k) / (k - ee))
}

/// Eccentricity of the contact ellipse of a sphere (radius `rs`) on the curved surface of a
/// cylinder (radius `rc`), axes crossed: `A = 1/(2 rs)`, `B = 1/(2 rs) + 1/(2 rc)`, so
/// `B/A = 1 + rs/rc`, and `e` solves `curvature_ratio(e) = B/A`.
///
/// The ratio grows monotonically from 1 (`e → 0`) to ∞ (`e → 1`); bisection on `e` converges
/// to machine precision in at most ~60 halvings and cannot miss the root.
pub fn sphere_cylinder_eccentricity(rs: f64, rc: f64) -> Result<f64, EllipticError> {
    let target = 1.0 + rs / rc;
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    while hi - lo > f64::EPSILON {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if curvature_ratio(mid)? < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// Sphere–cylinder elliptic Hertz constant (eq. 2 of Leonard et al. 2012, curved surface):
/// `(2/3) π E* √(2 rs) · √((K − E)/e²) · K^{−3/2}`, with `K`, `E` of modulus `e`.
/// Tends to [`k_sphere_flat`] as `rc → ∞`.
pub fn k_sphere_cylinder(effective_modulus: f64, rs: f64, rc: f64) -> Result<f64, EllipticError> {
    let e = sphere_cylinder_eccentricity(rs, rc)?;
    if e < 1e-4 {
        // (K − E)/e² → π/4 and K → π/2 as e → 0, where the difference K − E cancels digits;
        // the flat limit is exact to O(e²) there.
        return Ok(k_sphere_flat(effective_modulus, rs));
    }
    let (k, ee) = k_and_e(e)?;
    Ok(2.0 / 3.0
        * std::f64::consts::PI
        * effective_modulus
        * (2.0 * rs).sqrt()
        * ((k - ee) / (e * e)).sqrt()
        * k.powf(-1.5))
}
