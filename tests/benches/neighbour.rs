//! Criterion benchmark of the neighbour search (`NeighbourContacts`) against the fixed contact
//! list and the grid on the 100 × 100 lattice of the LAMMPS `in.perf` input (steel–steel, 19,801
//! particles, 59,004 candidate contacts, the four central spheres at 0.5 m/s): one velocity
//! Verlet step at dt = 1e-6 s, at rest (the first steps) and mid-wave (after 2,500 steps), and
//! one rebuild of the search's candidate list. The search covers sphere–sphere and
//! sphere–cylinder pairs with one `TensionCutoff<Hertz>` (which picks by the shapes), skin
//! 0.1 R. Throughput is in particles: criterion prints particle-steps per second; a table gives
//! ns per particle-step.
//!
//! After it, the overlap guard's cost on the grid path: 2,000 steps from rest with the guard
//! on and off, alternated over seven rounds (the same run, so the same machine load), median
//! and fastest of each.
//!
//! `cargo bench -p dem-tests --bench neighbour` (about two minutes).
mod common;

use common::{PERF_SPEED, R, steel, time_simulation_steps};
use criterion::{BatchSize, BenchmarkId, Criterion, SamplingMode, Throughput};
use dem_contacts::{Hertz, TensionCutoff};
use dem_core::{Body, Checks, ForceEval, ForceModel, Simulation, State, SystemBuilder, Vec2};
use dem_integrators::VelocityVerlet;
use dem_lattices::{CYLINDER, CenteredSquare, SPHERE};
use std::sync::Mutex;
use std::time::{Duration, Instant};

const SIZE: usize = 100;
const DT: f64 = 1e-6;
const WAVE_STEPS: u64 = 2500;
const SAMPLES: usize = 10;

static RECORDS: Mutex<Vec<(String, Vec<f64>)>> = Mutex::new(Vec::new());

fn record(id: &str, ns: f64) {
    let mut recs = RECORDS.lock().expect("not poisoned");
    match recs.iter_mut().find(|(i, _)| i == id) {
        Some((_, v)) => v.push(ns),
        None => recs.push((id.to_string(), vec![ns])),
    }
}

/// How the contacts are found.
#[derive(Debug, Clone, Copy)]
enum Path {
    List,
    Grid,
    Search,
}

/// The `in.perf` lattice with its contacts given along `path`.
fn perf(path: Path) -> (State, ForceModel) {
    let lattice = CenteredSquare::new(SIZE, SIZE, R);
    let m = steel();
    let mut b = SystemBuilder::new();
    let first = b
        .add_lattice(&lattice, Vec2::zeros(), |_, site| {
            if site.species == CYLINDER {
                Body::cylinder(site.radius, 2.0 * R, m)
            } else {
                Body::sphere(site.radius, m)
            }
        })
        .expect("valid lattice");
    let law = TensionCutoff(Hertz);
    match path {
        Path::List => b.add_contacts(law, &dem_core::Lattice::contacts(&lattice)),
        Path::Grid => b.add_lattice_contacts(law, &lattice, first),
        Path::Search => {
            b.add_neighbour_contacts(law, &[(SPHERE, SPHERE), (SPHERE, CYLINDER)], 0.1 * R)
        }
    }
    .expect("valid contacts");
    let c = SIZE / 2;
    let s = PERF_SPEED / 2f64.sqrt();
    for (x, sx) in [(c, -1.0), (c + 1, 1.0)] {
        for (y, sy) in [(c, -1.0), (c + 1, 1.0)] {
            let i = lattice.sphere_index(x, y).expect("central sphere");
            b.set_velocity(i, Vec2::new(sx * s, sy * s)).expect("valid");
        }
    }
    b.build()
}

/// The extended run's checks (finiteness every 100 steps, no energy check), guard as given.
fn checks(guard: bool) -> Checks {
    Checks {
        finite_every: 100,
        energy_every: 0,
        overlap_guard: guard,
        ..Checks::default()
    }
}

fn simulation(path: Path, guard: bool) -> Simulation<VelocityVerlet> {
    let (state, model) = perf(path);
    Simulation::new(state, model, VelocityVerlet::new(), DT)
        .and_then(|s| s.with_checks(checks(guard)))
        .expect("valid simulation")
}

/// Seconds for `steps` steps of a fresh simulation along `path` (the guard's first sweep
/// included).
fn timed_run(path: Path, guard: bool, steps: u64) -> f64 {
    let mut sim = simulation(path, guard);
    let t = Instant::now();
    sim.run(steps, &mut ()).expect("a stable run");
    t.elapsed().as_secs_f64()
}

fn median_and_min(v: &mut [f64]) -> (f64, f64) {
    v.sort_by(f64::total_cmp);
    (v[v.len() / 2], v[0])
}

fn main() {
    let particles = perf(Path::List).0.len();
    let mut c = Criterion::default()
        .without_plots()
        .sample_size(SAMPLES)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(4))
        .configure_from_args();
    let mut g = c.benchmark_group("neighbour_step");
    g.sampling_mode(SamplingMode::Flat);
    g.throughput(Throughput::Elements(particles as u64));
    for path in [Path::List, Path::Grid, Path::Search] {
        // One step first, so that the guard (made at the first step) is in the clones the
        // timing restarts from, not made again every 100 steps.
        let mut rest = simulation(path, true);
        rest.run(1, &mut ()).expect("a stable run");
        let mut wave = rest.clone();
        wave.run(WAVE_STEPS, &mut ()).expect("a stable run");
        wave.current_forces();
        for (label, start) in [("rest", &rest), ("wave", &wave)] {
            let id = format!("{path:?}/{label}").to_lowercase();
            g.bench_function(BenchmarkId::from_parameter(&id), |b| {
                b.iter_custom(|iters| {
                    let e = time_simulation_steps(start, iters);
                    record(&id, e.as_nanos() as f64 / iters as f64);
                    e
                })
            });
        }
    }
    // One build of the candidate list (the first evaluation of a fresh term) and its forces.
    let (state, fresh) = perf(Path::Search);
    let mut out = vec![Vec2::zeros(); state.len()];
    g.bench_function(BenchmarkId::from_parameter("search/rebuild"), |b| {
        b.iter_batched(
            || fresh.clone(),
            |model| {
                let t = Instant::now();
                model.eval_forces(0.0, state.pos(), state.vel(), &mut out);
                record("search/rebuild", t.elapsed().as_nanos() as f64);
                model
            },
            BatchSize::PerIteration,
        )
    });
    g.finish();
    c.final_summary();

    let mut recs = RECORDS.lock().expect("not poisoned");
    println!(
        "\n{:<24} {:>14} {:>18}",
        "benchmark (median)", "ns per step", "ns/particle-step"
    );
    for (id, v) in recs.iter_mut() {
        let k = v.len().saturating_sub(SAMPLES);
        let (ns, _) = median_and_min(&mut v[k..]);
        println!("{id:<24} {ns:>14.0} {:>18.3}", ns / particles as f64);
    }

    // The guard's cost: whole runs, alternated.
    let steps = 2000;
    let (mut on, mut off) = (Vec::new(), Vec::new());
    for _ in 0..7 {
        on.push(timed_run(Path::Grid, true, steps));
        off.push(timed_run(Path::Grid, false, steps));
    }
    let mut sim = simulation(Path::Grid, true);
    sim.run(steps, &mut ()).expect("a stable run");
    let ((on_med, on_min), (off_med, off_min)) =
        (median_and_min(&mut on), median_and_min(&mut off));
    println!(
        "\noverlap guard, grid path, {steps} steps from rest ({} sweeps), median (fastest): \
         on {on_med:.4} s ({on_min:.4}), off {off_med:.4} s ({off_min:.4}): {:+.2} % ({:+.2} %)",
        sim.overlap_sweeps(),
        100.0 * (on_med / off_med - 1.0),
        100.0 * (on_min / off_min - 1.0)
    );
}
