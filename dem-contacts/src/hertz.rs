use crate::kernel::{FloatLaw, Real, hertz_energy, hertz_force, hertz_stiffness};
use crate::stiffness::{k_sphere_cylinder, k_sphere_flat, k_sphere_sphere};
use dem_core::{Body, Contact, DemError, ImpactScale, Result, Shape};

/// `t_c = HERTZ_CONTACT_TIME · δ_max / v`: the duration of a binary Hertz collision in units of
/// `δ_max / v`, rounded as `granular-crystal` has always used it (the exact value is
/// `(4/5) B(2/5, 1/2) = 2.943 26…`, 1.4e-5 below).
pub const HERTZ_CONTACT_TIME: f64 = 2.9433;

/// The binary collision of a Hertz contact `F = k δ^{3/2}` (`k` in N/m^{3/2}) of reduced mass
/// `reduced_mass` (kg) at approach speed `speed` (m/s):
///
/// * peak overlap `δ_max = (5 μ v² / (4 k))^{2/5}` (all the kinetic energy `½ μ v²` stored as
///   `(2/5) k δ^{5/2}`),
/// * linearised frequency `ω = √(1.5 k δ_max^{1/2} / μ)` (the tangent stiffness at `δ_max`),
/// * contact time `t_c = 2.9433 δ_max / v` ([`HERTZ_CONTACT_TIME`]).
///
/// The same arithmetic, bit for bit, as `granular-crystal`'s `timestep::auto_dt` per contact;
/// every Hertz law's [`Contact::impact_scale`] is this.
///
/// ```
/// use dem_contacts::{hertz_impact, k_sphere_sphere};
/// use dem_core::Material;
///
/// // Two steel spheres of 19.05 mm at 0.73 m/s (docs/physics.md: δ_max ≈ 15.8 µm, t_c ≈ 63.6 µs).
/// let steel = Material::new(8000.0, 193e9, 0.30)?;
/// let r = 9.525e-3;
/// let k = k_sphere_sphere(steel.effective_modulus(&steel), r, r);
/// let m = steel.density * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
/// let c = hertz_impact(k, m / 2.0, 0.73);
/// assert!((c.peak_overlap - 15.8e-6).abs() < 0.05e-6);
/// assert!((c.contact_time - 63.6e-6).abs() < 0.05e-6);
/// assert!((c.omega * c.contact_time - 4.03).abs() < 0.01); // the same for every Hertz contact
/// # Ok::<(), dem_core::DemError>(())
/// ```
pub fn hertz_impact(k: f64, reduced_mass: f64, speed: f64) -> ImpactScale {
    let (mu, v) = (reduced_mass, speed);
    let d = (5.0 * mu * v * v / (4.0 * k)).powf(0.4);
    let k_lin = 1.5 * k * d.sqrt();
    ImpactScale {
        peak_overlap: d,
        omega: (k_lin / mu).sqrt(),
        contact_time: HERTZ_CONTACT_TIME * d / v,
    }
}

/// Per-contact constant of every Hertz law: `F = k δ^{3/2}`. `T = f64` as built at assembly,
/// `f32` for the displacement-form force path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzParams<T = f64> {
    /// Stiffness constant, N/m^{3/2}.
    pub k: T,
}

fn checked(law: &'static str, k: f64) -> Result<HertzParams> {
    if k.is_finite() && k > 0.0 {
        Ok(HertzParams { k })
    } else {
        Err(DemError::invalid(
            format!("{law} stiffness k"),
            k,
            "must be finite and > 0",
        ))
    }
}

/// The Hertz kernel of every Hertz law: the [`Contact`] methods (f64) and [`FloatLaw`] (any
/// [`Real`]) both call the generic functions of [`crate::kernel`].
macro_rules! hertz_kernel {
    () => {
        type Params = HertzParams;
        #[inline(always)]
        fn force(&self, p: &HertzParams, overlap: f64) -> f64 {
            hertz_force(p.k, overlap)
        }
        #[inline(always)]
        fn energy(&self, p: &HertzParams, overlap: f64) -> f64 {
            hertz_energy(p.k, overlap)
        }
        #[inline(always)]
        fn stiffness(&self, p: &HertzParams, overlap: f64) -> f64 {
            hertz_stiffness(p.k, overlap)
        }
        /// [`hertz_impact`] with the contact's `k`.
        fn impact_scale(
            &self,
            p: &HertzParams,
            reduced_mass: f64,
            speed: f64,
        ) -> Option<ImpactScale> {
            Some(hertz_impact(p.k, reduced_mass, speed))
        }
    };
}

macro_rules! hertz_float_law {
    ($($law:ty),*) => {$(
        impl<T: Real> FloatLaw<T> for $law {
            type FloatParams = HertzParams<T>;
            #[inline(always)]
            fn float_params(&self, p: &HertzParams) -> HertzParams<T> {
                HertzParams { k: T::of(p.k) }
            }
            #[inline(always)]
            fn float_force(&self, p: &HertzParams<T>, overlap: T) -> T {
                hertz_force(p.k, overlap)
            }
            #[inline(always)]
            fn float_energy(&self, p: &HertzParams<T>, overlap: T) -> T {
                hertz_energy(p.k, overlap)
            }
            #[inline(always)]
            fn float_stiffness(&self, p: &HertzParams<T>, overlap: T) -> T {
                hertz_stiffness(p.k, overlap)
            }
        }
    )*};
}

hertz_float_law!(
    HertzSphereSphere,
    HertzSphereCylinder,
    HertzSphereWall,
    Hertz
);

/// Hertz contact of two spheres (eq. 1 of Leonard et al. 2012).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct HertzSphereSphere;

impl HertzSphereSphere {
    fn k(a: &Body, b: &Body) -> Result<HertzParams> {
        match (a.shape, b.shape) {
            (Shape::Sphere, Shape::Sphere) => checked(
                "sphere-sphere",
                k_sphere_sphere(
                    a.material.effective_modulus(&b.material),
                    a.radius,
                    b.radius,
                ),
            ),
            _ => Err(DemError::IncompatibleShapes {
                law: "hertz sphere-sphere",
                a: a.shape,
                b: b.shape,
            }),
        }
    }
}

impl Contact for HertzSphereSphere {
    hertz_kernel!();
    fn name(&self) -> &'static str {
        "hertz sphere-sphere"
    }
    fn pair_params(&self, a: &Body, b: &Body) -> Result<HertzParams> {
        Self::k(a, b)
    }
}

/// Elliptic Hertz contact of a sphere on the curved surface of a cylinder whose axis is
/// perpendicular to the plane (eq. 2 of Leonard et al. 2012). The eccentricity is solved per
/// contact from the two radii, so disordered radii give each contact its own `k`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct HertzSphereCylinder;

impl HertzSphereCylinder {
    fn k(a: &Body, b: &Body) -> Result<HertzParams> {
        let (s, c) = match (a.shape, b.shape) {
            (Shape::Sphere, Shape::Cylinder { .. }) => (a, b),
            (Shape::Cylinder { .. }, Shape::Sphere) => (b, a),
            _ => {
                return Err(DemError::IncompatibleShapes {
                    law: "hertz sphere-cylinder",
                    a: a.shape,
                    b: b.shape,
                });
            }
        };
        let e_star = s.material.effective_modulus(&c.material);
        let k = k_sphere_cylinder(e_star, s.radius, c.radius).map_err(|e| {
            DemError::invalid("sphere-cylinder eccentricity parameter m", e.m, "in [0, 1)")
        })?;
        checked("sphere-cylinder", k)
    }
}

impl Contact for HertzSphereCylinder {
    hertz_kernel!();
    fn name(&self) -> &'static str {
        "hertz sphere-cylinder"
    }
    fn pair_params(&self, a: &Body, b: &Body) -> Result<HertzParams> {
        Self::k(a, b)
    }
}

/// Hertz contact of a sphere (or the curved side of a cylinder, treated as a sphere of its radius)
/// on a flat wall: `k = (4/3) E* √R`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct HertzSphereWall;

impl HertzSphereWall {
    fn k(a: &Body, b: &Body) -> Result<HertzParams> {
        let (p, w) = match (a.shape, b.shape) {
            (Shape::Wall, Shape::Wall) => {
                return Err(DemError::IncompatibleShapes {
                    law: "hertz sphere-wall",
                    a: a.shape,
                    b: b.shape,
                });
            }
            (_, Shape::Wall) => (a, b),
            (Shape::Wall, _) => (b, a),
            _ => {
                return Err(DemError::IncompatibleShapes {
                    law: "hertz sphere-wall",
                    a: a.shape,
                    b: b.shape,
                });
            }
        };
        checked(
            "sphere-wall",
            k_sphere_flat(p.material.effective_modulus(&w.material), p.radius),
        )
    }
}

impl Contact for HertzSphereWall {
    hertz_kernel!();
    fn name(&self) -> &'static str {
        "hertz sphere-wall"
    }
    fn pair_params(&self, a: &Body, b: &Body) -> Result<HertzParams> {
        Self::k(a, b)
    }
}

/// Any Hertz contact: sphere–sphere, sphere–cylinder or body–wall, chosen by the shapes when the
/// pair is assembled. One list (one pass over the particles) then serves a whole crystal.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Hertz;

impl Contact for Hertz {
    hertz_kernel!();
    fn name(&self) -> &'static str {
        "hertz"
    }
    fn pair_params(&self, a: &Body, b: &Body) -> Result<HertzParams> {
        match (a.shape, b.shape) {
            (Shape::Sphere, Shape::Sphere) => HertzSphereSphere::k(a, b),
            (Shape::Sphere, Shape::Cylinder { .. }) | (Shape::Cylinder { .. }, Shape::Sphere) => {
                HertzSphereCylinder::k(a, b)
            }
            (Shape::Wall, _) | (_, Shape::Wall) => HertzSphereWall::k(a, b),
            _ => Err(DemError::IncompatibleShapes {
                law: "hertz",
                a: a.shape,
                b: b.shape,
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::TensionCutoff;
    use dem_core::Material;

    /// The stiffness check every law's parameters pass: finite and > 0, zero, infinity,
    /// negative and NaN refused with the law's field named.
    #[test]
    fn stiffness_must_be_finite_and_positive() {
        assert_eq!(checked("law", 2.5).unwrap().k, 2.5);
        assert!(checked("law", f64::MIN_POSITIVE).is_ok());
        for k in [0.0, -1.0, f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            let e = checked("law", k).unwrap_err().to_string();
            assert!(e.contains("law stiffness k"), "k = {k}: {e}");
        }
    }

    /// Each law refuses the shapes it does not describe, naming itself as it names itself
    /// elsewhere (summaries, messages).
    #[test]
    fn laws_refuse_shapes_they_do_not_describe() {
        let steel = Material::new(8000.0, 193e9, 0.30).unwrap();
        let sphere = Body::sphere(0.01, steel).unwrap();
        let cylinder = Body::cylinder(0.004, 0.02, steel).unwrap();
        let wall = Body::wall(steel).unwrap();
        fn refused<C: Contact>(law: C, a: &Body, b: &Body) {
            match law.pair_params(a, b) {
                Err(DemError::IncompatibleShapes { law: named, .. }) => {
                    assert_eq!(named, law.name(), "{:?} {:?}", a.shape, b.shape)
                }
                other => panic!("{} on {:?}, {:?}: {other:?}", law.name(), a.shape, b.shape),
            }
        }
        refused(HertzSphereSphere, &sphere, &cylinder);
        refused(HertzSphereCylinder, &sphere, &sphere);
        refused(HertzSphereWall, &wall, &wall);
        refused(HertzSphereWall, &sphere, &sphere);
        refused(Hertz, &cylinder, &cylinder);
        assert!(HertzSphereWall.pair_params(&sphere, &wall).is_ok());
        assert!(HertzSphereWall.pair_params(&wall, &cylinder).is_ok());
    }

    /// `∫₀¹ dx / √(1 − x^{5/2})`: half the Hertz contact time in units of `δ_max / v`. With
    /// `x = 1 − s²` the integrand `2s / √(1 − (1 − s²)^{5/2})` is smooth on `[0, 1]` (it tends to
    /// `2/√(5/2)` at `s = 0`), so composite Simpson converges fast.
    fn half_contact_time_integral() -> f64 {
        let f = |s: f64| {
            if s == 0.0 {
                2.0 / 2.5f64.sqrt()
            } else {
                2.0 * s / (1.0 - (1.0 - s * s).powf(2.5)).sqrt()
            }
        };
        let n = 20_000;
        let h = 1.0 / n as f64;
        let mut sum = f(0.0) + f(1.0);
        for i in 1..n {
            sum += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        sum * h / 3.0
    }

    /// The closed form against an independent computation of the same binary collision: the
    /// peak overlap by bisection on the energy balance `½ μ v² = U(δ)` with the law's own
    /// energy, the frequency from the law's tangent stiffness there, and the contact time as
    /// `2 δ_max/v ∫₀¹ dx / √(1 − x^{5/2})` by quadrature (the analytic value of the integral is
    /// `(2/5) B(2/5, 1/2) = 1.471 63…`). Tolerances: 1e-12 relative on `δ_max` and `ω` (rounding
    /// of the bisection), 5e-5 on `t_c` (the rounded factor 2.9433 is 1.4e-5 above the exact
    /// 2.943 26…). Steel spheres at 0.73 m/s, a steel sphere on a PTFE wall at 3 m/s, and a
    /// light delrin pair at 0.05 m/s.
    #[test]
    fn hertz_impact_matches_an_independent_binary_collision() {
        let integral = half_contact_time_integral();
        assert!((integral - 1.471_63).abs() < 1e-5, "integral {integral}");
        let steel = Material::new(8000.0, 193e9, 0.30).unwrap();
        let delrin = Material::new(1400.0, 3.1e9, 0.35).unwrap();
        let ptfe = Material::new(2200.0, 0.5e9, 0.46).unwrap();
        let r = 9.525e-3;
        let law = TensionCutoff(Hertz);
        let cases = [
            (Body::sphere(r, steel), Body::sphere(r, steel), 0.73),
            (Body::sphere(r, steel), Body::wall(ptfe), 3.0),
            (Body::sphere(r, delrin), Body::sphere(0.5 * r, delrin), 0.05),
        ];
        for (a, b, v) in cases {
            let (a, b) = (a.unwrap(), b.unwrap());
            let p = law.pair_params(&a, &b).unwrap();
            let mu = dem_core::reduced_mass(a.mass, b.mass);
            let got = law.impact_scale(&p, mu, v).unwrap();
            let kinetic = 0.5 * mu * v * v;
            let (mut lo, mut hi) = (0.0f64, 1e-2);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if law.energy(&p, mid) < kinetic {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let d = 0.5 * (lo + hi);
            let omega = (law.stiffness(&p, d) / mu).sqrt();
            let tc = 2.0 * d / v * integral;
            let rel = |x: f64, y: f64| ((x - y) / y).abs();
            assert!(rel(got.peak_overlap, d) < 1e-12, "{got:?} vs δ {d}");
            assert!(rel(got.omega, omega) < 1e-12, "{got:?} vs ω {omega}");
            assert!(rel(got.contact_time, tc) < 5e-5, "{got:?} vs t_c {tc}");
        }
    }
}
