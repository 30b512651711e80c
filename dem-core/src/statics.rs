//! Static equilibrium under load: particles pressed by pairs of flat walls that push with a
//! given force (or are held in place), solved by Newton's method on the exact Hessian.
//!
//! The unknowns are the particles' free coordinates and, per pressed pair of walls, its
//! half-width `h` (the two walls face each other across a fixed centre, at distance `h` on each
//! side). The equilibrium is a stationary point of
//!
//! ```text
//! Π(x, h) = U(x, h) + Σ_pairs 2 P h
//! ```
//!
//! where `U` is the model's energy plus the pressed walls' contacts and `P` the load on each wall
//! of a pair (work done by the loads as the walls move in). `∂Π/∂x = 0` is force balance at every
//! particle; `∂Π/∂h = 2P − Σ F_wall = 0` says that the two walls together carry `2P`; balance of
//! the particles between them then gives each wall `P`.
//!
//! Why Newton and not a relaxation alone: the particles at the edge of a finite crystal have
//! fewer neighbours than those inside, so the uniformly squeezed lattice is not the equilibrium
//! and every particle moves a little; a relaxation (FIRE, damped dynamics) converges linearly at
//! a rate set by the lowest mode (thousands of steps to 1e-9 in a 20 × 20 crystal), while Newton
//! from the uniform squeeze converges quadratically in a handful of steps. The no-tension rule
//! is an active set: a contact of a law that only pushes and is open at the iterate has zero
//! force and stiffness, so it drops out of both the residual and the Hessian, and it re-enters
//! as soon as a step closes it. Each step solves `H Δ = −∇Π` by conjugate gradients
//! preconditioned by the diagonal; a direction of negative curvature (far from equilibrium, or a
//! buckling mode) falls back to the preconditioned steepest descent, and a backtracking line
//! search keeps `Π` (or, once `Π` changes below its rounding, the residual) decreasing.
use crate::force::{ForceEval, ForceModel};
use crate::linear::Geometric;
use crate::{Body, Contact, DemError, Result, State, Vec2, Wall};

/// How a pair of walls is driven.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WallLoad {
    /// Each wall of the pair pushes with this force, N (> 0); the half-width is an unknown.
    Force(f64),
    /// The walls stay at their given half-width (displacement control).
    Held,
}

/// Two parallel flat walls facing each other across `centre`: the first at `centre − h n`
/// with inward normal `n`, the second at `centre + h n` with inward normal `−n`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallPair {
    /// The point halfway between the walls, m (fixed).
    pub centre: Vec2,
    /// Unit normal of the first wall, pointing into the domain.
    pub normal: Vec2,
    /// Half the distance between the walls, m (the starting guess for a pressed pair).
    pub half_width: f64,
    /// The load.
    pub load: WallLoad,
}

impl WallPair {
    /// The two walls at half-width `h`.
    pub fn walls_at(&self, h: f64) -> [Wall; 2] {
        [
            Wall {
                point: self.centre - self.normal * h,
                normal: self.normal,
            },
            Wall {
                point: self.centre + self.normal * h,
                normal: -self.normal,
            },
        ]
    }
}

/// Particle–wall contacts of pairs of walls that move, all with one law `C`.
#[derive(Debug, Clone)]
pub struct PressedWalls<C: Contact> {
    law: C,
    pairs: Vec<WallPair>,
    /// (particle, pair, side 0 or 1).
    contacts: Vec<(u32, u32, u8)>,
    contact_distance: Vec<f64>,
    params: Vec<C::Params>,
}

impl<C: Contact> PressedWalls<C> {
    /// Every particle of `particles` against both walls of every pair, the walls of material
    /// `wall_body`. Fails on a normal that is not a finite non-zero vector, a half-width that
    /// is not finite, a force load that is not finite and > 0, or a particle out of range.
    pub fn new(
        law: C,
        bodies: &[Body],
        mut pairs: Vec<WallPair>,
        wall_body: &Body,
        particles: &[usize],
    ) -> Result<Self> {
        for p in &mut pairs {
            let len = p.normal.norm();
            if !(len.is_finite() && len > 0.0) {
                return Err(DemError::invalid(
                    "wall pair normal length",
                    len,
                    "must be finite and > 0",
                ));
            }
            p.normal /= len;
            if !p.half_width.is_finite() {
                return Err(DemError::invalid(
                    "wall pair half-width",
                    p.half_width,
                    "must be finite",
                ));
            }
            if let WallLoad::Force(f) = p.load
                && !(f.is_finite() && f > 0.0)
            {
                return Err(DemError::invalid(
                    "wall load",
                    f,
                    "must be finite and > 0 N",
                ));
            }
        }
        let mut out = PressedWalls {
            law,
            pairs,
            contacts: Vec::new(),
            contact_distance: Vec::new(),
            params: Vec::new(),
        };
        for &p in particles {
            let body = bodies.get(p).ok_or(DemError::IndexOutOfRange {
                field: "pressed wall contact",
                index: p,
                count: bodies.len(),
            })?;
            for k in 0..out.pairs.len() {
                for side in 0..2u8 {
                    out.params.push(out.law.pair_params(body, wall_body)?);
                    out.contact_distance
                        .push(out.law.contact_distance(body, wall_body));
                    out.contacts.push((p as u32, k as u32, side));
                }
            }
        }
        Ok(out)
    }

    /// The pairs of walls (at their starting half-widths).
    pub fn pairs(&self) -> &[WallPair] {
        &self.pairs
    }

    /// The law.
    pub fn law(&self) -> &C {
        &self.law
    }

    /// Calls `visit(particle, pair, side, inward normal, overlap, params)` for every contact at
    /// positions `pos` and half-widths `h`.
    fn for_each(
        &self,
        pos: &[Vec2],
        h: &[f64],
        mut visit: impl FnMut(usize, usize, usize, Vec2, f64, &C::Params),
    ) {
        for ((&(p, k, side), &dc), prm) in (self.contacts.iter())
            .zip(&self.contact_distance)
            .zip(&self.params)
        {
            let pair = &self.pairs[k as usize];
            let n = if side == 0 { pair.normal } else { -pair.normal };
            let gap = (pos[p as usize] - pair.centre).dot(&n) + h[k as usize];
            visit(p as usize, k as usize, side as usize, n, dc - gap, prm);
        }
    }
}

/// When to stop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticOptions {
    /// The largest net force allowed on any particle or wall at the solution, N.
    pub tolerance: f64,
    /// Newton steps before giving up.
    pub max_steps: usize,
}

/// A static equilibrium.
#[derive(Debug, Clone)]
pub struct Equilibrium {
    /// The state at equilibrium (velocities zero, time unchanged).
    pub state: State,
    /// Per pair of walls, its half-width at equilibrium, m.
    pub half_widths: Vec<f64>,
    /// Per pair, its two walls at equilibrium (first, second).
    pub walls: Vec<[Wall; 2]>,
    /// Per pair, the force each of its two walls carries (sum of its contact forces), N.
    pub wall_forces: Vec<[f64; 2]>,
    /// The largest net force left on a particle's free coordinates, N.
    pub particle_residual: f64,
    /// The largest `|force carried − load|` of a pressed wall, N.
    pub wall_residual: f64,
    /// Newton steps taken.
    pub steps: usize,
}

impl Equilibrium {
    /// The larger of the particle and wall residuals, N.
    pub fn residual(&self) -> f64 {
        self.particle_residual.max(self.wall_residual)
    }
}

/// The problem: which coordinates move, and the evaluations of `Π`, its gradient and Hessian.
struct Problem<'a, C: Contact> {
    model: &'a ForceModel,
    walls: &'a PressedWalls<C>,
    /// Free coordinates: `2 i + axis`.
    free: Vec<usize>,
    /// Pairs whose half-width is an unknown, with the index of its unknown.
    pressed: Vec<(usize, f64)>,
    base: State,
}

/// `Π`, the gradient over the unknowns, the wall forces and the residuals at one point.
struct Eval {
    energy: f64,
    grad: Vec<f64>,
    wall_forces: Vec<[f64; 2]>,
    particle_residual: f64,
    wall_residual: f64,
}

impl<C: Contact> Problem<'_, C> {
    /// The state and half-widths at unknowns `z`.
    fn unpack(&self, z: &[f64]) -> (State, Vec<f64>) {
        let mut s = self.base.clone();
        {
            let (_, pos, vel, _) = s.kinematics_mut();
            for (&d, &v) in self.free.iter().zip(z) {
                pos[d / 2][d % 2] = v;
            }
            vel.iter_mut().for_each(|v| *v = Vec2::zeros());
        }
        let mut h: Vec<f64> = self.walls.pairs.iter().map(|p| p.half_width).collect();
        for (j, &(k, _)) in self.pressed.iter().enumerate() {
            h[k] = z[self.free.len() + j];
        }
        (s, h)
    }

    fn pack(&self, s: &State, h: &[f64]) -> Vec<f64> {
        let mut z: Vec<f64> = self.free.iter().map(|&d| s.pos()[d / 2][d % 2]).collect();
        z.extend(self.pressed.iter().map(|&(k, _)| h[k]));
        z
    }

    fn eval(&self, z: &[f64]) -> Eval {
        let (s, h) = self.unpack(z);
        let n = s.len();
        let mut f = vec![Vec2::zeros(); n];
        self.model.eval_forces(s.time(), s.pos(), s.vel(), &mut f);
        let mut energy = self.model.potential_energy(&s);
        let mut wall_forces = vec![[0.0; 2]; self.walls.pairs.len()];
        let law = &self.walls.law;
        self.walls
            .for_each(s.pos(), &h, |p, k, side, nrm, overlap, prm| {
                let fc = law.force(prm, overlap);
                energy += law.energy(prm, overlap);
                f[p] += nrm * fc;
                wall_forces[k][side] += fc;
            });
        let mut grad: Vec<f64> = self.free.iter().map(|&d| -f[d / 2][d % 2]).collect();
        let mut wall_residual: f64 = 0.0;
        for &(k, load) in &self.pressed {
            energy += 2.0 * load * h[k];
            grad.push(2.0 * load - wall_forces[k][0] - wall_forces[k][1]);
            for side in wall_forces[k] {
                wall_residual = wall_residual.max((side - load).abs());
            }
        }
        // Per particle, the norm of the net force over its free coordinates.
        let mut sq = vec![0.0; n];
        for (&d, g) in self.free.iter().zip(&grad) {
            sq[d / 2] += g * g;
        }
        let particle_residual = sq.iter().fold(0.0f64, |m, v| m.max(v.sqrt()));
        Eval {
            energy,
            grad,
            wall_forces,
            particle_residual,
            wall_residual,
        }
    }

    /// The Hessian of `Π` over the unknowns at `z`, as an operator, and its diagonal.
    fn hessian(&self, z: &[f64]) -> Result<Operator> {
        let (s, h) = self.unpack(z);
        let mut hm = self.model.hessian(&s, Geometric::Included)?;
        let np = self.walls.pairs.len();
        // Wall contacts: K n nᵀ on the particle, K n between the particle and h, K on h.
        let mut hh = vec![0.0; np];
        let mut couple: Vec<(usize, usize, Vec2)> = Vec::new();
        let law = &self.walls.law;
        self.walls
            .for_each(s.pos(), &h, |p, k, _, nrm, overlap, prm| {
                let kn = law.stiffness(prm, overlap);
                if kn != 0.0 {
                    hm.add_diagonal(p, nrm * nrm.transpose() * kn);
                    hh[k] += kn;
                    couple.push((p, k, nrm * kn));
                }
            });
        let mut slot = vec![usize::MAX; 2 * s.len()];
        for (j, &d) in self.free.iter().enumerate() {
            slot[d] = j;
        }
        let mut wall_slot = vec![usize::MAX; np];
        for (j, &(k, _)) in self.pressed.iter().enumerate() {
            wall_slot[k] = self.free.len() + j;
        }
        let mut diag: Vec<f64> = (self.free.iter())
            .map(|&d| hm.diagonal()[d / 2][(d % 2, d % 2)])
            .collect();
        diag.extend(self.pressed.iter().map(|&(k, _)| hh[k]));
        let couple = (couple.into_iter())
            .filter(|&(_, k, _)| wall_slot[k] != usize::MAX)
            .map(|(p, k, c)| (p, wall_slot[k], c))
            .collect();
        Ok(Operator {
            h: hm,
            slot,
            free: self.free.clone(),
            couple,
            wall_slots: (self.pressed.iter())
                .map(|&(k, _)| (wall_slot[k], hh[k]))
                .collect(),
            diag,
        })
    }
}

/// The Hessian of `Π` restricted to the unknowns.
struct Operator {
    h: crate::Hessian,
    slot: Vec<usize>,
    free: Vec<usize>,
    /// (particle, unknown of h, K n).
    couple: Vec<(usize, usize, Vec2)>,
    /// (unknown of h, Σ K).
    wall_slots: Vec<(usize, f64)>,
    diag: Vec<f64>,
}

impl Operator {
    fn apply(&self, v: &[f64], out: &mut [f64], full_in: &mut [f64], full_out: &mut [f64]) {
        full_in.iter_mut().for_each(|x| *x = 0.0);
        for (&d, &x) in self.free.iter().zip(v) {
            full_in[d] = x;
        }
        self.h.mul_vec(full_in, full_out);
        for (j, &d) in self.free.iter().enumerate() {
            out[j] = full_out[d];
        }
        for &(j, khh) in &self.wall_slots {
            out[j] = khh * v[j];
        }
        for &(p, j, c) in &self.couple {
            for axis in 0..2 {
                let i = self.slot[2 * p + axis];
                if i != usize::MAX {
                    out[i] += c[axis] * v[j];
                    out[j] += c[axis] * v[i];
                }
            }
        }
    }

    /// Solves `H d = −g` by conjugate gradients with the diagonal as preconditioner; on a
    /// direction of negative or zero curvature returns the iterate so far, or the preconditioned
    /// steepest descent if there is none yet.
    fn newton_direction(&self, g: &[f64], full: usize) -> Vec<f64> {
        let n = g.len();
        let inv: Vec<f64> = (self.diag.iter())
            .map(|&d| if d > 0.0 { 1.0 / d } else { 1.0 })
            .collect();
        let (mut fi, mut fo) = (vec![0.0; full], vec![0.0; full]);
        let mut x = vec![0.0; n];
        let mut r: Vec<f64> = g.iter().map(|v| -v).collect();
        let mut zv: Vec<f64> = r.iter().zip(&inv).map(|(a, b)| a * b).collect();
        let mut p = zv.clone();
        let mut rz: f64 = r.iter().zip(&zv).map(|(a, b)| a * b).sum();
        let r0 = dot(&r, &r).sqrt();
        let mut ap = vec![0.0; n];
        for _ in 0..(10 * n).max(50) {
            self.apply(&p, &mut ap, &mut fi, &mut fo);
            let pap = dot(&p, &ap);
            if pap.is_nan() || pap <= 0.0 {
                if x.iter().all(|v| *v == 0.0) {
                    return zv_descent(g, &inv);
                }
                return x;
            }
            let alpha = rz / pap;
            for i in 0..n {
                x[i] += alpha * p[i];
                r[i] -= alpha * ap[i];
            }
            if dot(&r, &r).sqrt() <= 1e-13 * r0 {
                break;
            }
            for i in 0..n {
                zv[i] = r[i] * inv[i];
            }
            let rz_new = dot(&r, &zv);
            let beta = rz_new / rz;
            rz = rz_new;
            for i in 0..n {
                p[i] = zv[i] + beta * p[i];
            }
        }
        x
    }
}

fn zv_descent(g: &[f64], inv: &[f64]) -> Vec<f64> {
    g.iter().zip(inv).map(|(a, b)| -a * b).collect()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Finds the static equilibrium of `model` plus the pressed `walls`, starting from `start` (its
/// positions and the pairs' half-widths are the first guess), with only the coordinates marked
/// in `free` moving (`free[2 i + axis]`; a particle held entirely, such as a striker waiting
/// outside, keeps its position, and a chain can be kept on its axis).
///
/// Stops when the largest net force on a particle and the largest `|force − load|` of a pressed
/// wall are both at most `options.tolerance`; fails with [`DemError::NoEquilibrium`] (giving
/// the residual reached) when `options.max_steps` Newton steps do not get there, a step cannot
/// lower the residual, or the residual stops falling (by 10 % over 4 steps: the floating-point
/// floor of the positions, about `K · ulp(x)` per contact, is above the tolerance).
pub fn solve<C: Contact>(
    model: &ForceModel,
    start: &State,
    free: &[bool],
    walls: &PressedWalls<C>,
    options: StaticOptions,
) -> Result<Equilibrium> {
    if free.len() != 2 * start.len() {
        return Err(DemError::invalid(
            "free coordinates length",
            free.len() as f64,
            "must be twice the number of particles",
        ));
    }
    if !(options.tolerance.is_finite() && options.tolerance > 0.0) {
        return Err(DemError::invalid(
            "equilibrium tolerance",
            options.tolerance,
            "must be finite and > 0 N",
        ));
    }
    let problem = Problem {
        model,
        walls,
        free: (0..free.len()).filter(|&d| free[d]).collect(),
        pressed: (walls.pairs.iter().enumerate())
            .filter_map(|(k, p)| match p.load {
                WallLoad::Force(f) => Some((k, f)),
                WallLoad::Held => None,
            })
            .collect(),
        base: start.clone(),
    };
    let h0: Vec<f64> = walls.pairs.iter().map(|p| p.half_width).collect();
    let mut z = problem.pack(start, &h0);
    let mut e = problem.eval(&z);
    let mut steps = 0;
    // Newton converges quadratically; a residual within 1e3 of the tolerance that no longer
    // falls (by 10 % in 4 steps) has reached the rounding of the positions.
    let (mut best, mut stalled) = (f64::INFINITY, 0);
    let converged = |e: &Eval| e.particle_residual.max(e.wall_residual) <= options.tolerance;
    while !converged(&e) {
        if steps == options.max_steps {
            return Err(no_equilibrium(&e, steps, "too many Newton steps"));
        }
        let res_now = e.particle_residual.max(e.wall_residual);
        if res_now < 0.9 * best || res_now > 1e3 * options.tolerance {
            // Far from the solution the damped steps may raise the residual while Π falls.
            (best, stalled) = (best.min(res_now), 0);
        } else {
            stalled += 1;
            if stalled == 4 {
                return Err(no_equilibrium(
                    &e,
                    steps,
                    "the residual stalled: the tolerance is below the rounding of the positions, \
                     about K·ulp(x) per contact; a larger tolerance, or coordinates nearer the origin",
                ));
            }
        }
        steps += 1;
        let op = problem.hessian(&z)?;
        let d = op.newton_direction(&e.grad, 2 * start.len());
        let slope = dot(&e.grad, &d);
        let res = e.particle_residual.max(e.wall_residual);
        let mut alpha = 1.0;
        let next = loop {
            let trial: Vec<f64> = z.iter().zip(&d).map(|(a, b)| a + alpha * b).collect();
            let et = problem.eval(&trial);
            let lower = et.energy <= e.energy + 1e-4 * alpha * slope;
            let rt = et.particle_residual.max(et.wall_residual);
            // Near the solution Π changes below its own rounding: then the residual decides.
            if (lower && rt.is_finite()) || rt < res {
                break Some((trial, et));
            }
            alpha *= 0.5;
            if alpha < 1e-12 {
                break None;
            }
        };
        match next {
            Some((zt, et)) => {
                z = zt;
                e = et;
            }
            None => return Err(no_equilibrium(&e, steps, "no step lowers the residual")),
        }
    }
    let (mut state, half_widths) = problem.unpack(&z);
    state
        .kinematics_mut()
        .2
        .iter_mut()
        .for_each(|v| *v = Vec2::zeros());
    Ok(Equilibrium {
        state,
        walls: (walls.pairs.iter().zip(&half_widths))
            .map(|(p, &h)| p.walls_at(h))
            .collect(),
        half_widths,
        wall_forces: e.wall_forces,
        particle_residual: e.particle_residual,
        wall_residual: e.wall_residual,
        steps,
    })
}

fn no_equilibrium(e: &Eval, steps: usize, reason: &'static str) -> DemError {
    DemError::NoEquilibrium {
        residual: e.particle_residual.max(e.wall_residual),
        steps,
        reason,
    }
}
