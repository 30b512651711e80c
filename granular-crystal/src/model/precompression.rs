//! Precompressed periodic lattices for `dispersion`: which lattice, of which materials, under
//! which static force, and the squeezed unit cell that force gives.
//!
//! The precompression `F` is the static force of each sphere–sphere contact, N. In a lattice of
//! one sphere species (the centered square, the square packing, the triangular packing) every
//! sphere–sphere contact has the overlap `δ_ss = (F/k_ss)^{2/3}`, so the cell is the touching
//! cell squeezed uniformly to the lattice constant `2R − δ_ss`; the cylinders' overlap then
//! follows from the geometry (`δ_ss/√2` in the centered square). In a chain every contact
//! carries the same force `F` (1D equilibrium), so each contact of the pattern has its own
//! overlap `(F/k_i)^{2/3}` and the cell's length is `Σ (R_i + R_{i+1} − δ_i)`.
use crate::model::error::{AppError, AppResult, num};
use dem_contacts::{Hertz, TensionCutoff};
use dem_core::{Body, Contact, Lattice, Material, UnitCell, Vec2};
use dem_lattices::{CenteredSquare, Hexagonal, PeriodicChain};

/// A periodic lattice and its materials.
#[derive(Debug, Clone, PartialEq)]
pub enum PeriodicSystem {
    /// The centered-square crystal: spheres, and cylinders in the cells unless `None` (then the
    /// square packing).
    CenteredSquare {
        /// Sphere material `(name, material)`.
        sphere: (String, Material),
        /// Cylinder material, `None` without intruders.
        cylinder: Option<(String, Material)>,
    },
    /// The triangular (hexagonal) packing of one material.
    Hexagonal {
        /// Sphere material.
        sphere: (String, Material),
    },
    /// A chain repeating a pattern of sphere materials (one: monatomic; two: diatomic).
    Chain {
        /// The pattern's materials.
        pattern: Vec<(String, Material)>,
    },
}

impl PeriodicSystem {
    /// A short description, e.g. `centered square, steel spheres, ptfe cylinders`.
    pub fn describe(&self) -> String {
        match self {
            PeriodicSystem::CenteredSquare { sphere, cylinder } => match cylinder {
                Some(c) => format!("centered square, {} spheres, {} cylinders", sphere.0, c.0),
                None => format!("square packing of {} spheres (no intruders)", sphere.0),
            },
            PeriodicSystem::Hexagonal { sphere } => {
                format!("hexagonal packing of {} spheres", sphere.0)
            }
            PeriodicSystem::Chain { pattern } => format!(
                "chain of {}",
                pattern
                    .iter()
                    .map(|p| p.0.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }
    }

    /// The name of the standard path through the zone.
    pub fn path_name(&self) -> &'static str {
        match self {
            PeriodicSystem::CenteredSquare { .. } => "Γ–X–M–Γ",
            PeriodicSystem::Hexagonal { .. } => "Γ–K–M–Γ",
            PeriodicSystem::Chain { .. } => "Γ–X ([0, π/a])",
        }
    }
}

/// What `dispersion` computes.
#[derive(Debug, Clone, PartialEq)]
pub struct DispersionSpec {
    /// The lattice.
    pub system: PeriodicSystem,
    /// Sphere radius, m (every sphere; the cylinders are `(√2 − 1) R`, height `2R`).
    pub radius: f64,
    /// Static force of each sphere–sphere contact, N (> 0).
    pub precompression: f64,
    /// Whether the geometric stiffness of the loaded contacts is included.
    pub geometric: bool,
    /// Wave vectors per segment of the path.
    pub per_segment: usize,
    /// An extra wave vector at which to list the frequencies, in units of π/a per axis.
    pub q: Option<(f64, f64)>,
}

/// The squeezed cell with one body per site, its lattice constant (m) and the sphere–sphere
/// overlap (m; per contact of the pattern for a chain).
#[derive(Debug, Clone)]
pub struct SqueezedCell {
    /// The cell at the static state.
    pub cell: UnitCell,
    /// One body per site.
    pub bodies: Vec<Body>,
    /// The length of the first lattice vector, m.
    pub lattice_constant: f64,
    /// The sphere–sphere overlaps (one for a plane lattice, one per contact of a chain's
    /// pattern), m.
    pub sphere_overlaps: Vec<f64>,
}

impl DispersionSpec {
    /// Checks the numbers: a precompression finite and > 0 (an unloaded Hertz lattice has no
    /// linear waves), a radius > 0, 1..=10000 wave vectors per segment, a finite `q`.
    pub fn validate(&self) -> AppResult<()> {
        let f = self.precompression;
        if !(f.is_finite() && f > 0.0) {
            return Err(AppError::invalid(
                "--precompression",
                num(f),
                "a finite number > 0 N (the static force of each sphere-sphere contact; \
                 an unloaded Hertz lattice has no linear waves)",
            ));
        }
        crate::model::error::positive("--radius", self.radius, "m")?;
        if !(1..=10_000).contains(&self.per_segment) {
            return Err(AppError::invalid(
                "--points",
                self.per_segment,
                "an integer in 1..=10000 (wave vectors per segment of the path)",
            ));
        }
        if let Some((x, y)) = self.q
            && !(x.is_finite() && y.is_finite())
        {
            return Err(AppError::invalid(
                "--q",
                format!("{},{}", num(x), num(y)),
                "two finite numbers (units of π/a)",
            ));
        }
        if let PeriodicSystem::Chain { pattern } = &self.system
            && pattern.is_empty()
        {
            return Err(AppError::invalid(
                "--chain",
                "(empty)",
                "one material (monatomic) or a comma-separated pattern, e.g. steel,delrin",
            ));
        }
        Ok(())
    }

    fn sphere(&self, m: Material) -> AppResult<Body> {
        Body::sphere(self.radius, m).map_err(AppError::Run)
    }

    /// The cell squeezed by the precompression, with its bodies.
    pub fn squeezed_cell(&self) -> AppResult<SqueezedCell> {
        self.validate()?;
        let r = self.radius;
        let law = TensionCutoff(Hertz);
        let overlap_at = |a: &Body, b: &Body| -> AppResult<f64> {
            let p = law.pair_params(a, b).map_err(AppError::Run)?;
            Ok((self.precompression / p.k).powf(2.0 / 3.0))
        };
        match &self.system {
            PeriodicSystem::CenteredSquare { sphere, cylinder } => {
                let lat = CenteredSquare {
                    intruders: cylinder.is_some(),
                    ..CenteredSquare::new(1, 1, r)
                };
                let s = self.sphere(sphere.1)?;
                let mut bodies = vec![s];
                if let Some(c) = cylinder {
                    bodies.push(
                        Body::cylinder(lat.intruder_radius(), 2.0 * r, c.1)
                            .map_err(AppError::Run)?,
                    );
                }
                let d = overlap_at(&s, &s)?;
                Ok(uniform(lat.unit_cell(), bodies, r, d))
            }
            PeriodicSystem::Hexagonal { sphere } => {
                let s = self.sphere(sphere.1)?;
                let d = overlap_at(&s, &s)?;
                Ok(uniform(Hexagonal::new(1, 1, r).unit_cell(), vec![s], r, d))
            }
            PeriodicSystem::Chain { pattern } => {
                let bodies: Vec<Body> = (pattern.iter())
                    .map(|p| self.sphere(p.1))
                    .collect::<AppResult<_>>()?;
                let n = bodies.len();
                let overlaps: Vec<f64> = (0..n)
                    .map(|i| overlap_at(&bodies[i], &bodies[(i + 1) % n]))
                    .collect::<AppResult<_>>()?;
                let mut cell = PeriodicChain {
                    cells: 1,
                    radii: vec![r; n],
                }
                .unit_cell()
                .expect("a non-empty pattern has a cell");
                let mut x = 0.0;
                for (site, d) in cell.sites.iter_mut().zip(&overlaps) {
                    site.position = Vec2::new(x, 0.0);
                    x += 2.0 * r - d;
                }
                cell.lattice[0] = Vec2::new(x, 0.0);
                Ok(SqueezedCell {
                    cell,
                    bodies,
                    lattice_constant: x,
                    sphere_overlaps: overlaps,
                })
            }
        }
    }

    /// The extra wave vector in rad/m, checked to lie in the first zone.
    pub fn wave_vector(&self, sq: &SqueezedCell) -> AppResult<Option<Vec2>> {
        let Some((x, y)) = self.q else {
            return Ok(None);
        };
        let unit = std::f64::consts::PI / sq.lattice_constant;
        let q = Vec2::new(x, y) * unit;
        if !sq.cell.in_first_zone(q) {
            let allowed = match self.system {
                PeriodicSystem::Chain { .. } => "qy = 0 and |qx| <= 1 (units of π/a)",
                PeriodicSystem::CenteredSquare { .. } => "|qx| <= 1 and |qy| <= 1 (units of π/a)",
                PeriodicSystem::Hexagonal { .. } => {
                    "a point of the hexagonal first Brillouin zone (|q| <= 4/3 along x, units of π/a)"
                }
            };
            return Err(AppError::invalid(
                "--q",
                format!("{},{}", num(x), num(y)),
                allowed,
            ));
        }
        Ok(Some(q))
    }
}

fn uniform(cell: Option<UnitCell>, bodies: Vec<Body>, r: f64, delta: f64) -> SqueezedCell {
    let cell = cell
        .expect("the built-in plane lattices have cells")
        .scaled((2.0 * r - delta) / (2.0 * r));
    SqueezedCell {
        lattice_constant: cell.lattice[0].norm(),
        cell,
        bodies,
        sphere_overlaps: vec![delta],
    }
}

/// The tolerance of a finite crystal's static equilibrium under walls pushing `force` per row
/// (N): `1e-9 F`, unless the rounding of the positions is larger — `6 K ulp(x)`, with `K` the
/// stiffest contact's tangent stiffness at that load (a sphere against the wall or another
/// sphere) and `x` the farthest coordinate from the origin (the crystal spans `0 .. 2(nx − 1)R`
/// in x, `±(ny − 1)R` in y). Returns the tolerance (N) and whether the rounding set it.
pub fn pressed_tolerance(
    radius: f64,
    sphere: Material,
    wall: Material,
    force: f64,
    nx: usize,
    ny: usize,
) -> AppResult<(f64, bool)> {
    let s = Body::sphere(radius, sphere).map_err(AppError::Model)?;
    let w = Body::wall(wall).map_err(AppError::Model)?;
    let kss = (Hertz.pair_params(&s, &s)).map_err(AppError::Model)?.k;
    let ksw = (dem_contacts::HertzSphereWall.pair_params(&s, &w))
        .map_err(AppError::Model)?
        .k;
    let tangent = |k: f64| 1.5 * k * (force / k).powf(1.0 / 3.0);
    let stiffest = tangent(kss).max(tangent(ksw));
    let reach = (2.0 * (nx.max(1) - 1) as f64 * radius + radius).max(ny as f64 * radius);
    let floor = 6.0 * stiffest * reach * f64::EPSILON;
    let rule = 1e-9 * force;
    Ok(if floor > rule {
        (floor, true)
    } else {
        (rule, false)
    })
}
