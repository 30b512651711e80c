//! Linear waves in a periodic lattice: a unit cell with its lattice vectors ([`UnitCell`], given
//! by a [`crate::Lattice`] that has one, [`crate::Lattice::unit_cell`]), the Bloch matrix at a
//! wave vector ([`PeriodicModel::bloch_matrix`]), band structures along the standard path of the
//! Brillouin zone ([`BandPath::standard`], [`bands`]) and the gaps between bands
//! ([`Bands::gaps`]).
//!
//! The cell's contacts are linearised about the cell's own geometry (the static, precompressed
//! state) exactly as a finite system's are ([`crate::Contact::pair_stiffness`]); a cell whose
//! sites do not all carry zero net force is refused, since its linearisation would be about a
//! state that is not an equilibrium.
use crate::linear::{Geometric, Mat2, contact_block};
use crate::{Body, Contact, DemError, Result, Site, Vec2};
use nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// One contact of a periodic lattice: site `a` of a cell with site `b` of the cell shifted by
/// `shift[0]·a₁ + shift[1]·a₂` (a chain uses `shift[0]` only).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct CellBond {
    /// Site of the reference cell.
    pub a: usize,
    /// Site of the shifted cell.
    pub b: usize,
    /// The shifted cell, in lattice vectors.
    pub shift: [i32; 2],
}

/// The repeating unit of a periodic lattice: one lattice vector (a chain, whose sites move
/// along it, as in a guide) or two (a plane lattice, two degrees of freedom per site), the
/// sites of one cell, and each contact once.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UnitCell {
    /// The primitive lattice vectors, m: one or two.
    pub lattice: Vec<Vec2>,
    /// The sites of one cell.
    pub sites: Vec<Site>,
    /// The contacts, each once.
    pub bonds: Vec<CellBond>,
}

impl UnitCell {
    /// Checks one or two independent, finite lattice vectors, at least one site and bonds that
    /// name existing sites (and never a site with itself in the same cell).
    pub fn validate(&self) -> Result<()> {
        let n = self.lattice.len();
        if !(1..=2).contains(&n) {
            return Err(DemError::invalid(
                "unit cell lattice vectors",
                n as f64,
                "one (a chain) or two (a plane lattice)",
            ));
        }
        let area = self.measure();
        if !(area.is_finite() && area > 0.0) {
            return Err(DemError::invalid(
                "unit cell size (length or area)",
                area,
                "lattice vectors must be finite and independent",
            ));
        }
        if self.sites.is_empty() {
            return Err(DemError::invalid(
                "unit cell sites",
                0.0,
                "at least one site",
            ));
        }
        for (i, bond) in self.bonds.iter().enumerate() {
            for s in [bond.a, bond.b] {
                if s >= self.sites.len() {
                    return Err(DemError::IndexOutOfRange {
                        field: "unit cell bond",
                        index: s,
                        count: self.sites.len(),
                    });
                }
            }
            if bond.a == bond.b && bond.shift == [0, 0] {
                return Err(DemError::SelfContact {
                    contact: i,
                    particle: bond.a,
                });
            }
            if n == 1 && bond.shift[1] != 0 {
                return Err(DemError::invalid(
                    format!("unit cell bond {i} shift[1]"),
                    bond.shift[1] as f64,
                    "a chain's cell has one lattice vector: shift[1] must be 0",
                ));
            }
        }
        Ok(())
    }

    /// The cell's length (a chain) or area (a plane lattice), m or m².
    pub fn measure(&self) -> f64 {
        match self.lattice.as_slice() {
            [a] => a.norm(),
            [a, b] => (a.x * b.y - a.y * b.x).abs(),
            _ => f64::NAN,
        }
    }

    /// The same cell with every position and lattice vector multiplied by `factor` (radii
    /// kept): a lattice squeezed uniformly, as every lattice whose contacts share one overlap
    /// is under an isotropic precompression.
    pub fn scaled(&self, factor: f64) -> UnitCell {
        UnitCell {
            lattice: self.lattice.iter().map(|v| v * factor).collect(),
            sites: (self.sites.iter())
                .map(|s| Site {
                    position: s.position * factor,
                    ..*s
                })
                .collect(),
            bonds: self.bonds.clone(),
        }
    }

    /// The shift of a bond's far cell, m.
    pub fn shift_vector(&self, shift: [i32; 2]) -> Vec2 {
        self.lattice
            .iter()
            .zip(shift)
            .fold(Vec2::zeros(), |acc, (v, s)| acc + v * s as f64)
    }

    /// The vector from a bond's site `a` to its site `b` in the shifted cell, m.
    pub fn bond_vector(&self, bond: &CellBond) -> Vec2 {
        self.sites[bond.b].position + self.shift_vector(bond.shift) - self.sites[bond.a].position
    }

    /// The reciprocal lattice vectors `b_i` with `a_i · b_j = 2π δ_ij`, rad/m (a chain's along
    /// its axis).
    pub fn reciprocal(&self) -> Vec<Vec2> {
        match self.lattice.as_slice() {
            [a] => vec![a * (2.0 * PI / a.norm_squared())],
            [a, b] => {
                let det = a.x * b.y - a.y * b.x;
                vec![
                    Vec2::new(b.y, -b.x) * (2.0 * PI / det),
                    Vec2::new(-a.y, a.x) * (2.0 * PI / det),
                ]
            }
            _ => Vec::new(),
        }
    }

    /// True when `q` (rad/m) lies in the first Brillouin zone (closed, to a relative 1e-9):
    /// `q · G ≤ |G|²/2` for every reciprocal lattice vector `G` near the origin.
    pub fn in_first_zone(&self, q: Vec2) -> bool {
        let b = self.reciprocal();
        let range = |i: usize| if i < b.len() { -2..=2 } else { 0..=0 };
        for m in range(0) {
            for n in range(1) {
                if (m, n) == (0, 0) {
                    continue;
                }
                let g = b[0] * m as f64 + b.get(1).map_or(Vec2::zeros(), |v| v * n as f64);
                if q.dot(&g) > 0.5 * g.norm_squared() * (1.0 + 1e-9) {
                    return false;
                }
            }
        }
        // A chain's wave vector lies along its axis.
        b.len() == 2
            || (q - b[0] * (q.dot(&b[0]) / b[0].norm_squared())).norm() <= 1e-9 * b[0].norm()
    }
}

/// A periodic lattice linearised about its cell's geometry: per bond its 2×2 stiffness, per
/// site its mass; the Bloch matrix at any wave vector.
#[derive(Debug, Clone)]
pub struct PeriodicModel {
    cell: UnitCell,
    inv_sqrt_mass: Vec<f64>,
    blocks: Vec<Mat2>,
    forces: Vec<f64>,
    overlaps: Vec<f64>,
}

impl PeriodicModel {
    /// Linearises `cell` with the bodies `bodies` (one per site) and the law `law` for every
    /// bond (a law that picks its formula by the shapes, e.g. `dem_contacts::Hertz`, serves
    /// lattices of several species).
    ///
    /// Fails when the cell is invalid, a law rejects a pair, or a site's net static force is
    /// above 1e-9 of the largest bond force (the cell is then not an equilibrium).
    pub fn new<C: Contact>(
        cell: UnitCell,
        bodies: &[Body],
        law: &C,
        geometric: Geometric,
    ) -> Result<Self> {
        cell.validate()?;
        if bodies.len() != cell.sites.len() {
            return Err(DemError::invalid(
                "periodic model bodies",
                bodies.len() as f64,
                "one body per site of the unit cell",
            ));
        }
        for b in bodies {
            b.validate()?;
        }
        let mut blocks = Vec::with_capacity(cell.bonds.len());
        let mut forces = Vec::with_capacity(cell.bonds.len());
        let mut overlaps = Vec::with_capacity(cell.bonds.len());
        let mut net = vec![Vec2::zeros(); cell.sites.len()];
        for bond in &cell.bonds {
            let (ba, bb) = (&bodies[bond.a], &bodies[bond.b]);
            let p = law.pair_params(ba, bb)?;
            let dc = law.contact_distance(ba, bb);
            let r = cell.bond_vector(bond);
            let overlap = dc - r.norm();
            let f = law.force(&p, overlap);
            let push = r / r.norm() * f;
            net[bond.a] -= push;
            net[bond.b] += push;
            forces.push(f);
            overlaps.push(overlap);
            blocks.push(contact_block(law, &p, dc, r, geometric));
        }
        let f_max = forces.iter().fold(0.0f64, |m, f| m.max(f.abs()));
        if let Some((i, f)) = net
            .iter()
            .enumerate()
            .find(|(_, f)| f.norm() > 1e-9 * f_max)
        {
            return Err(DemError::invalid(
                format!("net static force on site {i} of the unit cell"),
                f.norm(),
                "must vanish (the cell must be an equilibrium to be linearised)",
            ));
        }
        let axis = (cell.lattice.len() == 1).then(|| cell.lattice[0] / cell.lattice[0].norm());
        if let Some(t) = axis {
            for (i, s) in cell.sites.iter().enumerate() {
                let off = s.position - cell.sites[0].position;
                if (off - t * off.dot(&t)).norm() > 1e-9 * cell.lattice[0].norm() {
                    return Err(DemError::invalid(
                        format!("unit cell site {i} distance from the chain's axis"),
                        (off - t * off.dot(&t)).norm(),
                        "a chain's sites lie on its axis",
                    ));
                }
            }
        }
        Ok(PeriodicModel {
            inv_sqrt_mass: bodies.iter().map(|b| 1.0 / b.mass.sqrt()).collect(),
            cell,
            blocks,
            forces,
            overlaps,
        })
    }

    /// The cell.
    pub fn cell(&self) -> &UnitCell {
        &self.cell
    }

    /// Per bond, the static compressive force, N.
    pub fn bond_forces(&self) -> &[f64] {
        &self.forces
    }

    /// Per bond, the static overlap, m.
    pub fn bond_overlaps(&self) -> &[f64] {
        &self.overlaps
    }

    /// Degrees of freedom per site: 1 for a chain (along its axis), 2 in the plane.
    pub fn dofs_per_site(&self) -> usize {
        if self.cell.lattice.len() == 1 { 1 } else { 2 }
    }

    /// Number of bands: sites × degrees of freedom per site.
    pub fn band_count(&self) -> usize {
        self.cell.sites.len() * self.dofs_per_site()
    }

    /// The Hermitian Bloch (dynamical) matrix at wave vector `q` (rad/m), rad²/s²:
    /// `D(q)_ab = Σ (m_a m_b)^{-1/2} ∂²U/∂u_a∂u_b e^{i q·R}` over the bonds, for displacements
    /// `u_{a,R} = U_a e^{i q·R}` of site `a` in the cell at `R`. A chain keeps the axial
    /// components only.
    pub fn bloch_matrix(&self, q: Vec2) -> DMatrix<Complex<f64>> {
        let d = self.dofs_per_site();
        let n = self.band_count();
        let mut m = DMatrix::from_element(n, n, Complex::new(0.0, 0.0));
        let axis = self.cell.lattice[0] / self.cell.lattice[0].norm();
        // The block as this model's degrees of freedom see it.
        let reduce = |k: &Mat2| -> Vec<f64> {
            if d == 1 {
                vec![axis.dot(&(k * axis))]
            } else {
                vec![k[(0, 0)], k[(0, 1)], k[(1, 0)], k[(1, 1)]]
            }
        };
        for (bond, k) in self.cell.bonds.iter().zip(&self.blocks) {
            let (a, b) = (bond.a, bond.b);
            let (wa, wb) = (self.inv_sqrt_mass[a], self.inv_sqrt_mass[b]);
            let phase = q.dot(&self.cell.shift_vector(bond.shift));
            let e = Complex::new(phase.cos(), phase.sin());
            let kk = reduce(k);
            for r in 0..d {
                for c in 0..d {
                    let v = kk[r * d + c];
                    m[(a * d + r, a * d + c)] += Complex::new(v * wa * wa, 0.0);
                    m[(b * d + r, b * d + c)] += Complex::new(v * wb * wb, 0.0);
                    m[(a * d + r, b * d + c)] -= e * (v * wa * wb);
                    m[(b * d + r, a * d + c)] -= e.conj() * (v * wa * wb);
                }
            }
        }
        m
    }

    /// The angular frequencies at wave vector `q` (rad/m), rad/s, ascending; a negative value
    /// `−√|ω²|` marks a negative eigenvalue `ω²` (an unstable branch, e.g. the transverse
    /// motion of a compressed lattice with nothing resisting shear). Fails when `q` lies
    /// outside the first Brillouin zone.
    pub fn frequencies(&self, q: Vec2) -> Result<Vec<f64>> {
        if !(q.x.is_finite() && q.y.is_finite() && self.cell.in_first_zone(q)) {
            return Err(DemError::invalid(
                format!("wave vector ({:e}, {:e}) rad/m", q.x, q.y),
                q.norm(),
                "must lie in the first Brillouin zone of the unit cell",
            ));
        }
        Ok(self.frequencies_unchecked(q))
    }

    fn frequencies_unchecked(&self, q: Vec2) -> Vec<f64> {
        let m = self.bloch_matrix(q);
        let mut w: Vec<f64> = (m.symmetric_eigenvalues().iter())
            .map(|&w2| w2.signum() * w2.abs().sqrt())
            .collect();
        w.sort_by(f64::total_cmp);
        w
    }
}

/// A path through the Brillouin zone: labelled corners joined by straight segments.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BandPath {
    /// The corners in order, with their labels ("Γ", "X", "M", "K"), rad/m.
    pub points: Vec<(String, Vec2)>,
}

impl BandPath {
    /// The standard path of `cell`'s Bravais lattice: `Γ–X` (`[0, π/a]`) for a chain, `Γ–X–M–Γ`
    /// for a square lattice, `Γ–K–M–Γ` for a hexagonal (triangular) one. Fails for other
    /// lattices (say the path yourself).
    pub fn standard(cell: &UnitCell) -> Result<BandPath> {
        cell.validate()?;
        let b = cell.reciprocal();
        let g = Vec2::zeros();
        let pt = |l: &str, v: Vec2| (l.to_string(), v);
        match cell.lattice.as_slice() {
            [_] => Ok(BandPath {
                points: vec![pt("Γ", g), pt("X", b[0] * 0.5)],
            }),
            [a1, a2] => {
                let (l1, l2) = (a1.norm(), a2.norm());
                let cos = a1.dot(a2) / (l1 * l2);
                let equal = (l1 - l2).abs() <= 1e-9 * l1;
                if equal && cos.abs() <= 1e-9 {
                    Ok(BandPath {
                        points: vec![
                            pt("Γ", g),
                            pt("X", b[0] * 0.5),
                            pt("M", (b[0] + b[1]) * 0.5),
                            pt("Γ", g),
                        ],
                    })
                } else if equal && (cos.abs() - 0.5).abs() <= 1e-9 {
                    // With a₁·a₂ = +a²/2 the reciprocal vectors meet at 120°, and K is a third of
                    // the way along their difference's perpendicular: (2b₁ + b₂)/3 for 60°.
                    let k = if cos > 0.0 {
                        (b[0] * 2.0 + b[1]) / 3.0
                    } else {
                        (b[0] + b[1]) / 3.0
                    };
                    Ok(BandPath {
                        points: vec![pt("Γ", g), pt("K", k), pt("M", b[0] * 0.5), pt("Γ", g)],
                    })
                } else {
                    Err(DemError::invalid(
                        "unit cell lattice vectors' angle cosine",
                        cos,
                        "a standard path exists for square (0) and hexagonal (±0.5) lattices \
                         of equal vectors",
                    ))
                }
            }
            _ => unreachable!("validated"),
        }
    }
}

/// Band frequencies along a path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bands {
    /// The distance along the path of each wave vector, rad/m.
    pub distance: Vec<f64>,
    /// The wave vectors, rad/m.
    pub q: Vec<Vec2>,
    /// Per wave vector, the angular frequencies ascending, rad/s (negative: `ω² < 0`, see
    /// [`PeriodicModel::frequencies`]).
    pub omega: Vec<Vec<f64>>,
    /// The path's corners and their distances, rad/m.
    pub ticks: Vec<(String, f64)>,
}

/// A frequency range in which no band has a state along the path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gap {
    /// The band below the gap (0-based).
    pub below: usize,
    /// The top of band `below`, rad/s.
    pub lower: f64,
    /// The bottom of band `below + 1`, rad/s.
    pub upper: f64,
}

/// The bands of `model` along `path`, `per_segment` wave vectors per segment (the end of the
/// last segment included).
pub fn bands(model: &PeriodicModel, path: &BandPath, per_segment: usize) -> Result<Bands> {
    if per_segment == 0 {
        return Err(DemError::invalid(
            "wave vectors per path segment",
            0.0,
            "at least 1",
        ));
    }
    let mut out = Bands {
        distance: Vec::new(),
        q: Vec::new(),
        omega: Vec::new(),
        ticks: Vec::new(),
    };
    let mut s = 0.0;
    for (i, w) in path.points.windows(2).enumerate() {
        let ((l0, q0), (_, q1)) = (&w[0], &w[1]);
        out.ticks.push((l0.clone(), s));
        let len = (q1 - q0).norm();
        let last = i + 2 == path.points.len();
        let count = per_segment + usize::from(last);
        for k in 0..count {
            let t = k as f64 / per_segment as f64;
            let q = q0 + (q1 - q0) * t;
            out.omega.push(model.frequencies(q)?);
            out.q.push(q);
            out.distance.push(s + len * t);
        }
        s += len;
    }
    if let Some((l, _)) = path.points.last() {
        out.ticks.push((l.clone(), s));
    }
    Ok(out)
}

impl Bands {
    /// The complete gaps along the path: between bands `j` and `j + 1` wherever the top of band
    /// `j` lies below the bottom of band `j + 1` (a gap of the path; a full 2D gap also needs
    /// the zone's interior, which the standard path bounds for these lattices' bands in
    /// practice but not in principle).
    ///
    /// Bands that touch (a degeneracy at a zone corner) differ by rounding only; a gap narrower
    /// than 1e-9 of the highest `|ω|` is taken for such a touch, not listed.
    pub fn gaps(&self) -> Vec<Gap> {
        let n = self.omega.first().map_or(0, Vec::len);
        let scale = (self.omega.iter().flatten()).fold(0.0f64, |m, w| m.max(w.abs()));
        let mut out = Vec::new();
        for j in 0..n.saturating_sub(1) {
            let top = self.omega.iter().map(|w| w[j]).fold(f64::MIN, f64::max);
            let bottom = self.omega.iter().map(|w| w[j + 1]).fold(f64::MAX, f64::min);
            if bottom - top > 1e-9 * scale {
                out.push(Gap {
                    below: j,
                    lower: top,
                    upper: bottom,
                });
            }
        }
        out
    }
}
