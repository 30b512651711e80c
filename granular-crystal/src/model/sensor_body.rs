//! The sensor particles as built, resolved from `[sensors] mass` and `material`.
use crate::model::error::{AppError, AppResult, positive};
use crate::model::materials::MaterialTable;
use dem_core::{Body, Material};
use serde_json::{Value, json};

/// The sensor particles as built (`[sensors] mass`, `material`): every sensor position's sphere
/// gets this body instead of a crystal sphere. Its radius stays the site's (nominal or drawn by
/// the disorder); `material` sets its contact stiffness and, unless `mass` is given, its density.
/// A lab's sensor particle (an accelerometer embedded between two halves of a sphere) is heavier
/// or lighter than a solid one: give its `mass`. Default (neither given): the paper's model, the
/// sensors are crystal spheres.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorBody {
    /// Contact material (and density, unless `mass` is given).
    pub material: Material,
    /// The material's name as resolved.
    pub material_name: String,
    /// Mass, kg (`None`: density × the site's volume).
    pub mass: Option<f64>,
}

impl SensorBody {
    /// Resolves `[sensors] material` and `mass` (`None` for both: the paper's crystal spheres).
    pub fn resolve(
        material: Option<&str>,
        mass: Option<f64>,
        table: &MaterialTable,
        sphere: Material,
        sphere_name: &str,
    ) -> AppResult<Option<Self>> {
        if material.is_none() && mass.is_none() {
            return Ok(None);
        }
        let (material, material_name) = match material {
            Some(n) => (table.get("sensors.material", n)?, table.canonical_name(n)),
            None => (sphere, sphere_name.to_string()),
        };
        let mass = mass
            .map(|m| positive("sensors.mass", m, "kg"))
            .transpose()?;
        Ok(Some(SensorBody {
            material,
            material_name,
            mass,
        }))
    }

    /// The body of a sensor particle on a site of radius `radius`.
    pub fn body(&self, radius: f64) -> AppResult<Body> {
        let mut b = Body::sphere(radius, self.material).map_err(AppError::Model)?;
        if let Some(m) = self.mass {
            b.mass = m;
        }
        Ok(b)
    }

    /// `summary.json`'s account of the sensor particles as run (`None`: the paper's).
    pub fn json(s: Option<&SensorBody>, nominal_radius: f64) -> Value {
        match s {
            None => json!({"as_built": "the paper's: crystal spheres"}),
            Some(s) => {
                let mass = s.body(nominal_radius).map_or(f64::NAN, |b| b.mass);
                json!({
                    "as_built": "their own (from [sensors] mass/material)",
                    "material": {
                        "name": s.material_name,
                        "density_kg_m3": s.material.density,
                        "youngs_modulus_pa": s.material.youngs_modulus,
                        "poisson_ratio": s.material.poisson_ratio,
                    },
                    "mass_kg": mass,
                    "mass_rule": if s.mass.is_some() { "given (sensors.mass)" } else { "density x 4/3 pi r^3 of the site's radius (here at the nominal radius)" },
                    "radius": "the site's (nominal, or drawn by [disorder])",
                })
            }
        }
    }
}
