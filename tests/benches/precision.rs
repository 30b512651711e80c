//! The f32 displacement-form contact forces against the f64 path: one force evaluation
//! (`ForceModel::eval_forces`) on the 20 × 20 crystal of each of the four systems (with its
//! striker), at time 0 and mid-wave (600 automatic steps of f64 Verlet after impact).
//!
//! `cargo bench -p dem-tests --bench precision` (about a minute). Criterion reports each
//! variant; then, because the machine is shared, an interleaved A/B table: f64 and f32 timed
//! alternately (blocks of 2000 evaluations, 15 rounds), the median time of each and the median of
//! the per-round ratios f32/f64.
use criterion::{BenchmarkId, Criterion, SamplingMode};
use dem_core::{ForceEval, ForceModel, Simulation, State, Vec2};
use granular_crystal::model::assemble::assemble;
use granular_crystal::model::precision::{Precision, model_at};
use granular_crystal::model::scene::{SYSTEMS, Scene};
use std::hint::black_box;
use std::time::{Duration, Instant};

struct Case {
    id: String,
    state: State,
    f64_model: ForceModel,
    f32_model: ForceModel,
}

fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    for (system, ..) in SYSTEMS {
        let s = Scene::for_system(system)
            .and_then(|s| s.resolve())
            .expect("a paper system");
        let a = assemble(&s).expect("assembles");
        let sites = a.state.pos().to_vec();
        let f32_model = model_at(Precision::F32, &a.model, &sites).expect("f32 model");
        let dt = granular_crystal::run::crystal::time_scales(&a, s.striker_velocity).dt;
        let mut sim = Simulation::new(a.state.clone(), a.model.clone(), s.integrator.build(), dt)
            .expect("valid simulation");
        sim.run(600, &mut ()).expect("a stable run");
        let wave = sim.state().clone();
        for (label, state) in [("rest", a.state.clone()), ("wave", wave)] {
            out.push(Case {
                id: format!("{system}/{label}"),
                state,
                f64_model: a.model.clone(),
                f32_model: f32_model.clone(),
            });
        }
    }
    out
}

fn time_evals(model: &ForceModel, state: &State, out: &mut [Vec2], iters: u64) -> Duration {
    let t = Instant::now();
    for _ in 0..iters {
        model.eval_forces(
            black_box(state.time()),
            black_box(state.pos()),
            state.vel(),
            black_box(&mut *out),
        );
    }
    t.elapsed()
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let cases = cases();
    let mut c = Criterion::default()
        .without_plots()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(1))
        .configure_from_args();
    let mut g = c.benchmark_group("eval_forces_precision");
    g.sampling_mode(SamplingMode::Flat);
    for case in &cases {
        let mut out = vec![Vec2::zeros(); case.state.len()];
        for (p, model) in [("f64", &case.f64_model), ("f32", &case.f32_model)] {
            g.bench_function(BenchmarkId::new(p, &case.id), |b| {
                b.iter_custom(|iters| time_evals(model, &case.state, &mut out, iters))
            });
        }
    }
    g.finish();
    c.final_summary();

    println!(
        "\n{:<22} {:>12} {:>12} {:>14}",
        "interleaved A/B", "f64 µs/eval", "f32 µs/eval", "f32/f64 median"
    );
    const BLOCK: u64 = 2000;
    for case in &cases {
        let mut out = vec![Vec2::zeros(); case.state.len()];
        let (mut t64, mut t32, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..15 {
            let a = time_evals(&case.f64_model, &case.state, &mut out, BLOCK).as_secs_f64();
            let b = time_evals(&case.f32_model, &case.state, &mut out, BLOCK).as_secs_f64();
            t64.push(a / BLOCK as f64 * 1e6);
            t32.push(b / BLOCK as f64 * 1e6);
            ratio.push(b / a);
        }
        println!(
            "{:<22} {:>12.2} {:>12.2} {:>14.3}",
            case.id,
            median(&mut t64),
            median(&mut t32),
            median(&mut ratio)
        );
    }
}
