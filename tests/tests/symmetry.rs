//! Mirror symmetry: a centered-square crystal with an even number of rows is symmetric under
//! `y ↔ (ny − 1)·2R − y`; a symmetric excitation must keep positions and momenta symmetric to
//! rounding, with both integrators.
mod common;

use common::{R, proptest_config, steel};
use dem_contacts::{Hertz, TensionCutoff};
use dem_core::{Body, Integrator, Lattice, Simulation, State, SystemBuilder, Vec2};
use dem_integrators::{RungeKutta4, VelocityVerlet};
use dem_lattices::CenteredSquare;
use proptest::prelude::*;

/// Relative tolerance of the symmetry (of `R` for positions, of the velocity scale for velocities).
const TOL: f64 = 1e-9;

/// The mirror partner of every particle of `lat` (plus `extra` self-symmetric particles appended
/// after the lattice, e.g. a striker on the mid-line).
fn mirror_map(lat: &CenteredSquare, extra: usize) -> Vec<usize> {
    let n = lat.n_spheres() + lat.n_cylinders();
    let mut m = vec![usize::MAX; n + extra];
    for x in 1..=lat.nx {
        for y in 1..=lat.ny {
            m[lat.sphere_index(x, y).unwrap()] = lat.sphere_index(x, lat.ny + 1 - y).unwrap();
        }
    }
    for i in 1..lat.nx {
        for j in 1..lat.ny {
            m[lat.cylinder_index(i, j).unwrap()] = lat.cylinder_index(i, lat.ny - j).unwrap();
        }
    }
    for (k, slot) in m.iter_mut().enumerate().skip(n) {
        *slot = k;
    }
    assert!(m.iter().all(|&p| p != usize::MAX));
    m
}

/// Largest asymmetry of positions (relative to R) and velocities (relative to `v_scale`).
fn asymmetry(state: &State, mirror: &[usize], height: f64, v_scale: f64) -> (f64, f64) {
    let (mut dx, mut dv): (f64, f64) = (0.0, 0.0);
    for (i, &j) in mirror.iter().enumerate() {
        let (xi, xj) = (state.pos()[i], state.pos()[j]);
        let (vi, vj) = (state.vel()[i], state.vel()[j]);
        dx = dx
            .max((xi.x - xj.x).abs())
            .max((xi.y + xj.y - height).abs());
        dv = dv.max((vi.x - vj.x).abs()).max((vi.y + vj.y).abs());
    }
    (dx / R, dv / v_scale)
}

fn run_and_check<I: Integrator>(
    state: State,
    model: dem_core::ForceModel,
    integ: I,
    mirror: &[usize],
    height: f64,
    v_scale: f64,
    steps: u64,
) -> (f64, f64, f64) {
    let mut sim = Simulation::new(state, model, integ, 1e-7).unwrap();
    let (mut ax, mut av): (f64, f64) = (0.0, 0.0);
    for _ in 0..steps / 50 {
        sim.run(50, &mut ()).unwrap();
        let (x, v) = asymmetry(sim.state(), mirror, height, v_scale);
        ax = ax.max(x);
        av = av.max(v);
    }
    // How much transverse motion there is: the symmetry must not hold only because nothing moved.
    let max_vy = sim
        .state()
        .vel()
        .iter()
        .map(|v| v.y.abs())
        .fold(0.0, f64::max);
    (ax, av, max_vy / v_scale)
}

#[test]
fn striker_on_the_mid_line_keeps_the_crystal_symmetric() {
    for (cyl, name) in [(common::ptfe(), "steel-PTFE"), (steel(), "steel-steel")] {
        let lat = CenteredSquare::new(8, 6, R);
        let mut b = SystemBuilder::new();
        b.add_lattice(&lat, Vec2::zeros(), |_, site| {
            Ok(common::body_for(site, site.radius, steel(), cyl))
        })
        .unwrap();
        // The striker touches spheres (1, 3) and (1, 4) on the mid-line y = (ny − 1) R.
        let v0 = 0.73;
        let striker = b
            .add_particle(
                Body::sphere(R, steel()).unwrap(),
                Vec2::new(-3f64.sqrt() * R, (lat.ny as f64 - 1.0) * R),
                Vec2::new(v0, 0.0),
                0,
            )
            .unwrap();
        let mut pairs = lat.contacts();
        pairs.push([striker, lat.sphere_index(1, 3).unwrap()]);
        pairs.push([striker, lat.sphere_index(1, 4).unwrap()]);
        b.add_contacts(TensionCutoff(Hertz), &pairs).unwrap();
        let (state, model) = b.build();
        let mirror = mirror_map(&lat, 1);
        let height = (lat.ny as f64 - 1.0) * 2.0 * R;
        // Symmetric at the start, to the rounding of the site positions.
        let (ax0, av0) = asymmetry(&state, &mirror, height, v0);
        assert!(ax0 < 1e-14 && av0 == 0.0, "{ax0:e} {av0:e}");
        for rk4 in [false, true] {
            let (ax, av, vy) = if rk4 {
                run_and_check(
                    state.clone(),
                    model.clone(),
                    RungeKutta4::new(),
                    &mirror,
                    height,
                    v0,
                    3000,
                )
            } else {
                run_and_check(
                    state.clone(),
                    model.clone(),
                    VelocityVerlet::new(),
                    &mirror,
                    height,
                    v0,
                    3000,
                )
            };
            println!(
                "{name}, rk4 = {rk4}: asymmetry positions {ax:.2e} R, velocities {av:.2e} V; max |v_y| = {vy:.2e} V"
            );
            assert!(ax <= TOL && av <= TOL, "{name} rk4 = {rk4}: {ax:e}, {av:e}");
            assert!(vy > 1e-2, "the wave must spread sideways ({vy:e})");
        }
    }
}

proptest! {
    #![proptest_config(proptest_config(24, "proptest-regressions/symmetry.txt"))]

    /// Random mirror-symmetric initial velocities (particles on the mid-line move along it).
    #[test]
    fn symmetric_velocities_stay_symmetric(
        nx in 2usize..6,
        half_ny in 1usize..4,
        vel in prop::collection::vec((-0.5..0.5f64, -0.5..0.5f64), 64),
        cyl in 0usize..3,
    ) {
        let lat = CenteredSquare::new(nx, 2 * half_ny, R);
        let mirror = mirror_map(&lat, 0);
        let n = mirror.len();
        // Velocity of particle i: taken from the lower half, mirrored to the upper one.
        let height = (lat.ny as f64 - 1.0) * 2.0 * R;
        let sites = lat.sites();
        let v = |i: usize| {
            let j = mirror[i];
            let lower = sites[i].position.y < 0.5 * height - 1e-9 * R;
            let (vx, vy) = vel[i.min(j) % vel.len()];
            if j == i {
                Vec2::new(vx, 0.0)
            } else if lower {
                Vec2::new(vx, vy)
            } else {
                Vec2::new(vx, -vy)
            }
        };
        let (state, model) = common::hertz_system(
            &lat, steel(), common::materials()[cyl], |_, s| s.radius, v,
        );
        prop_assert_eq!(state.len(), n);
        let (ax0, av0) = asymmetry(&state, &mirror, height, 1.0);
        prop_assert!(ax0 < 1e-14 && av0 == 0.0, "{ax0:e} {av0:e}");
        for rk4 in [false, true] {
            let (ax, av, _) = if rk4 {
                run_and_check(state.clone(), model.clone(), RungeKutta4::new(), &mirror, height, 0.5, 400)
            } else {
                run_and_check(state.clone(), model.clone(), VelocityVerlet::new(), &mirror, height, 0.5, 400)
            };
            prop_assert!(ax <= TOL && av <= TOL, "rk4 = {rk4}: {ax:e}, {av:e}");
        }
    }
}
