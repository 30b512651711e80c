use crate::kernel::{FloatLaw, Real, hertz_energy, hertz_force, hertz_stiffness};
use crate::stiffness::{k_sphere_cylinder, k_sphere_flat, k_sphere_sphere};
use dem_core::{Body, Contact, DemError, Result, Shape};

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
