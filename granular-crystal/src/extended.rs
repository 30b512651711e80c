//! The extended crystal of Figs. 2–3: `N × N` spheres and the `(N − 1)²` cylindrical intruders,
//! free boundaries, excited symmetrically by equal speeds on the four spheres around the central
//! cylinder; the eq. 3 total compressive force field over time, and the regime it shows
//! ([`crate::regime`]).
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
//! sphere layers) carries more than [`crate::regime::FRONT_LEVEL`] × the field's largest force:
//! nothing later is observed, since reflections from the free edges would then mix into the field.
//! The regime is measured on the last snapshot before that one. A cap of [`T_CAP_S`] guards runs
//! whose front never gets there.
use crate::active::{ActiveSet, ActiveStats};
use crate::error::{AppError, AppResult, num, positive};
use crate::materials::MaterialTable;
use crate::regime::{Classification, FRONT_LEVEL, classify};
use crate::scene::{SYSTEMS, system_names};
use crate::timestep::{auto_dt, check_step_budget};
use dem_contacts::{Hertz, HertzParams, TensionCutoff};
use dem_core::{Body, Checks, Contact, ForceModel, Lattice, Material, Simulation, State};
use dem_core::{SystemBuilder, Vec2};
use dem_integrators::VelocityVerlet;
use dem_lattices::{CYLINDER, CenteredSquare, SPHERE};
use std::time::Instant;

/// Default size `N` (spheres per side): 70 × 70 spheres + 69 × 69 cylinders = 9,661 particles, the
/// paper's "about 10 000".
pub const DEFAULT_SIZE: usize = 70;
/// Default speed of the four excited spheres, m/s (the LAMMPS peer's `in.perf`).
pub const DEFAULT_SPEED: f64 = 0.5;
/// Sphere radius, m (19.05 mm diameter, as in the experiments).
pub const SPHERE_RADIUS: f64 = 19.05e-3 / 2.0;
/// Time between force-field snapshots of an automatically stopped run, s. About a tenth of the
/// time a steel-chain pulse needs to cross one sphere (19 mm at ~ 500 m/s), so the front moves by
/// well under one particle between snapshots.
pub const SNAPSHOT_EVERY_S: f64 = 5e-6;
/// Outer fraction of the half-width that counts as the boundary region.
pub const BOUNDARY_FRACTION: f64 = 0.2;
/// The boundary region is at least this many sphere layers deep (small test lattices).
pub const BOUNDARY_MIN_LAYERS: usize = 2;
/// Hard cap on the simulated time of an automatically stopped run, s: ten times the time a pulse at
/// the slowest wave speed of the map's corners (~ 100 m/s) needs to cross a 70-lattice.
pub const T_CAP_S: f64 = 0.02;
/// Largest size accepted (a 1000 × 1000 crystal already has two million particles).
pub const MAX_SIZE: usize = 1000;

/// Direction of the four excited spheres' initial velocities.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// Radially outward, along the diagonals (away from the central cylinder): the default.
    Outward,
    /// Radially inward (towards the central cylinder).
    Inward,
    /// Along ±x, away from the centre (a push along the lattice rows).
    AxisX,
    /// Along ±y, away from the centre.
    AxisY,
}

impl Direction {
    /// Parses `outward`, `inward`, `x` or `y`.
    pub fn parse(field: &str, s: &str) -> AppResult<Self> {
        match s {
            "outward" => Ok(Direction::Outward),
            "inward" => Ok(Direction::Inward),
            "x" => Ok(Direction::AxisX),
            "y" => Ok(Direction::AxisY),
            _ => Err(AppError::invalid(field, s, "outward, inward, x, y")),
        }
    }
    /// The name as parsed.
    pub fn name(self) -> &'static str {
        match self {
            Direction::Outward => "outward",
            Direction::Inward => "inward",
            Direction::AxisX => "x",
            Direction::AxisY => "y",
        }
    }
    /// Velocity of a sphere whose centre is in the quadrant of signs `(sx, sy)` (each ±1).
    fn velocity(self, speed: f64, sx: f64, sy: f64) -> Vec2 {
        let d = speed / std::f64::consts::SQRT_2;
        match self {
            Direction::Outward => Vec2::new(sx * d, sy * d),
            Direction::Inward => Vec2::new(-sx * d, -sy * d),
            Direction::AxisX => Vec2::new(sx * speed, 0.0),
            Direction::AxisY => Vec2::new(0.0, sy * speed),
        }
    }
}

/// An extended-crystal scene, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct ExtendedScene {
    /// Name for messages and summaries (the system, or `m<mass>-k<stiffness>`).
    pub name: String,
    /// Spheres per side, even, ≥ 4.
    pub size: usize,
    /// Sphere radius, m.
    pub radius: f64,
    /// Sphere material name.
    pub sphere_name: String,
    /// Sphere material.
    pub sphere: Material,
    /// Intruder material (named, or derived from the ratios).
    pub cylinder: Material,
    /// `m_c/m_s`.
    pub mass_ratio: f64,
    /// `E_c/E_s`.
    pub stiffness_ratio: f64,
    /// Speed of the four excited spheres, m/s.
    pub speed: f64,
    /// Their direction.
    pub direction: Direction,
    /// Time step, s (`None`: automatic).
    pub dt: Option<f64>,
    /// Exactly this many steps (`None`: stop when the front reaches the boundary region).
    pub steps: Option<u64>,
    /// Simulate only the rings the wave has reached ([`crate::active`]); `false`: the whole
    /// crystal every step.
    pub active_set: bool,
}

/// Checks an extended-crystal size: even, 4..=[`MAX_SIZE`].
pub fn check_size(field: &str, n: usize) -> AppResult<usize> {
    if n < 4 || !n.is_multiple_of(2) || n > MAX_SIZE {
        return Err(AppError::invalid(
            field,
            n,
            format!("an even integer in 4..={MAX_SIZE} (one cylinder at the centre)"),
        ));
    }
    Ok(n)
}

/// Checks a ratio: finite and > 0.
pub fn check_ratio(field: &str, v: f64) -> AppResult<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(AppError::invalid(field, num(v), "a finite number > 0"))
    }
}

/// Mass of a sphere of radius `r` and of the intruder (radius `(√2−1) r`, height `2r`) per unit
/// density: the ratio of the two volumes converts a mass ratio into a density.
fn volumes(r: f64) -> (f64, f64) {
    let rc = (std::f64::consts::SQRT_2 - 1.0) * r;
    (
        4.0 / 3.0 * std::f64::consts::PI * r.powi(3),
        std::f64::consts::PI * rc * rc * 2.0 * r,
    )
}

impl ExtendedScene {
    /// A scene of one of the paper's four systems.
    pub fn for_system(system: &str, size: usize) -> AppResult<Self> {
        let (name, s, c) = SYSTEMS
            .iter()
            .find(|s| s.0 == system)
            .ok_or_else(|| AppError::invalid("--system", system, system_names()))?;
        let table = MaterialTable::default();
        let sphere = table.get("--system", s)?;
        let cylinder = table.get("--system", c)?;
        let (vs, vc) = volumes(SPHERE_RADIUS);
        Ok(ExtendedScene {
            name: name.to_string(),
            size: check_size("--size", size)?,
            radius: SPHERE_RADIUS,
            sphere_name: s.to_string(),
            sphere,
            cylinder,
            mass_ratio: cylinder.density * vc / (sphere.density * vs),
            stiffness_ratio: cylinder.youngs_modulus / sphere.youngs_modulus,
            speed: DEFAULT_SPEED,
            direction: Direction::Outward,
            dt: None,
            steps: None,
            active_set: true,
        })
    }

    /// A scene with intruders of the given ratios to the sphere material `sphere_name`;
    /// `poisson` is the intruders' Poisson ratio (default: the sphere's).
    pub fn for_ratios(
        sphere_name: &str,
        mass_ratio: f64,
        stiffness_ratio: f64,
        poisson: Option<f64>,
        size: usize,
    ) -> AppResult<Self> {
        let table = MaterialTable::default();
        let sphere = table.get("--sphere-material", sphere_name)?;
        let mass_ratio = check_ratio("--mass-ratio", mass_ratio)?;
        let stiffness_ratio = check_ratio("--stiffness-ratio", stiffness_ratio)?;
        let nu = poisson.unwrap_or(sphere.poisson_ratio);
        if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
            return Err(AppError::invalid(
                "--intruder-poisson",
                num(nu),
                "a number in (-1, 0.5)",
            ));
        }
        let (vs, vc) = volumes(SPHERE_RADIUS);
        let density = mass_ratio * sphere.density * vs / vc;
        let cylinder = Material::new(density, stiffness_ratio * sphere.youngs_modulus, nu)
            .map_err(AppError::Model)?;
        Ok(ExtendedScene {
            name: format!("m{mass_ratio}-k{stiffness_ratio}"),
            size: check_size("--size", size)?,
            radius: SPHERE_RADIUS,
            sphere_name: table.canonical_name(sphere_name),
            sphere,
            cylinder,
            mass_ratio,
            stiffness_ratio,
            speed: DEFAULT_SPEED,
            direction: Direction::Outward,
            dt: None,
            steps: None,
            active_set: true,
        })
    }

    /// Sets the excitation (speed checked > 0).
    pub fn with_excitation(mut self, speed: f64, direction: Direction) -> AppResult<Self> {
        self.speed = positive("--speed", speed, "m/s")?;
        self.direction = direction;
        Ok(self)
    }

    /// Particle indices of the four excited spheres (`X, Y ∈ {N/2, N/2 + 1}`).
    pub fn excited(&self) -> [usize; 4] {
        let c = self.size / 2;
        let l = self.lattice();
        [(c, c), (c, c + 1), (c + 1, c), (c + 1, c + 1)]
            .map(|(x, y)| l.sphere_index(x, y).expect("inside"))
    }

    /// The lattice (its particle order and contacts).
    pub fn lattice(&self) -> CenteredSquare {
        CenteredSquare::new(self.size, self.size, self.radius)
    }
}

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
    /// Bodies and contact pairs, for [`crate::active`].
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
    let scale = |a: &Body, c: &Body| -> AppResult<crate::assemble::ContactScale> {
        let p: HertzParams = law.pair_params(a, c).map_err(AppError::Model)?;
        Ok(crate::assemble::ContactScale {
            k: p.k,
            mu: a.mass * c.mass / (a.mass + c.mass),
        })
    };
    let scales = [scale(&sphere, &sphere)?, scale(&sphere, &cyl)?];
    b.add_lattice_contacts(law, &lattice, 0)
        .map_err(AppError::Model)?;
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

/// What the time loop is asked to do.
#[derive(Debug, Clone)]
pub struct LoopPlan {
    /// Exactly this many steps (no stopping rule); `None`: stop at the boundary region.
    pub fixed_steps: Option<u64>,
    /// Most steps of an automatically stopped run (the cap).
    pub max_steps: u64,
    /// Snapshot the force field every this many steps (`None`: never).
    pub snapshot_every: Option<u64>,
    /// Particles of the boundary region.
    pub boundary: Vec<usize>,
    /// Step only the window the wave has reached ([`crate::active`]); `None`: everything.
    pub active: Option<ActiveSet>,
}

/// One snapshot of the eq. 3 total compressive force field.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldFrame {
    /// Time, s.
    pub t: f64,
    /// Per particle, N.
    pub force: Vec<f64>,
}

/// What the time loop gives back.
#[derive(Debug, Clone)]
pub struct LoopOutcome {
    /// Snapshots, in time order (the last one is where the front reached the boundary region, when
    /// it did).
    pub frames: Vec<FieldFrame>,
    /// `"steps"` (fixed count), `"boundary"` (front reached the boundary region) or `"cap"`.
    pub stop_reason: &'static str,
    /// Wall time of the loop, s.
    pub wall_time_s: f64,
    /// Steps taken.
    pub steps: u64,
}

/// True when the front has reached the boundary region in this field.
pub fn front_at_boundary(force: &[f64], boundary: &[usize]) -> bool {
    let max = force.iter().cloned().fold(0.0f64, f64::max);
    max > 0.0 && boundary.iter().any(|&i| force[i] > FRONT_LEVEL * max)
}

/// The checks of an extended run's simulation.
pub fn extended_checks() -> Checks {
    Checks {
        finite_every: 100,
        energy_every: 0,
        energy_tolerance: 1e-2,
    }
}

/// The time loop of an extended run, all of it: stepping, snapshots, the stopping rule; with
/// [`LoopPlan::active`], [`crate::active::time_loop`] (whose statistics come back too).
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
        let (out, stats) = crate::active::time_loop(sim, plan, set)?;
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
        let chunk = plan
            .snapshot_every
            .unwrap_or(target)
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
}

/// Runs an extended scene. `snapshots`: record the force field even in a fixed-step run (for the
/// figures and the CSV); an automatically stopped run always records it.
pub fn run_extended(s: &ExtendedScene, snapshots: bool) -> AppResult<ExtendedRun> {
    let sys = assemble_extended(s)?;
    let dt = s.dt.unwrap_or(sys.auto_dt);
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
        active: s.active_set.then(|| sys.active.clone()),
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
    let classification = classify(s, &positions, &analysis.force);
    Ok(ExtendedRun {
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

/// `summary.json` of an extended run.
pub fn extended_summary(r: &ExtendedRun) -> serde_json::Value {
    let s = &r.scene;
    let c = &r.classification;
    let mat = |m: &Material| serde_json::json!({"density_kg_m3": m.density, "youngs_modulus_pa": m.youngs_modulus, "poisson_ratio": m.poisson_ratio});
    let e_final = r.kinetic_energy_j + r.potential_energy_j;
    serde_json::json!({
        "scene": s.name,
        "size": s.size,
        "mass_ratio": s.mass_ratio,
        "stiffness_ratio": s.stiffness_ratio,
        "materials": {"sphere": mat(&s.sphere), "sphere_name": s.sphere_name, "cylinder": mat(&s.cylinder)},
        "excitation": {"speed_m_s": s.speed, "direction": s.direction.name(), "spheres": s.excited()},
        "regime": c.regime.name(),
        "front_shape": c.shape.name(),
        "metrics": c.metrics,
        "analysis_time_s": r.analysis.t,
        "particles": r.particles,
        "contacts": r.contacts,
        "steps": r.steps,
        "dt_s": r.dt,
        "t_end_s": r.t_end,
        "stop_reason": r.stop_reason,
        "wall_time_s": r.wall_time_s,
        "kinetic_energy_j": r.kinetic_energy_j,
        "potential_energy_j": r.potential_energy_j,
        "initial_energy_j": r.initial_energy_j,
        "energy_error": if r.initial_energy_j > 0.0 { (e_final - r.initial_energy_j).abs() / r.initial_energy_j } else { 0.0 },
        "snapshot_times_s": r.frames.iter().map(|f| f.t).collect::<Vec<_>>(),
        "active_set": r.active.map(|a| serde_json::json!({
            "particle_steps": a.particle_steps,
            "full_particle_steps": a.full_particle_steps,
            "fraction": a.particle_steps as f64 / a.full_particle_steps.max(1) as f64,
            "growths": a.growths,
            "final_window": a.final_window,
        })),
        "definitions": crate::regime::DEFINITIONS,
    })
}

/// What `extended` writes.
#[derive(Debug, Clone, Default)]
pub struct OutputChoice {
    /// Only `summary.json` (the benchmark form).
    pub summary_only: bool,
    /// Figures of the force field.
    pub figures: bool,
    /// Times at which to write the field (default: four snapshots up to the analysis time).
    pub field_times: Vec<f64>,
}

/// The snapshots nearest to `times` (each once, in time order); default: the snapshots nearest to
/// 1/4, 1/2, 3/4 and 1 of the analysis time.
pub fn frames_at<'a>(r: &'a ExtendedRun, times: &[f64]) -> Vec<&'a FieldFrame> {
    if r.frames.is_empty() {
        return vec![&r.analysis];
    }
    let defaults: Vec<f64>;
    let times = if times.is_empty() {
        defaults = [0.25, 0.5, 0.75, 1.0]
            .iter()
            .map(|f| f * r.analysis.t)
            .collect();
        &defaults
    } else {
        times
    };
    let mut idx: Vec<usize> = times
        .iter()
        .map(|&t| {
            (0..r.frames.len())
                .min_by(|&a, &b| {
                    (r.frames[a].t - t)
                        .abs()
                        .total_cmp(&(r.frames[b].t - t).abs())
                })
                .expect("frames not empty")
        })
        .collect();
    idx.sort_unstable();
    idx.dedup();
    idx.into_iter().map(|i| &r.frames[i]).collect()
}

/// `force_field.csv`: `t_s,particle,species,x_m,y_m,force_n` at the chosen snapshots (initial
/// positions).
pub fn field_csv(r: &ExtendedRun, frames: &[&FieldFrame]) -> String {
    use std::fmt::Write as _;
    let mut s = String::from("t_s,particle,species,x_m,y_m,force_n\n");
    for f in frames {
        for (i, &v) in f.force.iter().enumerate() {
            let p = r.positions[i];
            let sp = if r.species[i] == CYLINDER {
                "cylinder"
            } else {
                "sphere"
            };
            writeln!(s, "{:e},{i},{sp},{:e},{:e},{:e}", f.t, p.x, p.y, v).expect("string");
        }
    }
    s
}

/// Runs an extended scene and writes `summary.json` (and unless `summary_only` the force field CSV
/// and figures) into `out`, atomically.
pub fn run_and_write_extended(
    s: &ExtendedScene,
    out: &std::path::Path,
    choice: &OutputChoice,
) -> AppResult<ExtendedRun> {
    let dir = crate::output::OutDir::prepare(out)?;
    let r = run_extended(s, !choice.summary_only)?;
    dir.write(
        "summary.json",
        serde_json::to_string_pretty(&extended_summary(&r))
            .expect("serialisable")
            .as_bytes(),
    )?;
    if !choice.summary_only {
        let frames = frames_at(&r, &choice.field_times);
        dir.write("force_field.csv", field_csv(&r, &frames).as_bytes())?;
        if choice.figures {
            crate::regime_figures::extended_figures(&r, &frames, &dir)?;
        }
    }
    dir.commit()?;
    Ok(r)
}
