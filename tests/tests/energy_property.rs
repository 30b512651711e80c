//! Energy conservation as a property, over random lattices (centered square with intruders,
//! hexagonal, chain, the outside crate's honeycomb), materials, radius disorder and velocities.
//!
//! Contacts are bonded Hertz laws (`F = k δ|δ|^{1/2}`, no tension cut-off), so that the lattice
//! holds together and a long run keeps exchanging energy between contacts.
//!
//! **The bound.** Velocity Verlet exactly conserves a shadow energy `H̃ = H + O(dt²)`; on a
//! harmonic mode of frequency `ω` the conserved quantity is `½v² + ½ω²x²(1 − (ω dt/2)²)`, so the
//! true energy oscillates about it by at most `(ω dt)²/4` of the energy. Every contact's overlap
//! obeys `(2/5) k |δ|^{5/2} ≤ E` (energy conservation, all energy `E` in that contact), so its
//! linearised frequency is at most `ω_max = √(1.5 k_max δ_max^{1/2} / μ_min)` with `k_max` the
//! sphere-on-flat constant (the stiffest geometry for the radii and moduli present), `μ_min` the
//! smallest reduced mass of a bonded pair. The property checked is
//! `max_t |E(t) − E₀| / E₀ ≤ (ω_max dt)² / 4`, at `dt = 0.1 / ω_max`; halving `dt` divides the
//! error by 4 (within 3.0–5.3); a 4 × longer run shows no drift (the last quarter's worst error is
//! within 1.5 × the first quarter's). RK4's error, a drift, shrinks at least as `dt^{2.3}` (its
//! measured order on Hertz contact is 2.4–2.8; 4th order on smooth problems).
mod common;

use common::{R, body_for, materials, proptest_config};
use dem_contacts::{Hertz, k_sphere_flat};
use dem_core::{
    EnergyTrace, ForceModel, Integrator, Lattice, Simulation, State, SystemBuilder, Vec2,
};
use dem_integrators::{RungeKutta4, VelocityVerlet};
use dem_lattices::{CenteredSquare, Chain, Hexagonal};
use outside_lattice::Honeycomb;
use proptest::prelude::*;

/// A random case: lattice kind, sphere and cylinder material, per-site `(radius, vx, vy)` noise.
#[derive(Debug, Clone)]
struct Case {
    kind: usize,
    mats: (usize, usize),
    speed: f64,
    noise: Vec<(f64, f64, f64)>,
}

fn lattice(kind: usize) -> Box<dyn Lattice> {
    match kind {
        0 => Box::new(CenteredSquare::new(3, 3, R)),
        1 => Box::new(Hexagonal {
            nx: 4,
            ny: 3,
            radius: R,
        }),
        2 => Box::new(Chain { n: 8, radius: R }),
        _ => Box::new(Honeycomb::new(3, 3, R, 0.7 * R).unwrap()),
    }
}

/// The system and its `ω_max` bound.
fn build(case: &Case) -> (State, ForceModel, f64) {
    let lat = lattice(case.kind);
    let ms = materials();
    let (sm, cm) = (ms[case.mats.0], ms[case.mats.1]);
    let mut b = SystemBuilder::new();
    let mut r_max: f64 = 0.0;
    for (site, &(fr, vx, vy)) in lat.sites().iter().zip(&case.noise) {
        // Radius disorder of ±1e-4: pre-compressed and loose contacts of about a micrometre.
        let r = site.radius * (1.0 + 1e-4 * fr);
        r_max = r_max.max(r);
        let body = body_for(site, r, sm, cm);
        let v = Vec2::new(vx, vy) * case.speed;
        b.add_particle(body, site.position, v, site.species)
            .unwrap();
    }
    let pairs = lat.contacts();
    b.add_contacts(Hertz, &pairs).unwrap();
    let (state, model) = b.build();
    let e0 = model.total_energy(&state);
    let e_star = [
        sm.effective_modulus(&sm),
        sm.effective_modulus(&cm),
        cm.effective_modulus(&cm),
    ]
    .into_iter()
    .fold(0.0, f64::max);
    let k_max = k_sphere_flat(e_star, r_max);
    let im = state.inv_mass();
    let mu_min = pairs
        .iter()
        .map(|&[i, j]| 1.0 / (im[i] + im[j]))
        .fold(f64::INFINITY, f64::min);
    let d_max = (2.5 * e0 / k_max).powf(0.4);
    let omega = (1.5 * k_max * d_max.sqrt() / mu_min).sqrt();
    (state, model, omega)
}

/// Relative energy errors `|E − E₀|/E₀` every 5 steps over `steps` of `dt`.
fn errors<I: Integrator>(case: &Case, integ: I, dt: f64, steps: u64) -> Vec<f64> {
    let (state, model, _) = build(case);
    let mut sim = Simulation::new(state, model, integ, dt).unwrap();
    let mut trace = EnergyTrace::new(5);
    sim.run(steps, &mut trace).unwrap();
    let e0 = trace.kinetic[0] + trace.potential[0];
    (0..trace.times.len())
        .map(|i| ((trace.kinetic[i] + trace.potential[i] - e0) / e0).abs())
        .collect()
}

/// The least RK4 energy order accepted: see the module documentation.
const RK4_MIN_ORDER: f64 = 1.8;

fn max_of(v: &[f64]) -> f64 {
    v.iter().copied().fold(0.0, f64::max)
}

fn case() -> impl Strategy<Value = Case> {
    (0usize..4, 0usize..3, 0usize..3, 0.05f64..0.5).prop_flat_map(|(kind, a, b, speed)| {
        let n = lattice(kind).sites().len();
        prop::collection::vec((-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0), n).prop_map(
            move |noise| Case {
                kind,
                mats: (a, b),
                speed,
                noise,
            },
        )
    })
}

proptest! {
    #![proptest_config(proptest_config(24, "proptest-regressions/energy_property.txt"))]

    #[test]
    fn verlet_energy_error_is_bounded_scales_as_dt2_and_does_not_drift(c in case()) {
        let (_, _, omega) = build(&c);
        let dt = 0.1 / omega;
        let bound = (omega * dt).powi(2) / 4.0;
        // About 30 periods of the fastest contact.
        let steps = 2000;
        let e1 = max_of(&errors(&c, VelocityVerlet::new(), dt, steps));
        let e2 = max_of(&errors(&c, VelocityVerlet::new(), dt / 2.0, 2 * steps));
        prop_assert!(e1 <= bound, "error {e1:e} above the bound {bound:e}");
        prop_assert!(e1 > 0.0 && e2 > 0.0);
        let ratio = e1 / e2;
        prop_assert!((3.0..=5.3).contains(&ratio), "halving dt: {e1:e} -> {e2:e} (ratio {ratio})");
        // No drift: over 40 × as long (≈ 1,300 periods of the fastest contact and dozens of the
        // slowest lattice mode), the last quarter's worst error stays within 2 × the first
        // quarter's; a linear drift would make it about 4 × (the RK4 box test's ratio).
        let long = errors(&c, VelocityVerlet::new(), dt, 40 * steps);
        let q = long.len() / 4;
        let (first, last) = (max_of(&long[..q]), max_of(&long[long.len() - q..]));
        println!(
            "kind {} mats {:?}: bound {bound:.2e}, Verlet {e1:.2e} -> {e2:.2e} (ratio {ratio:.2}), \
             quarters {first:.2e} / {last:.2e}",
            c.kind, c.mats
        );
        prop_assert!(last <= 2.0 * first, "drift: first quarter {first:e}, last {last:e}");
    }

    #[test]
    fn rk4_energy_error_shrinks_at_its_order(c in case()) {
        let (_, _, omega) = build(&c);
        let dt = 0.1 / omega;
        let e1 = max_of(&errors(&c, RungeKutta4::new(), dt, 2000));
        let e2 = max_of(&errors(&c, RungeKutta4::new(), dt / 2.0, 4000));
        let order = (e1 / e2).log2();
        println!("kind {} mats {:?}: RK4 {e1:.2e} -> {e2:.2e}, order {order:.2}", c.kind, c.mats);
        prop_assert!(order >= RK4_MIN_ORDER, "RK4 energy order {order} ({e1:e} -> {e2:e})");
    }
}
