//! Criterion benchmark of one step of the extended crystal (`granular-crystal extended`): the
//! 100 × 100 steel–steel scene (19,801 particles, 59,004 contacts, the LAMMPS `in.perf` run), one
//! velocity Verlet step with the extended run's checks, dt = 1e-6 s, built through the library
//! (`assemble_extended`, `scaling::extended_simulation`) so that whatever force path the assembly
//! chooses is the one timed. Two states: `rest`, the first steps after the excitation (time 0;
//! almost every contact open), and `wave`, after 2,500 steps (prepared once, outside the timing;
//! the wave covers most of the lattice). Throughput is in particles, so criterion prints
//! particle-steps per second; the table after it gives ns per step and per particle-step.
//!
//! The same two with Tsuji contact damping (e = 0.8) beside them: the damped step's cost; and
//! with a per-pair table (sphere–sphere 0.8, sphere–cylinder 0.7, each bond its own constant):
//! per-pair damping against the single-law damped step, in the same run.
//!
//! `cargo bench -p dem-tests --bench extended_step` (under two minutes).
mod common;

use common::time_simulation_steps;
use criterion::{BenchmarkId, Criterion, SamplingMode, Throughput};
use granular_crystal::model::damping::{DampingSpec, PairSpec};
use granular_crystal::model::extended::ExtendedScene;
use granular_crystal::run::extended::assemble_extended;
use granular_crystal::study::scaling::extended_simulation;
use std::sync::Mutex;
use std::time::Duration;

/// Spheres per side.
const SIZE: usize = 100;
/// Time step, s (the LAMMPS input's).
const DT: f64 = 1e-6;
/// Steps from the excitation to the `wave` state (half the 5,000-step LAMMPS run).
const WAVE_STEPS: u64 = 2500;
/// Samples per benchmark.
const SAMPLES: usize = 10;

/// Per-sample ns per step, per benchmark, for the table.
static RECORDS: Mutex<Vec<(String, Vec<f64>)>> = Mutex::new(Vec::new());

fn record(id: &str, ns: f64) {
    let mut recs = RECORDS.lock().expect("not poisoned");
    match recs.iter_mut().find(|(i, _)| i == id) {
        Some((_, v)) => v.push(ns),
        None => recs.push((id.to_string(), vec![ns])),
    }
}

fn main() {
    let scene = ExtendedScene::for_system("steel-steel", SIZE).expect("a paper system");
    let sys = assemble_extended(&scene).expect("assembles");
    let particles = sys.state.len();
    let mut rest = extended_simulation(&sys, DT).expect("valid simulation");
    rest.current_forces();
    let mut wave = rest.clone();
    wave.run(WAVE_STEPS, &mut ()).expect("a stable run");
    wave.current_forces();
    eprintln!(
        "extended {SIZE} x {SIZE}: {particles} particles, {} contacts; wave state at t = {:.3e} s",
        sys.contacts,
        wave.state().time()
    );

    let mut c = Criterion::default()
        .without_plots()
        .sample_size(SAMPLES)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(4))
        .configure_from_args();
    // The same scene with Tsuji contact damping (e = 0.8): the damped step against the elastic
    // one (its wave state is its own, attenuated, after the same 2,500 steps).
    let damped = |pair: Vec<PairSpec>| {
        let mut crystal = granular_crystal::model::scene::Scene::for_system("steel-steel")
            .expect("a paper system");
        crystal.damping = Some(DampingSpec {
            model: "tsuji".into(),
            restitution: Some(0.8),
            damping_time_s: None,
            pair,
            flags: false,
        });
        let s = ExtendedScene::from_scene(&crystal, SIZE).expect("a crystal scene");
        let damped_sys = assemble_extended(&s).expect("assembles");
        let mut rest = extended_simulation(&damped_sys, DT).expect("valid simulation");
        rest.current_forces();
        let mut wave = rest.clone();
        wave.run(WAVE_STEPS, &mut ()).expect("a stable run");
        wave.current_forces();
        (rest, wave)
    };
    let (damped_rest, damped_wave) = damped(Vec::new());
    let (pairs_rest, pairs_wave) = damped(vec![PairSpec {
        materials: None,
        kind: Some("sphere-cylinder".into()),
        model: None,
        restitution: Some(0.7),
        damping_time_s: None,
    }]);

    let mut g = c.benchmark_group("extended_step");
    g.sampling_mode(SamplingMode::Flat);
    g.throughput(Throughput::Elements(particles as u64));
    for (label, start) in [
        ("rest", &rest),
        ("tsuji-0.8-rest", &damped_rest),
        ("tsuji-pairs-rest", &pairs_rest),
        ("wave", &wave),
        ("tsuji-0.8-wave", &damped_wave),
        ("tsuji-pairs-wave", &pairs_wave),
    ] {
        let id = format!("steel-steel-{SIZE}/{label}");
        g.bench_function(BenchmarkId::from_parameter(&id), |b| {
            b.iter_custom(|iters| {
                let e = time_simulation_steps(start, iters);
                record(&id, e.as_nanos() as f64 / iters as f64);
                e
            })
        });
    }
    g.finish();
    c.final_summary();

    let mut recs = RECORDS.lock().expect("not poisoned");
    if !recs.is_empty() {
        println!(
            "\n{:<32} {:>14} {:>16} {:>15}",
            "benchmark (median of samples)", "ns per step", "ns/particle-step", "ns/contact-step"
        );
    }
    for (id, v) in recs.iter_mut() {
        // Criterion's warm-up calls come first.
        let k = v.len().saturating_sub(SAMPLES);
        let v = &mut v[k..];
        v.sort_by(f64::total_cmp);
        let ns = v[v.len() / 2];
        println!(
            "{id:<32} {ns:>14.0} {:>16.3} {:>15.3}",
            ns / particles as f64,
            ns / sys.contacts as f64
        );
    }
}
