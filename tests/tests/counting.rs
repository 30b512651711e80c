//! Cost per step: `dem_core::CountingForces` counts force evaluations.
//!
//! Velocity Verlet needs the forces at the initial state once (the very first step evaluates them,
//! since nothing is cached yet), then exactly one evaluation per step, because the end-of-step
//! forces are the start-of-step forces of the next: `n` steps cost `n + 1` evaluations.
//! RK4 evaluates 4 stages per step; its first stage is the forces at the current state, which are
//! never valid at the end of a step (stage 4 is at a trial state), so `n` steps cost exactly `4n`.
//! Forces asked for by an observer between steps are cached and reused, adding nothing to Verlet
//! and making RK4's next first stage free (so one extra evaluation in all, after the last step).
mod common;

use dem_core::{CountingForces, Integrator, Vec2};
use dem_integrators::{AnyIntegrator, RungeKutta4, VelocityVerlet, Yoshida4};

fn struck_crystal() -> (dem_core::State, dem_core::ForceModel) {
    let lat = dem_lattices::CenteredSquare::new(4, 4, common::R);
    common::hertz_system(
        &lat,
        common::steel(),
        common::steel(),
        |_, s| s.radius,
        |s| {
            if s == 0 {
                Vec2::new(0.5, 0.2)
            } else {
                Vec2::zeros()
            }
        },
    )
}

/// Steps `n` times, optionally asking for the forces after each step like an observer; returns
/// the evaluation count.
fn count<I: Integrator>(mut integrator: I, n: u64, observe: bool) -> u64 {
    let (mut state, model) = struck_crystal();
    let forces = CountingForces::new(model);
    for _ in 0..n {
        integrator.step(&forces, &mut state, 1e-7);
        if observe {
            let f = integrator.current_forces(&forces, &state);
            assert!(f.iter().all(|v| v.x.is_finite() && v.y.is_finite()));
        }
    }
    forces.calls()
}

#[test]
fn verlet_one_evaluation_per_step() {
    assert_eq!(VelocityVerlet::new().evaluations_per_step(), 1);
    for n in [1, 2, 10, 137] {
        // One extra evaluation: the forces at the initial state.
        assert_eq!(count(VelocityVerlet::new(), n, false), n + 1);
        // Observed forces come from the cache.
        assert_eq!(count(VelocityVerlet::new(), n, true), n + 1);
    }
    // Steady state: the difference between two run lengths is exactly 1 per step.
    assert_eq!(
        count(VelocityVerlet::new(), 200, false) - count(VelocityVerlet::new(), 100, false),
        100
    );
}

/// Yoshida4 is three Verlet substeps, each ending on forces the next one starts from: three
/// evaluations per step after the initial one.
#[test]
fn yoshida4_three_evaluations_per_step() {
    assert_eq!(Yoshida4::new().evaluations_per_step(), 3);
    for n in [1, 2, 10, 137] {
        assert_eq!(count(Yoshida4::new(), n, false), 3 * n + 1);
        assert_eq!(count(Yoshida4::new(), n, true), 3 * n + 1);
    }
}

#[test]
fn rk4_four_evaluations_per_step() {
    assert_eq!(RungeKutta4::new().evaluations_per_step(), 4);
    for n in [1, 2, 10, 137] {
        assert_eq!(count(RungeKutta4::new(), n, false), 4 * n);
        // Observed forces are the next step's first stage: one extra in all, after the last step.
        assert_eq!(count(RungeKutta4::new(), n, true), 4 * n + 1);
    }
    assert_eq!(
        count(RungeKutta4::new(), 200, false) - count(RungeKutta4::new(), 100, false),
        400
    );
}

#[test]
fn any_integrator_keeps_the_cost() {
    let v = AnyIntegrator::from_name("verlet").unwrap();
    let r = AnyIntegrator::from_name("rk4").unwrap();
    assert_eq!(count(v, 50, true), 51);
    assert_eq!(count(r, 50, false), 200);
    assert!(AnyIntegrator::from_name("euler").is_none());
}

#[test]
fn invalidate_costs_one_evaluation() {
    // After the state is changed from outside, Verlet must re-evaluate once (and only once).
    let (mut state, model) = struck_crystal();
    let forces = CountingForces::new(model);
    let mut vv = VelocityVerlet::new();
    for _ in 0..10 {
        vv.step(&forces, &mut state, 1e-7);
    }
    assert_eq!(forces.calls(), 11);
    vv.invalidate();
    for _ in 0..10 {
        vv.step(&forces, &mut state, 1e-7);
    }
    assert_eq!(forces.calls(), 22);
}
