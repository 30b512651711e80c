//! FIRE, the fast inertial relaxation engine (Bitzek, Koskinen, Gähler, Moseler, Gumbsch,
//! PRL 97, 170201, 2006): the last stage of settling with `[settling] method = "fire"`.
//!
//! Why: once gravity is gone, damped dynamics (`−c m v`) approaches rest like an overdamped
//! oscillator on the packing's softest mode (Hertz contacts are infinitely soft at zero overlap),
//! so most of its steps are spent creeping at kinetic energies of 1e-9 of the striker's. FIRE
//! keeps the motion inertial while it goes downhill and steers it along the force, and stops it
//! the moment it goes uphill; its step grows while it goes downhill.
//!
//! Each step, with the forces `F` at the current positions and the power `P = F·v`:
//!
//! * `P > 0`: `v ← (1 − α) v + α |v| F/|F|`; after more than `n_min` such steps in a row,
//!   `dt ← min(f_inc dt, dt_max)` and `α ← f_α α`;
//! * `P ≤ 0`: `x ← x − v dt/2` (FIRE 2.0's correction), `v ← 0`, `dt ← f_dec dt`, `α ← α_start`;
//!
//! then one velocity-Verlet step of the conservative forces (contacts and walls; no gravity, no
//! damping). `dt_max` is a fraction of the Gershgorin bound `2/ω̂` of Verlet's stability limit at
//! the current state (the damped settling's bound, [`crate::run::settle`]), updated every check.
//!
//! **At rest**: the same criteria as the damped settling, checked every `check_every` steps:
//! kinetic energy below `kinetic_tolerance` × the striker's and largest net force below
//! `force_tolerance` × its force scale. FIRE's restarts zero the velocities, so the kinetic
//! criterion alone says little right after one; the force criterion is what holds it to rest.
use crate::model::error::{AppError, AppResult, num};
use crate::model::fire::FireSpec;
use dem_core::{ForceEval, State, Vec2};

/// The rest criteria and the striker's scales they are relative to.
#[derive(Debug, Clone, Copy)]
pub struct Rest {
    /// The striker's kinetic energy, J.
    pub energy_scale: f64,
    /// The striker's force scale, N.
    pub force_scale: f64,
    /// Kinetic energy below this fraction of `energy_scale`.
    pub kinetic_tolerance: f64,
    /// Largest net force below this fraction of `force_scale`.
    pub force_tolerance: f64,
    /// Give up at this time, s.
    pub max_time: f64,
    /// Give up after this many steps (see [`step_cap`]): a relaxation whose step collapses
    /// never reaches `max_time`, and must still end.
    pub max_steps: u64,
    /// Steps between checks.
    pub check_every: u64,
}

/// What the relaxation did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Relaxed {
    /// Steps taken.
    pub steps: u64,
    /// Smallest and largest step, s.
    pub dt_range: [f64; 2],
    /// Largest net force at the end, over the force scale.
    pub residual: f64,
    /// Kinetic energy at the end, over the energy scale.
    pub kinetic: f64,
}

/// A step below this fraction of the largest one has collapsed (about 40 restarts in a row
/// without the step growing back): the relaxation is making no progress and ends with an error
/// at the next check rather than crawling on to the step cap.
pub const COLLAPSED: f64 = 1e-12;

/// The step cap of a relaxation from time `t0` with step `dt0` to `max_time`: the steps that
/// reach `max_time` at `dt0` (FIRE's step is never below `dt0` for long, since it grows by
/// `f_inc` after `n_min` steps downhill; a run at rest takes far fewer). A FIRE that restarts at
/// every step (its step halving each time) reaches it in about `(max_time − t0)/dt0` steps
/// rather than looping for ever below `max_time`.
pub fn step_cap(t0: f64, dt0: f64, max_time: f64) -> u64 {
    let steps = ((max_time - t0) / dt0).ceil();
    if steps.is_finite() && steps > 1.0 {
        steps.min(u64::MAX as f64) as u64
    } else {
        1
    }
}

/// Relaxes `state` under `model` (conservative forces only) until at rest by `rest`, starting
/// with step `dt0`; `dt_bound(pos)` is the stability bound `2/ω̂` at `pos`. Fails with
/// [`AppError::NotSettled`] (naming `realization`) when not at rest by `rest.max_time` or
/// after `rest.max_steps` steps.
pub fn relax<F: ForceEval + ?Sized>(
    model: &F,
    state: &mut State,
    fire: &FireSpec,
    rest: &Rest,
    dt0: f64,
    mut dt_bound: impl FnMut(&[Vec2]) -> f64,
    realization: u64,
) -> AppResult<Relaxed> {
    let n = state.len();
    let mut force = vec![Vec2::zeros(); n];
    model.eval_forces(state.time(), state.pos(), state.vel(), &mut force);
    let mut dt_max = fire.dt_max * dt_bound(state.pos());
    let mut dt = dt0.min(dt_max);
    let mut alpha = fire.alpha_start;
    let mut downhill = 0u32;
    let mut dt_range = [dt, dt];
    let mut steps = 0u64;
    loop {
        {
            let (time, pos, vel, inv_mass) = state.kinematics_mut();
            let power: f64 = force.iter().zip(vel.iter()).map(|(f, v)| f.dot(v)).sum();
            if power > 0.0 {
                let v_norm = vel.iter().map(|v| v.norm_squared()).sum::<f64>().sqrt();
                let f_norm = force.iter().map(|f| f.norm_squared()).sum::<f64>().sqrt();
                let steer = if f_norm > 0.0 {
                    alpha * v_norm / f_norm
                } else {
                    0.0
                };
                for (v, f) in vel.iter_mut().zip(&force) {
                    *v = *v * (1.0 - alpha) + f * steer;
                }
                downhill += 1;
                if downhill > fire.n_min {
                    dt = (dt * fire.f_inc).min(dt_max);
                    alpha *= fire.f_alpha;
                }
            } else {
                // FIRE 2.0's correction (Guénolé et al., Comput. Mater. Sci. 175, 109584, 2020):
                // step back half a step from the uphill move before stopping (here 15 % fewer
                // steps for steel-steel, 15 % for delrin-steel, over 15 members).
                for (p, v) in pos.iter_mut().zip(vel.iter()) {
                    *p -= *v * (0.5 * dt);
                }
                model.eval_forces(*time, pos, vel, &mut force);
                vel.fill(Vec2::zeros());
                downhill = 0;
                dt *= fire.f_dec;
                alpha = fire.alpha_start;
            }
            let half = 0.5 * dt;
            for ((p, v), (f, w)) in pos
                .iter_mut()
                .zip(vel.iter_mut())
                .zip(force.iter().zip(inv_mass))
            {
                *v += f * (half * w);
                *p += *v * dt;
            }
            *time += dt;
            model.eval_forces(*time, pos, vel, &mut force);
            for ((v, f), w) in vel.iter_mut().zip(&force).zip(inv_mass) {
                *v += f * (half * w);
            }
        }
        steps += 1;
        dt_range = [dt_range[0].min(dt), dt_range[1].max(dt)];
        if !steps.is_multiple_of(rest.check_every) {
            continue;
        }
        crate::model::interrupt::check()?;
        let kinetic = state.kinetic_energy() / rest.energy_scale;
        let residual = force.iter().map(|f| f.norm()).fold(0.0, f64::max) / rest.force_scale;
        if !(kinetic.is_finite() && residual.is_finite()) {
            return Err(AppError::NotSettled(format!(
                "realization {realization}: FIRE relaxation went non-finite at t = {} s",
                num(state.time())
            )));
        }
        if kinetic < rest.kinetic_tolerance && residual < rest.force_tolerance {
            return Ok(Relaxed {
                steps,
                dt_range,
                residual,
                kinetic,
            });
        }
        let collapsed = dt < COLLAPSED * dt_max;
        if collapsed || steps >= rest.max_steps {
            let why = if collapsed {
                format!(
                    "its step collapsed to {} s, below {COLLAPSED:e} of the largest",
                    num(dt)
                )
            } else {
                format!(
                    "the step cap {}: settling.max_time at the handover step",
                    rest.max_steps
                )
            };
            return Err(AppError::NotSettled(format!(
                "realization {realization} not at rest after {steps} FIRE steps ({why}; t = {} \
                 s, kinetic energy {kinetic:.3e}, residual force {residual:.3e} of the \
                 striker's); use settling.method = \"damped\" or other [settling.fire] \
                 parameters",
                num(state.time())
            )));
        }
        if state.time() >= rest.max_time {
            return Err(AppError::NotSettled(format!(
                "realization {realization} not at rest after settling.max_time = {} s with FIRE \
                 (kinetic energy {kinetic:.3e}, residual force {residual:.3e} of the striker's); \
                 raise settling.max_time or use settling.method = \"damped\"",
                num(rest.max_time)
            )));
        }
        dt_max = fire.dt_max * dt_bound(state.pos());
        dt = dt.min(dt_max);
    }
}
