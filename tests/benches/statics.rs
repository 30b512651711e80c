//! Criterion benchmark of the static equilibrium under pressing walls (`dem_core::statics`,
//! through `granular_crystal::model::pressed`): the steel–PTFE crystal with intruders pressed
//! by its four walls at 10 N per row, 20 × 20 (761 particles), solved to 1e-9 F from the
//! uniform squeeze, both assemblies included. (Larger crystals are solved to the rounding floor
//! of their positions instead, `6 K ulp(x)`: docs/precompression.md.)
//!
//! `cargo bench -p dem-tests --bench statics`.
use criterion::Criterion;
use granular_crystal::model::pressed::assemble_pressed;
use granular_crystal::model::scene::{Resolved, Scene};
use std::hint::black_box;
use std::time::Duration;

fn scene(n: usize) -> Resolved {
    let mut s = Scene::for_system("steel-ptfe").expect("a paper system");
    s.output.figures = false;
    s.lattice.nx = n;
    s.lattice.ny = n;
    s.sensors.paper = false;
    s.sensors.extra = vec!["X4Y4".into()];
    s.boundaries.kind = "box".into();
    s.boundaries.precompression_n = Some(10.0);
    s.resolve().expect("valid")
}

fn main() {
    let mut c = Criterion::default()
        .configure_from_args()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(10));
    {
        let n = 20;
        let s = scene(n);
        let p = assemble_pressed(&s).expect("solves");
        eprintln!(
            "{n} x {n}: {} Newton steps, residual {:.2e} N",
            p.steps, p.particle_residual
        );
        c.bench_function(&format!("statics/pressed_{n}x{n}"), |b| {
            b.iter(|| black_box(assemble_pressed(black_box(&s)).expect("solves")))
        });
    }
    c.final_summary();
}
