//! An f32 force path in displacement form: the contacts of a [`ContactList`] evaluated in single
//! precision from the particles' displacements relative to reference sites.
//!
//! **Why displacements.** In absolute f32 positions a 20-sphere crystal of 19 mm spheres spans
//! 0.4 m, where one f32 ulp is 3e-8 m: overlaps of 1e-7–1e-5 m would keep one to three digits. With
//! reference sites `s_i` (f64, the positions at assembly) and displacements `u_i = x_i − s_i`
//! (rounded to f32, where an ulp of a µm-sized displacement is 1e-13 m), a pair with reference
//! separation `S = s_b − s_a` and reference overlap `δ₀ = d_c − |S|` (both formed in f64 once,
//! then rounded) has
//!
//! `δ = δ₀ − (|S + Δu| − |S|)`, `|S + Δu| − |S| = (2 S·Δu + Δu·Δu) / (|S + Δu| + |S|)`,
//!
//! the second form free of cancellation, so every f32 operation keeps a relative error of order
//! `ε₃₂ = 6e-8` of *its own* (small) operands. The force direction is `S + Δu`; the force from the
//! law in f32 ([`FloatLaw`]); forces are accumulated into the f64 output.
//!
//! **Loop.** Three passes over structure-of-arrays data: displacements per particle; per contact a
//! gather of the two displacements; a branch-free pass over contiguous f32 arrays (the cut-off as
//! a select, [`crate::kernel::cut_off_select`]: with the branch it was 1.5 × slower); then a
//! scatter into the f64 forces. On the x86-64 baseline target the compiler keeps the middle pass
//! scalar (`sqrtss`, `divss`), and unlike the f64 [`ContactList`] it computes every contact, open
//! ones included: measured 1.4–2.0 × the f64 evaluation's time on the 20 × 20 crystals
//! (`cargo bench -p dem-tests --bench precision`), so it is an option, not the default.
use crate::kernel::FloatLaw;
use dem_core::{ContactList, DemError, ForceTerm, Result, Vec2};
use std::sync::Mutex;

/// Working arrays of one evaluation (reused between calls).
#[derive(Debug, Default)]
struct Scratch {
    /// Displacements per particle, m.
    ux: Vec<f32>,
    uy: Vec<f32>,
    /// Per contact: `Δu = u_b − u_a`, then the force on `b`, N.
    du_x: Vec<f32>,
    du_y: Vec<f32>,
}

/// The contacts of a [`ContactList`] in f32 displacement form (see the module docs), as a
/// [`ForceTerm`]: a drop-in replacement of the list in a [`dem_core::ForceModel`].
#[derive(Debug)]
pub struct DisplacementContacts<C: FloatLaw<f32>> {
    law: C,
    /// Reference sites, m (f64).
    sites: Vec<Vec2>,
    a: Vec<u32>,
    b: Vec<u32>,
    /// Reference separation `S = s_b − s_a`, m.
    sep_x: Vec<f32>,
    sep_y: Vec<f32>,
    /// `|S|`, m.
    sep_norm: Vec<f32>,
    /// Reference overlap `δ₀ = d_c − |S|` (formed in f64), m.
    overlap0: Vec<f32>,
    params: Vec<C::FloatParams>,
    scratch: Mutex<Scratch>,
}

impl<C: FloatLaw<f32>> Clone for DisplacementContacts<C> {
    fn clone(&self) -> Self {
        DisplacementContacts {
            law: self.law.clone(),
            sites: self.sites.clone(),
            a: self.a.clone(),
            b: self.b.clone(),
            sep_x: self.sep_x.clone(),
            sep_y: self.sep_y.clone(),
            sep_norm: self.sep_norm.clone(),
            overlap0: self.overlap0.clone(),
            params: self.params.clone(),
            scratch: Mutex::new(Scratch::default()),
        }
    }
}

impl<C: FloatLaw<f32>> DisplacementContacts<C> {
    /// The contacts of `list`, with reference sites `sites` (one per particle; usually the
    /// positions at assembly). Fails when a contact's particle has no site, a site is not finite,
    /// or two sites of a contact coincide.
    pub fn new(list: &ContactList<C>, sites: &[Vec2]) -> Result<Self> {
        let m = list.len();
        let mut out = DisplacementContacts {
            law: list.law().clone(),
            sites: sites.to_vec(),
            a: Vec::with_capacity(m),
            b: Vec::with_capacity(m),
            sep_x: Vec::with_capacity(m),
            sep_y: Vec::with_capacity(m),
            sep_norm: Vec::with_capacity(m),
            overlap0: Vec::with_capacity(m),
            params: Vec::with_capacity(m),
            scratch: Mutex::new(Scratch::default()),
        };
        for (i, s) in sites.iter().enumerate() {
            if !(s.x.is_finite() && s.y.is_finite()) {
                return Err(DemError::NonFiniteVector {
                    field: "reference site",
                    index: i,
                    x: s.x,
                    y: s.y,
                });
            }
        }
        for ((&[a, b], &dc), p) in list
            .pairs()
            .iter()
            .zip(list.contact_distances())
            .zip(list.params())
        {
            for idx in [a, b] {
                if idx as usize >= sites.len() {
                    return Err(DemError::IndexOutOfRange {
                        field: "reference site",
                        index: idx as usize,
                        count: sites.len(),
                    });
                }
            }
            let sep = sites[b as usize] - sites[a as usize];
            let norm = sep.norm();
            if norm.is_nan() || norm <= 0.0 {
                return Err(DemError::invalid(
                    format!("reference separation of pair ({a}, {b})"),
                    norm,
                    "must be > 0 (distinct sites)",
                ));
            }
            out.a.push(a);
            out.b.push(b);
            out.sep_x.push(sep.x as f32);
            out.sep_y.push(sep.y as f32);
            out.sep_norm.push(norm as f32);
            out.overlap0.push((dc - norm) as f32);
            out.params.push(out.law.float_params(p));
        }
        Ok(out)
    }

    /// The reference sites, m.
    pub fn sites(&self) -> &[Vec2] {
        &self.sites
    }

    /// Number of contacts.
    pub fn len(&self) -> usize {
        self.a.len()
    }

    /// True when there are no contacts.
    pub fn is_empty(&self) -> bool {
        self.a.is_empty()
    }

    /// Overlap `δ = δ₀ − (2 S·Δu + Δu·Δu)/(|S + Δu| + |S|)`, `S + Δu` and `|S + Δu|`: the one
    /// formula of the path, for a contact with reference separation `(sx, sy)`, `|S|` = `sn` and
    /// reference overlap `d0`.
    #[inline(always)]
    fn overlap_at(sx: f32, sy: f32, sn: f32, d0: f32, dux: f32, duy: f32) -> (f32, f32, f32, f32) {
        let (px, py) = (sx + dux, sy + duy);
        let dist = (px * px + py * py).sqrt();
        let stretch = (2.0 * (sx * dux + sy * duy) + (dux * dux + duy * duy)) / (dist + sn);
        (d0 - stretch, px, py, dist)
    }

    /// Fills the scratch with displacements and, per contact, `Δu`.
    fn gather(&self, pos: &[Vec2], s: &mut Scratch) {
        let n = self.sites.len();
        s.ux.resize(n, 0.0);
        s.uy.resize(n, 0.0);
        for ((ux, uy), (x, site)) in
            s.ux.iter_mut()
                .zip(&mut s.uy)
                .zip(pos.iter().zip(&self.sites))
        {
            *ux = (x.x - site.x) as f32;
            *uy = (x.y - site.y) as f32;
        }
        s.du_x.clear();
        s.du_y.clear();
        for (&a, &b) in self.a.iter().zip(&self.b) {
            let (a, b) = (a as usize, b as usize);
            s.du_x.push(s.ux[b] - s.ux[a]);
            s.du_y.push(s.uy[b] - s.uy[a]);
        }
    }

    /// Overwrites the scratch's `Δu` with the force on `b` of every contact (branch-free, over
    /// contiguous arrays).
    fn pair_forces(&self, s: &mut Scratch) {
        let reference = self
            .sep_x
            .iter()
            .zip(&self.sep_y)
            .zip(self.sep_norm.iter().zip(&self.overlap0))
            .zip(&self.params);
        for ((fx, fy), (((&sx, &sy), (&sn, &d0)), p)) in
            s.du_x.iter_mut().zip(s.du_y.iter_mut()).zip(reference)
        {
            let (overlap, px, py, dist) = Self::overlap_at(sx, sy, sn, d0, *fx, *fy);
            let scale = self.law.float_force(p, overlap) / dist;
            *fx = px * scale;
            *fy = py * scale;
        }
    }

    /// Runs `body` with the scratch, computing the pair forces first. A second user at the same
    /// time (a model shared between threads) gets fresh arrays instead of waiting.
    fn with_forces<R>(&self, pos: &[Vec2], body: impl FnOnce(&Scratch) -> R) -> R {
        let run = |s: &mut Scratch| {
            self.gather(pos, s);
            self.pair_forces(s);
            body(s)
        };
        match self.scratch.try_lock() {
            Ok(mut s) => run(&mut s),
            Err(_) => run(&mut Scratch::default()),
        }
    }
}

impl<C: FloatLaw<f32>> ForceTerm for DisplacementContacts<C> {
    fn name(&self) -> &str {
        self.law.name()
    }

    fn accumulate(&self, _t: f64, pos: &[Vec2], _vel: &[Vec2], out: &mut [Vec2]) {
        self.with_forces(pos, |s| {
            for ((&a, &b), (&fx, &fy)) in self.a.iter().zip(&self.b).zip(s.du_x.iter().zip(&s.du_y))
            {
                let f = Vec2::new(f64::from(fx), f64::from(fy));
                out[a as usize] -= f;
                out[b as usize] += f;
            }
        });
    }

    fn potential_energy(&self, pos: &[Vec2]) -> f64 {
        let mut s = Scratch::default();
        self.gather(pos, &mut s);
        (0..self.len())
            .map(|c| {
                let (overlap, ..) = Self::overlap_at(
                    self.sep_x[c],
                    self.sep_y[c],
                    self.sep_norm[c],
                    self.overlap0[c],
                    s.du_x[c],
                    s.du_y[c],
                );
                f64::from(self.law.float_energy(&self.params[c], overlap))
            })
            .sum()
    }

    fn accumulate_force_squares(&self, pos: &[Vec2], out: &mut [f64]) {
        self.with_forces(pos, |s| {
            for ((&a, &b), (&fx, &fy)) in self.a.iter().zip(&self.b).zip(s.du_x.iter().zip(&s.du_y))
            {
                let sq = f64::from(fx).powi(2) + f64::from(fy).powi(2);
                out[a as usize] += sq;
                out[b as usize] += sq;
            }
        });
    }

    fn accumulate_axial_forces(&self, pos: &[Vec2], axis: Vec2, out: &mut [f64]) {
        self.with_forces(pos, |s| {
            for ((&a, &b), (&fx, &fy)) in self.a.iter().zip(&self.b).zip(s.du_x.iter().zip(&s.du_y))
            {
                let v = (f64::from(fx) * axis.x + f64::from(fy) * axis.y).abs();
                out[a as usize] += v;
                out[b as usize] += v;
            }
        });
    }

    fn contact_pairs(&self) -> Vec<[usize; 2]> {
        self.a
            .iter()
            .zip(&self.b)
            .map(|(&a, &b)| [a as usize, b as usize])
            .collect()
    }

    fn clone_box(&self) -> Box<dyn ForceTerm> {
        Box::new(self.clone())
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}
