//! Linearisation about a state: each contact's 2×2 stiffness, the sparse Hessian of a
//! [`ForceModel`] and the mass-weighted dynamical matrix.
//!
//! A central contact of overlap `δ = d_c − |r|` (`r = x_b − x_a`, `d = |r|`, `n = r/d`) stores
//! `U(δ)`. Its second derivative with respect to `r` is
//!
//! ```text
//! ∂²U/∂r∂r = K_n n nᵀ − (F/d)(I − n nᵀ),     K_n = dF/dδ,  F = dU/dδ (> 0 compressive)
//! ```
//!
//! from `∂U/∂r = −F n` and `∂n/∂r = (I − n nᵀ)/d`. The second term is the geometric stiffness
//! of a loaded contact: a compressed contact (F > 0) softens the motion across its line of
//! centres, a stretched bonded one (F < 0) stiffens it, as a string's tension does. It can be
//! left out ([`Geometric::Omitted`]) to compare with the usual "springs along the bonds" model.
//! A flat wall has no such term (its normal does not turn), and an open contact of a law that
//! only pushes contributes nothing (its force and stiffness are both zero).
use crate::force::ForceModel;
use crate::{DemError, Result, State, Vec2};
use nalgebra::Matrix2;

/// The dense matrix type of [`Hessian::to_dense`] (nalgebra's).
pub use nalgebra::DMatrix;

/// A 2×2 block of a Hessian, N/m.
pub type Mat2 = Matrix2<f64>;

/// Whether the geometric (initial-stress) stiffness `−(F/d)(I − n nᵀ)` of loaded contacts is in
/// the linearisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Geometric {
    /// The exact second derivative of the energy (the default).
    #[default]
    Included,
    /// Only the normal part `K_n n nᵀ` ("springs along the bonds").
    Omitted,
}

/// The stiffness block `K_n n nᵀ − (F/d)(I − n nᵀ)` of a central contact with tangent stiffness
/// `kn` (N/m), compressive force `force` (N, negative in tension), centre distance `dist` (m) and
/// unit normal `n` (from one centre to the other; the sign of `n` does not matter), N/m.
#[inline]
pub fn pair_block(kn: f64, force: f64, dist: f64, n: Vec2, geometric: Geometric) -> Mat2 {
    let nn = n * n.transpose();
    match geometric {
        Geometric::Included => nn * kn - (Mat2::identity() - nn) * (force / dist),
        Geometric::Omitted => nn * kn,
    }
}

/// A symmetric block-sparse matrix over particles: one 2×2 block per particle on the diagonal
/// and one per coupled pair `(a, b)`, `a < b` (the `(b, a)` block is its transpose). A
/// [`ForceModel`]'s Hessian `∂²U/∂x∂x` ([`ForceModel::hessian`]), or the dynamical matrix
/// `M^{-1/2} H M^{-1/2}` ([`Hessian::mass_weighted`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Hessian {
    diag: Vec<Mat2>,
    /// `(a, b, block)` with `a < b`, one entry per pair (merged by [`Hessian::add_pair`] callers
    /// through [`Hessian::compress`]).
    off: Vec<(u32, u32, Mat2)>,
}

impl Hessian {
    /// The zero matrix over `particles` particles.
    pub fn zeros(particles: usize) -> Self {
        Hessian {
            diag: vec![Mat2::zeros(); particles],
            off: Vec::new(),
        }
    }

    /// Number of particles (the matrix is `2n × 2n`).
    pub fn particles(&self) -> usize {
        self.diag.len()
    }

    /// Number of degrees of freedom, `2n`.
    pub fn dim(&self) -> usize {
        2 * self.diag.len()
    }

    /// The diagonal blocks.
    pub fn diagonal(&self) -> &[Mat2] {
        &self.diag
    }

    /// The off-diagonal blocks `(a, b, H_ab)`, `a < b`.
    pub fn off_diagonal(&self) -> &[(u32, u32, Mat2)] {
        &self.off
    }

    /// Adds a two-body term of stiffness block `k` between particles `a` and `b`:
    /// `H_aa += k`, `H_bb += k`, `H_ab = H_ba −= k`.
    pub fn add_pair(&mut self, a: usize, b: usize, k: Mat2) {
        self.diag[a] += k;
        self.diag[b] += k;
        let (lo, hi) = (a.min(b), a.max(b));
        self.off.push((lo as u32, hi as u32, -k));
    }

    /// Adds a one-body term (a wall, a field) of stiffness `k` at particle `p`.
    pub fn add_diagonal(&mut self, p: usize, k: Mat2) {
        self.diag[p] += k;
    }

    /// Sorts the off-diagonal blocks by `(a, b)` and merges repeated pairs (two terms coupling
    /// the same particles), dropping exact zeros.
    pub fn compress(&mut self) {
        self.off.sort_by_key(|&(a, b, _)| (a, b));
        let mut merged: Vec<(u32, u32, Mat2)> = Vec::with_capacity(self.off.len());
        for &(a, b, k) in &self.off {
            match merged.last_mut() {
                Some(last) if last.0 == a && last.1 == b => last.2 += k,
                _ => merged.push((a, b, k)),
            }
        }
        merged.retain(|(_, _, k)| *k != Mat2::zeros());
        self.off = merged;
    }

    /// `y = H x` for vectors of length [`Hessian::dim`] (x and y of particle `i` at `2i`, `2i+1`).
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        assert_eq!(x.len(), self.dim());
        assert_eq!(y.len(), self.dim());
        for (i, k) in self.diag.iter().enumerate() {
            let (x0, x1) = (x[2 * i], x[2 * i + 1]);
            y[2 * i] = k[(0, 0)] * x0 + k[(0, 1)] * x1;
            y[2 * i + 1] = k[(1, 0)] * x0 + k[(1, 1)] * x1;
        }
        for &(a, b, k) in &self.off {
            let (a, b) = (a as usize, b as usize);
            let (xa0, xa1, xb0, xb1) = (x[2 * a], x[2 * a + 1], x[2 * b], x[2 * b + 1]);
            y[2 * a] += k[(0, 0)] * xb0 + k[(0, 1)] * xb1;
            y[2 * a + 1] += k[(1, 0)] * xb0 + k[(1, 1)] * xb1;
            y[2 * b] += k[(0, 0)] * xa0 + k[(1, 0)] * xa1;
            y[2 * b + 1] += k[(0, 1)] * xa0 + k[(1, 1)] * xa1;
        }
    }

    /// The dense `2n × 2n` matrix (for small systems and tests).
    pub fn to_dense(&self) -> DMatrix<f64> {
        let mut m = DMatrix::zeros(self.dim(), self.dim());
        for (i, k) in self.diag.iter().enumerate() {
            let mut v = m.fixed_view_mut::<2, 2>(2 * i, 2 * i);
            v += k;
        }
        for &(a, b, k) in &self.off {
            let (a, b) = (a as usize, b as usize);
            let mut v = m.fixed_view_mut::<2, 2>(2 * a, 2 * b);
            v += k;
            let mut v = m.fixed_view_mut::<2, 2>(2 * b, 2 * a);
            v += k.transpose();
        }
        m
    }

    /// The mass-weighted matrix `M^{-1/2} H M^{-1/2}` with `inv_mass[i] = 1/m_i` (a particle of
    /// infinite mass, `1/m = 0`, drops out): the dynamical matrix, whose eigenvalues are the
    /// squared angular frequencies `ω²` (rad²/s²) of the normal modes.
    pub fn mass_weighted(&self, inv_mass: &[f64]) -> Result<Hessian> {
        if inv_mass.len() != self.particles() {
            return Err(DemError::invalid(
                "inverse masses length",
                inv_mass.len() as f64,
                "must equal the number of particles of the Hessian",
            ));
        }
        if let Some(i) = inv_mass.iter().position(|w| !(w.is_finite() && *w >= 0.0)) {
            return Err(DemError::invalid(
                format!("inverse mass of particle {i}"),
                inv_mass[i],
                "must be finite and >= 0",
            ));
        }
        let s: Vec<f64> = inv_mass.iter().map(|w| w.sqrt()).collect();
        Ok(Hessian {
            diag: self.diag.iter().zip(&s).map(|(k, s)| k * (s * s)).collect(),
            off: (self.off.iter())
                .map(|&(a, b, k)| (a, b, k * (s[a as usize] * s[b as usize])))
                .collect(),
        })
    }
}

impl ForceModel {
    /// The Hessian `∂²U/∂x∂x` of the model's potential at the positions of `state` (N/m), every
    /// term adding its blocks ([`crate::ForceTerm::add_hessian`]), with repeated pairs merged.
    ///
    /// Fails with [`DemError::NoLinearisation`] when a term with contacts cannot linearise
    /// itself. Velocity-dependent terms (dashpots, viscous damping) add their elastic part only:
    /// this is the stiffness, not the damping matrix.
    pub fn hessian(&self, state: &State, geometric: Geometric) -> Result<Hessian> {
        let mut h = Hessian::zeros(state.len());
        for t in self.terms() {
            t.add_hessian(state.pos(), geometric, &mut h)?;
        }
        h.compress();
        Ok(h)
    }

    /// The dynamical matrix `M^{-1/2} H M^{-1/2}` at `state` (rad²/s²): [`ForceModel::hessian`]
    /// weighted by the state's masses.
    pub fn dynamical_matrix(&self, state: &State, geometric: Geometric) -> Result<Hessian> {
        self.hessian(state, geometric)?
            .mass_weighted(state.inv_mass())
    }
}

/// The block of a pair contact at separation `r = x_b − x_a`: the law's
/// [`crate::Contact::pair_stiffness`] at the overlap `dc − |r|`, zero for coincident centres.
#[inline]
pub(crate) fn contact_block<C: crate::Contact>(
    law: &C,
    params: &C::Params,
    dc: f64,
    r: Vec2,
    geometric: Geometric,
) -> Mat2 {
    let dist = r.norm();
    if dist.is_nan() || dist <= 0.0 {
        return Mat2::zeros();
    }
    law.pair_stiffness(params, dc - dist, dist, r / dist, geometric)
}

/// Normal modes: angular frequencies ascending (rad/s; negative `−√|ω²|` where `ω² < 0`) and
/// their mass-weighted shapes.
#[derive(Debug, Clone, PartialEq)]
pub struct Modes {
    /// Angular frequencies, rad/s, ascending.
    pub omega: Vec<f64>,
    /// Per mode, its unit eigenvector of the dynamical matrix (x and y of particle `i` at `2i`,
    /// `2i + 1`); the displacement is this times `m_i^{-1/2}`.
    pub shapes: Vec<Vec<f64>>,
}

impl Hessian {
    /// The lowest `count` modes of this matrix taken as a dynamical matrix
    /// ([`Hessian::mass_weighted`]), by a dense symmetric eigen-decomposition (nalgebra's
    /// `SymmetricEigen`: `O(n³)`, for systems of up to a few thousand degrees of freedom).
    /// Fails when `count` is 0 or above the degrees of freedom.
    pub fn lowest_modes_dense(&self, count: usize) -> Result<Modes> {
        if count == 0 || count > self.dim() {
            return Err(DemError::invalid(
                "mode count",
                count as f64,
                "must be in 1..=the degrees of freedom (2 per particle)",
            ));
        }
        let eig = self.to_dense().symmetric_eigen();
        let mut order: Vec<usize> = (0..self.dim()).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        order.truncate(count);
        Ok(Modes {
            omega: (order.iter())
                .map(|&i| {
                    let w2 = eig.eigenvalues[i];
                    w2.signum() * w2.abs().sqrt()
                })
                .collect(),
            shapes: (order.iter())
                .map(|&i| eig.eigenvectors.column(i).iter().copied().collect())
                .collect(),
        })
    }
}
