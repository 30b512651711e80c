//! # dem-lattices
//!
//! [`dem_core::Lattice`] plug-ins:
//!
//! * [`CenteredSquare`]: an `nx × ny` square packing of spheres (radius `R`, spacing `2R`) with a
//!   cylindrical intruder of radius `(√2 − 1) R` in every cell (optional: without them it is the
//!   plain square packing), the crystal of Leonard et al. 2012;
//! * [`Chain`]: a straight 1D chain of touching spheres;
//! * [`Hexagonal`]: the triangular packing of touching discs (the close packing of equal discs in
//!   the plane; each disc has six neighbours on a hexagon), coordination 6.
//!
//! * [`PeriodicChain`]: a chain repeating a pattern of radii (the diatomic chain).
//!
//! Each of them gives its unit cell ([`dem_core::Lattice::unit_cell`]) for band structures.
//!
//! All sites of the ideal lattices touch their neighbours exactly (zero initial overlap), unless
//! a gap is asked for ([`CenteredSquare::with_gap`]).
//!
//! **Rows and columns.** Every lattice here has `row(j)` and `column(i)`, 0-based on all of them
//! (`row(0)` the bottom row, `column(0)` the left edge), listing the lattice's particle indices
//! along the row from left to right or up the column, whatever the lattice's own site order or
//! labels ([`CenteredSquare`]'s labels count from 1, as the paper's do).
//!
//! The lattices are planar, as the whole framework is (see [`dem_core::Lattice`]).
#![warn(missing_docs)]

use dem_core::{BondFamily, GridBlock, GridStructure, Lattice, Site, UnitCell, Vec2};

mod cells;
pub use cells::PeriodicChain;
use serde::{Deserialize, Serialize};

/// Species id of a sphere in [`CenteredSquare`] and [`Chain`].
pub const SPHERE: u32 = 0;
/// Species id of a cylindrical intruder in [`CenteredSquare`].
pub const CYLINDER: u32 = 1;

/// The centered-square crystal: spheres at `((X−1)·d, (Y−1)·d)`, `d = 2R + gap` (touching when
/// `gap = 0`), for `X = 1…nx` (columns, counted from the impacted edge at `x = 0`) and `Y = 1…ny`
/// (rows), and optionally cylinders at the centres of the `(nx−1) × (ny−1)` cells. Without
/// intruders it is the plain square packing ([`CenteredSquare::square`]).
///
/// **Two index conventions, kept apart.** The *site labels* `(X, Y)` of
/// [`CenteredSquare::sphere_index`] and `(i, j)` of [`CenteredSquare::cylinder_index`] count from
/// 1, as the paper and the LAMMPS peer do. The *row and column helpers*
/// ([`CenteredSquare::row`], [`CenteredSquare::column`]) count from 0, as on every lattice of this
/// crate ([`Hexagonal::row`], [`Chain::row`]): `row(0)` is the bottom row (`Y = 1`), and its `k`-th
/// entry is the sphere `k` places from the left edge. Use the helpers and no index arithmetic is
/// needed.
///
/// Particle order: sphere `(X, Y)` is `(X−1)·ny + (Y−1)`; cylinder `(i, j)`, `i = 1…nx−1`,
/// `j = 1…ny−1`, is `nx·ny + (i−1)·(ny−1) + (j−1)` (the same order as the LAMMPS peer's atom ids).
///
/// ```
/// use dem_core::Lattice;
/// use dem_lattices::CenteredSquare;
///
/// // A plain 30 × 30 square packing of touching spheres, no intruders.
/// let sq = CenteredSquare::square(30, 30, 9.525e-3);
/// assert_eq!(sq.sites().len(), 900);
/// // The middle row, left to right: its first sphere is on the left edge (x = 0).
/// let row = sq.row(15).expect("inside");
/// assert_eq!(row.len(), 30);
/// assert_eq!(Some(row[0]), sq.sphere_index(1, 16)); // the labels count from 1
/// assert_eq!(sq.sites()[row[5]].position.x, 5.0 * 2.0 * 9.525e-3);
/// // The same with 0.1 mm gaps between neighbours.
/// let gapped = CenteredSquare::square(30, 30, 9.525e-3).with_gap(1e-4);
/// assert_eq!(gapped.spacing(), 2.0 * 9.525e-3 + 1e-4);
/// ```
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
    /// Gap between neighbouring spheres along rows and columns, m (0: touching; the intruders
    /// then touch their corner spheres too). Centres are `2R + gap` apart.
    #[serde(default)]
    pub gap: f64,
}

impl CenteredSquare {
    /// The crystal with intruders, touching (`gap = 0`).
    pub fn new(nx: usize, ny: usize, sphere_radius: f64) -> Self {
        CenteredSquare {
            nx,
            ny,
            sphere_radius,
            intruders: true,
            gap: 0.0,
        }
    }

    /// The plain square packing: `nx` columns of `ny` touching spheres, no intruders.
    pub fn square(nx: usize, ny: usize, sphere_radius: f64) -> Self {
        CenteredSquare {
            intruders: false,
            ..Self::new(nx, ny, sphere_radius)
        }
    }

    /// The same lattice with `gap` (m) between neighbouring spheres: centres `2R + gap` apart,
    /// the intruders (if any) at the cells' centres with their radius unchanged, so that a gap
    /// leaves them loose too. The contacts are the same pairs (they close under compression).
    pub fn with_gap(self, gap: f64) -> Self {
        CenteredSquare { gap, ..self }
    }

    /// Distance between neighbouring sphere centres along a row or a column, `2R + gap`, m.
    pub fn spacing(&self) -> f64 {
        2.0 * self.sphere_radius + self.gap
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
        let d = self.spacing();
        Vec2::new((x as f64 - 1.0) * d, (y as f64 - 1.0) * d)
    }

    /// The spheres of row `j` (**0-based**: `j = 0` is the bottom row, label `Y = j + 1`), from
    /// the left edge (`x = 0`) to the right: entry `k` is the sphere `k` places from the left
    /// edge. `None` when `j ≥ ny`. Indices are the lattice's (add the offset
    /// [`dem_core::SystemBuilder::add_lattice`] returned).
    pub fn row(&self, j: usize) -> Option<Vec<usize>> {
        (j < self.ny).then(|| (0..self.nx).map(|i| i * self.ny + j).collect())
    }

    /// The spheres of column `i` (**0-based**: `i = 0` is the left, impacted edge, label
    /// `X = i + 1`), from the bottom up. `None` when `i ≥ nx`.
    pub fn column(&self, i: usize) -> Option<Vec<usize>> {
        (i < self.nx).then(|| (0..self.ny).map(|j| i * self.ny + j).collect())
    }
}

impl Lattice for CenteredSquare {
    /// The periodic lattice's cell (`cells.rs`).
    fn unit_cell(&self) -> Option<UnitCell> {
        Some(cells::centered_square(self))
    }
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
                        // The cell's centre (for gap = 0 exactly `+ (R, R)`).
                        position: self.sphere_position(i, j)
                            + Vec2::new(0.5 * self.spacing(), 0.5 * self.spacing()),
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
///
/// Site `i` (0-based, from the left end at `x = 0`) is particle `i`, at `(2R·i, 0)`. As a lattice
/// it is one row of `n` columns: [`Chain::row`]`(0)` is the whole chain, [`Chain::column`]`(i)`
/// sphere `i` alone, the same 0-based convention as [`CenteredSquare::row`] and
/// [`Hexagonal::row`].
///
/// ```
/// use dem_lattices::Chain;
///
/// let chain = Chain { n: 5, radius: 0.01 };
/// assert_eq!(chain.row(0), Some(vec![0, 1, 2, 3, 4]));
/// assert_eq!(chain.column(3), Some(vec![3]));
/// assert_eq!(chain.row(1), None);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Chain {
    /// Number of spheres.
    pub n: usize,
    /// Radius, m.
    pub radius: f64,
}

impl Chain {
    /// Row `j` (0-based): the whole chain, left to right, for `j = 0`; `None` otherwise.
    pub fn row(&self, j: usize) -> Option<Vec<usize>> {
        (j == 0).then(|| (0..self.n).collect())
    }

    /// Column `i` (0-based): sphere `i` alone, `None` when `i ≥ n`.
    pub fn column(&self, i: usize) -> Option<Vec<usize>> {
        (i < self.n).then(|| vec![i])
    }
}

impl Lattice for Chain {
    /// The periodic lattice's cell (`cells.rs`).
    fn unit_cell(&self) -> Option<UnitCell> {
        Some(cells::chain(self))
    }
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

/// The triangular packing of touching discs (spheres in the plane): `ny` rows of `nx`, odd rows
/// shifted by one radius, row spacing `√3 R`; each interior disc touches six neighbours on a
/// hexagon (the plane's close packing, hence the name; not the 3D "hexagonal close-packed" stacking).
///
/// **Sites.** Site `(i, j)`, `i = 0…nx−1` along row `j = 0…ny−1` (both 0-based), is particle
/// `j·nx + i` (row by row, [`Hexagonal::site_index`]), at
/// `(2R·i + (R if j is odd), √3 R·j)` ([`Hexagonal::site_position`]): rows run along `x`, row 0
/// lies on `y = 0`, site `(0, 0)` is at the origin. Species [`SPHERE`], radius `R`.
///
/// **Edges.** The left edge is `i = 0` (at `x = 0` on even rows, `x = R` on odd rows), the right
/// edge `i = nx−1`; the bottom row is `j = 0`, the top row `j = ny−1`. A row is a straight line of
/// touching discs, so a disc kicked along `+x` at `i = 0` sends its pulse straight along its row
/// (and, through the oblique contacts, into the rows around it).
///
/// **Contacts** ([`Lattice::contacts`]): `(i, j)–(i+1, j)` along each row, and each site with its
/// neighbours in the row above: `(i−1, j+1)` and `(i, j+1)` from an even row, `(i, j+1)` and
/// `(i+1, j+1)` from an odd row (where they exist). Interior sites have 6 contacts, edge sites 2–4.
///
/// ```
/// use dem_core::Lattice;
/// use dem_lattices::Hexagonal;
///
/// let hex = Hexagonal::new(4, 3, 0.01);
/// assert_eq!(hex.site_index(1, 2), Some(9));
/// assert_eq!(hex.sites()[9].position, hex.site_position(1, 2));
/// // Regular: the column-by-column GridContacts evaluate it (SystemBuilder::add_lattice_contacts).
/// assert!(hex.grid().is_some());
/// ```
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
    /// `ny` rows of `nx` discs of radius `radius` (m).
    pub fn new(nx: usize, ny: usize, radius: f64) -> Self {
        Hexagonal { nx, ny, radius }
    }

    /// Number of sites, `nx·ny`.
    pub fn n_sites(&self) -> usize {
        self.nx * self.ny
    }

    /// Index of site `(i, j)` (0-based: `i` along row `j`), `j·nx + i`, if it exists.
    pub fn site_index(&self, i: usize, j: usize) -> Option<usize> {
        (i < self.nx && j < self.ny).then(|| self.index(i, j))
    }

    /// Position of site `(i, j)` (0-based), `(2R·i + (R if j is odd), √3 R·j)`, m; the same bits
    /// as [`Lattice::sites`] gives it.
    pub fn site_position(&self, i: usize, j: usize) -> Vec2 {
        let r = self.radius;
        let shift = if j % 2 == 1 { r } else { 0.0 };
        Vec2::new(shift + i as f64 * 2.0 * r, j as f64 * 3f64.sqrt() * r)
    }

    /// The sites of row `j` (0-based, from the bottom row at `y = 0`), left to right: entry `k`
    /// is site `(k, j)`, `k` places from the left edge. `None` when `j ≥ ny`. The same convention
    /// as [`CenteredSquare::row`].
    ///
    /// ```
    /// use dem_lattices::Hexagonal;
    ///
    /// let hex = Hexagonal::new(4, 3, 0.01);
    /// assert_eq!(hex.row(2), Some(vec![8, 9, 10, 11]));
    /// assert_eq!(hex.column(1), Some(vec![1, 5, 9])); // a zigzag: odd rows are shifted by R
    /// ```
    pub fn row(&self, j: usize) -> Option<Vec<usize>> {
        (j < self.ny).then(|| (0..self.nx).map(|i| self.index(i, j)).collect())
    }

    /// The sites `(i, j)` of column `i` (0-based), from the bottom up: a zigzag, since odd rows
    /// are shifted right by `R`. `None` when `i ≥ nx`.
    pub fn column(&self, i: usize) -> Option<Vec<usize>> {
        (i < self.nx).then(|| (0..self.ny).map(|j| self.index(i, j)).collect())
    }

    fn index(&self, i: usize, j: usize) -> usize {
        j * self.nx + i
    }
}

impl Lattice for Hexagonal {
    /// The periodic lattice's cell (`cells.rs`).
    fn unit_cell(&self) -> Option<UnitCell> {
        Some(cells::hexagonal(self))
    }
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

    /// Regular: one block per row (block `j` is row `j`, one column of `nx` particles, so that
    /// [`GridBlock`]'s column-by-column numbering is the row-by-row order of the sites), and per
    /// row the families along the row, `(i, j)–(i+1, j)`, then to the row above: offsets −1 and 0
    /// in `i` from an even row, 0 and +1 from an odd row.
    ///
    /// Why not fewer, larger blocks: the neighbours above a site sit at offsets that alternate
    /// with the row's parity, and a bond family has one offset for all its bonds, so even and odd
    /// rows would have to be separate blocks; but a block is a contiguous run of particles and
    /// the sites are numbered row by row (kept, so that existing indices stay valid), so even rows
    /// cannot form one block. With one column per block, [`dem_core::GridContacts`] evaluates
    /// each family's row as one contiguous, vectorised run, but stays on one thread (its threads
    /// split a block's columns).
    fn grid(&self) -> Option<GridStructure> {
        let blocks = (0..self.ny)
            .map(|j| GridBlock {
                base: j * self.nx,
                cols: 1,
                rows: self.nx,
            })
            .collect();
        let fam = |from, to, dj| BondFamily {
            from,
            to,
            di: 0,
            dj,
        };
        let mut families = Vec::with_capacity(3 * self.ny);
        for j in 0..self.ny {
            families.push(fam(j, j, 1));
            if j + 1 < self.ny {
                let up = if j % 2 == 0 { [-1, 0] } else { [0, 1] };
                families.extend(up.map(|dj| fam(j, j + 1, dj)));
            }
        }
        Some(GridStructure { blocks, families })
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

#[cfg(test)]
mod tests {
    use super::*;

    fn sorted(pairs: Vec<[usize; 2]>) -> Vec<(usize, usize)> {
        let mut v: Vec<_> = pairs.iter().map(|&[a, b]| (a.min(b), a.max(b))).collect();
        v.sort_unstable();
        v
    }

    /// The grid's bonds are exactly the contact list's, as unordered pairs, for every size up
    /// to 8 × 8 (empty and single rows and columns included), and the site helpers agree with
    /// `sites()` to the bit.
    #[test]
    fn hexagonal_grid_is_its_contact_list() {
        for nx in 0..9 {
            for ny in 0..9 {
                let hex = Hexagonal::new(nx, ny, 4.7e-3);
                let grid = hex.grid().unwrap();
                grid.validate(hex.n_sites()).unwrap();
                assert_eq!(
                    sorted(grid.contacts()),
                    sorted(hex.contacts()),
                    "{nx} x {ny}"
                );
                let sites = hex.sites();
                for j in 0..ny {
                    for i in 0..nx {
                        let s = hex.site_index(i, j).unwrap();
                        assert_eq!(sites[s].position, hex.site_position(i, j));
                    }
                }
                assert_eq!(hex.site_index(nx, 0), None);
                assert_eq!(hex.site_index(0, ny), None);
            }
        }
    }

    /// Each row and column helper against the sites it names, found by hand from `sites()`:
    /// a row is the spheres at `y = j·d` ordered by `x`, a column those at `x = i·d` ordered by
    /// `y`; together the rows (and the columns) hold every sphere once. With gaps, with and
    /// without intruders, and single rows or columns.
    #[test]
    fn rows_and_columns_are_the_sites_by_position() {
        fn by_coordinate(
            sites: &[Site],
            keep: impl Fn(&Site) -> bool,
            along_x: bool,
        ) -> Vec<usize> {
            let mut v: Vec<usize> = (0..sites.len()).filter(|&s| keep(&sites[s])).collect();
            let key = |s: &usize| {
                if along_x {
                    sites[*s].position.x
                } else {
                    sites[*s].position.y
                }
            };
            v.sort_by(|a, b| key(a).total_cmp(&key(b)));
            v
        }
        for (nx, ny) in [(1, 1), (1, 4), (3, 1), (4, 3), (7, 5)] {
            for intruders in [false, true] {
                for gap in [0.0, 2.5e-4] {
                    let lat = CenteredSquare {
                        intruders,
                        ..CenteredSquare::square(nx, ny, 4.7e-3)
                    }
                    .with_gap(gap);
                    let sites = lat.sites();
                    let d = lat.spacing();
                    let mut seen = vec![0; lat.n_spheres()];
                    for j in 0..ny {
                        let y = j as f64 * d;
                        let hand = by_coordinate(
                            &sites,
                            |s| s.species == SPHERE && s.position.y == y,
                            true,
                        );
                        let row = lat.row(j).unwrap();
                        assert_eq!(row, hand, "{nx}x{ny} row {j}");
                        for (k, &s) in row.iter().enumerate() {
                            assert_eq!(sites[s].position, Vec2::new(k as f64 * d, y));
                            seen[s] += 1;
                        }
                    }
                    assert!(seen.iter().all(|&c| c == 1));
                    for i in 0..nx {
                        let x = i as f64 * d;
                        let hand = by_coordinate(
                            &sites,
                            |s| s.species == SPHERE && s.position.x == x,
                            false,
                        );
                        assert_eq!(lat.column(i).unwrap(), hand, "{nx}x{ny} column {i}");
                    }
                    assert_eq!((lat.row(ny), lat.column(nx)), (None, None));
                }
            }
        }
        for (nx, ny) in [(1, 1), (4, 3), (5, 6)] {
            let hex = Hexagonal::new(nx, ny, 4.7e-3);
            let sites = hex.sites();
            for j in 0..ny {
                let y = sites[hex.site_index(0, j).unwrap()].position.y;
                let hand = by_coordinate(&sites, |s| s.position.y == y, true);
                assert_eq!(hex.row(j).unwrap(), hand, "hex {nx}x{ny} row {j}");
            }
            for i in 0..nx {
                let col = hex.column(i).unwrap();
                for (j, &s) in col.iter().enumerate() {
                    assert_eq!(sites[s].position, hex.site_position(i, j));
                }
            }
            assert_eq!((hex.row(ny), hex.column(nx)), (None, None));
        }
        let chain = Chain { n: 6, radius: 1e-2 };
        let sites = chain.sites();
        assert_eq!(chain.row(0).unwrap(), by_coordinate(&sites, |_| true, true));
        assert_eq!(chain.column(5), Some(vec![5]));
        assert_eq!((chain.row(1), chain.column(6)), (None, None));
    }

    /// A gap moves the spheres to `(X−1)·(2R + gap)` and the intruders to the cells' centres;
    /// without one the positions are those of the touching lattice to the bit
    /// (`(X−1)·2R`, the cylinder at its corner sphere `+ (R, R)`).
    #[test]
    fn gaps_space_the_centres() {
        let r = 4.7e-3;
        let touching = CenteredSquare::new(4, 3, r);
        for (s, site) in touching.sites().iter().enumerate() {
            let n = touching.n_spheres();
            let expect = if s < n {
                Vec2::new((s / 3) as f64 * 2.0 * r, (s % 3) as f64 * 2.0 * r)
            } else {
                let c = s - n;
                Vec2::new((c / 2) as f64 * 2.0 * r + r, (c % 2) as f64 * 2.0 * r + r)
            };
            assert_eq!(site.position, expect, "site {s}");
        }
        let gap = 1e-4;
        let gapped = touching.with_gap(gap);
        let d = 2.0 * r + gap;
        assert_eq!(gapped.sphere_position(3, 2), Vec2::new(2.0 * d, d));
        let cyl = gapped.sites()[gapped.cylinder_index(1, 1).unwrap()].position;
        assert!((cyl - Vec2::new(0.5 * d, 0.5 * d)).norm() < 1e-18);
        assert_eq!(gapped.contacts(), touching.contacts());
        assert!(!CenteredSquare::square(4, 3, r).intruders);
    }
}
