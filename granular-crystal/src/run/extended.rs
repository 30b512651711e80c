//! The extended crystal of Figs. 2–3: `N × N` spheres and the `(N − 1)²` cylindrical intruders,
//! free boundaries, excited symmetrically by equal speeds on the four spheres around the central
//! cylinder; the eq. 3 total compressive force field over time, and the regime it shows
//! ([`crate::analysis::regime`]).
//!
//! **Geometry.** `N` is even, so one cylinder sits at the centre, which is the origin: sphere
//! `(X, Y)` (1-based) sits at `((2X − N − 1) R, (2Y − N − 1) R)` and the cylinder in cell `(i, j)` at
//! `((2i − N) R, (2j − N) R)`, each an integer times `R`, so that both mirror lines (`x = 0`, `y = 0`)
//! and both diagonals map every site exactly onto another. This is the scene of the LAMMPS peer's
//! `in.perf` (`gen_data.py perf N`) translated by `−(N − 1) R` in x and y: same particle order (spheres
//! column by column, then cylinders), same masses, same contacts, same excited spheres
//! `X, Y ∈ {N/2, N/2 + 1}`.
//!
//! **Intruders.** Either a named system (both materials from Table I) or a mass ratio `m_c/m_s` and a
//! stiffness ratio `E_c/E_s` relative to the sphere material: `E_c = (E_c/E_s) E_s`, the Poisson ratio
//! given (default: the sphere's), and the density that gives the mass ratio for the cylinder's volume
//! `π r² 2R`, `ρ_c = (m_c/m_s) m_s / (π r² 2R)`.
//!
//! **Stopping rule** (without `--steps`): every [`SNAPSHOT_EVERY_S`] the total compressive force
//! field is computed; the run stops at the first snapshot where some particle of the *boundary
//! region* (the outer [`BOUNDARY_FRACTION`] of the half-width, at least [`BOUNDARY_MIN_LAYERS`]
//! sphere layers) carries more than [`crate::analysis::regime::FRONT_LEVEL`] × the field's largest force:
//! nothing later is observed, since reflections from the free edges would then mix into the field.
//! The regime is measured on the last snapshot before that one. A cap of [`T_CAP_S`] guards runs
//! whose front never gets there.
use crate::analysis::regime::{Classification, classify_field};
use crate::model::assemble::scale;
use crate::model::error::{AppError, AppResult};
use crate::model::extended::{
    BOUNDARY_FRACTION, BOUNDARY_MIN_LAYERS, ExtendedScene, SNAPSHOT_EVERY_S, T_CAP_S,
};
use crate::model::timestep::{auto_dt, check_step_budget};
use crate::run::active::ActiveStats;
use crate::run::time_loop::ActiveSet;
use crate::run::time_loop::{
    FieldFrame, LoopOutcome, LoopPlan, extended_checks, front_at_boundary,
};
use dem_contacts::{Hertz, TensionCutoff};
use dem_core::{Body, ForceModel, Lattice, Simulation, State};
use dem_core::{SystemBuilder, Vec2};
use dem_integrators::VelocityVerlet;
use dem_lattices::{CYLINDER, SPHERE};
use std::time::Instant;

/// An assembled extended crystal.
#[derive(Debug, Clone)]
pub struct ExtendedSystem {
    /// Initial state.
    pub state: State,
    /// Forces (one Hertz contact list).
    pub model: ForceModel,
    /// Number of contacts.
    pub contacts: usize,
    /// Automatic time step, s.
    pub auto_dt: f64,
    /// Bodies and contact pairs, for [`crate::run::active`].
    pub active: ActiveSet,
}

/// Builds the particles, the contact list and the initial velocities.
pub fn assemble_extended(s: &ExtendedScene) -> AppResult<ExtendedSystem> {
    let lattice = s.lattice();
    let n = s.size as i64;
    let r = s.radius;
    let sphere = Body::sphere(r, s.sphere).map_err(AppError::Model)?;
    let cyl =
        Body::cylinder(lattice.intruder_radius(), 2.0 * r, s.cylinder).map_err(AppError::Model)?;
    let mut b = SystemBuilder::new();
    for x in 1..=n {
        for y in 1..=n {
            let p = Vec2::new((2 * x - n - 1) as f64 * r, (2 * y - n - 1) as f64 * r);
            b.add_particle(sphere, p, Vec2::zeros(), SPHERE)
                .map_err(AppError::Model)?;
        }
    }
    for i in 1..n {
        for j in 1..n {
            let p = Vec2::new((2 * i - n) as f64 * r, (2 * j - n) as f64 * r);
            b.add_particle(cyl, p, Vec2::zeros(), CYLINDER)
                .map_err(AppError::Model)?;
        }
    }
    for k in s.excited() {
        let p = b.positions()[k];
        let v = s.direction.velocity(s.speed, p.x.signum(), p.y.signum());
        b.set_velocity(k, v).map_err(AppError::Model)?;
    }
    let law = TensionCutoff(Hertz);
    let pairs = lattice.contacts();
    // Two kinds of contact only; their scales give the automatic step at the excitation speed.
    let scales = [scale(&law, &sphere, &sphere)?, scale(&law, &sphere, &cyl)?];
    crate::model::damping::add_lattice_contacts_table(&mut b, law, &s.damping, &lattice, 0)?;
    let bodies = b.bodies().to_vec();
    let (state, model) = b.build();
    Ok(ExtendedSystem {
        state,
        model,
        contacts: pairs.len(),
        auto_dt: auto_dt(&scales, s.speed).dt,
        active: ActiveSet {
            bodies,
            pairs,
            grid: lattice.grid(),
            radius: r,
        },
    })
}

/// The time loop of an extended run, all of it: stepping, snapshots, the stopping rule; with
/// [`LoopPlan::active`], [`crate::run::active::time_loop`] (whose statistics come back too).
///
/// It runs on a thread of rayon's pool (the calling thread only waits), so that each parallel
/// region of a step is shared with the thread that opens it instead of handed over to the pool
/// and waited for: two handovers per step were a quarter of a 2-thread `in.perf` run's stepping.
pub fn time_loop(
    sim: &mut Simulation<VelocityVerlet>,
    plan: &LoopPlan,
) -> AppResult<(LoopOutcome, Option<ActiveStats>)> {
    rayon::scope(|_| time_loop_in_pool(sim, plan))
}

fn time_loop_in_pool(
    sim: &mut Simulation<VelocityVerlet>,
    plan: &LoopPlan,
) -> AppResult<(LoopOutcome, Option<ActiveStats>)> {
    if let Some(set) = &plan.active {
        let (out, stats) = crate::run::active::time_loop(sim, plan, set)?;
        return Ok((out, Some(stats)));
    }
    let start = Instant::now();
    let mut frames = Vec::new();
    let snapshot = |sim: &Simulation<VelocityVerlet>| FieldFrame {
        t: sim.state().time(),
        force: sim.model().compressive_force(sim.state()),
    };
    let target = plan.fixed_steps.unwrap_or(plan.max_steps);
    let mut stop_reason = if plan.fixed_steps.is_some() {
        "steps"
    } else {
        "cap"
    };
    if plan.snapshot_every.is_some() {
        frames.push(snapshot(sim));
    }
    while sim.steps() < target {
        crate::model::interrupt::check()?;
        let chunk = plan
            .snapshot_every
            // Without snapshots, chunks short enough for a stop request to be seen within a
            // fraction of a second (the steps are the same: `run` is step by step).
            .unwrap_or(2000)
            .min(target - sim.steps());
        sim.run(chunk, &mut ()).map_err(AppError::Run)?;
        if plan.snapshot_every.is_some() {
            let f = snapshot(sim);
            let reached = plan.fixed_steps.is_none() && front_at_boundary(&f.force, &plan.boundary);
            frames.push(f);
            if reached {
                stop_reason = "boundary";
                break;
            }
        }
    }
    Ok((
        LoopOutcome {
            frames,
            stop_reason,
            wall_time_s: start.elapsed().as_secs_f64(),
            steps: sim.steps(),
        },
        None,
    ))
}

/// The particles of the boundary region: those whose centre is within the outer
/// [`BOUNDARY_FRACTION`] of the half-width (at least [`BOUNDARY_MIN_LAYERS`] sphere layers) of an edge.
pub fn boundary_region(s: &ExtendedScene, pos: &[Vec2]) -> Vec<usize> {
    let half = (s.size - 1) as f64 * s.radius;
    let depth = (BOUNDARY_FRACTION * half).max(BOUNDARY_MIN_LAYERS as f64 * 2.0 * s.radius);
    // Half a radius of slack so that the innermost boundary layer is not lost to rounding.
    let inner = half - depth + 0.5 * s.radius;
    (0..pos.len())
        .filter(|&i| pos[i].x.abs().max(pos[i].y.abs()) >= inner)
        .collect()
}

/// The outcome of an extended run.
#[derive(Debug, Clone)]
pub struct ExtendedRun {
    /// The scene.
    pub scene: ExtendedScene,
    /// Particles.
    pub particles: usize,
    /// Contacts.
    pub contacts: usize,
    /// Step used, s.
    pub dt: f64,
    /// Steps taken.
    pub steps: u64,
    /// Final time, s.
    pub t_end: f64,
    /// Wall time of the time loop, s.
    pub wall_time_s: f64,
    /// Why the run stopped.
    pub stop_reason: &'static str,
    /// Final kinetic energy, J.
    pub kinetic_energy_j: f64,
    /// Final potential energy, J.
    pub potential_energy_j: f64,
    /// Initial (kinetic) energy, J.
    pub initial_energy_j: f64,
    /// Energy dissipated by damped contacts, J (0 without damping).
    pub dissipated_energy_j: f64,
    /// Snapshots of the force field.
    pub frames: Vec<FieldFrame>,
    /// The field the regime was measured on (the last snapshot before the front reached the
    /// boundary region, or the final state without snapshots), and its time.
    pub analysis: FieldFrame,
    /// Regime, metrics, front shape.
    pub classification: Classification,
    /// Initial positions, m.
    pub positions: Vec<Vec2>,
    /// Radii, m.
    pub radii: Vec<f64>,
    /// Species.
    pub species: Vec<u32>,
    /// What the active set saved (`None`: the whole crystal was stepped).
    pub active: Option<ActiveStats>,
    /// Implausible values of the scene ([`ExtendedScene::review`]).
    pub warnings: Vec<String>,
}

/// Runs an extended scene. `snapshots`: record the force field even in a fixed-step run (for the
/// figures and the CSV); an automatically stopped run always records it.
pub fn run_extended(s: &ExtendedScene, snapshots: bool) -> AppResult<ExtendedRun> {
    let warnings = s.review()?;
    let mut sys = assemble_extended(s)?;
    // The extended crystal runs velocity Verlet.
    let dt = s.dt.unwrap_or_else(|| {
        sys.auto_dt
            * crate::model::accuracy_rule::factor(
                "verlet",
                s.accuracy,
                crate::model::accuracy_rule::Contacts::of(s.damping.dissipates()),
            )
    });
    check_step_budget(dt, s.steps.map_or(T_CAP_S, |n| n as f64 * dt))?;
    let positions = sys.state.pos().to_vec();
    let radii = sys.state.radius().to_vec();
    let species = sys.state.species().to_vec();
    let initial_energy_j = sys.model.total_energy(&sys.state);
    let every = ((SNAPSHOT_EVERY_S / dt).round() as u64).max(1);
    let plan = LoopPlan {
        fixed_steps: s.steps,
        max_steps: (T_CAP_S / dt).ceil() as u64,
        snapshot_every: (s.steps.is_none() || snapshots).then_some(every),
        boundary: boundary_region(s, &positions),
        // Moved, not cloned: the crystal's bodies and pairs are not needed again here.
        active: (s.active_set && !s.damping.is_damped()).then(|| std::mem::take(&mut sys.active)),
    };
    let mut sim = Simulation::new(sys.state, sys.model, VelocityVerlet::new(), dt)
        .and_then(|sim| sim.with_checks(extended_checks()))
        .map_err(AppError::Model)?;
    let (out, active) = time_loop(&mut sim, &plan)?;
    let state = sim.state();
    let final_frame = || FieldFrame {
        t: state.time(),
        force: sim.model().compressive_force(state),
    };
    let analysis = match (out.stop_reason, out.frames.len()) {
        ("boundary", k) if k >= 2 => out.frames[k - 2].clone(),
        (_, 0) => final_frame(),
        (_, k) => out.frames[k - 1].clone(),
    };
    let classification = classify_field(2.0 * s.radius, &positions, &analysis.force);
    Ok(ExtendedRun {
        warnings,
        particles: state.len(),
        contacts: sys.contacts,
        dt,
        steps: out.steps,
        t_end: state.time(),
        wall_time_s: out.wall_time_s,
        stop_reason: out.stop_reason,
        kinetic_energy_j: state.kinetic_energy(),
        potential_energy_j: sim.model().potential_energy(state),
        initial_energy_j,
        dissipated_energy_j: sim.stats().dissipated_energy,
        frames: out.frames,
        analysis,
        classification,
        positions,
        radii,
        species,
        active,
        scene: s.clone(),
    })
}
