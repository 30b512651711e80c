//! Contact laws: force = dU/dδ (central finite differences), the tension cut-off, the elliptic
//! sphere–cylinder law (flat limit, eccentricity, the reference table of physics.md against an
//! independent AGM computation of the elliptic integrals).
mod common;

use common::{R, agm_k_e, delrin, intruder_radius, proptest_config, ptfe, steel};
use dem_contacts::{
    Hertz, HertzSphereCylinder, HertzSphereSphere, HertzSphereWall, LinearSpring, TensionCutoff,
    k_sphere_cylinder, k_sphere_flat, sphere_cylinder_eccentricity,
};
use dem_core::{Body, Contact, Material};
use proptest::prelude::*;

/// Relative tolerance of the finite-difference checks. With step `h = 1e-5·|δ|` the truncation
/// error of the central difference is ~(h/δ)² = 1e-10 and the rounding error ~ε/(h/δ) = 2e-11.
const FD_TOL: f64 = 1e-7;

/// `F = dU/dδ` and `dF/dδ = stiffness` at `delta` (δ ≠ 0, the step never straddles zero).
fn check_derivatives<C: Contact>(law: &C, p: &C::Params, delta: f64) -> Result<(), TestCaseError> {
    let h = 1e-5 * delta.abs();
    let fd_force = (law.energy(p, delta + h) - law.energy(p, delta - h)) / (2.0 * h);
    let f = law.force(p, delta);
    prop_assert!(
        (fd_force - f).abs() <= FD_TOL * f.abs(),
        "{}: δ = {delta:e}: F = {f:e}, dU/dδ = {fd_force:e}",
        law.name()
    );
    let fd_stiff = (law.force(p, delta + h) - law.force(p, delta - h)) / (2.0 * h);
    let s = law.stiffness(p, delta);
    prop_assert!(
        (fd_stiff - s).abs() <= FD_TOL * s.abs(),
        "{}: δ = {delta:e}: stiffness = {s:e}, dF/dδ = {fd_stiff:e}",
        law.name()
    );
    Ok(())
}

/// The cut-off law: derivatives for δ > 0, exactly zero force, energy and stiffness for δ ≤ 0.
fn check_cutoff<C: Contact>(
    law: &TensionCutoff<C>,
    p: &C::Params,
    delta: f64,
) -> Result<(), TestCaseError> {
    let d = delta.abs();
    check_derivatives(law, p, d)?;
    // The uncut law agrees in compression.
    prop_assert_eq!(law.force(p, d), law.0.force(p, d));
    prop_assert_eq!(law.energy(p, d), law.0.energy(p, d));
    for neg in [-d, 0.0, -0.0] {
        prop_assert_eq!(law.force(p, neg), 0.0);
        prop_assert_eq!(law.energy(p, neg), 0.0);
        prop_assert_eq!(law.stiffness(p, neg), 0.0);
    }
    Ok(())
}

fn material() -> impl Strategy<Value = Material> {
    (500.0..20000.0f64, 7.0..12.5f64, -0.9..0.49f64)
        .prop_map(|(rho, log_e, nu)| Material::new(rho, 10f64.powf(log_e), nu).unwrap())
}

/// An overlap of random sign and magnitude 1e-8 … 1e-3 m.
fn overlap() -> impl Strategy<Value = f64> {
    (-8.0..-3.0f64, any::<bool>())
        .prop_map(|(l, neg)| if neg { -10f64.powf(l) } else { 10f64.powf(l) })
}

fn radius() -> impl Strategy<Value = f64> {
    1e-3..5e-2f64
}

proptest! {
    #![proptest_config(proptest_config(256, "proptest-regressions/contact_laws.txt"))]

    #[test]
    fn sphere_sphere_force_is_energy_derivative(
        r1 in radius(), r2 in radius(), m1 in material(), m2 in material(), delta in overlap()
    ) {
        let (a, b) = (Body::sphere(r1, m1).unwrap(), Body::sphere(r2, m2).unwrap());
        let p = HertzSphereSphere.pair_params(&a, &b).unwrap();
        check_derivatives(&HertzSphereSphere, &p, delta)?;
        check_cutoff(&TensionCutoff(HertzSphereSphere), &p, delta)?;
        // The generic law picks the same constant by shape.
        prop_assert_eq!(Hertz.pair_params(&a, &b).unwrap(), p);
        check_derivatives(&Hertz, &p, delta)?;
        check_cutoff(&TensionCutoff(Hertz), &p, delta)?;
    }

    #[test]
    fn sphere_cylinder_force_is_energy_derivative(
        rs in radius(), rc in radius(), m1 in material(), m2 in material(), delta in overlap()
    ) {
        let a = Body::sphere(rs, m1).unwrap();
        let b = Body::cylinder(rc, 2.0 * rs, m2).unwrap();
        let p = HertzSphereCylinder.pair_params(&a, &b).unwrap();
        // Either order of the pair gives the same constant.
        prop_assert_eq!(HertzSphereCylinder.pair_params(&b, &a).unwrap(), p);
        check_derivatives(&HertzSphereCylinder, &p, delta)?;
        check_cutoff(&TensionCutoff(HertzSphereCylinder), &p, delta)?;
        prop_assert_eq!(Hertz.pair_params(&b, &a).unwrap(), p);
        check_derivatives(&Hertz, &p, delta)?;
        check_cutoff(&TensionCutoff(Hertz), &p, delta)?;
    }

    #[test]
    fn sphere_wall_force_is_energy_derivative(
        rs in radius(), m1 in material(), m2 in material(), delta in overlap()
    ) {
        let a = Body::sphere(rs, m1).unwrap();
        let w = Body::wall(m2).unwrap();
        let p = HertzSphereWall.pair_params(&a, &w).unwrap();
        prop_assert_eq!(HertzSphereWall.pair_params(&w, &a).unwrap(), p);
        check_derivatives(&HertzSphereWall, &p, delta)?;
        check_cutoff(&TensionCutoff(HertzSphereWall), &p, delta)?;
        prop_assert_eq!(Hertz.pair_params(&a, &w).unwrap(), p);
        check_derivatives(&Hertz, &p, delta)?;
        check_cutoff(&TensionCutoff(Hertz), &p, delta)?;
    }

    #[test]
    fn linear_spring_force_is_energy_derivative(log_k in 2.0..10.0f64, delta in overlap()) {
        let law = LinearSpring::new(10f64.powf(log_k)).unwrap();
        let s = Body::sphere(R, steel()).unwrap();
        let p = law.pair_params(&s, &s).unwrap();
        check_derivatives(&law, &p, delta)?;
        check_cutoff(&TensionCutoff(law), &p, delta)?;
        // A bonded spring pulls in tension.
        prop_assert!(law.force(&p, -delta.abs()) < 0.0);
    }
}

#[test]
fn laws_reject_shapes_they_do_not_describe() {
    let s = Body::sphere(R, steel()).unwrap();
    let c = Body::cylinder(R, R, steel()).unwrap();
    let w = Body::wall(steel()).unwrap();
    assert!(HertzSphereSphere.pair_params(&s, &c).is_err());
    assert!(HertzSphereCylinder.pair_params(&s, &s).is_err());
    assert!(HertzSphereCylinder.pair_params(&c, &c).is_err());
    assert!(HertzSphereWall.pair_params(&s, &s).is_err());
    assert!(HertzSphereWall.pair_params(&w, &w).is_err());
    assert!(Hertz.pair_params(&c, &c).is_err());
    assert!(Hertz.pair_params(&w, &w).is_err());
}

/// Independent sphere–cylinder constant: eccentricity by bisection on the curvature-ratio equation
/// with AGM elliptic integrals, then eq. 2. Returns `(e, k)`.
fn independent_k_cs(e_star: f64, rs: f64, rc: f64) -> (f64, f64) {
    let target = 1.0 + rs / rc;
    let ratio = |e: f64| {
        let (k, ee) = agm_k_e(e * e);
        (ee / (1.0 - e * e) - k) / (k - ee)
    };
    let (mut lo, mut hi) = (1e-6_f64, 1.0 - 1e-15);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if ratio(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let e = 0.5 * (lo + hi);
    let (k, ee) = agm_k_e(e * e);
    let kcs = 2.0 / 3.0
        * std::f64::consts::PI
        * e_star
        * (2.0 * rs).sqrt()
        * ((k - ee) / (e * e)).sqrt()
        * k.powf(-1.5);
    (e, kcs)
}

#[test]
fn agm_elliptic_integrals_match_known_values() {
    // K(0) = E(0) = π/2; Legendre's relation at m = 1/2: 2 E K − K² = π/2;
    // K(1/2) = Γ(1/4)² / (4 √π) = 1.8540746773013719 (A&S table 17.1).
    let (k0, e0) = agm_k_e(0.0);
    assert!((k0 - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    assert!((e0 - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    let (k, e) = agm_k_e(0.5);
    assert!((k - 1.854_074_677_301_372).abs() < 1e-14, "K(1/2) = {k}");
    let legendre = 2.0 * e * k - k * k - std::f64::consts::FRAC_PI_2;
    assert!(
        legendre.abs() < 1e-14,
        "Legendre residual {legendre:e}, K = {k}, E = {e}"
    );
    // The library's ellip crate agrees with the AGM (its own K, E are what the law uses).
    for m in [0.1, 0.5, 0.8034, 0.99] {
        let (k, e) = agm_k_e(m);
        assert!((ellip::ellipk(m).unwrap() - k).abs() < 1e-13 * k);
        assert!((ellip::ellipe(m).unwrap() - e).abs() < 1e-13 * e);
    }
}

#[test]
fn nominal_eccentricity() {
    let rc = intruder_radius(R);
    // B/A = 1 + R/r = 2 + √2.
    assert!(((1.0 + R / rc) - (2.0 + std::f64::consts::SQRT_2)).abs() < 1e-14);
    let e = sphere_cylinder_eccentricity(R, rc).unwrap();
    let (e_ind, _) = independent_k_cs(1.0, R, rc);
    println!("nominal eccentricity: library {e:.12}, independent {e_ind:.12}");
    assert!((e - e_ind).abs() < 1e-12, "{e} vs {e_ind}");
    // physics.md prints e = 0.896317 (6 decimals): half a unit in the last place.
    assert!((e - 0.896317).abs() <= 5e-7, "e = {e}");
}

/// Half a unit in the last printed place of a value printed with 7 significant digits.
fn half_ulp_7(v: f64) -> f64 {
    0.5 * 10f64.powf(v.abs().log10().floor() - 6.0)
}

#[test]
fn stiffness_table_of_physics_md() {
    let rc = intruder_radius(R);
    // (name, sphere, cylinder, k_ss, k_cs) from physics.md.
    let table = [
        ("steel-PTFE", steel(), ptfe(), 9.757581e9, 6.242316e7),
        ("delrin-PTFE", delrin(), ptfe(), 1.625327e8, 5.308084e7),
        ("steel-steel", steel(), steel(), 9.757581e9, 1.046900e10),
        ("delrin-steel", delrin(), steel(), 1.625327e8, 3.430514e8),
    ];
    for (name, ms, mc, kss_table, kcs_table) in table {
        let s = Body::sphere(R, ms).unwrap();
        let c = Body::cylinder(rc, 2.0 * R, mc).unwrap();
        let kss = HertzSphereSphere.pair_params(&s, &s).unwrap().k;
        let kcs = HertzSphereCylinder.pair_params(&s, &c).unwrap().k;

        // Independent computations (E* and the formulas written out here, AGM integrals).
        let compliance = |m: &Material| (1.0 - m.poisson_ratio.powi(2)) / m.youngs_modulus;
        let e_ss = 1.0 / (2.0 * compliance(&ms));
        let e_sc = 1.0 / (compliance(&ms) + compliance(&mc));
        let kss_ind = 4.0 / 3.0 * e_ss * (R * R / (2.0 * R)).sqrt();
        let (_, kcs_ind) = independent_k_cs(e_sc, R, rc);
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        println!(
            "{name:13} k_ss = {kss:.9e} (table {kss_table:e}, rel {:.1e}; indep rel {:.1e})  \
             k_cs = {kcs:.9e} (table {kcs_table:e}, rel {:.1e}; indep rel {:.1e})",
            rel(kss, kss_table),
            rel(kss, kss_ind),
            rel(kcs, kcs_table),
            rel(kcs, kcs_ind)
        );
        assert!(rel(kss, kss_ind) < 1e-9, "{name} k_ss {kss} vs {kss_ind}");
        assert!(rel(kcs, kcs_ind) < 1e-9, "{name} k_cs {kcs} vs {kcs_ind}");
        // The table has 7 significant digits: agree to half a unit in the last place.
        assert!(
            (kss - kss_table).abs() <= half_ulp_7(kss_table),
            "{name} k_ss {kss}"
        );
        assert!(
            (kcs - kcs_table).abs() <= half_ulp_7(kcs_table),
            "{name} k_cs {kcs}"
        );
    }
}

#[test]
fn sphere_cylinder_tends_to_sphere_on_flat() {
    // Relative deviation from the flat law against ε = rs/rc = B/A − 1. Analytically it is ε/4 to
    // leading order: the equivalent radius 1/(2√(AB)) = rs/√(1 + ε) puts a factor (1 − ε/4) on
    // √R, and the ellipticity correction of the Hertz constant is O(e⁴) = O(ε²).
    let e_star = steel().effective_modulus(&steel());
    let flat = k_sphere_flat(e_star, R);
    for j in 0..=10 {
        let eps = 10f64.powi(-j);
        let rc = R / eps;
        let k = k_sphere_cylinder(e_star, R, rc).unwrap();
        let dev = (k / flat - 1.0).abs();
        // The public laws give the same constants: a cylinder of that radius, and a wall.
        let s = Body::sphere(R, steel()).unwrap();
        let c = Body::cylinder(rc, 2.0 * R, steel()).unwrap();
        let w = Body::wall(steel()).unwrap();
        assert_eq!(HertzSphereCylinder.pair_params(&s, &c).unwrap().k, k);
        assert_eq!(HertzSphereWall.pair_params(&s, &w).unwrap().k, flat);
        println!(
            "rc/rs = 1e{j}: |k_cs/k_flat - 1| = {dev:.4e}, divided by ε = {:.5}",
            dev / eps
        );
        // K − E comes from its series at small e (no cancellation), so the ε/4 law holds out to
        // the largest rc/rs tried.
        if j >= 2 {
            assert!(
                (dev / eps - 0.25).abs() < 2e-3,
                "rc/rs = 1e{j}: deviation {dev:e}"
            );
        }
    }
    // Far out, the law is the flat one to 1e-8.
    let k = k_sphere_cylinder(e_star, R, R * 1e9).unwrap();
    assert!((k / flat - 1.0).abs() < 1e-8);
}

proptest! {
    #![proptest_config(proptest_config(128, "proptest-regressions/contact_laws.txt"))]

    /// For random (disordered) radii, the library's per-contact `k_cs` and eccentricity match the
    /// independent AGM computation to 1e-9 relative.
    #[test]
    fn sphere_cylinder_k_matches_independent_computation(
        rs in 1e-3..5e-2f64, ratio in 0.02..20.0f64, log_e in 8.0..12.0f64
    ) {
        let rc = rs * ratio;
        let e_star = 10f64.powf(log_e);
        let k = k_sphere_cylinder(e_star, rs, rc).unwrap();
        let e = sphere_cylinder_eccentricity(rs, rc).unwrap();
        let (e_ind, k_ind) = independent_k_cs(e_star, rs, rc);
        prop_assert!(((k - k_ind) / k_ind).abs() < 1e-9, "k {k:e} vs {k_ind:e}");
        prop_assert!((e - e_ind).abs() < 1e-9, "e {e} vs {e_ind}");
        // A curved cylinder is softer than a flat (its equivalent radius is smaller).
        prop_assert!(k < k_sphere_flat(e_star, rs));
    }
}
