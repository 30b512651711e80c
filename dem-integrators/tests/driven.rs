//! A force prescribed in time: each integrator must evaluate it at the times its scheme says.
//!
//! A free particle of mass `m`, from rest at `t = 0`, under `F(t) = m c t` along x: exactly
//! `v = c t²/2`, `x = c t³/6`. With a force of time only, the schemes reduce to quadratures
//! whose errors are known in closed form:
//! - velocity Verlet's two half kicks are the trapezoid rule, exact for an acceleration linear
//!   in `t`, so `v` is exact; its drift `x += dt v_n + dt²/2 a_n` misses `c dt³/6` a step, so
//!   after `N` steps to `T`, `x = c T³/6 − c T dt²/6`;
//! - RK4 is Simpson's rule here, exact for the cubic `x` and the quadratic `v`;
//! - Yoshida4's substeps (`w₁ dt, w₀ dt, w₁ dt`) each miss `c (w dt)³/6`, which sum to zero by
//!   its third-order condition `w₀³ + 2 w₁³ = 0`: exact too.
//!
//! A force evaluated at a wrong time (the clock advanced the wrong way, a wrong half step, a
//! stage at the wrong time) moves these by far more than rounding.
use std::sync::Mutex;

use dem_core::{Body, ForceEval, Integrator, Material, State, SystemBuilder, Vec2};
use dem_integrators::{AnyIntegrator, RungeKutta4, VelocityVerlet, Yoshida4};

const MASS: f64 = 2.0;
/// The acceleration's rate, m/s³.
const C: f64 = 3.0;

struct Ramp;

impl ForceEval for Ramp {
    fn eval_forces(&self, t: f64, _pos: &[Vec2], _vel: &[Vec2], out: &mut [Vec2]) {
        for f in out.iter_mut() {
            *f = Vec2::new(MASS * C * t, 0.0);
        }
    }
}

fn at_rest() -> State {
    let steel = Material::new(8000.0, 200e9, 0.3).unwrap();
    let body = Body::sphere(0.01, steel).unwrap().with_mass(MASS).unwrap();
    let mut b = SystemBuilder::new();
    b.add_particle(body, Vec2::zeros(), Vec2::zeros(), 0)
        .unwrap();
    b.build().0
}

/// `(x, v, time)` after `steps` steps of `dt`.
fn run<I: Integrator>(mut integ: I, dt: f64, steps: u32) -> (f64, f64, f64) {
    let mut state = at_rest();
    for _ in 0..steps {
        integ.step(&Ramp, &mut state, dt);
    }
    (state.pos()[0].x, state.vel()[0].x, state.time())
}

fn close(name: &str, what: &str, got: f64, want: f64) {
    // Rounding over 100 steps is ~1e-14 of the values; a force a step off in time moves them by
    // O(dt/T) = 1e-2 or more.
    assert!(
        (got - want).abs() <= 1e-10 * want.abs(),
        "{name}: {what} {got:e}, want {want:e}"
    );
}

#[test]
fn a_force_of_time_is_integrated_as_each_scheme_says() {
    let (dt, steps) = (0.01, 100);
    let t = dt * f64::from(steps);
    let (x_exact, v_exact) = (C * t.powi(3) / 6.0, C * t * t / 2.0);
    let (x, v, time) = run(VelocityVerlet::new(), dt, steps);
    close("verlet", "x", x, x_exact - C * t * dt * dt / 6.0);
    close("verlet", "v", v, v_exact);
    close("verlet", "time", time, t);
    for (name, (x, v, time)) in [
        ("rk4", run(RungeKutta4::new(), dt, steps)),
        ("yoshida4", run(Yoshida4::new(), dt, steps)),
    ] {
        close(name, "x", x, x_exact);
        close(name, "v", v, v_exact);
        close(name, "time", time, t);
    }
}

/// The ramp, remembering the positions of its last evaluation.
struct Recording(Mutex<Vec<Vec2>>);

impl ForceEval for Recording {
    fn eval_forces(&self, t: f64, pos: &[Vec2], vel: &[Vec2], out: &mut [Vec2]) {
        Ramp.eval_forces(t, pos, vel, out);
        *self.0.lock().unwrap() = pos.to_vec();
    }
}

/// `forces_at_end` says whether a step's last force evaluation is at the positions the step ends
/// at (the simulation then takes the dissipated power from that evaluation instead of a pass of
/// its own): true for Verlet and Yoshida4, false for RK4, whose last stage is a trial state.
#[test]
fn forces_at_end_is_where_the_last_evaluation_was() {
    for name in AnyIntegrator::NAMES {
        let mut integ = AnyIntegrator::from_name(name).unwrap();
        let (mut state, f) = (at_rest(), Recording(Mutex::new(Vec::new())));
        for _ in 0..5 {
            integ.step(&f, &mut state, 0.01);
            let at_end = *f.0.lock().unwrap() == state.pos();
            assert_eq!(integ.forces_at_end(), at_end, "{name}");
        }
        assert_eq!(integ.forces_at_end(), name != "rk4", "{name}");
    }
}
