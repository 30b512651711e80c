//! Simulating only what the wave has reached: the extended crystal's time loop on a growing
//! window of rings around the excitation ([`time_loop`]).
//!
//! **Rings.** A particle's ring is its Chebyshev distance from the centre in lattice cells:
//! `k = round(max(|x|, |y|) / R)` is an integer (spheres odd, cylinders even), ring `⌈k / 2⌉`.
//!
//! **Window.** Only the particles of rings `≤ W` are simulated, as a sub-system built from the same
//! bodies and the contacts among them in their original order, with the particles in their
//! original order: each window particle's force is the same sum, in the same order, as in the full
//! crystal, minus the terms of its contacts with particles outside the window. Outside, nothing is
//! evaluated: a particle there stays at its initial position, and when the window takes it in it is
//! given the state the full run has for it, replayed exactly (the same velocity Verlet updates under
//! its constant initial force, a rounding-level ~ 1e-17 N from the ~ 1e-18 m overlaps of the ideal
//! lattice: its velocity, ~ 1e-18 m/s, does not move its position by one ulp). Without this replay
//! the missing ~ 1e-18 m/s had grown, by the end of the 100-lattice's run, to velocity differences of
//! ~ 1e-11 of the excitation speed; with it, positions come out bit-identical to the full run's.
//!
//! **Growth.** After every step, the particles of the outer [`MARGIN_RINGS`] rings of the window
//! are checked; as soon as one of them has *moved* — a speed above [`SPEED_EPS`] × the excitation
//! speed or a displacement above [`DISPLACEMENT_EPS`] × `R` — the window grows by
//! [`GROWTH_RINGS`] rings and is rebuilt from the current state. What is dropped is therefore
//! only the contact forces between ring `W` and ring `W + 1` while ring `W` is at rest to those
//! thresholds: rounding-level ones, and those of the wave's far precursor (a Hertz force
//! `k δ^{3/2}` at `δ ≤ 1e-14 R` is below 1e-13 N). `tests/active_set.rs` checks that the result equals the full
//! run to 1e-12 of the wave's scale over whole runs.
use crate::model::error::{AppError, AppResult};
use crate::run::time_loop::{
    ActiveSet, FieldFrame, LoopOutcome, LoopPlan, extended_checks, front_at_boundary,
};
use dem_contacts::{Hertz, TensionCutoff};
use dem_core::{
    Body, Contact, ForceModel, GridContacts, GridStructure, Simulation, State, SystemBuilder, Vec2,
};
use dem_integrators::VelocityVerlet;
use std::ops::Range;
use std::time::Instant;

/// Rings at the window's edge watched for motion.
pub const MARGIN_RINGS: usize = 3;
/// Rings added to the window each time it grows. A rebuild costs about one full-crystal step (it
/// filters every contact), and the wave takes some 50 steps per ring, so small growths pay.
pub const GROWTH_RINGS: usize = 4;
/// A watched particle faster than this × the excitation speed has been reached.
pub const SPEED_EPS: f64 = 1e-12;
/// A watched particle displaced by more than this × the sphere radius has been reached.
pub const DISPLACEMENT_EPS: f64 = 1e-14;

/// How much the window saved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ActiveStats {
    /// Particle-steps simulated (window size summed over the steps).
    pub particle_steps: u64,
    /// Particle-steps of the full crystal (particles × steps).
    pub full_particle_steps: u64,
    /// Times the window grew.
    pub growths: u32,
    /// Particles in the final window.
    pub final_window: usize,
}

/// Ring of every particle (see the module docs).
pub fn rings(pos: &[Vec2], radius: f64) -> Vec<usize> {
    pos.iter()
        .map(|p| {
            let k = (p.x.abs().max(p.y.abs()) / radius).round() as usize;
            k.div_ceil(2)
        })
        .collect()
}

/// The full crystal's state with the window's particles in it.
struct Full {
    pos0: Vec<Vec2>,
    state: State,
}

impl Full {
    fn gather(&mut self, members: &[usize], st: &State) {
        let (_, pos, vel, _) = self.state.kinematics_mut();
        for (k, &i) in members.iter().enumerate() {
            pos[i] = st.pos()[k];
            vel[i] = st.vel()[k];
        }
    }

    /// Particles `joining`, outside the window since the start, as the full run has them after
    /// `steps` steps: the same velocity Verlet updates under their constant initial
    /// (rounding-level) forces `f0`. Steps outermost, so that the particles' chains overlap.
    fn replay_at_rest(&mut self, joining: &[usize], f0: &[Vec2], steps: u64, dt: f64) {
        let half = 0.5 * dt;
        // A zero force leaves a particle exactly at rest.
        let moving: Vec<usize> = joining
            .iter()
            .copied()
            .filter(|&i| f0[i] != Vec2::zeros())
            .collect();
        let inv_mass = self.state.inv_mass();
        let kick: Vec<Vec2> = moving
            .iter()
            .map(|&i| f0[i] * (half * inv_mass[i]))
            .collect();
        let mut x: Vec<Vec2> = moving.iter().map(|&i| self.pos0[i]).collect();
        let mut v = vec![Vec2::zeros(); moving.len()];
        // Chunks of particles on rayon's threads (each particle's arithmetic is its own, so the
        // same bits for any thread count).
        use rayon::prelude::*;
        const CHUNK: usize = 64;
        (x.par_chunks_mut(CHUNK)
            .zip(v.par_chunks_mut(CHUNK))
            .zip(kick.par_chunks(CHUNK)))
        .for_each(|((x, v), kick)| {
            for _ in 0..steps {
                for ((x, v), k) in x.iter_mut().zip(v.iter_mut()).zip(kick) {
                    *v += k;
                    *x += *v * dt;
                    *v += k;
                }
            }
        });
        let (_, pos, vel, _) = self.state.kinematics_mut();
        for (j, &i) in moving.iter().enumerate() {
            pos[i] = x[j];
            vel[i] = v[j];
        }
    }
}

type Law = TensionCutoff<Hertz>;
type LawParams = <Law as Contact>::Params;

/// The extended crystal's law with its pair parameters computed once per pair of bodies: a
/// sphere–cylinder pair's takes elliptic integrals, and recomputing them for every contact made
/// each rebuild of the window cost several full-crystal steps. Same parameters, same force code,
/// so the same numbers to the bit.
#[derive(Debug, Clone)]
struct CachedLaw {
    law: Law,
    cache: Vec<(Body, Body, LawParams)>,
}

impl Contact for CachedLaw {
    type Params = LawParams;
    fn name(&self) -> &'static str {
        self.law.name()
    }
    fn pair_params(&self, a: &Body, b: &Body) -> dem_core::Result<LawParams> {
        match self.cache.iter().find(|(x, y, _)| x == a && y == b) {
            Some(&(_, _, p)) => Ok(p),
            None => self.law.pair_params(a, b),
        }
    }
    fn contact_distance(&self, a: &Body, b: &Body) -> f64 {
        self.law.contact_distance(a, b)
    }
    #[inline]
    fn force(&self, params: &LawParams, overlap: f64) -> f64 {
        self.law.force(params, overlap)
    }
    fn energy(&self, params: &LawParams, overlap: f64) -> f64 {
        self.law.energy(params, overlap)
    }
    fn stiffness(&self, params: &LawParams, overlap: f64) -> f64 {
        self.law.stiffness(params, overlap)
    }
    fn compressive_only(&self) -> bool {
        self.law.compressive_only()
    }
}

/// The law with the parameters of every pair of bodies the crystal's contacts join.
fn cached_law(set: &ActiveSet) -> AppResult<CachedLaw> {
    let law = TensionCutoff(Hertz);
    let mut cache: Vec<(Body, Body, LawParams)> = Vec::new();
    for &[a, c] in &set.pairs {
        let (x, y) = (set.bodies[a], set.bodies[c]);
        if !cache.iter().any(|(p, q, _)| *p == x && *q == y) {
            cache.push((x, y, law.pair_params(&x, &y).map_err(AppError::Model)?));
        }
    }
    Ok(CachedLaw { law, cache })
}

/// Where a window's contacts come from: the full crystal's grid term, or (a crystal without a
/// grid term) its contact pairs with the cached law.
enum WindowLaw {
    Grid(GridContacts<Law>),
    Pairs(CachedLaw),
}

impl WindowLaw {
    fn of(sim: &Simulation<VelocityVerlet>, set: &ActiveSet) -> AppResult<Self> {
        match (&set.grid, sim.model().find::<GridContacts<Law>>()) {
            (Some(_), Some(grid)) if sim.model().terms().len() == 1 => {
                Ok(WindowLaw::Grid(grid.clone()))
            }
            _ => Ok(WindowLaw::Pairs(cached_law(set)?)),
        }
    }
}

/// The window of rings `≤ w`: its members (ascending) and its simulation at the current state.
/// With the full crystal's grid term, the window's is cut from it ([`GridContacts::window`]:
/// the same constants, no rebuild from the bodies) and its state from the full one
/// ([`State::subset`]); otherwise both are assembled from the bodies.
fn build_window(
    set: &ActiveSet,
    law: &WindowLaw,
    full: &Full,
    ring: &[usize],
    w: usize,
    dt: f64,
) -> AppResult<(Vec<usize>, Simulation<VelocityVerlet>)> {
    let members: Vec<usize> = (0..ring.len()).filter(|&i| ring[i] <= w).collect();
    let model = match law {
        WindowLaw::Grid(parent) => grid_window(parent, &members),
        WindowLaw::Pairs(_) => None,
    };
    let (state, model) = match model {
        Some(model) => (full.state.subset(&members), model),
        None => assemble_window(set, law, full, &members)?,
    };
    let sim = Simulation::new(state, model, VelocityVerlet::new(), dt)
        .and_then(|s| s.with_checks(extended_checks()))
        .map_err(AppError::Model)?;
    Ok((members, sim))
}

/// The window's force model cut from the full crystal's grid term, when `members` are one
/// rectangle of columns and rows in each block.
fn grid_window(parent: &GridContacts<Law>, members: &[usize]) -> Option<ForceModel> {
    let ranges = window_ranges(parent.structure(), members);
    let (term, window_members) = parent.window(&ranges);
    (window_members == members).then(|| {
        let mut model = ForceModel::new();
        model.push(Box::new(term));
        model
    })
}

/// The window's state and force model assembled from the bodies: its own grid when `members`
/// form one, else the crystal's contacts among them, in their order.
fn assemble_window(
    set: &ActiveSet,
    law: &WindowLaw,
    full: &Full,
    members: &[usize],
) -> AppResult<(State, ForceModel)> {
    let law = match law {
        WindowLaw::Pairs(cached) => cached.clone(),
        WindowLaw::Grid(parent) => CachedLaw {
            law: *parent.law(),
            cache: Vec::new(),
        },
    };
    let mut local = vec![usize::MAX; full.state.len()];
    let mut b = SystemBuilder::new();
    let (pos, vel, species) = (full.state.pos(), full.state.vel(), full.state.species());
    for (k, &i) in members.iter().enumerate() {
        local[i] = k;
        b.add_particle(set.bodies[i], pos[i], vel[i], species[i])
            .map_err(AppError::Model)?;
    }
    match set.grid.as_ref().and_then(|g| sub_grid(g, members)) {
        Some(sub) => b.add_grid_contacts(law, sub),
        None => {
            let pairs: Vec<[usize; 2]> = set
                .pairs
                .iter()
                .filter(|&&[a, c]| local[a] != usize::MAX && local[c] != usize::MAX)
                .map(|&[a, c]| [local[a], local[c]])
                .collect();
            b.add_contacts(law, &pairs)
        }
    }
    .map_err(AppError::Model)?;
    Ok(b.build())
}

/// Per block of `grid`, the smallest rectangle of columns and rows holding its `members`.
fn window_ranges(grid: &GridStructure, members: &[usize]) -> Vec<(Range<usize>, Range<usize>)> {
    grid.blocks
        .iter()
        .map(|blk| {
            let (mut lo, mut hi) = ((usize::MAX, usize::MAX), (0, 0));
            for &m in members {
                if (blk.base..blk.base + blk.len()).contains(&m) {
                    let (i, j) = ((m - blk.base) / blk.rows, (m - blk.base) % blk.rows);
                    lo = (lo.0.min(i), lo.1.min(j));
                    hi = (hi.0.max(i + 1), hi.1.max(j + 1));
                }
            }
            (lo.0.min(hi.0)..hi.0, lo.1.min(hi.1)..hi.1)
        })
        .collect()
}

/// The sub-lattice of `members` (ascending), when they are one rectangle of columns and rows in
/// each block of `grid` (the rings of a centered square are): the window's own grid, numbered
/// like its members.
fn sub_grid(grid: &GridStructure, members: &[usize]) -> Option<GridStructure> {
    let (sub, sub_members) = grid.window(&window_ranges(grid, members));
    (sub_members == members).then_some(sub)
}

/// The window's outer margin: the window indices of its particles in the outer
/// [`MARGIN_RINGS`] rings, ascending, and their initial positions beside them (contiguous, so
/// that the check each step streams through two arrays).
struct Margin {
    index: Vec<usize>,
    pos0: Vec<Vec2>,
}

impl Margin {
    fn of(members: &[usize], ring: &[usize], w: usize, pos0: &[Vec2]) -> Self {
        let inner = w.saturating_sub(MARGIN_RINGS);
        let (index, pos0) = members
            .iter()
            .enumerate()
            .filter(|&(_, &i)| ring[i] > inner)
            .map(|(k, &i)| (k, pos0[i]))
            .unzip();
        Margin { index, pos0 }
    }

    /// True when a particle of the margin has moved (`v_eps2`, `x_eps2`: squared thresholds).
    fn reached(&self, st: &State, v_eps2: f64, x_eps2: f64) -> bool {
        let (pos, vel) = (st.pos(), st.vel());
        (self.index.iter().zip(&self.pos0))
            .any(|(&k, x0)| vel[k].norm_squared() > v_eps2 || (pos[k] - x0).norm_squared() > x_eps2)
    }
}

/// The windowed time loop: the same steps, snapshots (of the full crystal) and stopping rule as
/// [`crate::run::extended::time_loop`]. On return `sim` holds the full crystal's final state (its
/// time is `steps × dt`; its own step count restarts at 0: the outcome's `steps` is the count).
pub fn time_loop(
    sim: &mut Simulation<VelocityVerlet>,
    plan: &LoopPlan,
    set: &ActiveSet,
) -> AppResult<(LoopOutcome, ActiveStats)> {
    let start = Instant::now();
    let dt = sim.dt();
    let st0 = sim.state();
    let n = st0.len();
    let ring = rings(st0.pos(), set.radius);
    let max_ring = ring.iter().copied().max().unwrap_or(0);
    let v_scale = st0.vel().iter().map(|v| v.norm()).fold(0.0f64, f64::max);
    let (v_eps2, x_eps2) = (
        (SPEED_EPS * v_scale).powi(2),
        (DISPLACEMENT_EPS * set.radius).powi(2),
    );
    let mut full = Full {
        pos0: st0.pos().to_vec(),
        state: st0.clone(),
    };
    // Start with every moving particle inside, plus the margin and as much again.
    let moving = (0..n)
        .filter(|&i| st0.vel()[i].norm() > 0.0)
        .map(|i| ring[i])
        .max()
        .unwrap_or(0);
    // The full run's forces on particles at rest: rounding-level, and constant while they rest.
    let f0 = sim.current_forces().to_vec();
    let law = WindowLaw::of(sim, set)?;
    let mut w = (moving + 2 * MARGIN_RINGS).min(max_ring);
    let (mut members, mut win) = build_window(set, &law, &full, &ring, w, dt)?;
    let mut margin = Margin::of(&members, &ring, w, &full.pos0);
    let mut stats = ActiveStats::default();
    let mut frames = Vec::new();
    // Outside the window every particle is where it started, so its field is the initial one
    // (wanted only for snapshots).
    let initial_field = match plan.snapshot_every {
        Some(_) => sim.model().compressive_force(sim.state()),
        None => Vec::new(),
    };
    let snapshot = |members: &[usize], win: &Simulation<VelocityVerlet>, steps: u64| {
        let mut force = initial_field.clone();
        for (k, f) in win
            .model()
            .compressive_force(win.state())
            .into_iter()
            .enumerate()
        {
            force[members[k]] = f;
        }
        FieldFrame {
            t: steps as f64 * dt,
            force,
        }
    };
    let target = plan.fixed_steps.unwrap_or(plan.max_steps);
    let mut stop_reason = if plan.fixed_steps.is_some() {
        "steps"
    } else {
        "cap"
    };
    if plan.snapshot_every.is_some() {
        frames.push(FieldFrame {
            t: 0.0,
            force: initial_field.clone(),
        });
    }
    let mut steps = 0u64;
    while steps < target {
        if steps.is_multiple_of(256) {
            crate::model::interrupt::check()?;
        }
        win.run(1, &mut ()).map_err(AppError::Run)?;
        steps += 1;
        stats.particle_steps += members.len() as u64;
        if w < max_ring && margin.reached(win.state(), v_eps2, x_eps2) {
            full.gather(&members, win.state());
            let old = w;
            w = (w + GROWTH_RINGS).min(max_ring);
            let joining: Vec<usize> = (0..n).filter(|&i| ring[i] > old && ring[i] <= w).collect();
            full.replay_at_rest(&joining, &f0, steps, dt);
            stats.growths += 1;
            (members, win) = build_window(set, &law, &full, &ring, w, dt)?;
            margin = Margin::of(&members, &ring, w, &full.pos0);
        }
        if let Some(every) = plan.snapshot_every
            && (steps.is_multiple_of(every) || steps == target)
        {
            let f = snapshot(&members, &win, steps);
            let reached = plan.fixed_steps.is_none() && front_at_boundary(&f.force, &plan.boundary);
            frames.push(f);
            if reached {
                stop_reason = "boundary";
                break;
            }
        }
    }
    full.gather(&members, win.state());
    let mut state = full.state;
    *state.kinematics_mut().0 = steps as f64 * dt;
    let placeholder = {
        let (s, m) = SystemBuilder::new().build();
        Simulation::new(s, m, VelocityVerlet::new(), dt).map_err(AppError::Model)?
    };
    let (_, model, _) = std::mem::replace(sim, placeholder).into_parts();
    *sim = Simulation::new(state, model, VelocityVerlet::new(), dt)
        .and_then(|s| s.with_checks(extended_checks()))
        .map_err(AppError::Model)?;
    stats.full_particle_steps = n as u64 * steps;
    stats.final_window = members.len();
    Ok((
        LoopOutcome {
            frames,
            stop_reason,
            wall_time_s: start.elapsed().as_secs_f64(),
            steps,
        },
        stats,
    ))
}
