//! Unit cells of the periodic lattices ([`dem_core::Lattice::unit_cell`]), and [`PeriodicChain`],
//! a chain repeating a pattern of radii (a diatomic chain, or any period).
use crate::{CYLINDER, CenteredSquare, Chain, Hexagonal, SPHERE};
use dem_core::{CellBond, Lattice, Site, UnitCell, Vec2};
use serde::{Deserialize, Serialize};

fn bond(a: usize, b: usize, shift: [i32; 2]) -> CellBond {
    CellBond { a, b, shift }
}

/// The centered-square cell: a sphere at the origin, lattice vectors `(s, 0)`, `(0, s)` with
/// `s = 2R + gap` ([`CenteredSquare::spacing`]), its two sphere–sphere bonds (`+x`, `+y`) and,
/// with intruders, the cylinder at `(s/2, s/2)` with its four diagonal spheres.
pub(crate) fn centered_square(l: &CenteredSquare) -> UnitCell {
    let r = l.sphere_radius;
    let s = l.spacing();
    let mut sites = vec![Site {
        position: Vec2::zeros(),
        radius: r,
        species: SPHERE,
    }];
    let mut bonds = vec![bond(0, 0, [1, 0]), bond(0, 0, [0, 1])];
    if l.intruders {
        sites.push(Site {
            position: Vec2::new(0.5 * s, 0.5 * s),
            radius: l.intruder_radius(),
            species: CYLINDER,
        });
        bonds.extend([
            bond(1, 0, [0, 0]),
            bond(1, 0, [1, 0]),
            bond(1, 0, [0, 1]),
            bond(1, 0, [1, 1]),
        ]);
    }
    UnitCell {
        lattice: vec![Vec2::new(s, 0.0), Vec2::new(0.0, s)],
        sites,
        bonds,
    }
}

/// The triangular cell: one disc, lattice vectors `(2R, 0)` and `(R, √3 R)` at 60°, its three
/// bonds `a₁`, `a₂`, `a₂ − a₁`.
pub(crate) fn hexagonal(l: &Hexagonal) -> UnitCell {
    let r = l.radius;
    UnitCell {
        lattice: vec![Vec2::new(2.0 * r, 0.0), Vec2::new(r, 3f64.sqrt() * r)],
        sites: vec![Site {
            position: Vec2::zeros(),
            radius: r,
            species: SPHERE,
        }],
        bonds: vec![bond(0, 0, [1, 0]), bond(0, 0, [0, 1]), bond(0, 0, [-1, 1])],
    }
}

/// The chain's cell: one sphere, lattice vector `(2R, 0)`.
pub(crate) fn chain(l: &Chain) -> UnitCell {
    PeriodicChain {
        cells: 1,
        radii: vec![l.radius],
    }
    .unit_cell()
    .expect("a one-sphere pattern has a cell")
}

/// A straight chain along x of `cells` repetitions of the pattern `radii` (touching spheres;
/// species `k` is the pattern's `k`-th sphere): `radii = [R₁, R₂]` is the diatomic chain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PeriodicChain {
    /// Repetitions of the pattern.
    pub cells: usize,
    /// The pattern's radii, m (at least one).
    pub radii: Vec<f64>,
}

impl PeriodicChain {
    /// The pattern's length at contact, `Σ 2R_k`, m.
    pub fn period(&self) -> f64 {
        self.radii.iter().map(|r| 2.0 * r).sum()
    }
}

impl Lattice for PeriodicChain {
    fn species_names(&self) -> Vec<String> {
        (0..self.radii.len())
            .map(|k| format!("sphere {}", k + 1))
            .collect()
    }
    fn sites(&self) -> Vec<Site> {
        let mut out = Vec::with_capacity(self.cells * self.radii.len());
        let mut x = 0.0;
        let mut prev: Option<f64> = None;
        for _ in 0..self.cells {
            for (k, &r) in self.radii.iter().enumerate() {
                if let Some(p) = prev {
                    x += p + r;
                }
                out.push(Site {
                    position: Vec2::new(x, 0.0),
                    radius: r,
                    species: k as u32,
                });
                prev = Some(r);
            }
        }
        out
    }
    fn contacts(&self) -> Vec<[usize; 2]> {
        let n = self.cells * self.radii.len();
        (1..n).map(|i| [i - 1, i]).collect()
    }
    /// The pattern's spheres touching along x, lattice vector `(Σ 2R_k, 0)`; `None` for an
    /// empty pattern.
    fn unit_cell(&self) -> Option<UnitCell> {
        let m = self.radii.len();
        if m == 0 {
            return None;
        }
        let one = PeriodicChain {
            cells: 1,
            radii: self.radii.clone(),
        };
        let mut bonds: Vec<CellBond> = (1..m).map(|k| bond(k - 1, k, [0, 0])).collect();
        bonds.push(bond(m - 1, 0, [1, 0]));
        Some(UnitCell {
            lattice: vec![Vec2::new(self.period(), 0.0)],
            sites: one.sites(),
            bonds,
        })
    }
}
