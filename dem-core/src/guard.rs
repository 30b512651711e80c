//! The overlap guard of [`crate::Simulation`]: no two particles overlap unless some contact
//! term acts between them.
//!
//! **What it checks.** A fixed contact list ([`crate::ContactList`], [`crate::GridContacts`])
//! only pushes the pairs it lists; a pair nobody listed passes through itself silently (a
//! striker launched at the edge sphere of a lattice whose pair was not listed). The guard
//! sweeps a cell grid over all particles and stops the run with
//! [`DemError::UnlistedOverlap`] at the first pair (in the sweep's fixed order) that overlaps
//! by more than [`OVERLAP_TOLERANCE`] of its radii sum although no term lists it
//! ([`crate::ForceTerm::contact_pairs`]) or finds it ([`crate::ForceTerm::finds_pair`]).
//!
//! **Why nothing is missed between sweeps.** A sweep also measures `g`, the smallest gap
//! `|x_i − x_j| − (r_i + r_j)` among the unwatched pairs it sees (pairs in no adjacent cells
//! are farther than the cell side `h`, so their gap is at least `h − 2 r_max`, which bounds `g`
//! too). A gap closes no faster than the sum of the two speeds, so if every particle travels a
//! path shorter than `g/2` no unwatched pair can touch. The guard keeps a budget of `g/2` and
//! spends, each step, `v·dt` for a bound `v` on every particle's speed during the step, and
//! sweeps again when the budget is spent; an overlap is then seen at the end of the step that
//! made it, where the forces are evaluated too. The bound `v`:
//!
//! * when the model conserves its energy or accounts for what it dissipates
//!   ([`crate::ForceModel::energy_accounted`]) and no term stores negative energy, kinetic
//!   energy cannot exceed the energy `E = K + U` of the sweep, so no particle is faster than
//!   `√(2E/m_min)`; the guard takes twice that energy (a margin far beyond the energy error a
//!   stable run makes: the energy check stops a run at 1 %), and needs no pass over the
//!   particles between sweeps;
//! * otherwise (gravity, viscous damping, a driving field), or when the energy bound would
//!   spend the budget within [`ENERGY_BOUND_MIN_STEPS`] steps (many moving particles), twice
//!   the largest speed at the ends
//!   of the step (one pass over the velocities per step; the factor two covers the speed
//!   inside a step, which differs from its ends by `O(dt·|a|)`).
//!
//! **Cost.** In a lattice the unlisted pairs are a fraction of a diameter apart (`0.83 R` for
//! the diagonal spheres of the centered-square crystal), so the budget lasts hundreds to
//! thousands of steps: see docs/performance.md.
use crate::cells::CellGrid;
use crate::{DemError, ForceModel, Result, State};
use std::ops::ControlFlow;

/// The overlap the guard tolerates, relative to the sum of the two radii: rounding in
/// positions that just touch (an overlap of 10⁻⁹ of the radii sum under a Hertz law is a force
/// of order 10⁻¹³ of the contact's stiffness times a radius to the 3/2).
pub const OVERLAP_TOLERANCE: f64 = 1e-9;

/// Margin on the energy bound of every particle's kinetic energy (see the module's doc).
const ENERGY_MARGIN: f64 = 2.0;
/// Margin on the largest speed at the step's ends, for the speed inside the step.
const SPEED_MARGIN: f64 = 2.0;
/// The energy bound is kept only while its budget lasts at least this many steps; below, the
/// per-step largest speed is used instead. The energy bound assumes all the energy could
/// gather in the lightest particle, so with many moving particles (a settled packing, the
/// `scaling` benchmark's random velocities) it grows as `√N` and would sweep every few steps,
/// while a sweep costs tens of steps' worth of work and the pass over the velocities a small
/// fraction of one step: the pass then wins by far. Lattices struck by one striker keep the
/// energy bound (thousands of steps a sweep on `in.perf`).
const ENERGY_BOUND_MIN_STEPS: f64 = 200.0;

/// The guard's state: the listed pairs, the searching terms and the path budget.
#[derive(Debug, Clone)]
pub(crate) struct OverlapGuard {
    /// Listed neighbours of particle `i`: `neighbours[offsets[i] .. offsets[i + 1]]`.
    offsets: Vec<u32>,
    neighbours: Vec<u32>,
    /// Indices (in the model) of the terms that search for their contacts.
    searching: Vec<usize>,
    /// Path every particle may still travel before the next sweep, m (< 0: sweep now).
    budget: f64,
    /// A bound on every speed until the next sweep (the energy bound), or `None` for the
    /// per-step largest speed.
    speed_bound: Option<f64>,
    /// The largest speed at the end of the previous step (for the per-step bound).
    last_speed: f64,
    /// The last step's `dt`, s (0 before the first step).
    last_dt: f64,
    sweeps: u64,
}

impl OverlapGuard {
    /// The guard of `model` over `n` particles stepped by `dt`: the listed pairs once (the
    /// model's terms do not change during a simulation), and a sweep due at once.
    pub(crate) fn new(model: &ForceModel, n: usize, dt: f64) -> Self {
        let mut degree = vec![0u32; n + 1];
        let mut pairs = Vec::new();
        let mut searching = Vec::new();
        for (t, term) in model.terms().iter().enumerate() {
            if term.searches() {
                searching.push(t);
                continue;
            }
            for [a, b] in term.contact_pairs() {
                if a < n && b < n {
                    degree[a + 1] += 1;
                    degree[b + 1] += 1;
                    pairs.push([a as u32, b as u32]);
                }
            }
        }
        for i in 0..n {
            degree[i + 1] += degree[i];
        }
        let offsets = degree;
        let mut fill = offsets.clone();
        let mut neighbours = vec![0u32; pairs.len() * 2];
        for [a, b] in pairs {
            for (x, y) in [(a, b), (b, a)] {
                neighbours[fill[x as usize] as usize] = y;
                fill[x as usize] += 1;
            }
        }
        OverlapGuard {
            offsets,
            neighbours,
            searching,
            budget: -1.0,
            speed_bound: None,
            last_speed: 0.0,
            last_dt: dt,
            sweeps: 0,
        }
    }

    /// Sweeps made so far.
    pub(crate) fn sweeps(&self) -> u64 {
        self.sweeps
    }

    /// Makes a sweep due at the next check (after a velocity was set by hand).
    pub(crate) fn reset(&mut self) {
        self.budget = -1.0;
        self.last_speed = 0.0;
    }

    /// True when a term lists the pair or a searching term finds it.
    fn watched(&self, model: &ForceModel, i: usize, j: usize) -> bool {
        let listed = &self.neighbours[self.offsets[i] as usize..self.offsets[i + 1] as usize];
        listed.contains(&(j as u32))
            || (self.searching.iter()).any(|&t| model.terms()[t].finds_pair(i, j))
    }

    /// After a step of `dt` (or before the first, `dt = 0`): the searching terms' faults, then
    /// the budget, and a sweep when it is spent.
    pub(crate) fn check(
        &mut self,
        state: &State,
        model: &ForceModel,
        dt: f64,
        step: u64,
    ) -> Result<()> {
        for &t in &self.searching {
            if let Some(e) = model.terms()[t].fault() {
                return Err(e);
            }
        }
        if dt > 0.0 {
            self.last_dt = dt;
        }
        let speed = match self.speed_bound {
            Some(v) => v,
            None if self.budget < 0.0 => 0.0,
            None => {
                let now = max_speed(state);
                let v = SPEED_MARGIN * now.max(self.last_speed);
                self.last_speed = now;
                v
            }
        };
        self.budget -= speed * dt;
        if self.budget < 0.0 || self.budget.is_nan() {
            self.sweep(state, model, step)?;
        }
        Ok(())
    }

    /// One sweep: the first unwatched overlap is an error; else the smallest unwatched gap
    /// sets the new budget, and the speed bound is renewed.
    fn sweep(&mut self, state: &State, model: &ForceModel, step: u64) -> Result<()> {
        self.sweeps += 1;
        let (pos, radius) = (state.pos(), state.radius());
        let n = state.len();
        let r_max = radius.iter().copied().fold(0.0, f64::max);
        let members: Vec<u32> = (0..n as u32).collect();
        // A cell of three radii: unseen pairs are then at least a radius apart.
        let Some(grid) = CellGrid::new(pos, &members, 3.0 * r_max, 4 * n + 64) else {
            // Not finite (the finiteness check reports it) or no particle: look again next step.
            self.budget = -1.0;
            return Ok(());
        };
        let mut gap_min = grid.h() - 2.0 * r_max;
        let found = grid.for_each_pair(|i, j| {
            let (i, j) = (i.min(j), i.max(j));
            let touch = radius[i] + radius[j];
            let reach = touch + gap_min;
            let d2 = (pos[j] - pos[i]).norm_squared();
            if d2 >= reach * reach || self.watched(model, i, j) {
                return ControlFlow::Continue(());
            }
            let gap = d2.sqrt() - touch;
            if -gap > OVERLAP_TOLERANCE * touch {
                return ControlFlow::Break((i, j, -gap));
            }
            gap_min = gap_min.min(gap.max(0.0));
            ControlFlow::Continue(())
        });
        if let Some((a, b, overlap)) = found {
            return Err(DemError::UnlistedOverlap {
                a,
                b,
                overlap,
                time: state.time(),
                step,
            });
        }
        self.budget = 0.5 * gap_min;
        let (budget, dt) = (self.budget, self.last_dt);
        self.speed_bound = energy_speed_bound(state, model)
            .filter(|&v| dt <= 0.0 || budget >= ENERGY_BOUND_MIN_STEPS * v * dt);
        self.last_speed = max_speed(state);
        Ok(())
    }
}

/// The largest speed, m/s (a NaN velocity is left to the finiteness check). Large states are
/// split over the threads: a maximum is exact, so the result is the same bits for any thread
/// count, and the per-step bound's pass over the velocities stays off the serial path.
fn max_speed(state: &State) -> f64 {
    use rayon::prelude::*;
    // `f64::max` without a branch vectorises.
    let chunk_max = |c: &[crate::Vec2]| c.iter().map(|v| v.norm_squared()).fold(0.0, f64::max);
    let v = state.vel();
    let m = if v.len() >= MAX_SPEED_CHUNK * 4 && rayon::current_num_threads() > 1 {
        v.par_chunks(MAX_SPEED_CHUNK)
            .map(chunk_max)
            .reduce(|| 0.0, f64::max)
    } else {
        chunk_max(v)
    };
    m.sqrt()
}

/// Velocities per task of the parallel largest speed (a few hundred kB: a fork pays off).
const MAX_SPEED_CHUNK: usize = 1 << 15;

/// `√(2·margin·E/m_min)`, a bound on every speed until the next sweep, when the model's energy
/// is conserved or accounted and no term's energy is negative; `None` otherwise.
fn energy_speed_bound(state: &State, model: &ForceModel) -> Option<f64> {
    if !model.energy_accounted() {
        return None;
    }
    let mut energy = state.kinetic_energy();
    for term in model.terms() {
        let u = term.potential_energy(state.pos());
        if u.is_nan() || u < 0.0 {
            return None;
        }
        energy += u;
    }
    let inv_mass_max = state.inv_mass().iter().copied().fold(0.0, f64::max);
    let v = (2.0 * ENERGY_MARGIN * energy * inv_mass_max).sqrt();
    v.is_finite().then_some(v)
}
