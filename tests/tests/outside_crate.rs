//! A user's own lattice, contact law and integrator (crate `outside-lattice`, which depends on
//! `dem-core` alone) plugged into the framework: topology, the law's derivatives, and runs that
//! check momentum conservation, the integrator's first order and its bounded energy error.
mod common;

use common::{R, delrin, fitted_order, momentum_scale, order, proptest_config, steel};
use dem_contacts::{HertzSphereSphere, LinearSpring};
use dem_core::{
    AccelerationSensors, Body, Checks, Contact, CountingForces, EnergyTrace, ForceModel,
    Integrator, Lattice, Simulation, State, SystemBuilder, Vec2,
};
use dem_integrators::{RungeKutta4, VelocityVerlet};
use outside_lattice::{Honeycomb, PowerLaw, SUBLATTICE_A, SUBLATTICE_B, SymplecticEuler};
use proptest::prelude::*;
use std::collections::HashSet;

/// A honeycomb of steel `A` sites (radius 1.2 R) and delrin `B` sites (radius 0.8 R; bond length
/// 2R), velocities from `vel_of`, one contact list of `law`.
fn honeycomb_system<C: Contact>(
    nx: usize,
    ny: usize,
    law: C,
    mut vel_of: impl FnMut(usize) -> Vec2,
) -> (Honeycomb, State, ForceModel) {
    let lat = Honeycomb::new(nx, ny, 1.2 * R, 0.8 * R).unwrap();
    let mut b = SystemBuilder::new();
    b.add_lattice(&lat, Vec2::zeros(), |_, site| {
        let m = if site.species == SUBLATTICE_A {
            steel()
        } else {
            delrin()
        };
        Body::sphere(site.radius, m)
    })
    .unwrap();
    for s in 0..b.len() {
        b.set_velocity(s, vel_of(s)).unwrap();
    }
    b.add_contacts(law, &lat.contacts()).unwrap();
    let (state, model) = b.build();
    (lat, state, model)
}

proptest! {
    #![proptest_config(proptest_config(64, "proptest-regressions/outside_crate.txt"))]

    /// Unique, complete (exactly the touching pairs), zero initial overlap, A–B bonds only,
    /// interior coordination 3.
    #[test]
    fn honeycomb_topology(nx in 1usize..9, ny in 1usize..9, ra_frac in 0.2..0.8f64) {
        let d = 2.0 * R;
        let lat = Honeycomb::new(nx, ny, ra_frac * d, (1.0 - ra_frac) * d).unwrap();
        let sites = lat.sites();
        let contacts = lat.contacts();
        prop_assert_eq!(sites.len(), nx * ny);
        let mut seen = HashSet::new();
        let mut deg = vec![0usize; sites.len()];
        for &[a, b] in &contacts {
            prop_assert!(a != b && a < sites.len() && b < sites.len());
            prop_assert!(seen.insert((a.min(b), a.max(b))), "duplicate ({a}, {b})");
            prop_assert_ne!(sites[a].species, sites[b].species, "bond inside a sublattice");
            let sum = sites[a].radius + sites[b].radius;
            let dist = (sites[a].position - sites[b].position).norm();
            prop_assert!(((dist - sum) / sum).abs() < 1e-12, "overlap {:e}", sum - dist);
            deg[a] += 1;
            deg[b] += 1;
        }
        for a in 0..sites.len() {
            for b in a + 1..sites.len() {
                if !seen.contains(&(a, b)) {
                    let sum = sites[a].radius + sites[b].radius;
                    let dist = (sites[a].position - sites[b].position).norm();
                    prop_assert!(dist > sum * (1.0 + 1e-9), "{a}, {b} touch but are not bonded");
                }
            }
        }
        for j in 0..ny {
            for i in 0..nx {
                let s = lat.index(i, j).unwrap();
                prop_assert!(deg[s] <= 3);
                if i >= 1 && i + 1 < nx && j >= 1 && j + 1 < ny {
                    prop_assert_eq!(deg[s], 3, "interior site ({}, {})", i, j);
                }
            }
        }
        let groups = lat.contacts_by_species();
        prop_assert!(groups.iter().all(|(k, _)| *k == (SUBLATTICE_A, SUBLATTICE_B)));
    }

    /// The power law: `F = dU/dδ` and `dF/dδ = stiffness` by central differences (relative 1e-7),
    /// zero for δ ≤ 0.
    #[test]
    fn power_law_derivatives(
        p in 1.0..3.0f64, c in 0.1..10.0f64, log_d in -8.0..-3.0f64, r1 in 1e-3..5e-2f64, r2 in 1e-3..5e-2f64
    ) {
        let law = PowerLaw::new(c, p).unwrap();
        let a = Body::sphere(r1, steel()).unwrap();
        let b = Body::cylinder(r2, r1, delrin()).unwrap();
        let prm = law.pair_params(&a, &b).unwrap();
        let d = 10f64.powf(log_d);
        let h = 1e-5 * d;
        let fd = (law.energy(&prm, d + h) - law.energy(&prm, d - h)) / (2.0 * h);
        let f = law.force(&prm, d);
        prop_assert!((fd - f).abs() <= 1e-7 * f, "F {f:e} vs dU/dδ {fd:e}");
        let fs = (law.force(&prm, d + h) - law.force(&prm, d - h)) / (2.0 * h);
        let s = law.stiffness(&prm, d);
        prop_assert!((fs - s).abs() <= 1e-7 * s, "stiffness {s:e} vs dF/dδ {fs:e}");
        for neg in [0.0, -d] {
            prop_assert_eq!(law.force(&prm, neg), 0.0);
            prop_assert_eq!(law.energy(&prm, neg), 0.0);
        }
    }

    /// With `c = 4/3`, `p = 3/2` the user's law is the framework's sphere–sphere Hertz law.
    #[test]
    fn power_law_reduces_to_hertz(r1 in 1e-3..5e-2f64, r2 in 1e-3..5e-2f64, log_d in -8.0..-4.0f64) {
        let law = PowerLaw::new(4.0 / 3.0, 1.5).unwrap();
        let a = Body::sphere(r1, steel()).unwrap();
        let b = Body::sphere(r2, delrin()).unwrap();
        let k_own = law.pair_params(&a, &b).unwrap().k;
        let hertz = HertzSphereSphere.pair_params(&a, &b).unwrap();
        prop_assert!(((k_own - hertz.k) / hertz.k).abs() < 1e-14);
        let d = 10f64.powf(log_d);
        let p = law.pair_params(&a, &b).unwrap();
        let (f1, f2) = (law.force(&p, d), HertzSphereSphere.force(&hertz, d));
        prop_assert!(((f1 - f2) / f2).abs() < 1e-13);
        let (e1, e2) = (law.energy(&p, d), HertzSphereSphere.energy(&hertz, d));
        prop_assert!(((e1 - e2) / e2).abs() < 1e-13);
    }

    /// Momentum conservation with the user's lattice, law and integrator, random velocities.
    #[test]
    fn own_plugins_conserve_momentum(
        nx in 2usize..6, ny in 2usize..6,
        vel in prop::collection::vec((-1.0..1.0f64, -1.0..1.0f64), 36),
    ) {
        let law = PowerLaw::quadratic(1.0).unwrap();
        let (_, state, model) =
            honeycomb_system(nx, ny, law, |s| Vec2::new(vel[s].0, vel[s].1));
        let p0 = state.momentum();
        let scale = momentum_scale(&state);
        let mut sim = Simulation::new(state, model, SymplecticEuler::new(), 2e-7).unwrap();
        for _ in 0..20 {
            sim.run(25, &mut ()).unwrap();
            let dp = (sim.state().momentum() - p0).norm() / scale;
            prop_assert!(dp <= 1e-12, "momentum drift {dp:e}");
        }
    }
}

#[test]
fn wall_contacts_and_bad_input_are_refused_by_the_own_law() {
    let law = PowerLaw::quadratic(1.0).unwrap();
    let s = Body::sphere(R, steel()).unwrap();
    let w = Body::wall(steel()).unwrap();
    assert!(matches!(
        law.pair_params(&s, &w),
        Err(dem_core::DemError::IncompatibleShapes {
            law: "power law",
            ..
        })
    ));
    assert!(PowerLaw::new(-1.0, 2.0).is_err());
    assert!(Honeycomb::new(2, 2, 0.0, R).is_err());
}

/// A struck honeycomb (site 0 moves into the crystal at 0.5 m/s) with the quadratic law.
fn struck_honeycomb() -> (State, ForceModel) {
    let law = PowerLaw::quadratic(1.0).unwrap();
    let (_, s, m) = honeycomb_system(5, 4, law, |s| {
        if s == 0 {
            Vec2::new(0.5, 0.3)
        } else {
            Vec2::zeros()
        }
    });
    (s, m)
}

fn run_to<I: Integrator>(integ: I, dt: f64, t_end: f64) -> State {
    let (state, model) = struck_honeycomb();
    let mut sim = Simulation::new(state, model, integ, dt).unwrap();
    sim.run((t_end / dt).round() as u64, &mut ()).unwrap();
    sim.into_parts().0
}

/// Largest position error (relative to R) and velocity error (relative to 0.5 m/s).
fn state_error(a: &State, b: &State) -> f64 {
    let mut e: f64 = 0.0;
    for i in 0..a.len() {
        e = e.max((a.pos()[i] - b.pos()[i]).norm() / R);
        e = e.max((a.vel()[i] - b.vel()[i]).norm() / 0.5);
    }
    e
}

#[test]
fn symplectic_euler_is_first_order() {
    // Against an RK4 reference at a 64 times finer step, on the struck honeycomb over 40 µs (the
    // pulse crosses a few bonds; contacts open and close, the quadratic law is C¹ at onset).
    let t_end = 4e-5;
    let reference = run_to(RungeKutta4::new(), 2.5e-9, t_end);
    let dts: Vec<f64> = (0..4).map(|i| 1.6e-7 / 2f64.powi(i)).collect();
    let errs: Vec<f64> = dts
        .iter()
        .map(|&dt| state_error(&run_to(SymplecticEuler::new(), dt, t_end), &reference))
        .collect();
    // Verlet, for comparison, on the same problem.
    let errs_v: Vec<f64> = dts
        .iter()
        .map(|&dt| state_error(&run_to(VelocityVerlet::new(), dt, t_end), &reference))
        .collect();
    let orders: Vec<f64> = (1..4).map(|i| order(errs[i - 1], errs[i])).collect();
    let orders_v: Vec<f64> = (1..4).map(|i| order(errs_v[i - 1], errs_v[i])).collect();
    println!("struck honeycomb, quadratic law, dt = {dts:?}");
    println!(
        "  symplectic Euler errors {errs:?}: orders {orders:.3?}, fitted {:.3}",
        fitted_order(&dts, &errs)
    );
    println!(
        "  velocity Verlet  errors {errs_v:?}: orders {orders_v:.3?}, fitted {:.3}",
        fitted_order(&dts, &errs_v)
    );
    // The reference is far more accurate than the coarsest Euler runs.
    assert!(errs[3] > 1e3 * state_error(&run_to(RungeKutta4::new(), 5e-9, t_end), &reference));
    for p in &orders {
        assert!((0.9..=1.1).contains(p), "symplectic Euler order {p}");
    }
    let fv = fitted_order(&dts, &errs_v);
    assert!((1.8..=2.2).contains(&fv), "Verlet order {fv}");
}

#[test]
fn symplectic_euler_energy_is_bounded_and_first_order() {
    // A bonded honeycomb (the framework's linear spring on the user's lattice) with random-looking
    // velocities: a smooth Hamiltonian network. Symplectic Euler's energy error oscillates with
    // an O(dt) amplitude and does not drift.
    let k = 1e6;
    let run = |dt: f64, steps: u64| {
        let (_, state, model) = honeycomb_system(4, 4, LinearSpring::new(k).unwrap(), |s| {
            Vec2::new((1.3 * s as f64).sin(), (0.7 * s as f64 + 1.0).cos()) * 0.05
        });
        // A network of central springs has floppy modes: over 10^5 steps it folds until two
        // unbonded discs meet (the overlap guard found a pair 17 nm deep at step 120,353). The
        // test is about the integrator's energy on the springs it has: the guard is off.
        let checks = Checks {
            overlap_guard: false,
            ..Checks::default()
        };
        let mut sim = Simulation::new(state, model, SymplecticEuler::new(), dt)
            .and_then(|s| s.with_checks(checks))
            .unwrap();
        let mut trace = EnergyTrace::new(10);
        sim.run(steps, &mut trace).unwrap();
        let e0 = trace.kinetic[0] + trace.potential[0];
        let errs: Vec<f64> = (0..trace.times.len())
            .map(|i| ((trace.kinetic[i] + trace.potential[i] - e0) / e0).abs())
            .collect();
        errs
    };
    // ω_max ~ √(3k/m_B) ≈ 3e4 /s for the delrin sites; dt = 1 µs gives ω dt ≈ 0.03.
    let errs = run(1e-6, 200_000);
    let q = errs.len() / 4;
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    let (first, last) = (max(&errs[..q]), max(&errs[errs.len() - q..]));
    println!(
        "symplectic Euler, bonded honeycomb: max |ΔE|/E first quarter {first:.3e}, last {last:.3e}"
    );
    assert!(first > 0.0 && last < 1.5 * first && first < 1.5 * last);
    // First order in the energy: max error over the same 20 ms at dt, dt/2, dt/4.
    let e: Vec<f64> = [2e-6, 1e-6, 5e-7]
        .iter()
        .map(|&dt| max(&run(dt, (2e-2 / dt).round() as u64)))
        .collect();
    let orders = [order(e[0], e[1]), order(e[1], e[2])];
    println!("  energy error {e:?}: orders {orders:.3?}");
    for p in orders {
        assert!((0.9..=1.1).contains(&p), "energy order {p}");
    }
}

#[test]
fn own_integrator_costs_one_evaluation_per_step_and_feeds_observers() {
    let (mut state, model) = struck_honeycomb();
    let forces = CountingForces::new(model.clone());
    let mut se = SymplecticEuler::new();
    assert_eq!((se.order(), se.evaluations_per_step()), (1, 1));
    for _ in 0..50 {
        se.step(&forces, &mut state, 1e-7);
        let _ = se.current_forces(&forces, &state);
    }
    // One extra: the forces at the initial state.
    assert_eq!(forces.calls(), 51);

    // Through Simulation, with the framework's sensors on the user's lattice: the sensors read
    // the cached forces, which must equal a fresh evaluation.
    let (state, model) = struck_honeycomb();
    let n = state.len();
    let mut sensors = AccelerationSensors::new(vec!["s1".into()], vec![1], 1, n).unwrap();
    let mut sim = Simulation::new(state, model.clone(), SymplecticEuler::new(), 1e-7).unwrap();
    sim.run(400, &mut sensors).unwrap();
    assert_eq!(sensors.times().len(), 401);
    let last = *sensors.series(0).last().unwrap();
    let mut f = vec![Vec2::zeros(); n];
    dem_core::ForceEval::eval_forces(&model, 0.0, sim.state().pos(), sim.state().vel(), &mut f);
    let a = f[1] * sim.state().inv_mass()[1];
    assert!((a - last).norm() <= 1e-12 * a.norm().max(1e-300));
    assert!(a.norm() > 0.0, "the pulse reached site 1");
}
