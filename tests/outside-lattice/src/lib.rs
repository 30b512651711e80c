//! # outside-lattice
//!
//! A user's own crate that extends the DEM framework through the public API of `dem-core` alone
//! (it depends on nothing else of the workspace), with one plug-in of each kind:
//!
//! * [`Honeycomb`]: a [`Lattice`] — the honeycomb (graphene-like) network of two sublattices
//!   `A` and `B`, with **different radii**, coordination 3 in the interior;
//! * [`PowerLaw`]: a [`Contact`] law `F = k δ^p`, `U = k δ^{p+1}/(p+1)`, compressive only, with a
//!   per-pair `k = c · E* · R_eff^{2−p}` built from the two bodies (for `c = 4/3`, `p = 3/2` it is
//!   the sphere–sphere Hertz law, which makes a check against the framework's own law);
//! * [`SymplecticEuler`]: an [`Integrator`] — semi-implicit (symplectic) Euler, first order,
//!   one force evaluation per step.
//!
//! The integration tests in `tests/tests/outside_crate.rs` assemble and run systems with them.
#![warn(missing_docs)]

use dem_core::{
    Body, Contact, DemError, ForceEval, Integrator, Lattice, Result, Shape, Site, State, Vec2,
};

/// Species id of the `A` sublattice of [`Honeycomb`].
pub const SUBLATTICE_A: u32 = 0;
/// Species id of the `B` sublattice of [`Honeycomb`].
pub const SUBLATTICE_B: u32 = 1;

/// A honeycomb network of touching discs: `nx` sites per zig-zag row, `ny` rows.
///
/// Site `(i, j)` (`i < nx`, `j < ny`) is particle `j·nx + i`. It belongs to sublattice `A` when
/// `i + j` is even, `B` otherwise; every bond joins an `A` to a `B`, so the two sublattices may have
/// different radii `ra + rb = d` (the bond length). Geometry: `x = i·(√3/2)·d`,
/// `y = j·(3/2)·d + (d/2 if i + j is odd)`. Bonds: `(i, j)–(i+1, j)` along the zig-zag row, and
/// `(i, j)–(i, j+1)` (vertical, length `d`) when `i + j` is odd.
///
/// The nearest non-bonded distance is `√3·d`; as long as `2·max(ra, rb) < √3·d` only bonded sites
/// touch (checked by [`Honeycomb::new`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Honeycomb {
    nx: usize,
    ny: usize,
    ra: f64,
    rb: f64,
}

impl Honeycomb {
    /// A honeycomb of `nx × ny` sites with sublattice radii `ra` and `rb`.
    ///
    /// Fails unless `nx, ny ≥ 1`, both radii are finite and > 0, and no two non-bonded discs
    /// overlap (`2·max(ra, rb) < √3·(ra + rb)`).
    pub fn new(nx: usize, ny: usize, ra: f64, rb: f64) -> Result<Self> {
        for (field, n) in [("honeycomb.nx", nx), ("honeycomb.ny", ny)] {
            if n == 0 {
                return Err(DemError::invalid(field, 0.0, "at least 1 site"));
            }
        }
        for (field, r) in [("honeycomb.ra", ra), ("honeycomb.rb", rb)] {
            if !(r.is_finite() && r > 0.0) {
                return Err(DemError::invalid(field, r, "must be finite and > 0"));
            }
        }
        if 2.0 * ra.max(rb) >= 3f64.sqrt() * (ra + rb) {
            return Err(DemError::invalid(
                "honeycomb radius ratio max(ra, rb) / (ra + rb)",
                ra.max(rb) / (ra + rb),
                "must be < √3/2, so that non-bonded discs do not overlap",
            ));
        }
        Ok(Honeycomb { nx, ny, ra, rb })
    }

    /// Bond length `ra + rb`, m.
    pub fn bond_length(&self) -> f64 {
        self.ra + self.rb
    }

    /// Sites per row.
    pub fn nx(&self) -> usize {
        self.nx
    }

    /// Rows.
    pub fn ny(&self) -> usize {
        self.ny
    }

    /// Particle index of site `(i, j)`, if it exists.
    pub fn index(&self, i: usize, j: usize) -> Option<usize> {
        (i < self.nx && j < self.ny).then_some(j * self.nx + i)
    }

    fn is_b(i: usize, j: usize) -> bool {
        (i + j) % 2 == 1
    }
}

impl Lattice for Honeycomb {
    fn species_names(&self) -> Vec<String> {
        vec!["honeycomb A".into(), "honeycomb B".into()]
    }

    fn sites(&self) -> Vec<Site> {
        let d = self.bond_length();
        let mut out = Vec::with_capacity(self.nx * self.ny);
        for j in 0..self.ny {
            for i in 0..self.nx {
                let b = Self::is_b(i, j);
                let lift = if b { 0.5 * d } else { 0.0 };
                out.push(Site {
                    position: Vec2::new(
                        i as f64 * 0.5 * 3f64.sqrt() * d,
                        j as f64 * 1.5 * d + lift,
                    ),
                    radius: if b { self.rb } else { self.ra },
                    species: if b { SUBLATTICE_B } else { SUBLATTICE_A },
                });
            }
        }
        out
    }

    fn contacts(&self) -> Vec<[usize; 2]> {
        let mut c = Vec::new();
        for j in 0..self.ny {
            for i in 0..self.nx {
                let s = j * self.nx + i;
                if i + 1 < self.nx {
                    c.push([s, s + 1]);
                }
                if j + 1 < self.ny && Self::is_b(i, j) {
                    c.push([s, s + self.nx]);
                }
            }
        }
        c
    }
}

/// Per-pair constant of [`PowerLaw`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerLawParams {
    /// `k` of `F = k δ^p`, N/m^p.
    pub k: f64,
}

/// A compressive power-law repulsion `F = k δ^p` for `δ > 0` (zero otherwise), with energy
/// `U = k δ^{p+1}/(p+1)`, so that `F = dU/dδ`.
///
/// The per-pair stiffness is `k = c · E* · R_eff^{2−p}` with the combined modulus `E*` of the two
/// materials and `R_eff = R₁R₂/(R₁+R₂)`: dimensionally right for any `p`, and equal to the
/// sphere–sphere Hertz constant for `c = 4/3`, `p = 3/2`. Applies to spheres and cylinders (not walls).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerLaw {
    coefficient: f64,
    exponent: f64,
}

impl PowerLaw {
    /// A law with dimensionless `coefficient` (finite, > 0) and `exponent` `p` (finite, ≥ 1, so
    /// that the force is continuous and vanishes at contact onset).
    pub fn new(coefficient: f64, exponent: f64) -> Result<Self> {
        if !(coefficient.is_finite() && coefficient > 0.0) {
            return Err(DemError::invalid(
                "power law coefficient",
                coefficient,
                "must be finite and > 0",
            ));
        }
        if !(exponent.is_finite() && exponent >= 1.0) {
            return Err(DemError::invalid(
                "power law exponent",
                exponent,
                "must be finite and >= 1",
            ));
        }
        Ok(PowerLaw {
            coefficient,
            exponent,
        })
    }

    /// A quadratic repulsion, `p = 2`.
    pub fn quadratic(coefficient: f64) -> Result<Self> {
        Self::new(coefficient, 2.0)
    }

    /// The exponent `p`.
    pub fn exponent(&self) -> f64 {
        self.exponent
    }
}

impl Contact for PowerLaw {
    type Params = PowerLawParams;

    fn name(&self) -> &'static str {
        "power law"
    }

    fn pair_params(&self, a: &Body, b: &Body) -> Result<PowerLawParams> {
        if matches!(a.shape, Shape::Wall) || matches!(b.shape, Shape::Wall) {
            return Err(DemError::IncompatibleShapes {
                law: "power law",
                a: a.shape,
                b: b.shape,
            });
        }
        let r_eff = a.radius * b.radius / (a.radius + b.radius);
        let k = self.coefficient
            * a.material.effective_modulus(&b.material)
            * r_eff.powf(2.0 - self.exponent);
        if !(k.is_finite() && k > 0.0) {
            return Err(DemError::invalid(
                "power law stiffness k",
                k,
                "must be finite and > 0",
            ));
        }
        Ok(PowerLawParams { k })
    }

    #[inline]
    fn force(&self, p: &PowerLawParams, overlap: f64) -> f64 {
        if overlap > 0.0 {
            p.k * overlap.powf(self.exponent)
        } else {
            0.0
        }
    }

    #[inline]
    fn energy(&self, p: &PowerLawParams, overlap: f64) -> f64 {
        if overlap > 0.0 {
            p.k * overlap.powf(self.exponent + 1.0) / (self.exponent + 1.0)
        } else {
            0.0
        }
    }

    #[inline]
    fn stiffness(&self, p: &PowerLawParams, overlap: f64) -> f64 {
        if overlap > 0.0 {
            p.k * self.exponent * overlap.powf(self.exponent - 1.0)
        } else {
            0.0
        }
    }
}

/// Semi-implicit (symplectic) Euler: `v ← v + a(x)·dt`, then `x ← x + v·dt`.
///
/// First order, symplectic for position-dependent forces (bounded energy error, no drift), exact
/// conservation of linear momentum when the forces sum to zero. One force evaluation per step:
/// the forces at the new positions are evaluated at the end of a step and reused at the start of
/// the next (and by observers through [`Integrator::current_forces`]).
#[derive(Debug, Clone, Default)]
pub struct SymplecticEuler {
    forces: Vec<Vec2>,
    valid: bool,
}

impl SymplecticEuler {
    /// A new integrator (the force buffer is sized on first use).
    pub fn new() -> Self {
        Self::default()
    }

    fn ensure<F: ForceEval + ?Sized>(&mut self, f: &F, state: &State) {
        if !self.valid || self.forces.len() != state.len() {
            self.forces.resize(state.len(), Vec2::zeros());
            f.eval_forces(state.time(), state.pos(), state.vel(), &mut self.forces);
            self.valid = true;
        }
    }
}

impl Integrator for SymplecticEuler {
    fn name(&self) -> &'static str {
        "symplectic-euler"
    }

    fn order(&self) -> u32 {
        1
    }

    fn evaluations_per_step(&self) -> u32 {
        1
    }

    fn step<F: ForceEval + ?Sized>(&mut self, f: &F, state: &mut State, dt: f64) {
        self.ensure(f, state);
        let (time, pos, vel, inv_mass) = state.kinematics_mut();
        for (((x, v), a), im) in pos
            .iter_mut()
            .zip(vel.iter_mut())
            .zip(&self.forces)
            .zip(inv_mass)
        {
            *v += a * (dt * im);
            *x += *v * dt;
        }
        *time += dt;
        f.eval_forces(*time, pos, vel, &mut self.forces);
    }

    fn current_forces<F: ForceEval + ?Sized>(&mut self, f: &F, state: &State) -> &[Vec2] {
        self.ensure(f, state);
        &self.forces
    }

    fn invalidate(&mut self) {
        self.valid = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn honeycomb_rejects_bad_input() {
        assert!(matches!(
            Honeycomb::new(0, 3, 1.0, 1.0),
            Err(DemError::InvalidParameter { ref field, .. }) if field == "honeycomb.nx"
        ));
        assert!(matches!(
            Honeycomb::new(3, 3, -1.0, 1.0),
            Err(DemError::InvalidParameter { ref field, value, .. })
                if field == "honeycomb.ra" && value == -1.0
        ));
        // ra / (ra + rb) = 0.9 > √3/2: non-bonded A discs would overlap.
        assert!(Honeycomb::new(3, 3, 9.0, 1.0).is_err());
    }

    #[test]
    fn power_law_rejects_bad_input() {
        assert!(PowerLaw::new(0.0, 2.0).is_err());
        assert!(PowerLaw::new(1.0, 0.5).is_err());
        assert!(PowerLaw::new(1.0, f64::NAN).is_err());
    }
}
