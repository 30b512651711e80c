//! Criterion suite for the hot loop: one force evaluation (`ForceModel::eval_forces`), one
//! integrator step (velocity Verlet, RK4) and one `Simulation::step` (with and without its checks),
//! on the 20 × 20 steel–steel crystal with its striker and on the 100 × 100 lattice of the LAMMPS
//! `in.perf` input, each at time 0 (the lattice at rest, all overlaps ≈ 0) and mid-wave.
//!
//! `cargo bench -p dem-tests --bench forces` (about 2–3 minutes); a filter works as usual
//! (`cargo bench -p dem-tests --bench forces -- lattice100`). After criterion's own report a table
//! gives the median time per call in ns per particle and ns per contact, per force evaluation
//! and per step.

#[path = "common/mod.rs"]
mod common;

use common::{RESTART_EVERY, time_simulation_steps};
use common::{Scene, active_contacts, advanced, crystal20, perf};
use criterion::{BenchmarkId, Criterion, SamplingMode};
use dem_core::{Checks, ForceEval, Integrator, Simulation, State, Vec2};
use dem_integrators::{RungeKutta4, VelocityVerlet};
use std::hint::black_box;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Time steps: the crystal at 1e-7 s (its accuracy-limited step), the big lattice at the LAMMPS
/// input's 1e-6 s.
const DT_CRYSTAL: f64 = 1e-7;
const DT_PERF: f64 = 1e-6;
/// Steps from time 0 to the mid-wave snapshots: 150 µs in the crystal (the front is about half way
/// across) and 2500 steps in the big lattice (half the LAMMPS run).
const WAVE_STEPS_CRYSTAL: u64 = 1500;
const WAVE_STEPS_PERF: u64 = 2500;

/// One benchmark's per-sample times, for the summary table.
struct Record {
    id: String,
    particles: usize,
    contacts: usize,
    /// Force evaluations per call (1 for `eval_forces` and Verlet, 4 for RK4).
    evals: u32,
    ns_per_iter: Vec<f64>,
}

static RECORDS: Mutex<Vec<Record>> = Mutex::new(Vec::new());

fn record(id: &str, scene: &Scene, evals: u32, ns: f64) {
    let mut recs = RECORDS.lock().expect("not poisoned");
    if let Some(r) = recs.iter_mut().find(|r| r.id == id) {
        r.ns_per_iter.push(ns);
    } else {
        recs.push(Record {
            id: id.to_string(),
            particles: scene.particles(),
            contacts: scene.contacts,
            evals,
            ns_per_iter: vec![ns],
        });
    }
}

/// A scene and its two benchmarked states.
struct Case {
    name: &'static str,
    scene: Scene,
    dt: f64,
    states: [(&'static str, State); 2],
}

fn cases() -> Vec<Case> {
    let crystal = crystal20();
    let wave = advanced(&crystal, WAVE_STEPS_CRYSTAL, DT_CRYSTAL);
    let lattice = perf(100);
    let lwave = advanced(&lattice, WAVE_STEPS_PERF, DT_PERF);
    let out = vec![
        Case {
            name: "crystal20",
            states: [("rest", crystal.state.clone()), ("wave", wave)],
            scene: crystal,
            dt: DT_CRYSTAL,
        },
        Case {
            name: "lattice100",
            states: [("rest", lattice.state.clone()), ("wave", lwave)],
            scene: lattice,
            dt: DT_PERF,
        },
    ];
    for c in &out {
        for (label, s) in &c.states {
            eprintln!(
                "scene {}/{label}: {} particles, {} contacts, {} with positive overlap, t = {:.3e} s",
                c.name,
                c.scene.particles(),
                c.scene.contacts,
                active_contacts(&c.scene, s),
                s.time()
            );
        }
    }
    out
}

fn bench_forces(c: &mut Criterion, cases: &[Case]) {
    let mut g = c.benchmark_group("eval_forces");
    g.sampling_mode(SamplingMode::Flat);
    for case in cases {
        for (label, state) in &case.states {
            let id = format!("{}/{label}", case.name);
            let mut out = vec![Vec2::zeros(); state.len()];
            g.bench_function(BenchmarkId::from_parameter(&id), |b| {
                b.iter_custom(|iters| {
                    let t = Instant::now();
                    for _ in 0..iters {
                        case.scene.model.eval_forces(
                            black_box(state.time()),
                            black_box(state.pos()),
                            state.vel(),
                            black_box(&mut out),
                        );
                    }
                    let e = t.elapsed();
                    record(
                        &format!("eval_forces/{id}"),
                        &case.scene,
                        1,
                        per_iter(e, iters),
                    );
                    e
                })
            });
        }
    }
    g.finish();
}

fn per_iter(e: Duration, iters: u64) -> f64 {
    e.as_nanos() as f64 / iters as f64
}

/// Times `iters` integrator steps from `state`, restarting from it every [`RESTART_EVERY`] steps.
fn time_steps<I: Integrator>(case: &Case, state: &State, integ0: &I, iters: u64) -> Duration {
    let mut total = Duration::ZERO;
    let mut done = 0;
    while done < iters {
        let mut s = state.clone();
        let mut integ = integ0.clone();
        let chunk = (iters - done).min(RESTART_EVERY);
        let t = Instant::now();
        for _ in 0..chunk {
            integ.step(&case.scene.model, black_box(&mut s), case.dt);
        }
        total += t.elapsed();
        black_box(&s);
        done += chunk;
    }
    total
}

fn bench_integrators(c: &mut Criterion, cases: &[Case]) {
    fn one<I: Integrator>(c: &mut Criterion, cases: &[Case], fresh: impl Fn() -> I) {
        let name = fresh().name();
        let evals = fresh().evaluations_per_step();
        let mut g = c.benchmark_group(format!("step_{name}"));
        g.sampling_mode(SamplingMode::Flat);
        for case in cases {
            for (label, state) in &case.states {
                let id = format!("{}/{label}", case.name);
                // Forces at the snapshot are cached, as they are in a running simulation.
                let mut integ = fresh();
                integ.current_forces(&case.scene.model, state);
                g.bench_function(BenchmarkId::from_parameter(&id), |b| {
                    b.iter_custom(|iters| {
                        let e = time_steps(case, state, &integ, iters);
                        record(
                            &format!("step_{name}/{id}"),
                            &case.scene,
                            evals,
                            per_iter(e, iters),
                        );
                        e
                    })
                });
            }
        }
        g.finish();
    }
    one(c, cases, VelocityVerlet::new);
    one(c, cases, RungeKutta4::new);
}

/// `Simulation::step` with velocity Verlet mid-wave: the default checks (finiteness every step,
/// energy every 100 steps), finiteness only, and none, to price the checks.
fn bench_simulation(c: &mut Criterion, cases: &[Case]) {
    let variants = [
        ("default_checks", Checks::default()),
        (
            "finite_only",
            Checks {
                energy_every: 0,
                ..Checks::default()
            },
        ),
        (
            "no_checks",
            Checks {
                finite_every: 0,
                energy_every: 0,
                ..Checks::default()
            },
        ),
    ];
    let mut g = c.benchmark_group("sim_step_verlet");
    g.sampling_mode(SamplingMode::Flat);
    for case in cases {
        let (label, state) = &case.states[1];
        for (vname, checks) in variants {
            let id = format!("{}/{label}/{vname}", case.name);
            let mut sim0 = Simulation::new(
                state.clone(),
                case.scene.model.clone(),
                VelocityVerlet::new(),
                case.dt,
            )
            .and_then(|s| s.with_checks(checks))
            .expect("valid simulation");
            sim0.current_forces();
            g.bench_function(BenchmarkId::from_parameter(&id), |b| {
                b.iter_custom(|iters| {
                    let total = time_simulation_steps(&sim0, iters);
                    record(
                        &format!("sim_step_verlet/{id}"),
                        &case.scene,
                        1,
                        per_iter(total, iters),
                    );
                    total
                })
            });
        }
    }
    g.finish();
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Median over the last `samples` calls of each benchmark (criterion's warm-up calls come first).
fn summary(samples: usize) {
    let mut recs = RECORDS.lock().expect("not poisoned");
    if recs.is_empty() {
        return;
    }
    println!(
        "\n{:<48} {:>12} {:>14} {:>14} {:>16}",
        "benchmark (median of samples)", "µs/call", "ns/particle", "ns/contact", "ns/contact/eval"
    );
    for r in recs.iter_mut() {
        let k = r.ns_per_iter.len().saturating_sub(samples);
        let ns = median(&mut r.ns_per_iter[k..]);
        println!(
            "{:<48} {:>12.2} {:>14.3} {:>14.3} {:>16.3}",
            r.id,
            ns * 1e-3,
            ns / r.particles as f64,
            ns / r.contacts as f64,
            ns / (r.contacts as f64 * f64::from(r.evals)),
        );
    }
}

fn main() {
    const SAMPLES: usize = 20;
    let cases = cases();
    let mut c = Criterion::default()
        .sample_size(SAMPLES)
        .warm_up_time(Duration::from_millis(700))
        .measurement_time(Duration::from_secs(2))
        .configure_from_args();
    bench_forces(&mut c, &cases);
    bench_integrators(&mut c, &cases);
    bench_simulation(&mut c, &cases);
    c.final_summary();
    summary(SAMPLES);
}
