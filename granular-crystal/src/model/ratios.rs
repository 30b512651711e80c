//! The two numbers that place a sphere–cylinder pair on the regime map (Fig. 3), from the
//! materials and the sphere radius `R`:
//!
//! * the intruder is a cylinder of radius `r = (√2 − 1) R` (it touches its four diagonal
//!   spheres) and height `2R`, so with `V_s = 4/3 π R³` and `V_c = π r² 2R`
//!   `mass_ratio = m_c / m_s = ρ_c V_c / (ρ_s V_s) = 1.5 (√2 − 1)² ρ_c / ρ_s ≈ 0.2574 ρ_c / ρ_s`;
//! * `stiffness_ratio = E_c / E_s` (Young's moduli; the Poisson ratios enter the contacts'
//!   stiffness but not the map's coordinates, as in the paper).
//!
//! Inverting the first: `ρ_c = mass_ratio · ρ_s V_s / V_c`.
use dem_core::Material;
use serde::Serialize;

/// `r / R` of the intruders.
pub const CYLINDER_RADIUS_FACTOR: f64 = std::f64::consts::SQRT_2 - 1.0;

/// Volumes of a sphere of radius `r` and of its intruder (radius `(√2 − 1) r`, height `2r`).
pub fn volumes(r: f64) -> (f64, f64) {
    let rc = CYLINDER_RADIUS_FACTOR * r;
    (
        4.0 / 3.0 * std::f64::consts::PI * r.powi(3),
        std::f64::consts::PI * rc * rc * 2.0 * r,
    )
}

/// A pair's coordinates on the map and the intruder's size.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Ratios {
    /// `m_c / m_s`.
    pub mass_ratio: f64,
    /// `E_c / E_s`.
    pub stiffness_ratio: f64,
    /// Intruder radius `(√2 − 1) R`, m.
    pub cylinder_radius_m: f64,
    /// Intruder height `2R`, m.
    pub cylinder_height_m: f64,
}

impl Ratios {
    /// The ratios of `cylinder` to `sphere` for spheres of radius `radius` (m).
    pub fn of(sphere: &Material, cylinder: &Material, radius: f64) -> Ratios {
        let (vs, vc) = volumes(radius);
        Ratios {
            mass_ratio: cylinder.density * vc / (sphere.density * vs),
            stiffness_ratio: cylinder.youngs_modulus / sphere.youngs_modulus,
            cylinder_radius_m: CYLINDER_RADIUS_FACTOR * radius,
            cylinder_height_m: 2.0 * radius,
        }
    }

    /// The intruder density giving `mass_ratio` with spheres of density `sphere_density`.
    pub fn cylinder_density(mass_ratio: f64, sphere_density: f64, radius: f64) -> f64 {
        let (vs, vc) = volumes(radius);
        mass_ratio * sphere_density * vs / vc
    }
}
