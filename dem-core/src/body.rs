use crate::error::require_positive;
use crate::{DemError, Result};
use serde::{Deserialize, Serialize};

/// An isotropic linear-elastic material.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// Density in kg/m³.
    pub density: f64,
    /// Young's modulus in Pa.
    pub youngs_modulus: f64,
    /// Poisson's ratio, in (−1, 0.5).
    pub poisson_ratio: f64,
}

impl Material {
    /// A validated material: density and modulus finite and > 0, Poisson's ratio in (−1, 0.5).
    pub fn new(density: f64, youngs_modulus: f64, poisson_ratio: f64) -> Result<Self> {
        let m = Material {
            density,
            youngs_modulus,
            poisson_ratio,
        };
        m.validate()?;
        Ok(m)
    }

    /// Checks the invariants of [`Material::new`] (useful after deserialising).
    pub fn validate(&self) -> Result<()> {
        require_positive("material.density", self.density)?;
        require_positive("material.youngs_modulus", self.youngs_modulus)?;
        let nu = self.poisson_ratio;
        if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
            return Err(DemError::invalid(
                "material.poisson_ratio",
                nu,
                "must be in (-1, 0.5)",
            ));
        }
        Ok(())
    }

    /// `(1 − ν²)/E`, the material's share of the combined compliance.
    pub fn compliance(&self) -> f64 {
        (1.0 - self.poisson_ratio * self.poisson_ratio) / self.youngs_modulus
    }

    /// Combined modulus `E*` with `1/E* = (1 − ν₁²)/E₁ + (1 − ν₂²)/E₂`.
    pub fn effective_modulus(&self, other: &Material) -> f64 {
        1.0 / (self.compliance() + other.compliance())
    }
}

/// The shape of a body, as the contact laws see it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Shape {
    /// A sphere (moving in the plane through its centre).
    Sphere,
    /// A cylinder whose axis is perpendicular to the plane.
    Cylinder {
        /// Length along the axis, m.
        height: f64,
    },
    /// A fixed flat wall (radius 0, infinite mass).
    Wall,
}

/// A body: shape, radius, material and mass. Contact laws build their per-pair parameters from two bodies.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Body {
    /// Shape.
    pub shape: Shape,
    /// Radius in m (0 for a wall).
    pub radius: f64,
    /// Material.
    pub material: Material,
    /// Mass in kg (infinite for a wall).
    pub mass: f64,
}

impl Body {
    /// A sphere of the given radius; mass `ρ·4/3·π·R³`.
    pub fn sphere(radius: f64, material: Material) -> Result<Self> {
        require_positive("sphere.radius", radius)?;
        material.validate()?;
        let mass = material.density * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
        Ok(Body {
            shape: Shape::Sphere,
            radius,
            material,
            mass,
        })
    }

    /// A cylinder with its axis perpendicular to the plane; mass `ρ·π·r²·h`.
    pub fn cylinder(radius: f64, height: f64, material: Material) -> Result<Self> {
        require_positive("cylinder.radius", radius)?;
        require_positive("cylinder.height", height)?;
        material.validate()?;
        let mass = material.density * std::f64::consts::PI * radius * radius * height;
        Ok(Body {
            shape: Shape::Cylinder { height },
            radius,
            material,
            mass,
        })
    }

    /// A fixed flat wall of the given material.
    pub fn wall(material: Material) -> Result<Self> {
        material.validate()?;
        Ok(Body {
            shape: Shape::Wall,
            radius: 0.0,
            material,
            mass: f64::INFINITY,
        })
    }

    /// The same body with an explicit mass (e.g. a sensor particle), validated.
    pub fn with_mass(mut self, mass: f64) -> Result<Self> {
        self.mass = require_positive("body.mass", mass)?;
        Ok(self)
    }

    /// Checks radius, mass and material (for bodies built by hand).
    pub fn validate(&self) -> Result<()> {
        self.material.validate()?;
        match self.shape {
            Shape::Wall => Ok(()),
            Shape::Cylinder { height } => {
                require_positive("cylinder.height", height)?;
                require_positive("body.radius", self.radius)?;
                require_positive("body.mass", self.mass).map(|_| ())
            }
            Shape::Sphere => {
                require_positive("body.radius", self.radius)?;
                require_positive("body.mass", self.mass).map(|_| ())
            }
        }
    }
}
