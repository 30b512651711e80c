//! Stability limits and the instability error, per integrator.
//!
//! A bonded linear spring between two spheres is a harmonic oscillator of frequency
//! `ω = √(k/m*)`, on which each method's linear stability limit is known exactly: velocity Verlet
//! `ω dt < 2`, RK4 `ω dt < 2√2`, the Yoshida / Forest–Ruth composition `ω dt < 1.573` (the trace
//! of its amplification matrix `K(w₁)K(w₀)K(w₁)` reaches 2 there; computed from the substep weights).
//! Just below the limit the energy stays bounded (the test allows any error below 10⁶ relative:
//! near the limit the error is large but does not grow); just above it the energy grows
//! exponentially and the run stops with [`DemError::Unstable`], naming the integrator, the step,
//! the growth and a smaller suggested step, at which the same run does not blow up.
mod common;

use common::{R, steel};
use dem_contacts::LinearSpring;
use dem_core::{
    Body, Checks, DemError, ForceModel, Integrator, Simulation, State, SystemBuilder, Vec2,
};
use dem_integrators::{RungeKutta4, VelocityVerlet, Yoshida4};

const K: f64 = 1e6;

fn spring() -> (State, ForceModel, f64) {
    let s = Body::sphere(R, steel()).unwrap();
    let mut b = SystemBuilder::new();
    b.add_particle(s, Vec2::zeros(), Vec2::new(0.5, 0.0), 0)
        .unwrap();
    b.add_particle(s, Vec2::new(2.0 * R, 0.0), Vec2::zeros(), 0)
        .unwrap();
    b.add_contacts(LinearSpring::new(K).unwrap(), &[[0, 1]])
        .unwrap();
    let (state, model) = b.build();
    let w = (K / (0.5 * s.mass)).sqrt();
    (state, model, w)
}

/// Runs 2000 steps at `ω dt = z` with energy checks every step and the given tolerance.
fn run<I: Integrator>(integ: I, z: f64, tolerance: f64) -> (Result<u64, DemError>, f64) {
    let (state, model, w) = spring();
    let dt = z / w;
    let mut sim = Simulation::new(state, model, integ, dt)
        .unwrap()
        .with_checks(Checks {
            finite_every: 1,
            energy_every: 1,
            energy_tolerance: tolerance,
            ..Checks::default()
        })
        .unwrap();
    let r = sim.run(2000, &mut ()).map(|s| s.steps);
    (r, dt)
}

fn check_limit<I: Integrator>(make: impl Fn() -> I, limit: f64) {
    let name = make().name();
    // Below the limit: bounded, whatever the size of the error.
    let (below, _) = run(make(), 0.98 * limit, 1e6);
    assert!(below.is_ok(), "{name} at 0.98 x its limit: {below:?}");
    // Above it: stopped, with the integrator, the step and a smaller step named.
    let (above, dt) = run(make(), 1.02 * limit, 1e-2);
    let err = above.unwrap_err();
    let message = err.to_string();
    println!("{name} at 1.02 x its limit: {message}");
    match err {
        DemError::Unstable {
            integrator,
            step,
            energy_change,
            tolerance,
            dt: dt_used,
            suggested_dt,
            ..
        } => {
            assert_eq!(integrator, name);
            assert!((1..2000).contains(&step));
            assert!(energy_change > tolerance);
            assert_eq!(dt_used, dt);
            assert!(suggested_dt <= 0.5 * dt && suggested_dt >= dt / 64.0);
            assert!(message.contains(name) && message.contains("try dt <="));
            // The suggestion is under the stability limit: the same run does not blow up there
            // (its energy never changes by as much as itself). It need not be accurate: near the
            // limit Verlet's energy oscillates by (ω dt)²/4 and RK4 loses energy every step.
            let (state, model, _) = spring();
            let mut sim = Simulation::new(state, model, make(), suggested_dt)
                .unwrap()
                .with_checks(Checks {
                    finite_every: 1,
                    energy_every: 1,
                    energy_tolerance: 1.0,
                    ..Checks::default()
                })
                .unwrap();
            sim.run(2000, &mut ())
                .expect("the suggested step is stable");
        }
        other => panic!("{name}: expected Unstable, got {other}"),
    }
}

#[test]
fn verlet_limit_is_omega_dt_2() {
    check_limit(VelocityVerlet::new, 2.0);
}

#[test]
fn rk4_limit_is_omega_dt_2_sqrt_2() {
    check_limit(RungeKutta4::new, 2.0 * 2f64.sqrt());
}

#[test]
fn yoshida4_limit_is_omega_dt_1_573() {
    check_limit(Yoshida4::new, 1.573);
}
