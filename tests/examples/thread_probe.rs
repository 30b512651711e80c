//! Probe of the 2-thread step: ns per particle-step of the 100 × 100 `in.perf` scene at rest and
//! mid-wave (after 2,500 steps) on a 1- and a 2-thread pool, alternated in one process so that
//! both see the same machine; and, with `fj`, the cost of one 2-way fork-join of rayon here.
//!
//! `cargo run --release -p dem-tests --example thread_probe -- [ROUNDS]` (default 15), or `-- fj`.
use granular_crystal::model::extended::ExtendedScene;
use granular_crystal::run::extended::assemble_extended;
use granular_crystal::study::scaling::extended_simulation;
use std::time::Instant;

/// Steps per timed sample.
const STEPS: u64 = 200;

fn main() {
    let arg = std::env::args().nth(1);
    if arg.as_deref() == Some("fj") {
        fork_join_cost();
        return;
    }
    let rounds: usize = match arg.map(|s| s.parse()) {
        None => 15,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("ROUNDS: expected a positive integer or `fj`");
            std::process::exit(2);
        }
    };
    let scene = ExtendedScene::for_system("steel-steel", 100).expect("a paper system");
    let sys = assemble_extended(&scene).expect("assembles");
    let n = sys.state.len() as f64;
    let mut rest = extended_simulation(&sys, 1e-6).expect("valid");
    rest.current_forces();
    let mut wave = rest.clone();
    wave.run(2500, &mut ()).expect("a stable run");
    let pools: Vec<_> = [1, 2]
        .iter()
        .map(|&t| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .expect("a pool")
        })
        .collect();
    for (label, start) in [("rest", &rest), ("wave", &wave)] {
        let mut ns = [Vec::new(), Vec::new()];
        for _ in 0..rounds {
            for (k, pool) in pools.iter().enumerate() {
                let mut sim = start.clone();
                ns[k].push(pool.install(|| {
                    sim.run(5, &mut ()).expect("a stable run");
                    let t0 = Instant::now();
                    sim.run(STEPS, &mut ()).expect("a stable run");
                    t0.elapsed().as_nanos() as f64 / (STEPS as f64 * n)
                }));
            }
        }
        for v in &mut ns {
            v.sort_by(f64::total_cmp);
        }
        let med = |v: &[f64]| v[v.len() / 2];
        println!(
            "{label}: 1 thread median {:.2} min {:.2} | 2 threads median {:.2} min {:.2} | 2 vs 1: medians {:.2}x, minima {:.2}x",
            med(&ns[0]),
            ns[0][0],
            med(&ns[1]),
            ns[1][0],
            med(&ns[0]) / med(&ns[1]),
            ns[0][0] / ns[1][0]
        );
    }
}

/// The cost of one 2-way fork-join on a 2-thread pool beyond half the serial work, µs, for no
/// work and for two sizes of work.
fn fork_join_cost() {
    use rayon::prelude::*;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("a pool");
    let reps = 20_000;
    for work in [1usize, 2_000, 20_000] {
        let mut halves = vec![vec![1.0f64; work]; 2];
        let burn = |x: &mut Vec<f64>| x.iter_mut().for_each(|e| *e = (*e * 1.000_000_1).sqrt());
        let parallel = pool.install(|| {
            let t0 = Instant::now();
            for _ in 0..reps {
                halves.par_iter_mut().for_each(burn);
            }
            t0.elapsed().as_secs_f64() / reps as f64 * 1e6
        });
        let t0 = Instant::now();
        for _ in 0..reps {
            halves.iter_mut().for_each(burn);
        }
        let serial = t0.elapsed().as_secs_f64() / reps as f64 * 1e6;
        println!(
            "work {work:>6} per half: 2-way {parallel:.2} µs, serial {serial:.2} µs, overhead {:.2} µs",
            parallel - serial / 2.0
        );
    }
}
