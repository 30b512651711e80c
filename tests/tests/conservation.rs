//! Newton's third law and momentum conservation on random configurations.
mod common;

use common::{R, materials, momentum_scale, proptest_config};
use dem_contacts::{Hertz, HertzSphereCylinder, HertzSphereSphere, TensionCutoff};
use dem_core::{
    ForceEval, ForceModel, Integrator, Lattice, Simulation, State, SystemBuilder, Vec2,
};
use dem_integrators::{RungeKutta4, VelocityVerlet};
use dem_lattices::{CYLINDER, CenteredSquare, Chain, Hexagonal, SPHERE};
use proptest::prelude::*;

/// A perturbed centered-square crystal: per particle `(radius factor, dx, dy)` noise in [−1, 1].
fn perturbed_crystal(
    nx: usize,
    ny: usize,
    noise: &[(f64, f64, f64)],
    mats: (usize, usize),
    bonded: bool,
    split_by_species: bool,
) -> (State, ForceModel) {
    let lat = CenteredSquare::new(nx, ny, R);
    let ms = materials();
    let (sm, cm) = (ms[mats.0], ms[mats.1]);
    let mut b = SystemBuilder::new();
    for (s, site) in lat.sites().iter().enumerate() {
        let (fr, dx, dy) = noise[s];
        // 1 % radius disorder, displacements up to 0.2 % of R: some contacts open, others compress.
        let r = site.radius * (1.0 + 0.01 * fr);
        let body = common::body_for(site, r, sm, cm);
        let p = site.position + Vec2::new(dx, dy) * (2e-3 * R);
        b.add_particle(body, p, Vec2::zeros(), site.species)
            .unwrap();
    }
    if split_by_species {
        for ((s1, s2), pairs) in lat.contacts_by_species() {
            match (s1, s2, bonded) {
                (SPHERE, SPHERE, false) => b.add_contacts(TensionCutoff(HertzSphereSphere), &pairs),
                (SPHERE, SPHERE, true) => b.add_contacts(HertzSphereSphere, &pairs),
                (SPHERE, CYLINDER, false) => {
                    b.add_contacts(TensionCutoff(HertzSphereCylinder), &pairs)
                }
                (SPHERE, CYLINDER, true) => b.add_contacts(HertzSphereCylinder, &pairs),
                other => panic!("unexpected species pair {other:?}"),
            }
            .unwrap();
        }
    } else if bonded {
        b.add_contacts(Hertz, &lat.contacts()).unwrap();
    } else {
        b.add_contacts(TensionCutoff(Hertz), &lat.contacts())
            .unwrap();
    }
    b.build()
}

fn crystal_noise() -> impl Strategy<Value = (usize, usize, Vec<(f64, f64, f64)>)> {
    (2usize..7, 2usize..7).prop_flat_map(|(nx, ny)| {
        let n = nx * ny + (nx - 1) * (ny - 1);
        (
            Just(nx),
            Just(ny),
            prop::collection::vec((-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64), n),
        )
    })
}

proptest! {
    #![proptest_config(proptest_config(128, "proptest-regressions/conservation.txt"))]

    /// Forces sum to zero and exert no net torque (central pair forces), to rounding relative to
    /// `Σ|F|` (and `Σ|x||F|`), for random perturbed crystals.
    #[test]
    fn newtons_third_law(
        (nx, ny, noise) in crystal_noise(),
        mats in (0usize..3, 0usize..3),
        bonded: bool,
        split: bool,
    ) {
        let (state, model) = perturbed_crystal(nx, ny, &noise, mats, bonded, split);
        let mut f = vec![Vec2::zeros(); state.len()];
        model.eval_forces(0.0, state.pos(), state.vel(), &mut f);
        let sum = f.iter().fold(Vec2::zeros(), |a, v| a + v);
        let scale: f64 = f.iter().map(|v| v.norm()).sum();
        // With the cut-off, shrunken radii can leave every contact open: nothing to test then.
        prop_assume!(scale > 0.0);
        prop_assert!(sum.norm() <= 1e-13 * scale, "|ΣF| = {:e}, Σ|F| = {scale:e}", sum.norm());
        // Torque about the crystal's centre (positions relative to it keep the lever arms small).
        let c = state.pos().iter().fold(Vec2::zeros(), |a, x| a + x) / state.len() as f64;
        let (mut torque, mut tscale) = (0.0, 0.0);
        for (x, fi) in state.pos().iter().zip(&f) {
            let r = x - c;
            torque += r.x * fi.y - r.y * fi.x;
            tscale += r.norm() * fi.norm();
        }
        prop_assert!(torque.abs() <= 1e-12 * tscale, "torque {torque:e} of {tscale:e}");
    }
}

/// The three lattice families, small and random.
#[derive(Debug, Clone)]
enum AnyLattice {
    Square(CenteredSquare),
    Hex(Hexagonal),
    Chain(Chain),
}

fn any_lattice() -> impl Strategy<Value = AnyLattice> {
    prop_oneof![
        (2usize..6, 2usize..6, any::<bool>()).prop_map(|(nx, ny, intruders)| AnyLattice::Square(
            CenteredSquare {
                intruders,
                ..CenteredSquare::new(nx, ny, R)
            }
        )),
        (2usize..6, 2usize..6).prop_map(|(nx, ny)| AnyLattice::Hex(Hexagonal {
            nx,
            ny,
            radius: R
        })),
        (2usize..12).prop_map(|n| AnyLattice::Chain(Chain { n, radius: R })),
    ]
}

fn build_any(lat: &AnyLattice, vel: &[(f64, f64)], radius_noise: &[f64]) -> (State, ForceModel) {
    fn go<L: Lattice>(l: &L, vel: &[(f64, f64)], rn: &[f64]) -> (State, ForceModel) {
        common::hertz_system(
            l,
            common::steel(),
            common::delrin(),
            // 0.1 % radius disorder: some gaps, some pre-compression.
            |s, site| site.radius * (1.0 + 1e-3 * rn[s]),
            |s| Vec2::new(vel[s].0, vel[s].1),
        )
    }
    match lat {
        AnyLattice::Square(l) => go(l, vel, radius_noise),
        AnyLattice::Hex(l) => go(l, vel, radius_noise),
        AnyLattice::Chain(l) => go(l, vel, radius_noise),
    }
}

/// Momentum drift over `steps` steps, relative to `Σ m|v|` at the start. Also returns the
/// largest relative energy error seen (as a sanity check that the run was resolved).
fn momentum_drift<I: Integrator>(
    state: State,
    model: ForceModel,
    integ: I,
    steps: u64,
) -> (f64, f64) {
    let p0 = state.momentum();
    let scale = momentum_scale(&state);
    let e0 = model.total_energy(&state);
    let mut sim = Simulation::new(state, model, integ, 1e-7).unwrap();
    let mut max_dp: f64 = 0.0;
    let mut max_de: f64 = 0.0;
    for _ in 0..steps / 10 {
        sim.run(10, &mut ()).unwrap();
        max_dp = max_dp.max((sim.state().momentum() - p0).norm() / scale);
        max_de = max_de.max(((sim.energy() - e0) / e0).abs());
    }
    (max_dp, max_de)
}

proptest! {
    #![proptest_config(proptest_config(48, "proptest-regressions/conservation.txt"))]

    /// A free system's total momentum stays constant to 1e-12 relative to `Σ m|v|`, for both
    /// integrators, on all three lattice families with random velocities (up to 1 m/s).
    #[test]
    fn momentum_is_conserved(
        (lat, vel, rn) in any_lattice().prop_flat_map(|l| {
            let n = match &l {
                AnyLattice::Square(s) => s.n_spheres() + s.n_cylinders(),
                AnyLattice::Hex(h) => h.nx * h.ny,
                AnyLattice::Chain(c) => c.n,
            };
            (
                Just(l),
                prop::collection::vec((-1.0..1.0f64, -1.0..1.0f64), n),
                prop::collection::vec(-1.0..1.0f64, n),
            )
        })
    ) {
        for rk4 in [false, true] {
            let (state, model) = build_any(&lat, &vel, &rn);
            let (dp, de) = if rk4 {
                momentum_drift(state, model, RungeKutta4::new(), 500)
            } else {
                momentum_drift(state, model, VelocityVerlet::new(), 500)
            };
            prop_assert!(dp <= 1e-12, "rk4 = {rk4}: momentum drift {dp:e}");
            // 500 steps of 0.1 µs are well resolved: energy to well under a percent.
            prop_assert!(de < 1e-2, "rk4 = {rk4}: energy error {de:e}");
        }
    }
}

#[test]
fn contacts_actually_act_in_the_momentum_runs() {
    // Guard against a vacuous momentum test: a head-on pair in a chain exchanges momentum.
    let lat = AnyLattice::Chain(Chain { n: 2, radius: R });
    let (state, model) = build_any(&lat, &[(1.0, 0.0), (-1.0, 0.0)], &[0.0, 0.0]);
    let mut sim = Simulation::new(state, model, VelocityVerlet::new(), 1e-7).unwrap();
    sim.run(1000, &mut ()).unwrap();
    // Elastic head-on collision of equal spheres: velocities swap.
    assert!((sim.state().vel()[0].x + 1.0).abs() < 1e-6);
    assert!(sim.state().momentum().norm() < 1e-15);
}
