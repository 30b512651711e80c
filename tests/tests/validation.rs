//! Bad input gives the structured `DemError` variant naming the value; a run whose state turns
//! non-finite stops with `NonFiniteState` or `Unstable` naming the step and the particle,
//! before any observer sees a non-finite value.
mod common;

use common::{R, steel};
use dem_contacts::{Hertz, HertzSphereSphere, LinearSpring, TensionCutoff};
use dem_core::{
    AccelerationSensors, Body, Checks, DemError, ForceModel, Material, Observer, Shape, Simulation,
    State, SystemBuilder, Vec2,
};
use dem_integrators::{RungeKutta4, VelocityVerlet};

/// Asserts an `InvalidParameter` error for `field` carrying `value` (NaN matches NaN).
#[track_caller]
fn assert_invalid<T: std::fmt::Debug>(r: Result<T, DemError>, field: &str, value: f64) {
    match r {
        Err(DemError::InvalidParameter {
            field: f,
            value: v,
            allowed,
        }) => {
            assert_eq!(f, field);
            assert!(
                v == value || (v.is_nan() && value.is_nan()),
                "{v} vs {value}"
            );
            assert!(!allowed.is_empty());
            // The message names the field and the value.
            let msg = DemError::InvalidParameter {
                field: f.clone(),
                value: v,
                allowed,
            }
            .to_string();
            assert!(msg.contains(&f) && msg.contains(&format!("{v}")), "{msg}");
        }
        other => panic!("expected InvalidParameter({field} = {value}), got {other:?}"),
    }
}

const BAD_POSITIVE: [f64; 5] = [0.0, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY];

#[test]
fn material_validation() {
    for v in BAD_POSITIVE {
        assert_invalid(Material::new(v, 1e9, 0.3), "material.density", v);
        assert_invalid(Material::new(1000.0, v, 0.3), "material.youngs_modulus", v);
    }
    for nu in [-1.0, -1.5, 0.5, 0.7, f64::NAN, f64::INFINITY] {
        assert_invalid(Material::new(1000.0, 1e9, nu), "material.poisson_ratio", nu);
    }
    // The open interval's interior is accepted, including auxetic values.
    for nu in [-0.999, -0.5, 0.0, 0.499] {
        assert!(Material::new(1000.0, 1e9, nu).is_ok());
    }
    // Deserialised (unchecked) materials are caught by validate.
    let m = Material {
        density: 1.0,
        youngs_modulus: -5.0,
        poisson_ratio: 0.3,
    };
    assert_invalid(m.validate(), "material.youngs_modulus", -5.0);
}

#[test]
fn body_validation() {
    for v in BAD_POSITIVE {
        assert_invalid(Body::sphere(v, steel()), "sphere.radius", v);
        assert_invalid(Body::cylinder(v, R, steel()), "cylinder.radius", v);
        assert_invalid(Body::cylinder(R, v, steel()), "cylinder.height", v);
        assert_invalid(
            Body::sphere(R, steel()).unwrap().with_mass(v),
            "body.mass",
            v,
        );
    }
    let mut b = Body::sphere(R, steel()).unwrap();
    b.mass = -2.0;
    assert_invalid(b.validate(), "body.mass", -2.0);
    b.mass = 1.0;
    b.radius = f64::NAN;
    assert_invalid(b.validate(), "body.radius", f64::NAN);
    // A hand-built body with a bad mass is refused by the builder too.
    let mut bad = Body::sphere(R, steel()).unwrap();
    bad.mass = 0.0;
    let mut sb = SystemBuilder::new();
    assert_invalid(
        sb.add_particle(bad, Vec2::zeros(), Vec2::zeros(), 0),
        "body.mass",
        0.0,
    );
    // Walls are not particles.
    let w = Body::wall(steel()).unwrap();
    assert!(matches!(w.shape, Shape::Wall));
    assert!(sb.add_particle(w, Vec2::zeros(), Vec2::zeros(), 0).is_err());
    assert!(sb.is_empty());
}

#[test]
fn non_finite_vectors() {
    let s = Body::sphere(R, steel()).unwrap();
    let mut b = SystemBuilder::new();
    b.add_particle(s, Vec2::zeros(), Vec2::zeros(), 0).unwrap();
    for bad in [f64::NAN, f64::INFINITY] {
        match b.add_particle(s, Vec2::new(1.0, bad), Vec2::zeros(), 0) {
            Err(DemError::NonFiniteVector {
                field, index, y, ..
            }) => {
                assert_eq!(field, "position");
                assert_eq!(index, 1);
                assert!(y.is_nan() || y.is_infinite());
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            b.add_particle(s, Vec2::zeros(), Vec2::new(bad, 0.0), 0),
            Err(DemError::NonFiniteVector {
                field: "velocity",
                index: 1,
                ..
            })
        ));
        assert!(matches!(
            b.set_velocity(0, Vec2::new(0.0, bad)),
            Err(DemError::NonFiniteVector {
                field: "velocity",
                index: 0,
                ..
            })
        ));
    }
    assert!(matches!(
        b.set_velocity(5, Vec2::zeros()),
        Err(DemError::IndexOutOfRange {
            index: 5,
            count: 1,
            ..
        })
    ));
    assert!(dem_core::Wall::new(Vec2::zeros(), Vec2::zeros()).is_err());
    assert!(dem_core::Wall::new(Vec2::new(f64::NAN, 0.0), Vec2::new(1.0, 0.0)).is_err());
}

fn three_spheres() -> SystemBuilder {
    let s = Body::sphere(R, steel()).unwrap();
    let mut b = SystemBuilder::new();
    for i in 0..3 {
        b.add_particle(s, Vec2::new(2.0 * R * i as f64, 0.0), Vec2::zeros(), 0)
            .unwrap();
    }
    b
}

#[test]
fn contact_list_validation() {
    let mut b = three_spheres();
    assert_eq!(
        b.add_contacts(HertzSphereSphere, &[[0, 1], [2, 2]])
            .unwrap_err(),
        DemError::SelfContact {
            contact: 1,
            particle: 2
        }
    );
    // Within one list: the same pair twice, in either order.
    for pairs in [[[0, 1], [0, 1]], [[0, 1], [1, 0]]] {
        assert!(matches!(
            three_spheres().add_contacts(HertzSphereSphere, &pairs),
            Err(DemError::DuplicateContact { .. })
        ));
    }
    // Across lists.
    let mut b = three_spheres();
    b.add_contacts(TensionCutoff(Hertz), &[[0, 1]]).unwrap();
    assert_eq!(
        b.add_contacts(LinearSpring::new(1.0).unwrap(), &[[1, 2], [1, 0]])
            .unwrap_err(),
        DemError::DuplicateContact { a: 1, b: 0 }
    );
    assert_eq!(
        three_spheres().add_contacts(Hertz, &[[0, 3]]).unwrap_err(),
        DemError::IndexOutOfRange {
            field: "contact",
            index: 3,
            count: 3
        }
    );
    // A law that does not describe the pair of shapes.
    let mut b = three_spheres();
    let c = Body::cylinder(R, R, steel()).unwrap();
    let ci = b
        .add_particle(c, Vec2::new(0.0, 5.0 * R), Vec2::zeros(), 1)
        .unwrap();
    assert!(matches!(
        b.add_contacts(HertzSphereSphere, &[[0, ci]]),
        Err(DemError::IncompatibleShapes {
            law: "hertz sphere-sphere",
            ..
        })
    ));
    for k in BAD_POSITIVE {
        assert_invalid(LinearSpring::new(k), "linear spring k", k);
    }
}

fn two_sphere_sim(dt: f64) -> Result<Simulation<VelocityVerlet>, DemError> {
    let mut b = three_spheres();
    b.add_contacts(TensionCutoff(Hertz), &[[0, 1], [1, 2]])
        .unwrap();
    let (state, model) = b.build();
    Simulation::new(state, model, VelocityVerlet::new(), dt)
}

#[test]
fn time_step_validation() {
    for dt in [0.0, -1e-7, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_invalid(two_sphere_sim(dt), "dt", dt);
        let mut sim = two_sphere_sim(1e-7).unwrap();
        assert_invalid(sim.set_dt(dt), "dt", dt);
        assert_eq!(sim.dt(), 1e-7);
    }
    let sim = two_sphere_sim(1e-7).unwrap();
    let checks = Checks {
        energy_tolerance: 0.0,
        ..Checks::default()
    };
    assert_invalid(sim.with_checks(checks), "energy_tolerance", 0.0);
    let mut sim = two_sphere_sim(1e-7).unwrap();
    assert_invalid(sim.run_until(f64::NAN, &mut ()), "t_end", f64::NAN);
    assert!(matches!(
        sim.set_velocity(7, Vec2::zeros()),
        Err(DemError::IndexOutOfRange { index: 7, .. })
    ));
    assert!(sim.set_velocity(0, Vec2::new(f64::NAN, 0.0)).is_err());
    assert!(
        AccelerationSensors::new(vec!["a".into()], vec![9], 1, 3).is_err()
            && AccelerationSensors::new(vec!["a".into()], vec![0], 0, 3).is_err()
            && AccelerationSensors::new(vec![], vec![0], 1, 3).is_err()
    );
}

/// Records every step and remembers whether anything it was shown was not finite.
#[derive(Default)]
struct Watchdog {
    seen: u64,
    last_step: u64,
    saw_non_finite: bool,
}

impl Observer for Watchdog {
    fn wants(&self, _step: u64) -> bool {
        true
    }
    fn observe(&mut self, step: u64, state: &State, forces: &[Vec2], _m: &ForceModel) {
        self.seen += 1;
        self.last_step = step;
        let finite = |v: &Vec2| v.x.is_finite() && v.y.is_finite();
        if !(state.pos().iter().all(finite)
            && state.vel().iter().all(finite)
            && forces.iter().all(finite))
        {
            self.saw_non_finite = true;
        }
    }
}

/// A bonded (no cut-off) Hertz pair, pre-compressed by 1 % of R, with a time step 10⁵ times the
/// contact's oscillation period: the explicit integrators blow up.
fn exploding(energy_every: u64) -> (State, ForceModel, Checks) {
    let s = Body::sphere(R, steel()).unwrap();
    let mut b = SystemBuilder::new();
    b.add_particle(s, Vec2::zeros(), Vec2::new(0.1, 0.0), 0)
        .unwrap();
    b.add_particle(s, Vec2::new(1.99 * R, 0.0), Vec2::zeros(), 0)
        .unwrap();
    b.add_contacts(Hertz, &[[0, 1]]).unwrap();
    let (state, model) = b.build();
    let checks = Checks {
        finite_every: 1,
        energy_every,
        energy_tolerance: 1e-2,
        ..Checks::default()
    };
    (state, model, checks)
}

fn check_blow_up<I: dem_core::Integrator>(integrator: I, energy_every: u64) {
    let (state, model, checks) = exploding(energy_every);
    let n = state.len();
    let mut sim = Simulation::new(state, model, integrator, 1e-2)
        .unwrap()
        .with_checks(checks)
        .unwrap();
    let mut watch = Watchdog::default();
    let err = sim.run(100_000, &mut watch).unwrap_err();
    println!("{}: {err}", sim.integrator().name());
    match err {
        DemError::NonFiniteState {
            step,
            particle,
            quantity,
            time,
        } => {
            assert!(step >= 1 && particle < n && time > 0.0);
            assert!(["position", "velocity", "force"].contains(&quantity));
            assert_eq!(step, sim.steps());
            // Statistics count the steps taken, also when the run stopped with an error.
            assert_eq!(sim.stats().steps, step);
            // The run stopped at the first non-finite step: the step before was observed, not this one.
            assert_eq!(watch.last_step, step - 1);
        }
        DemError::Unstable {
            integrator,
            step,
            particle,
            energy_change,
            tolerance,
            dt,
            suggested_dt,
            ..
        } => {
            assert!(energy_every > 0, "no energy check was asked for");
            assert!(step >= 1 && particle < n);
            assert!(energy_change.is_nan() || energy_change.abs() > tolerance);
            assert_eq!(integrator, sim.integrator().name());
            assert!(suggested_dt < dt && suggested_dt >= dt / 64.0);
        }
        other => panic!("unexpected error {other}"),
    }
    assert!(watch.seen >= 1);
    assert!(
        !watch.saw_non_finite,
        "an observer was shown a non-finite value"
    );
}

#[test]
fn blow_up_stops_the_run() {
    // Without energy checks only the finiteness check can stop it; with them, the energy check
    // usually fires first.
    for every in [0, 1, 100] {
        check_blow_up(VelocityVerlet::new(), every);
        check_blow_up(RungeKutta4::new(), every);
    }
}

/// The same pair (bonded Hertz, 1 % pre-compression, a small transverse velocity too) over a sweep
/// of time steps: whatever the path to overflow, no observer is shown a non-finite value. Before
/// `Simulation` checked the observed forces, RK4 showed NaN forces at a finite state far out in
/// the blow-up for about 40 % of these steps (positions ~1e160 overflow `|Δx|²` in the kernel).
#[test]
fn blow_up_sweep_never_shows_observers_non_finite_values() {
    for rk4 in [false, true] {
        for j in 0..120 {
            let dt = 1e-4 * 1.03f64.powi(j);
            let s = Body::sphere(R, steel()).unwrap();
            let mut b = SystemBuilder::new();
            b.add_particle(s, Vec2::zeros(), Vec2::new(0.1, 0.03), 0)
                .unwrap();
            b.add_particle(s, Vec2::new(1.99 * R, 0.0), Vec2::zeros(), 0)
                .unwrap();
            b.add_contacts(Hertz, &[[0, 1]]).unwrap();
            let (state, model) = b.build();
            let checks = Checks {
                finite_every: 1,
                energy_every: 0,
                energy_tolerance: 1e-2,
                ..Checks::default()
            };
            let mut watch = Watchdog::default();
            let err = if rk4 {
                Simulation::new(state, model, RungeKutta4::new(), dt)
                    .unwrap()
                    .with_checks(checks)
                    .unwrap()
                    .run(100_000, &mut watch)
            } else {
                Simulation::new(state, model, VelocityVerlet::new(), dt)
                    .unwrap()
                    .with_checks(checks)
                    .unwrap()
                    .run(100_000, &mut watch)
            }
            .unwrap_err();
            assert!(
                matches!(err, DemError::NonFiniteState { particle, .. } if particle < 2),
                "{err}"
            );
            assert!(
                !watch.saw_non_finite,
                "rk4 = {rk4}, dt = {dt:e}: observer saw non-finite"
            );
        }
    }
}

#[test]
fn finite_state_with_non_finite_forces_is_not_observed() {
    // Finite positions 1e200 apart: |Δx|² overflows, and the bonded law's force is NaN.
    let s = Body::sphere(R, steel()).unwrap();
    let mut b = SystemBuilder::new();
    b.add_particle(s, Vec2::zeros(), Vec2::zeros(), 0).unwrap();
    b.add_particle(s, Vec2::new(1e200, 0.0), Vec2::zeros(), 0)
        .unwrap();
    b.add_contacts(Hertz, &[[0, 1]]).unwrap();
    let (state, model) = b.build();
    let mut sim = Simulation::new(state, model, RungeKutta4::new(), 1e-7).unwrap();
    let mut watch = Watchdog::default();
    let err = sim.run(10, &mut watch).unwrap_err();
    assert!(
        matches!(
            err,
            DemError::NonFiniteState {
                step: 0,
                quantity: "force",
                particle: 0,
                ..
            }
        ),
        "{err}"
    );
    assert_eq!(watch.seen, 0);
}

#[test]
fn a_rejected_contact_list_leaves_the_builder_unchanged() {
    // The second list is refused (it repeats (0, 1) of the first); its other pair (1, 2) must not
    // count as added, so that the corrected list is then accepted.
    let mut b = three_spheres();
    b.add_contacts(TensionCutoff(Hertz), &[[0, 1]]).unwrap();
    assert!(matches!(
        b.add_contacts(TensionCutoff(Hertz), &[[1, 2], [1, 0]]),
        Err(DemError::DuplicateContact { a: 1, b: 0 })
    ));
    b.add_contacts(TensionCutoff(Hertz), &[[1, 2]]).unwrap();
    let (_, model) = b.build();
    assert_eq!(model.terms().len(), 2);
    let pairs: Vec<_> = model
        .terms()
        .iter()
        .flat_map(|t| t.contact_pairs())
        .collect();
    assert_eq!(pairs, vec![[0, 1], [1, 2]]);
}
