//! # dem-lattices
//!
//! [`dem_core::Lattice`] plug-ins:
//!
//! * [`CenteredSquare`]: an `nx × ny` square packing of spheres (radius `R`, spacing `2R`) with a
//!   cylindrical intruder of radius `(√2 − 1) R` in every cell (optional: without them it is the
//!   plain square packing), the crystal of Leonard et al. 2012;
//! * [`Chain`]: a straight 1D chain of touching spheres;
//! * [`Hexagonal`]: a triangular (hexagonal close-packed) array of touching discs, coordination 6.
//!
//! All sites of the ideal lattices touch their neighbours exactly (zero initial overlap).
#![warn(missing_docs)]

use dem_core::{BondFamily, GridBlock, GridStructure, Lattice, Site, Vec2};
use serde::{Deserialize, Serialize};

/// Species id of a sphere in [`CenteredSquare`] and [`Chain`].
pub const SPHERE: u32 = 0;
/// Species id of a cylindrical intruder in [`CenteredSquare`].
pub const CYLINDER: u32 = 1;

/// The centered-square crystal: spheres at `((X−1)·2R, (Y−1)·2R)` for `X = 1…nx` (columns, counted
/// from the impacted edge at `x = 0`) and `Y = 1…ny` (rows), and optionally cylinders at the centres
/// of the `(nx−1) × (ny−1)` cells.
///
/// Particle order: sphere `(X, Y)` is `(X−1)·ny + (Y−1)`; cylinder `(i, j)`, `i = 1…nx−1`,
/// `j = 1…ny−1`, is `nx·ny + (i−1)·(ny−1) + (j−1)` (the same order as the LAMMPS peer's atom ids).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CenteredSquare {
    /// Columns of spheres (≥ 1).
    pub nx: usize,
    /// Rows of spheres (≥ 1).
    pub ny: usize,
    /// Sphere radius `R`, m.
    pub sphere_radius: f64,
    /// Whether the cells hold cylindrical intruders.
    pub intruders: bool,
}

impl CenteredSquare {
    /// The crystal with intruders.
    pub fn new(nx: usize, ny: usize, sphere_radius: f64) -> Self {
        CenteredSquare {
            nx,
            ny,
            sphere_radius,
            intruders: true,
        }
    }

    /// Radius of the intruders, `(√2 − 1) R`: they touch their four diagonal spheres.
    pub fn intruder_radius(&self) -> f64 {
        (std::f64::consts::SQRT_2 - 1.0) * self.sphere_radius
    }

    /// Number of spheres.
    pub fn n_spheres(&self) -> usize {
        self.nx * self.ny
    }

    /// Number of cylinders.
    pub fn n_cylinders(&self) -> usize {
        if self.intruders {
            self.nx.saturating_sub(1) * self.ny.saturating_sub(1)
        } else {
            0
        }
    }

    /// Index of sphere `(X, Y)` (1-based), if it exists.
    pub fn sphere_index(&self, x: usize, y: usize) -> Option<usize> {
        (x >= 1 && x <= self.nx && y >= 1 && y <= self.ny).then(|| (x - 1) * self.ny + (y - 1))
    }

    /// Index of the cylinder in cell `(i, j)` (1-based; the cell between columns `i, i+1` and
    /// rows `j, j+1`), if it exists.
    pub fn cylinder_index(&self, i: usize, j: usize) -> Option<usize> {
        (self.intruders && i >= 1 && i < self.nx && j >= 1 && j < self.ny)
            .then(|| self.n_spheres() + (i - 1) * (self.ny - 1) + (j - 1))
    }

    /// Position of sphere `(X, Y)` (1-based).
    pub fn sphere_position(&self, x: usize, y: usize) -> Vec2 {
        let d = 2.0 * self.sphere_radius;
        Vec2::new((x as f64 - 1.0) * d, (y as f64 - 1.0) * d)
    }
}

impl Lattice for CenteredSquare {
    fn species_names(&self) -> Vec<String> {
        vec!["sphere".into(), "cylinder".into()]
    }

    fn sites(&self) -> Vec<Site> {
        let mut sites = Vec::with_capacity(self.n_spheres() + self.n_cylinders());
        for x in 1..=self.nx {
            for y in 1..=self.ny {
                sites.push(Site {
                    position: self.sphere_position(x, y),
                    radius: self.sphere_radius,
                    species: SPHERE,
                });
            }
        }
        if self.intruders {
            let r = self.intruder_radius();
            for i in 1..self.nx {
                for j in 1..self.ny {
                    sites.push(Site {
                        position: self.sphere_position(i, j)
                            + Vec2::new(self.sphere_radius, self.sphere_radius),
                        radius: r,
                        species: CYLINDER,
                    });
                }
            }
        }
        sites
    }

    /// Regular: the spheres are block 0 (`nx` columns of `ny`), the cylinders block 1; the
    /// families are the sphere pairs along a column (`Y`, `Y+1`), along a row (`X`, `X+1`), and each
    /// cylinder with its four corner spheres.
    fn grid(&self) -> Option<GridStructure> {
        let mut blocks = vec![GridBlock {
            base: 0,
            cols: self.nx,
            rows: self.ny,
        }];
        let fam = |from, to, di, dj| BondFamily { from, to, di, dj };
        let mut families = vec![fam(0, 0, 0, 1), fam(0, 0, 1, 0)];
        if self.intruders {
            blocks.push(GridBlock {
                base: self.n_spheres(),
                cols: self.nx.saturating_sub(1),
                rows: self.ny.saturating_sub(1),
            });
            families.extend([
                fam(1, 0, 0, 0),
                fam(1, 0, 1, 0),
                fam(1, 0, 0, 1),
                fam(1, 0, 1, 1),
            ]);
        }
        Some(GridStructure { blocks, families })
    }

    /// Sphere–sphere contacts along rows and columns, then each cylinder with its four corner
    /// spheres. Ordered so that a pass over the list walks memory mostly forward.
    fn contacts(&self) -> Vec<[usize; 2]> {
        let mut c = Vec::new();
        for x in 1..=self.nx {
            for y in 1..=self.ny {
                let s = (x - 1) * self.ny + (y - 1);
                if y < self.ny {
                    c.push([s, s + 1]);
                }
                if x < self.nx {
                    c.push([s, s + self.ny]);
                }
            }
        }
        if self.intruders {
            for i in 1..self.nx {
                for j in 1..self.ny {
                    let cyl = self.cylinder_index(i, j).expect("cell inside lattice");
                    for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                        let s = self.sphere_index(i + dx, j + dy).expect("corner inside");
                        c.push([s, cyl]);
                    }
                }
            }
        }
        c
    }
}

/// A straight chain of `n` touching spheres of radius `radius` along x, starting at the origin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Chain {
    /// Number of spheres.
    pub n: usize,
    /// Radius, m.
    pub radius: f64,
}

impl Lattice for Chain {
    fn species_names(&self) -> Vec<String> {
        vec!["sphere".into()]
    }
    fn sites(&self) -> Vec<Site> {
        (0..self.n)
            .map(|i| Site {
                position: Vec2::new(i as f64 * 2.0 * self.radius, 0.0),
                radius: self.radius,
                species: SPHERE,
            })
            .collect()
    }
    fn contacts(&self) -> Vec<[usize; 2]> {
        (1..self.n).map(|i| [i - 1, i]).collect()
    }
}

/// A triangular (hexagonal close-packed) array of touching discs: `ny` rows of `nx`, odd rows
/// shifted by one radius, row spacing `√3 R`. Interior coordination 6.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Hexagonal {
    /// Sites per row.
    pub nx: usize,
    /// Rows.
    pub ny: usize,
    /// Radius, m.
    pub radius: f64,
}

impl Hexagonal {
    fn index(&self, i: usize, j: usize) -> usize {
        j * self.nx + i
    }
}

impl Lattice for Hexagonal {
    fn species_names(&self) -> Vec<String> {
        vec!["sphere".into()]
    }
    fn sites(&self) -> Vec<Site> {
        let r = self.radius;
        let mut out = Vec::with_capacity(self.nx * self.ny);
        for j in 0..self.ny {
            let shift = if j % 2 == 1 { r } else { 0.0 };
            for i in 0..self.nx {
                out.push(Site {
                    position: Vec2::new(shift + i as f64 * 2.0 * r, j as f64 * 3f64.sqrt() * r),
                    radius: r,
                    species: SPHERE,
                });
            }
        }
        out
    }
    fn contacts(&self) -> Vec<[usize; 2]> {
        let mut c = Vec::new();
        for j in 0..self.ny {
            for i in 0..self.nx {
                let s = self.index(i, j);
                if i + 1 < self.nx {
                    c.push([s, self.index(i + 1, j)]);
                }
                if j + 1 < self.ny {
                    // Upper neighbours: on an even row at i−1 and i, on an odd row at i and i+1.
                    let (lo, hi) = if j % 2 == 0 {
                        (i.checked_sub(1), Some(i))
                    } else {
                        (Some(i), (i + 1 < self.nx).then_some(i + 1))
                    };
                    for k in [lo, hi].into_iter().flatten() {
                        c.push([s, self.index(k, j + 1)]);
                    }
                }
            }
        }
        c
    }
}
