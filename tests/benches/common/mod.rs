//! Scenes shared by the criterion suite (`benches/forces.rs`) and the LAMMPS timing example
//! (`examples/lammps_peer.rs`): the 20 × 20 crystal with its striker and the 100 × 100 lattice
//! of the LAMMPS `in.perf` input, both steel–steel; and the restart-timing of stepping benchmarks
//! (also used by `benches/extended_step.rs`).
#![allow(dead_code)] // each target uses a different subset

use dem_contacts::{Hertz, TensionCutoff};
use dem_core::{
    Body, ContactList, ForceModel, Integrator, Lattice, Material, Result, Simulation, State,
    SystemBuilder, Vec2,
};
use dem_integrators::VelocityVerlet;
use dem_lattices::{CYLINDER, CenteredSquare};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Sphere radius of the experiment, m (19.05 mm diameter).
pub const R: f64 = 19.05e-3 / 2.0;
/// Steel striker speed, m/s (physics.md).
pub const STRIKER_SPEED: f64 = 0.73;
/// Speed of the four central spheres of the LAMMPS `in.perf` scene, m/s.
pub const PERF_SPEED: f64 = 0.5;

/// The contact law of every scene here: one list, shapes pick the Hertz variant.
pub type Law = TensionCutoff<Hertz>;

/// A system ready to run, with its sizes for per-particle and per-contact figures.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The state at time 0.
    pub state: State,
    /// The force model.
    pub model: ForceModel,
    /// Number of candidate contacts (the length of the contact list).
    pub contacts: usize,
}

impl Scene {
    /// Number of particles.
    pub fn particles(&self) -> usize {
        self.state.len()
    }
}

/// Stainless steel 316 (Table I).
pub fn steel() -> Material {
    Material::new(8000.0, 193e9, 0.30).expect("valid material")
}

fn lattice_builder(lattice: &CenteredSquare, m: Material) -> Result<SystemBuilder> {
    let mut b = SystemBuilder::new();
    b.add_lattice(lattice, Vec2::zeros(), |_, site| {
        if site.species == CYLINDER {
            Body::cylinder(site.radius, 2.0 * R, m)
        } else {
            Body::sphere(site.radius, m)
        }
    })?;
    Ok(b)
}

/// Builds a centered-square steel–steel scene with the library's Hertz laws.
fn scene_with<L: dem_core::Contact>(
    lattice: &CenteredSquare,
    law: L,
    extra: impl FnOnce(&mut SystemBuilder, &mut Vec<[usize; 2]>) -> Result<()>,
) -> Result<Scene> {
    let mut b = lattice_builder(lattice, steel())?;
    let mut pairs = lattice.contacts();
    extra(&mut b, &mut pairs)?;
    b.add_contacts(law, &pairs)?;
    let contacts = pairs.len();
    let (state, model) = b.build();
    Ok(Scene {
        state,
        model,
        contacts,
    })
}

/// The 20 × 20 crystal struck by a steel sphere at 0.73 m/s, centred between edge spheres
/// Y10 and Y11 and just touching both (the striker is the last particle).
pub fn crystal20_with<L: dem_core::Contact>(law: L) -> Result<Scene> {
    let lattice = CenteredSquare::new(20, 20, R);
    scene_with(&lattice, law, |b, pairs| {
        let striker = b.add_particle(
            Body::sphere(R, steel())?,
            Vec2::new(-3f64.sqrt() * R, 19.0 * R),
            Vec2::new(STRIKER_SPEED, 0.0),
            0,
        )?;
        pairs.push([striker, lattice.sphere_index(1, 10).expect("edge sphere")]);
        pairs.push([striker, lattice.sphere_index(1, 11).expect("edge sphere")]);
        Ok(())
    })
}

/// [`crystal20_with`] and the library law.
pub fn crystal20() -> Scene {
    crystal20_with(TensionCutoff(Hertz)).expect("valid crystal")
}

/// The `n × n` lattice of the LAMMPS `in.perf` input (n even): the four spheres around the
/// central cylinder start at 0.5 m/s radially outward, everything else at rest.
pub fn perf_with<L: dem_core::Contact>(n: usize, law: L) -> Result<Scene> {
    let lattice = CenteredSquare::new(n, n, R);
    scene_with(&lattice, law, |b, _| {
        let c = n / 2;
        let s = PERF_SPEED / 2f64.sqrt();
        for (x, sx) in [(c, -1.0), (c + 1, 1.0)] {
            for (y, sy) in [(c, -1.0), (c + 1, 1.0)] {
                let i = lattice.sphere_index(x, y).expect("central sphere");
                b.set_velocity(i, Vec2::new(sx * s, sy * s))?;
            }
        }
        Ok(())
    })
}

/// [`perf`] with its contacts sorted by their lower particle index (sphere–cylinder contacts
/// interleaved with the sphere–sphere ones instead of after them), to measure locality.
pub fn perf_sorted(n: usize) -> Scene {
    let lattice = CenteredSquare::new(n, n, R);
    let base = perf(n);
    let mut b = lattice_builder(&lattice, steel()).expect("valid lattice");
    for (i, v) in base.state.vel().iter().enumerate() {
        b.set_velocity(i, *v).expect("valid velocity");
    }
    let mut pairs = lattice.contacts();
    pairs.sort_by_key(|&[a, c]| (a.min(c), a.max(c)));
    b.add_contacts(TensionCutoff(Hertz), &pairs)
        .expect("valid pairs");
    let contacts = pairs.len();
    let (state, model) = b.build();
    Scene {
        state,
        model,
        contacts,
    }
}

/// [`perf_with`] and the library law.
pub fn perf(n: usize) -> Scene {
    perf_with(n, TensionCutoff(Hertz)).expect("valid lattice")
}

/// The state after `steps` velocity Verlet steps of `dt` from the scene's initial state.
pub fn advanced(scene: &Scene, steps: u64, dt: f64) -> State {
    let mut state = scene.state.clone();
    let mut integ = VelocityVerlet::new();
    for _ in 0..steps {
        integ.step(&scene.model, &mut state, dt);
    }
    state
}

/// Contacts with a positive overlap in `state` (the ones the wave has reached).
pub fn active_contacts(scene: &Scene, state: &State) -> usize {
    let list = scene
        .model
        .find::<ContactList<Law>>()
        .expect("the scene has one Hertz contact list");
    (0..list.len())
        .filter(|&c| list.overlap(c, state.pos()) > 0.0)
        .count()
}

/// Stepping benchmarks restart from their starting state every this many steps (outside the
/// timing), so that the measured state stays close to the named one however many iterations
/// criterion asks for.
pub const RESTART_EVERY: u64 = 100;

/// Times `iters` steps of `start` (its checks included), restarting from it every
/// [`RESTART_EVERY`] steps; on a thread of rayon's pool, as the CLI steps (see
/// `granular_crystal::run::extended::time_loop`).
pub fn time_simulation_steps<I: Integrator + Sync>(start: &Simulation<I>, iters: u64) -> Duration {
    rayon::scope(|_| time_steps_in_pool(start, iters))
}

fn time_steps_in_pool<I: Integrator>(start: &Simulation<I>, iters: u64) -> Duration {
    let mut total = Duration::ZERO;
    let mut done = 0;
    while done < iters {
        let mut sim = start.clone();
        let chunk = (iters - done).min(RESTART_EVERY);
        let t = Instant::now();
        for _ in 0..chunk {
            black_box(&mut sim).step().expect("a stable run");
        }
        total += t.elapsed();
        done += chunk;
    }
    total
}
