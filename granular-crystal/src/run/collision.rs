//! Runs a binary collision ([`CollisionSpec`]) to the moment the contact force is off for good:
//! measured restitution, contact time, peak overlap and the energy balance.
use crate::model::collision::{CollisionSpec, Geometry, STEPS_PER_CONTACT};
use crate::model::error::{AppError, AppResult};
use crate::model::sense::{Quantity, check};
use dem_contacts::{Hertz, HertzSphereWall, TensionCutoff, hertz_impact};
use dem_core::{Contact, Simulation, SystemBuilder, Vec2, Wall};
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
    /// The restitution of the law's own scaled collision (RK4, converged to 1e-12) for this
    /// pair, damping and speed: an independent value for the measured one (1 when elastic).
    pub restitution_law: f64,
    /// The pair's Hertz constant, N/m^{3/2}, and reduced mass, kg.
    pub pair: (f64, f64),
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

/// The collisions of one pair: a run per speed, and the fit that gave their damping, if any.
#[derive(Debug, Clone)]
pub struct CollisionTable {
    /// One run per speed, in the order given.
    pub runs: Vec<CollisionRun>,
    /// The fitted damping constants (`--fit-restitution`), if the damping was fitted.
    pub fit: Option<crate::model::collision::RestitutionFit>,
}

/// Largest excess of a measured restitution over 1 taken for the integrator's error (the elastic
/// collision at `t_c/2000` measures 1 + 5.4e-10); beyond it the run is a failure.
pub const RESTITUTION_SLACK: f64 = 1e-6;

/// Runs the collision with velocity Verlet at `t_c / 2000` of the elastic collision, in the
/// centre-of-mass frame (a wall stays put: its mass is infinite), until the force is off and the
/// bodies no longer overlap.
pub fn run_collision(spec: &CollisionSpec) -> AppResult<CollisionRun> {
    spec.validate()?;
    let [a, b] = spec.bodies()?;
    let r = spec.radius;
    let mu = dem_core::reduced_mass(a.mass, b.mass);
    let v = spec.speed;
    // Centre distance at first touch; the other body's centre (or the wall) sits there.
    let touch = a.radius + b.radius;
    let mut builder = SystemBuilder::new();
    builder
        .add_particle(a, Vec2::zeros(), Vec2::new(v * mu / a.mass, 0.0), 0)
        .map_err(AppError::Model)?;
    let k = if spec.geometry == Geometry::SphereWall {
        let wall =
            Wall::new(Vec2::new(touch, 0.0), Vec2::new(-1.0, 0.0)).map_err(AppError::Model)?;
        let law = TensionCutoff(HertzSphereWall);
        let k = law.pair_params(&a, &b).map_err(AppError::Model)?.k;
        crate::model::damping::add_walls(
            &mut builder,
            law,
            spec.damping,
            vec![wall],
            b.material,
            &[0],
        )?;
        k
    } else {
        builder
            .add_particle(
                b,
                Vec2::new(touch, 0.0),
                Vec2::new(-v * mu / b.mass, 0.0),
                0,
            )
            .map_err(AppError::Model)?;
        // The crystal's law, which picks sphere-sphere or the elliptic sphere-cylinder Hertz
        // law by the shapes.
        let law = TensionCutoff(Hertz);
        let k = law.pair_params(&a, &b).map_err(AppError::Model)?.k;
        crate::model::damping::add_contacts(&mut builder, law, spec.damping, &[[0, 1]])?;
        k
    };
    let (state, model) = builder.build();
    let scale = hertz_impact(k, mu, v);
    let dt = scale.contact_time / STEPS_PER_CONTACT;
    let mut sim =
        Simulation::new(state, model, VelocityVerlet::new(), dt).map_err(AppError::Model)?;
    let e0 = sim.energy();
    // Position of b (the wall stays at `touch`) and the relative velocity along x.
    let other = |s: &dem_core::State| s.pos().get(1).map_or(touch, |p| p.x);
    let relative = |s: &dem_core::State| s.vel().get(1).map_or(0.0, |u| u.x) - s.vel()[0].x;
    let (mut on, mut max_overlap, mut started) = (0u64, 0.0f64, false);
    let cap = (20.0 * STEPS_PER_CONTACT) as u64;
    while sim.steps() < cap {
        sim.step().map_err(AppError::Run)?;
        let (xa, xb) = (sim.state().pos()[0].x, other(sim.state()));
        let overlap = touch - (xb - xa);
        if xb <= xa {
            // The centres crossed: the pair passed through each other, and any "restitution"
            // measured after this (negative) means nothing.
            return Err(pass_through(spec, sim.state().time()));
        }
        max_overlap = max_overlap.max(overlap);
        if sim.current_forces()[0].norm() > 0.0 {
            (started, on) = (true, sim.steps());
        } else if started && overlap <= 0.0 {
            // Once the clamped force is zero the pair flies apart freely (the rebound speed is
            // final), but the overlap's elastic energy is only given up, to the clamp, as the
            // overlap closes: run until it has, so that the dissipated energy is all of it.
            break;
        }
    }
    let dissipated = sim.stats().dissipated_energy;
    let measured = relative(sim.state()) / v;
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
        restitution_law: crate::model::collision::law_restitution(&a, &b, spec.damping, v)?,
        pair: (k, mu),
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
             bodies passed through each other), no restitution can be measured"
        ),
    )
}
