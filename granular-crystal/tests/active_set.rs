//! The active set ([`granular_crystal::run::active`]) against the full crystal over whole runs.
//!
//! Norms: positions are compared as `max_i |x_i^window − x_i^full|` against `1e-12 R` (the sphere
//! radius, the scale of the lattice and far above the wave's displacements' rounding); velocities
//! as `max_i |v_i^window − v_i^full|` against `1e-12 ×` the excitation speed; force-field
//! snapshots as `max_i |F_i^window − F_i^full|` against `1e-12 ×` the snapshot's largest force.
use dem_core::Simulation;
use dem_integrators::VelocityVerlet;
use granular_crystal::model::extended::ExtendedScene;
use granular_crystal::run::extended::{
    assemble_extended, boundary_region, run_extended, time_loop,
};
use granular_crystal::run::time_loop::{LoopPlan, extended_checks};

const TOL: f64 = 1e-12;

struct Compared {
    pos_err: f64,
    vel_err: f64,
    field_err: f64,
    window_fraction: f64,
    growths: u32,
}

/// Runs the scene's time loop with and without the active set and compares the final states and
/// every snapshot.
fn compare(s: &ExtendedScene, fixed_steps: Option<u64>) -> Compared {
    let sys = assemble_extended(s).unwrap();
    let dt = sys.auto_dt;
    let every = ((granular_crystal::model::extended::SNAPSHOT_EVERY_S / dt).round() as u64).max(1);
    let plan = |active| LoopPlan {
        fixed_steps,
        max_steps: (granular_crystal::model::extended::T_CAP_S / dt).ceil() as u64,
        snapshot_every: Some(every),
        boundary: boundary_region(s, sys.state.pos()),
        active,
    };
    let sim = || {
        Simulation::new(
            sys.state.clone(),
            sys.model.clone(),
            VelocityVerlet::new(),
            dt,
        )
        .unwrap()
        .with_checks(extended_checks())
        .unwrap()
    };
    let (mut full, mut win) = (sim(), sim());
    let (out_full, none) = time_loop(&mut full, &plan(None)).unwrap();
    let (out_win, stats) = time_loop(&mut win, &plan(Some(sys.active.clone()))).unwrap();
    let stats = stats.unwrap();
    assert!(none.is_none());
    assert_eq!(out_full.steps, out_win.steps);
    assert_eq!(out_full.stop_reason, out_win.stop_reason);
    if let Some(n) = fixed_steps {
        assert_eq!(out_win.steps, n);
    }
    assert_eq!(full.state().time(), win.state().time());
    assert_eq!(out_full.frames.len(), out_win.frames.len());
    let max_diff = |a: &[dem_core::Vec2], b: &[dem_core::Vec2]| {
        a.iter()
            .zip(b)
            .map(|(p, q)| (p - q).norm())
            .fold(0.0f64, f64::max)
    };
    let mut field_err = 0.0f64;
    for (a, b) in out_full.frames.iter().zip(&out_win.frames) {
        assert_eq!(a.t, b.t);
        let scale = a.force.iter().cloned().fold(0.0f64, f64::max).max(1e-300);
        let e = a
            .force
            .iter()
            .zip(&b.force)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0f64, f64::max);
        field_err = field_err.max(e / scale);
    }
    Compared {
        pos_err: max_diff(full.state().pos(), win.state().pos()) / s.radius,
        vel_err: max_diff(full.state().vel(), win.state().vel()) / s.speed,
        field_err,
        window_fraction: stats.particle_steps as f64 / stats.full_particle_steps as f64,
        growths: stats.growths,
    }
}

fn assert_close(c: &Compared) {
    eprintln!(
        "position error {:.3e} R, velocity error {:.3e} v0, field error {:.3e} max, window {:.3} of the particle-steps, {} growths",
        c.pos_err, c.vel_err, c.field_err, c.window_fraction, c.growths
    );
    assert!(c.pos_err <= TOL, "position error {:e} R", c.pos_err);
    assert!(c.vel_err <= TOL, "velocity error {:e} v0", c.vel_err);
    assert!(c.field_err <= TOL, "field error {:e}", c.field_err);
}

#[test]
fn window_equals_full_run_until_the_boundary_stop() {
    for system in ["steel-steel", "steel-ptfe"] {
        let s = ExtendedScene::for_system(system, 30).unwrap();
        let c = compare(&s, None);
        assert!(
            c.growths >= 2,
            "{system}: the window grew {} times",
            c.growths
        );
        assert!(c.window_fraction < 1.0);
        assert_close(&c);
    }
}

#[test]
fn window_equals_full_run_over_fixed_steps() {
    let s = ExtendedScene::for_system("steel-steel", 40).unwrap();
    let c = compare(&s, Some(2500));
    assert!(c.growths >= 4, "the window grew {} times", c.growths);
    assert_close(&c);
}

#[test]
fn regime_and_metrics_identical_with_and_without() {
    let mut s = ExtendedScene::for_system("delrin-steel", 24).unwrap();
    let a = run_extended(&s, false).unwrap();
    s.active_set = false;
    let b = run_extended(&s, false).unwrap();
    assert!(a.active.is_some() && b.active.is_none());
    assert_eq!(a.steps, b.steps);
    assert_eq!(a.stop_reason, b.stop_reason);
    assert_eq!(a.classification, b.classification);
    assert_eq!(a.analysis.t, b.analysis.t);
    let e = |r: &granular_crystal::run::extended::ExtendedRun| {
        r.kinetic_energy_j + r.potential_energy_j
    };
    assert!((e(&a) - e(&b)).abs() <= TOL * a.initial_energy_j);
}

/// The benchmark scene at full size (slow in a debug build: `cargo test --release -p
/// granular-crystal --test active_set -- --ignored`).
#[test]
#[ignore]
fn window_equals_full_run_at_size_100() {
    let s = ExtendedScene::for_system("steel-steel", 100).unwrap();
    assert_close(&compare(&s, None));
}

/// The windowed run on 1, 2, 3, 4 and 8 threads (more than this machine's cores: oversubscribed,
/// which only slows it down): the same final state and force-field snapshots, bit for bit, and
/// the same growths. At size 60 the final window (7,081 particles) is above the parallel
/// thresholds of the forces and the updates, so several bands do the work.
#[test]
fn window_run_is_the_same_bits_for_any_thread_count() {
    let s = ExtendedScene::for_system("steel-ptfe", 60).unwrap();
    let sys = assemble_extended(&s).unwrap();
    let dt = sys.auto_dt;
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let plan = LoopPlan {
                fixed_steps: Some(1500),
                max_steps: 1500,
                snapshot_every: Some(250),
                boundary: boundary_region(&s, sys.state.pos()),
                active: Some(sys.active.clone()),
            };
            let mut sim = Simulation::new(
                sys.state.clone(),
                sys.model.clone(),
                VelocityVerlet::new(),
                dt,
            )
            .unwrap()
            .with_checks(extended_checks())
            .unwrap();
            let (out, stats) = time_loop(&mut sim, &plan).unwrap();
            let bits: Vec<u64> = (sim.state().pos().iter().chain(sim.state().vel()))
                .flat_map(|v| [v.x.to_bits(), v.y.to_bits()])
                .chain(
                    out.frames
                        .iter()
                        .flat_map(|f| f.force.iter().map(|x| x.to_bits())),
                )
                .collect();
            (bits, stats.unwrap())
        })
    };
    let (one, stats) = run(1);
    assert!(stats.growths >= 3 && stats.final_window > 4096, "{stats:?}");
    for threads in [2, 3, 4, 8] {
        let (bits, st) = run(threads);
        assert_eq!(st, stats, "{threads} threads");
        assert!(
            bits == one,
            "{threads} threads: results differ from one thread's"
        );
    }
}
