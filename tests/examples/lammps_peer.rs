//! The two LAMMPS peer scenes (`../shared/peers/lammps`), run by this code for a side-by-side
//! timing and a check that both codes compute the same motion.
//!
//! ```sh
//! cargo build --release -p dem-tests --example lammps_peer
//! target/release/examples/lammps_peer perf      # in.perf: 100 × 100, 5000 steps of 1e-6 s
//! target/release/examples/lammps_peer crystal   # in.crystal steel-steel, dt 1e-6, 2 ms
//! ```
//!
//! Options after the scene: `--steps N` (default 5000 for `perf`, 2000 for `crystal`),
//! `--given-k` (use the peer's rounded stiffnesses `k_ss = 9.757581e9`, `k_cs = 1.046900e10`
//! instead of the library's, so that the final kinetic energy can be compared with LAMMPS's
//! thermo output to many digits), `--no-checks` (no finiteness/energy checks, like LAMMPS),
//! `--every N` (print the kinetic energy every N steps, as LAMMPS's `thermo N`; it is printed
//! from inside the timed loop, so leave it off for timings).
//!
//! Both scenes use velocity Verlet through `Simulation::run`, like LAMMPS's `fix nve`. Printed:
//! the time of the stepping loop alone (LAMMPS's "Loop time"), ns per particle-step and the final
//! kinetic energy in LAMMPS's `%.10e` format.

#[path = "../benches/common/mod.rs"]
mod common;

use common::{Scene, crystal20_with, perf_with};
use dem_contacts::{Hertz, TensionCutoff};
use dem_core::{
    Body, Checks, Contact, DemError, ForceModel, Observer, Result, Shape, Simulation, State, Vec2,
};
use dem_integrators::VelocityVerlet;
use std::time::Instant;

/// Hertz with the peer's stiffness constants (rounded to 7 digits in its `params.py`), picked by
/// the shapes as [`Hertz`] does; compressive only.
#[derive(Debug, Clone, Copy)]
struct PeerHertz;

const K_SS: f64 = 9.757581e9;
const K_CS: f64 = 1.046900e10;

impl Contact for PeerHertz {
    type Params = f64;
    fn name(&self) -> &'static str {
        "hertz (peer constants)"
    }
    fn pair_params(&self, a: &Body, b: &Body) -> Result<f64> {
        match (a.shape, b.shape) {
            (Shape::Sphere, Shape::Sphere) => Ok(K_SS),
            (Shape::Sphere, Shape::Cylinder { .. }) | (Shape::Cylinder { .. }, Shape::Sphere) => {
                Ok(K_CS)
            }
            _ => Err(DemError::IncompatibleShapes {
                law: "hertz (peer constants)",
                a: a.shape,
                b: b.shape,
            }),
        }
    }
    #[inline(always)]
    fn force(&self, k: &f64, overlap: f64) -> f64 {
        if overlap > 0.0 {
            k * overlap * overlap.sqrt()
        } else {
            0.0
        }
    }
    #[inline(always)]
    fn energy(&self, k: &f64, overlap: f64) -> f64 {
        if overlap > 0.0 {
            0.4 * k * overlap * overlap * overlap.sqrt()
        } else {
            0.0
        }
    }
    #[inline(always)]
    fn stiffness(&self, k: &f64, overlap: f64) -> f64 {
        if overlap > 0.0 {
            1.5 * k * overlap.sqrt()
        } else {
            0.0
        }
    }
    fn compressive_only(&self) -> bool {
        true
    }
}

/// Prints the kinetic energy every `every` steps, in LAMMPS's thermo format.
struct KineticEnergyLog {
    every: u64,
}

impl Observer for KineticEnergyLog {
    fn wants(&self, step: u64) -> bool {
        self.every > 0 && step.is_multiple_of(self.every)
    }
    fn observe(&mut self, step: u64, state: &State, _: &[Vec2], _: &ForceModel) {
        println!("step {step} KE {:.10e}", state.kinetic_energy());
    }
}

fn usage() -> ! {
    eprintln!("usage: lammps_peer perf|crystal [--steps N] [--given-k] [--no-checks] [--every N]");
    std::process::exit(2)
}

fn main() -> std::result::Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let scene_name = args.next().unwrap_or_else(|| usage());
    let (mut steps, mut given_k, mut checks, mut every) = (None, false, true, 0);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--steps" => {
                steps = Some(
                    args.next()
                        .and_then(|s| s.parse::<u64>().ok())
                        .unwrap_or_else(|| usage()),
                )
            }
            "--every" => {
                every = args
                    .next()
                    .and_then(|s| s.parse::<u64>().ok())
                    .unwrap_or_else(|| usage())
            }
            "--given-k" => given_k = true,
            "--no-checks" => checks = false,
            _ => usage(),
        }
    }
    let dt = 1e-6;
    let (scene, default_steps): (Scene, u64) = match (scene_name.as_str(), given_k) {
        ("perf", false) => (perf_with(100, TensionCutoff(Hertz))?, 5000),
        ("perf", true) => (perf_with(100, PeerHertz)?, 5000),
        ("crystal", false) => (crystal20_with(TensionCutoff(Hertz))?, 2000),
        ("crystal", true) => (crystal20_with(PeerHertz)?, 2000),
        _ => usage(),
    };
    let steps = steps.unwrap_or(default_steps);
    let ke0 = scene.state.kinetic_energy();
    let n = scene.particles();
    let mut sim = Simulation::new(scene.state, scene.model, VelocityVerlet::new(), dt)?;
    if !checks {
        sim = sim.with_checks(Checks {
            finite_every: 0,
            energy_every: 0,
            ..Checks::default()
        })?;
    }
    let t = Instant::now();
    let stats = sim.run(steps, &mut KineticEnergyLog { every })?;
    let loop_s = t.elapsed().as_secs_f64();
    println!(
        "{scene_name}: {n} particles, {} contacts, {steps} steps of {dt:e} s, k {}, checks {}",
        scene.contacts,
        if given_k { "peer" } else { "library" },
        if checks { "default" } else { "off" }
    );
    println!("step 0 KE {ke0:.10e}");
    println!(
        "step {} KE {:.10e}",
        stats.steps,
        sim.state().kinetic_energy()
    );
    println!(
        "loop time {loop_s:.4} s = {:.2} ns per particle-step",
        loop_s * 1e9 / (steps as f64 * n as f64)
    );
    Ok(())
}
