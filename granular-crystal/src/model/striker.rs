//! The striker as built: its material, radius and mass, resolved from `[excitation]`.
//!
//! The paper's striker is a copy of a crystal sphere (same material, same radius, so the same
//! mass). A lab's striker need not be: `[excitation]` may give it its own `striker_material`
//! (contact stiffness and, unless a mass is given, density), `striker_radius` (contact geometry
//! and, unless a mass is given, volume) and `striker_mass` (kg; a striker that is not a solid ball
//! of its material, e.g. a hollow or instrumented one). A striker other than the paper's needs its
//! speed stated: the paper's speeds (0.73 m/s steel, 0.92 m/s delrin) are those of its striker.
//!
//! Geometry: the striker touches the two middle edge spheres (at `(0, ±R)`) with zero overlap, so
//! its centre is at `(−√((R + R_s)² − R²), 0)`; for `R_s = R` this is `−√3 R`, computed as such so
//! the paper's crystal keeps its bits. The struck-edge wall of an ensemble's box (its opening's
//! rims at the middle spheres' contact points, `y = ±R`) clears any striker radius: the striker's
//! section in the wall's plane has a half-width `< R` for every `R_s` (it tends to `R` as
//! `R_s → ∞`).
use crate::model::error::{AppError, AppResult, positive};
use crate::model::materials::MaterialTable;
use dem_core::{Body, Material, Vec2};
use serde_json::{Value, json};

/// The striker as built (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Striker {
    /// Contact material (and density, unless `mass_given`).
    pub material: Material,
    /// The material's name as resolved.
    pub material_name: String,
    /// Radius, m.
    pub radius: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Whether the mass was given (`striker_mass`) rather than the material's density × volume.
    pub mass_given: bool,
    /// Whether this is the paper's striker: a copy of a crystal sphere (nothing of
    /// `striker_material`, `striker_radius`, `striker_mass` given, or all equal to the sphere's).
    pub paper: bool,
}

/// The striker fields of `[excitation]` (and of the `crystal` flags), before resolution.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StrikerFields<'a> {
    /// `striker_material`.
    pub material: Option<&'a str>,
    /// `striker_radius`, m.
    pub radius: Option<f64>,
    /// `striker_mass`, kg.
    pub mass: Option<f64>,
}

impl Striker {
    /// The paper's striker: a copy of a crystal sphere of radius `radius` and material `sphere`.
    pub fn copy_of_sphere(radius: f64, sphere: Material, sphere_name: &str) -> AppResult<Self> {
        let body = Body::sphere(radius, sphere).map_err(AppError::Model)?;
        Ok(Striker {
            material: sphere,
            material_name: sphere_name.to_string(),
            radius,
            mass: body.mass,
            mass_given: false,
            paper: true,
        })
    }

    /// Resolves the striker fields against the crystal's sphere (`radius`, `sphere`,
    /// `sphere_name`) and the scene's materials `table`; errors name the `excitation.*` field.
    pub fn resolve(
        f: StrikerFields<'_>,
        table: &MaterialTable,
        radius: f64,
        sphere: Material,
        sphere_name: &str,
    ) -> AppResult<Self> {
        let paper = Self::copy_of_sphere(radius, sphere, sphere_name)?;
        let (material, material_name) = match f.material {
            Some(n) => (
                table.get("excitation.striker_material", n)?,
                table.canonical_name(n),
            ),
            None => (sphere, sphere_name.to_string()),
        };
        let rs = match f.radius {
            Some(v) => positive("excitation.striker_radius", v, "m")?,
            None => radius,
        };
        let solid = Body::sphere(rs, material).map_err(AppError::Model)?.mass;
        let mass = match f.mass {
            Some(m) => positive("excitation.striker_mass", m, "kg")?,
            None => solid,
        };
        let s = Striker {
            material,
            material_name,
            radius: rs,
            mass,
            mass_given: f.mass.is_some(),
            paper: false,
        };
        // Everything equal to the sphere's (e.g. its own name given): the paper's striker.
        let same = s.material == paper.material && s.radius == paper.radius && s.mass == paper.mass;
        Ok(if same { paper } else { s })
    }

    /// The striker's body (its mass as resolved).
    pub fn body(&self) -> AppResult<Body> {
        let mut b = Body::sphere(self.radius, self.material).map_err(AppError::Model)?;
        b.mass = self.mass;
        Ok(b)
    }

    /// Its centre at the moment of impact, touching the two middle edge spheres of radius `r`
    /// (at `(0, ±r)`) with zero overlap.
    pub fn centre(&self, r: f64) -> Vec2 {
        if self.radius == r {
            // The paper's geometry, bit for bit.
            Vec2::new(-3f64.sqrt() * r, 0.0)
        } else {
            let d = r + self.radius;
            Vec2::new(-(d * d - r * r).sqrt(), 0.0)
        }
    }

    /// `summary.json`'s account of the striker as run, at `speed` m/s.
    pub fn json(&self, speed: f64) -> Value {
        json!({
            "kind": "striker",
            "as_built": if self.paper { "the paper's: a copy of a crystal sphere" } else { "its own (from [excitation])" },
            "material": {
                "name": self.material_name,
                "density_kg_m3": self.material.density,
                "youngs_modulus_pa": self.material.youngs_modulus,
                "poisson_ratio": self.material.poisson_ratio,
            },
            "radius_m": self.radius,
            "mass_kg": self.mass,
            "mass_rule": if self.mass_given { "given (excitation.striker_mass)" } else { "density x 4/3 pi r^3" },
            "speed_m_s": speed,
            "momentum_kg_m_s": self.mass * speed,
            "kinetic_energy_j": 0.5 * self.mass * speed * speed,
            "struck": "the two middle spheres of the struck edge, X1Y(ny/2) and X1Y(ny/2+1)",
        })
    }
}
