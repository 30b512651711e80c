//! Runs a binary collision ([`CollisionSpec`]) to the moment the contact force is off for good:
//! measured restitution, contact time, peak overlap and the energy balance.
use crate::model::collision::{CollisionSpec, STEPS_PER_CONTACT};
use crate::model::error::{AppError, AppResult};
use crate::model::sense::{Quantity, check};
use dem_contacts::{HertzSphereSphere, TensionCutoff, hertz_impact, k_sphere_sphere};
use dem_core::{Body, Simulation, SystemBuilder, Vec2};
use dem_integrators::VelocityVerlet;

/// The outcome of a collision.
#[derive(Debug, Clone)]
pub struct CollisionRun {
    /// The collision.
    pub spec: CollisionSpec,
    /// Implausible radius or speed ([`crate::model::sense`]), one line each.
    pub warnings: Vec<String>,
    /// Relative normal speed after over before, in [0, 1]: the measured value, except that an
    /// excess over 1 within [`RESTITUTION_SLACK`] (the integrator's error on an elastic
    /// collision, ~5e-10 at the step used) reads 1.
    pub restitution: f64,
    /// The measured ratio itself (above 1 by the integration error for an elastic contact).
    pub restitution_measured: f64,
    /// Time the contact force was on, s (to a step).
    pub contact_time_s: f64,
    /// Largest overlap, m.
    pub max_overlap_m: f64,
    /// The elastic collision's peak overlap `δ_max`, m, and contact time `2.9433 δ_max / v`, s.
    pub elastic: (f64, f64),
    /// Step, s, and steps taken.
    pub dt: f64,
    /// Steps taken.
    pub steps: u64,
    /// Kinetic energy before, J.
    pub initial_energy_j: f64,
    /// Energy dissipated by the contact, J.
    pub dissipated_energy_j: f64,
    /// `|E + D − E₀| / E₀` at the end (kinetic + potential + dissipated).
    pub energy_error: f64,
}

/// Largest excess of a measured restitution over 1 taken for the integrator's error (the elastic
/// collision at `t_c/2000` measures 1 + 5.4e-10); beyond it the run is a failure.
pub const RESTITUTION_SLACK: f64 = 1e-6;

/// Runs the collision with velocity Verlet at `t_c / 2000` of the elastic collision, in the
/// centre-of-mass frame, until the force is off and the bodies no longer overlap.
pub fn run_collision(spec: &CollisionSpec) -> AppResult<CollisionRun> {
    spec.validate()?;
    let r = spec.radius;
    let a = Body::sphere(r, spec.materials[0]).map_err(AppError::Model)?;
    let b = Body::sphere(r, spec.materials[1]).map_err(AppError::Model)?;
    let mu = dem_core::reduced_mass(a.mass, b.mass);
    let v = spec.speed;
    let mut builder = SystemBuilder::new();
    builder
        .add_particle(a, Vec2::zeros(), Vec2::new(v * mu / a.mass, 0.0), 0)
        .map_err(AppError::Model)?;
    builder
        .add_particle(
            b,
            Vec2::new(2.0 * r, 0.0),
            Vec2::new(-v * mu / b.mass, 0.0),
            0,
        )
        .map_err(AppError::Model)?;
    let law = TensionCutoff(HertzSphereSphere);
    crate::model::damping::add_contacts(&mut builder, law, spec.damping, &[[0, 1]])?;
    let (state, model) = builder.build();
    let k = k_sphere_sphere(a.material.effective_modulus(&b.material), r, r);
    let scale = hertz_impact(k, mu, v);
    let dt = scale.contact_time / STEPS_PER_CONTACT;
    let mut sim =
        Simulation::new(state, model, VelocityVerlet::new(), dt).map_err(AppError::Model)?;
    let e0 = sim.energy();
    let (mut on, mut max_overlap, mut started) = (0u64, 0.0f64, false);
    let cap = (20.0 * STEPS_PER_CONTACT) as u64;
    while sim.steps() < cap {
        sim.step().map_err(AppError::Run)?;
        let p = sim.state().pos();
        let overlap = 2.0 * r - (p[1] - p[0]).norm();
        if p[1].x <= p[0].x {
            // The centres crossed: the pair passed through each other, and any "restitution"
            // measured after this (negative) means nothing.
            return Err(pass_through(spec, sim.state().time()));
        }
        max_overlap = max_overlap.max(overlap);
        if sim.current_forces()[1].norm() > 0.0 {
            (started, on) = (true, sim.steps());
        } else if started && overlap <= 0.0 {
            // Once the clamped force is zero the pair flies apart freely (the rebound speed is
            // final), but the overlap's elastic energy is only given up, to the clamp, as the
            // overlap closes: run until it has, so that the dissipated energy is all of it.
            break;
        }
    }
    let s = sim.state();
    let dissipated = sim.stats().dissipated_energy;
    let measured = (s.vel()[1].x - s.vel()[0].x) / v;
    if !(0.0..=1.0 + RESTITUTION_SLACK).contains(&measured) {
        return Err(AppError::invalid(
            "--speed",
            format!("{} m/s", spec.speed),
            format!(
                "a speed whose measured restitution is in [0, 1] (here {measured}, allowed \
                 excess {RESTITUTION_SLACK:e}): the contact law cannot model this collision"
            ),
        ));
    }
    Ok(CollisionRun {
        spec: spec.clone(),
        restitution: measured.min(1.0),
        restitution_measured: measured,
        warnings: [
            check("--radius", Quantity::Radius, r),
            check("--speed", Quantity::Speed, v),
        ]
        .into_iter()
        .flatten()
        .collect(),
        contact_time_s: on as f64 * dt,
        max_overlap_m: max_overlap,
        elastic: (scale.peak_overlap, scale.contact_time),
        dt,
        steps: sim.steps(),
        initial_energy_j: e0,
        dissipated_energy_j: dissipated,
        energy_error: ((sim.energy() + dissipated - e0) / e0).abs(),
    })
}

/// The failure of a collision whose spheres passed through each other at `t`.
fn pass_through(spec: &CollisionSpec, t: f64) -> AppError {
    AppError::invalid(
        "--speed",
        format!("{} m/s", spec.speed),
        format!(
            "a speed at which the spheres rebound: at {t:.3e} s their centres crossed (the \
             spheres passed through each other), no restitution can be measured"
        ),
    )
}
