//! A realization of weak disorder: every particle's radius, drawn from the scene's
//! [`crate::model::disorder`] parameters (the distribution, the tolerances and the random
//! streams are described there).
use crate::model::disorder::Distribution;
use crate::model::error::{AppError, AppResult, num};
use crate::model::scene::Resolved;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, StandardNormal, Uniform};

/// The radii of one realization, indexed like the crystal's particles (spheres column by column,
/// then cylinders; the striker is not included: it stays nominal).
#[derive(Debug, Clone, PartialEq)]
pub struct Realization {
    /// Realization index (the random stream).
    pub index: u64,
    /// Sphere radii, m, `nx · ny` of them.
    pub sphere_radii: Vec<f64>,
    /// Cylinder radii, m, `(nx − 1)(ny − 1)` of them (empty without intruders).
    pub cylinder_radii: Vec<f64>,
}

impl Realization {
    /// The ideal crystal: every radius nominal.
    pub fn nominal(scene: &Resolved) -> Realization {
        let n_cyl = if scene.intruders {
            (scene.nx - 1) * (scene.ny - 1)
        } else {
            0
        };
        Realization {
            index: 0,
            sphere_radii: vec![scene.radius; scene.nx * scene.ny],
            cylinder_radii: vec![intruder_radius(scene.radius); n_cyl],
        }
    }

    /// True when every radius is nominal.
    pub fn is_nominal(&self, scene: &Resolved) -> bool {
        *self
            == Realization {
                index: self.index,
                ..Realization::nominal(scene)
            }
    }
}

/// The intruder radius fixed by the geometry, `(√2 − 1) R` (as `dem_lattices::CenteredSquare`).
pub fn intruder_radius(sphere_radius: f64) -> f64 {
    (std::f64::consts::SQRT_2 - 1.0) * sphere_radius
}

/// The random generator of realization `k`.
pub fn realization_rng(seed: u64, k: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(k);
    rng
}

/// One radius drawn about `nominal` for a diameter tolerance `tol`.
fn draw(rng: &mut ChaCha8Rng, distribution: Distribution, nominal: f64, tol: f64) -> f64 {
    if tol == 0.0 {
        return nominal;
    }
    let diameter_deviation = match distribution {
        Distribution::Normal => {
            let z: f64 = StandardNormal.sample(rng);
            z * tol / 3.0
        }
        Distribution::Uniform => Uniform::new_inclusive(-tol, tol)
            .expect("tol is finite and > 0")
            .sample(rng),
    };
    nominal + 0.5 * diameter_deviation
}

/// The radii of realization `k` of a scene (nominal radii when the scene has no `[disorder]`).
///
/// Fails when a drawn radius would not be positive (a tolerance as large as the particle).
pub fn realize(scene: &Resolved, realization: u64) -> AppResult<Realization> {
    let mut out = Realization::nominal(scene);
    out.index = realization;
    let Some(d) = &scene.disorder else {
        return Ok(out);
    };
    let mut rng = realization_rng(d.seed, realization);
    let ts = d.sphere_tolerance * d.tolerance_scale;
    let tc = d.cylinder_tolerance * d.tolerance_scale;
    for r in out.sphere_radii.iter_mut() {
        *r = draw(&mut rng, d.distribution, *r, ts);
    }
    for r in out.cylinder_radii.iter_mut() {
        *r = draw(&mut rng, d.distribution, *r, tc);
    }
    if let Some(bad) = out
        .sphere_radii
        .iter()
        .chain(&out.cylinder_radii)
        .find(|r| !(r.is_finite() && **r > 0.0))
    {
        return Err(AppError::invalid(
            "disorder.tolerance_scale",
            num(d.tolerance_scale),
            format!("a scale that keeps every radius > 0 (realization {realization} drew {bad} m)"),
        ));
    }
    Ok(out)
}
