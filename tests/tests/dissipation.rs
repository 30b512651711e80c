//! Damped contact laws (`dem_contacts::Damped`: Tsuji, Kuwabara–Kono) through the force paths
//! and integrators: the measured restitution of a binary collision against the `e` the law was
//! made for, `e = 1` against the elastic law's bits, the energy balance (kinetic + potential +
//! dissipated) and momentum on random lattices, the grid against the contact list, one thread
//! against two, and the integrators' order on a damped collision.
mod common;

use common::{R, materials, momentum_scale, proptest_config};
use dem_contacts::{
    Damped, Hertz, HertzSphereSphere, KuwabaraKono, PowerLaw, TensionCutoff, Tsuji, hertz_impact,
    k_sphere_sphere, kuwabara_kono_restitution, kuwabara_kono_restitution_for,
};
use dem_core::{
    Body, Contact, ForceEval, ForceModel, Integrator, Lattice, Material, Simulation, State,
    SystemBuilder, Vec2,
};
use dem_integrators::{RungeKutta4, VelocityVerlet, Yoshida4};
use dem_lattices::{CenteredSquare, Chain, Hexagonal};
use proptest::prelude::*;

type TsujiHertz = Damped<TensionCutoff<Hertz>, Tsuji>;

/// An integrator that sees the forces without [`ForceEval::predict_velocity`]: velocity Verlet
/// then evaluates a damped law at the half-step velocity (LAMMPS's scheme).
#[derive(Debug, Clone)]
struct HalfStep<I>(I);

struct NoPredict<'f, F: ?Sized>(&'f F);

impl<F: ForceEval + ?Sized> ForceEval for NoPredict<'_, F> {
    fn eval_forces(&self, t: f64, pos: &[Vec2], vel: &[Vec2], out: &mut [Vec2]) {
        self.0.eval_forces(t, pos, vel, out);
    }
}

impl<I: Integrator> Integrator for HalfStep<I> {
    fn name(&self) -> &'static str {
        "half-step"
    }
    fn order(&self) -> u32 {
        1
    }
    fn evaluations_per_step(&self) -> u32 {
        self.0.evaluations_per_step()
    }
    fn step<F: ForceEval + ?Sized>(&mut self, f: &F, state: &mut State, dt: f64) {
        self.0.step(&NoPredict(f), state, dt);
    }
    fn current_forces<F: ForceEval + ?Sized>(&mut self, f: &F, state: &State) -> &[Vec2] {
        self.0.current_forces(&NoPredict(f), state)
    }
    fn invalidate(&mut self) {
        self.0.invalidate();
    }
}

fn tsuji(e: f64) -> TsujiHertz {
    Damped::new(TensionCutoff(Hertz), Tsuji::from_restitution(e).unwrap())
}

/// The outcome of a binary collision.
struct Collision {
    restitution: f64,
    contact_time: f64,
    max_overlap: f64,
}

/// Two spheres of radius `r` (materials `ma`, `mb`) meeting head on at `speed` along the
/// direction `angle`, under `law`, with `integrator` at `dt_fraction` of the elastic contact
/// time, until the contact opens: the ratio of the normal relative speeds after and before,
/// the time the contact force was on and the largest overlap.
fn collide<C: Contact, I: Integrator>(
    law: C,
    integrator: I,
    mats: (Material, Material),
    speed: f64,
    angle: f64,
    dt_fraction: f64,
) -> Collision {
    collide_from(
        law,
        integrator,
        mats,
        (speed, 0.0),
        angle,
        dt_fraction,
        false,
    )
}

/// [`collide`] from an initial overlap `start.1` (m) at approach speed `start.0` (the time scale
/// taken at 1 m/s when that is 0), the forces seen through [`HalfStep`] when `half_step`.
fn collide_from<C: Contact, I: Integrator>(
    law: C,
    integrator: I,
    (ma, mb): (Material, Material),
    (speed, overlap0): (f64, f64),
    angle: f64,
    dt_fraction: f64,
    half_step: bool,
) -> Collision {
    let n = Vec2::new(angle.cos(), angle.sin());
    let (a, b) = (Body::sphere(R, ma).unwrap(), Body::sphere(R, mb).unwrap());
    let mut builder = SystemBuilder::new();
    // Touching at t = 0, b approaching a at `speed` in the frame of the centre of mass.
    let mu = dem_core::reduced_mass(a.mass, b.mass);
    let (va, vb) = (n * (speed * mu / a.mass), -n * (speed * mu / b.mass));
    builder.add_particle(a, Vec2::zeros(), va, 0).unwrap();
    builder
        .add_particle(b, n * (2.0 * R - overlap0), vb, 0)
        .unwrap();
    // The law's own binary collision (for a Hertz law `hertz_impact`, to the bit).
    let params = law.pair_params(&a, &b).unwrap();
    let tc = law
        .impact_scale(&params, mu, if speed > 0.0 { speed } else { 1.0 })
        .unwrap()
        .contact_time;
    builder.add_contacts(law, &[[0, 1]]).unwrap();
    let (state, model) = builder.build();
    let dt = tc * dt_fraction;
    if half_step {
        let sim = Simulation::new(state, model, HalfStep(integrator), dt).unwrap();
        return finish(sim, n, speed, dt);
    }
    let sim = Simulation::new(state, model, integrator, dt).unwrap();
    finish(sim, n, speed, dt)
}

/// Runs a collision set up by [`collide_from`] to its end.
fn finish<I: Integrator>(mut sim: Simulation<I>, n: Vec2, speed: f64, dt: f64) -> Collision {
    let (mut on, mut max_overlap, mut started) = (0u64, 0.0f64, false);
    loop {
        sim.step().unwrap();
        let s = sim.state();
        max_overlap = max_overlap.max(2.0 * R - (s.pos()[1] - s.pos()[0]).norm());
        if sim.current_forces()[1].norm() > 0.0 {
            (started, on) = (true, sim.steps());
        } else if started {
            // Open, or the clamped force is zero: from here the pair flies apart freely.
            break;
        }
        assert!(sim.steps() < 100_000, "collision did not end");
    }
    let s = sim.state();
    let rel = (s.vel()[1] - s.vel()[0]).dot(&n);
    Collision {
        restitution: if speed > 0.0 { rel / speed } else { rel },
        contact_time: on as f64 * dt,
        max_overlap,
    }
}

/// Tsuji at `e` in {0.5, 0.8, 0.95}, impact speeds 0.1–5 m/s, steel on steel and steel on
/// delrin: the measured restitution is `e` to 1.5e-3 at the application's automatic step
/// (`t_c / 100`) and to 1.5e-4 at `t_c / 1000` (the `collision` subcommand's step). The error is
/// the time discretisation at contact onset, where `η ∝ δ^{1/4}` makes the force `∝ t^{1/4}`
/// (see `integrator_orders_on_a_damped_collision`); α(e) itself is exact to 1e-12
/// (dem-contacts). The largest errors are printed.
#[test]
fn tsuji_restitution_is_e_at_every_speed() {
    let [steel, delrin, _] = materials();
    for (fraction, tolerance) in [(0.01, 1.5e-3), (0.001, 1.5e-4)] {
        let mut worst = 0.0f64;
        for e in [0.5, 0.8, 0.95] {
            for v in [0.1, 0.5, 1.0, 2.0, 5.0] {
                for mats in [(steel, steel), (steel, delrin)] {
                    let c = collide(tsuji(e), VelocityVerlet::new(), mats, v, 0.3, fraction);
                    let err = (c.restitution - e).abs();
                    worst = worst.max(err);
                    assert!(err < tolerance, "e {e}, v {v}: measured {}", c.restitution);
                }
            }
        }
        println!("dt = t_c x {fraction}: largest |e_measured - e| = {worst:.2e}");
    }
}

/// Kuwabara–Kono: the measured restitution at each speed equals the scaled collision's
/// `e(β)` ([`kuwabara_kono_restitution`], an independent RK4 of the scaled equation) to 2e-4,
/// and falls with the speed.
#[test]
fn kuwabara_kono_restitution_follows_the_scaled_collision() {
    let [steel, _, _] = materials();
    let a_time = 2e-6;
    let law = Damped::new(TensionCutoff(Hertz), KuwabaraKono::new(a_time).unwrap());
    let b = Body::sphere(R, steel).unwrap();
    let mu = dem_core::reduced_mass(b.mass, b.mass);
    let k = k_sphere_sphere(steel.effective_modulus(&steel), R, R);
    let mut last = 1.0;
    for v in [0.1, 0.5, 2.0, 5.0] {
        let expected = kuwabara_kono_restitution(a_time, k, mu, v);
        let c = collide(law, VelocityVerlet::new(), (steel, steel), v, 1.0, 0.01);
        assert!(
            (c.restitution - expected).abs() < 2e-4,
            "v {v}: {} vs {expected}",
            c.restitution
        );
        assert!(expected < last, "e(v) must fall with v");
        last = expected;
    }
}

/// Tsuji on power laws `F = k δ^n` (steel spheres, `k = (4/3) E* R_eff^{2−n}`), the user's
/// case of issue 27 (`Damped<TensionCutoff<PowerLaw>, Tsuji>` with `e = 0.9` rebounded at
/// 0.52–0.64 when given Hertz's α): for n in {1.5, 1.8, 2.5} and e in {0.5, 0.8, 0.9}, at 0.1,
/// 1 and 5 m/s, the measured restitution is `e` to 1.5e-3 at `t_c/100` (the automatic step) and
/// to 1.5e-4 at `t_c/1000`, the tolerances of the Hertz test above (the error is the onset's,
/// where the dashpot grows as `t^{(n−1)/2}`: smallest for the stiffest exponent). The largest
/// errors are printed.
#[test]
fn tsuji_on_a_power_law_rebounds_at_e_at_every_speed() {
    let steel = common::steel();
    for (fraction, tolerance) in [(0.01, 1.5e-3), (0.001, 1.5e-4)] {
        for n in [1.5, 1.8, 2.5] {
            let mut worst = 0.0f64;
            for e in [0.5, 0.8, 0.9] {
                let law = Damped::new(
                    TensionCutoff(PowerLaw::from_modulus(4.0 / 3.0, n).unwrap()),
                    Tsuji::from_restitution(e).unwrap(),
                );
                for v in [0.1, 1.0, 5.0] {
                    let c = collide(law, VelocityVerlet::new(), (steel, steel), v, 0.3, fraction);
                    let err = (c.restitution - e).abs();
                    worst = worst.max(err);
                    assert!(
                        err < tolerance,
                        "n {n}, e {e}, v {v}, dt = t_c x {fraction}: measured {}",
                        c.restitution
                    );
                }
            }
            println!("n {n}, dt = t_c x {fraction}: largest |e_measured - e| = {worst:.2e}");
        }
    }
}

/// Kuwabara–Kono on a power law (n = 1.8, `η = n A k δ^{n−1}`): the measured restitution follows
/// the law's own scaled collision ([`kuwabara_kono_restitution_for`]) to 2e-4 at `t_c/100`, as
/// for Hertz, and falls with the speed.
#[test]
fn kuwabara_kono_on_a_power_law_follows_its_scaled_collision() {
    let steel = common::steel();
    let (n, a_time) = (1.8, 2e-6);
    let elastic = PowerLaw::from_modulus(4.0 / 3.0, n).unwrap();
    let law = Damped::new(TensionCutoff(elastic), KuwabaraKono::new(a_time).unwrap());
    let b = Body::sphere(R, steel).unwrap();
    let mu = dem_core::reduced_mass(b.mass, b.mass);
    let k = elastic.pair_params(&b, &b).unwrap().k;
    let mut last = 1.0;
    for v in [0.1, 0.5, 2.0, 5.0] {
        let expected = kuwabara_kono_restitution_for(n, a_time, k, mu, v);
        let c = collide(law, VelocityVerlet::new(), (steel, steel), v, 1.0, 0.01);
        assert!(
            (c.restitution - expected).abs() < 2e-4,
            "v {v}: {} vs {expected}",
            c.restitution
        );
        assert!(expected < last, "e(v) must fall with v");
        last = expected;
    }
}

/// The elastic power law's collision: `e = 1`, the peak overlap and the contact time of
/// [`PowerLaw::impact`] (energy balance; the law's scaled collision) come out of a run at
/// `t_c/500`, to 1e-5 and 5e-3 (the contact time is counted in whole steps), for n = 1.8, 2.5.
#[test]
fn power_law_collision_scales() {
    let steel = common::steel();
    for n in [1.8, 2.5] {
        let elastic = PowerLaw::from_modulus(4.0 / 3.0, n).unwrap();
        let law = Damped::new(
            TensionCutoff(elastic),
            Tsuji::from_restitution(1.0).unwrap(),
        );
        let c = collide(law, VelocityVerlet::new(), (steel, steel), 0.73, 0.0, 0.002);
        let b = Body::sphere(R, steel).unwrap();
        let k = elastic.pair_params(&b, &b).unwrap().k;
        let scale = elastic.impact(k, b.mass / 2.0, 0.73);
        assert!((c.restitution - 1.0).abs() < 1e-6, "{}", c.restitution);
        assert!((c.max_overlap / scale.peak_overlap - 1.0).abs() < 1e-5);
        assert!((c.contact_time / scale.contact_time - 1.0).abs() < 5e-3);
    }
}

/// The elastic contact time and peak overlap (`2.9433 δ_max / v`, `δ_max`) come out of the
/// collision with `e = 1`.
#[test]
fn elastic_collision_scales() {
    let [steel, _, _] = materials();
    let c = collide(
        tsuji(1.0),
        VelocityVerlet::new(),
        (steel, steel),
        0.73,
        0.0,
        0.002,
    );
    let b = Body::sphere(R, steel).unwrap();
    let k = k_sphere_sphere(steel.effective_modulus(&steel), R, R);
    let scale = hertz_impact(k, b.mass / 2.0, 0.73);
    assert!((c.restitution - 1.0).abs() < 1e-6, "{}", c.restitution);
    assert!((c.max_overlap / scale.peak_overlap - 1.0).abs() < 1e-5);
    assert!((c.contact_time / scale.contact_time - 1.0).abs() < 5e-3);
}

/// A small generator (xorshift), uniform in [0, 1).
fn uniform(seed: &mut u64) -> f64 {
    *seed ^= *seed << 13;
    *seed ^= *seed >> 7;
    *seed ^= *seed << 17;
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

/// A centered-square crystal (steel spheres, delrin cylinders), jittered, with random
/// velocities, under `law`, as a grid or a contact list.
fn crystal<C: Contact>(n: usize, law: C, grid: bool, seed: u64) -> (State, ForceModel) {
    let r = 0.00476;
    let lattice = CenteredSquare::new(n, n + 3, r);
    let steel = Material::new(8000.0, 193e9, 0.3).unwrap();
    let delrin = Material::new(1400.0, 2.5e9, 0.35).unwrap();
    let mut b = SystemBuilder::new();
    let offset = b
        .add_lattice(&lattice, Vec2::zeros(), |_, site| {
            if site.species == 0 {
                Body::sphere(site.radius, steel)
            } else {
                Body::cylinder(site.radius, 2.0 * r, delrin)
            }
        })
        .unwrap();
    if grid {
        b.add_lattice_contacts(law, &lattice, offset).unwrap();
    } else {
        b.add_contacts(law, &lattice.contacts()).unwrap();
    }
    let (mut state, model) = b.build();
    let mut s = seed;
    let (_, pos, vel, _) = state.kinematics_mut();
    for (p, v) in pos.iter_mut().zip(vel.iter_mut()) {
        *p += Vec2::new(uniform(&mut s) - 0.5, uniform(&mut s) - 0.5) * (2e-3 * r);
        *v = Vec2::new(uniform(&mut s) - 0.5, uniform(&mut s) - 0.5) * 0.1;
    }
    (state, model)
}

fn bits(s: &State) -> Vec<u64> {
    s.pos()
        .iter()
        .chain(s.vel())
        .flat_map(|v| [v.x.to_bits(), v.y.to_bits()])
        .collect()
}

fn run<I: Integrator>(state: &State, model: &ForceModel, integrator: I, steps: u64) -> State {
    let mut sim = Simulation::new(state.clone(), model.clone(), integrator, 2e-8).unwrap();
    sim.run(steps, &mut ()).unwrap();
    sim.state().clone()
}

/// `e = 1` (α = 0) gives the elastic law's trajectories to the bit: through the contact list
/// and the grid (staged, above its threshold, for the elastic law), with Verlet and RK4.
#[test]
fn restitution_one_is_the_elastic_law_bit_for_bit() {
    for (n, grid) in [(6, false), (6, true), (40, true)] {
        let (state, elastic) = crystal(n, TensionCutoff(Hertz), grid, 5);
        let (_, damped) = crystal(n, tsuji(1.0), grid, 5);
        let a = run(&state, &elastic, VelocityVerlet::new(), 40);
        let b = run(&state, &damped, VelocityVerlet::new(), 40);
        assert_ne!(bits(&a), bits(&state));
        assert!(bits(&a) == bits(&b), "verlet, {n}, grid {grid}");
        let a = run(&state, &elastic, RungeKutta4::new(), 10);
        let b = run(&state, &damped, RungeKutta4::new(), 10);
        assert!(bits(&a) == bits(&b), "rk4, {n}, grid {grid}");
    }
}

/// The damped term through the grid (column kernel, AVX2 where present) gives the contact
/// list's forces and dissipated power to rounding, and trajectories to 1e-12 over 100 steps.
#[test]
fn damped_grid_matches_the_contact_list() {
    for n in [7, 40] {
        let (state, grid) = crystal(n, tsuji(0.6), true, 11);
        let (_, list) = crystal(n, tsuji(0.6), false, 11);
        assert!(grid.find::<dem_core::GridContacts<TsujiHertz>>().is_some());
        let f = |m: &ForceModel| {
            let mut out = vec![Vec2::zeros(); state.len()];
            m.eval_forces(0.0, state.pos(), state.vel(), &mut out);
            out
        };
        let (fg, fl) = (f(&grid), f(&list));
        let scale = fl.iter().map(|v| v.norm()).fold(0.0, f64::max);
        assert!(scale > 0.0);
        for (a, b) in fg.iter().zip(&fl) {
            assert!((a - b).norm() <= 1e-12 * scale, "{a} vs {b}");
        }
        // The damping is in those forces: the elastic law's differ.
        let (_, elastic) = crystal(n, TensionCutoff(Hertz), false, 11);
        let fe = f(&elastic);
        assert!(
            fe.iter()
                .zip(&fl)
                .any(|(a, b)| (a - b).norm() > 1e-6 * scale)
        );
        let (pg, pl) = (
            grid.dissipation_power(&state),
            list.dissipation_power(&state),
        );
        assert!(pl > 0.0 && (pg - pl).abs() <= 1e-12 * pl, "{pg} vs {pl}");
        let (a, b) = (
            run(&state, &grid, VelocityVerlet::new(), 100),
            run(&state, &list, VelocityVerlet::new(), 100),
        );
        let span = state.pos().iter().map(|p| p.norm()).fold(0.0, f64::max);
        for (x, y) in a.pos().iter().zip(b.pos()) {
            assert!((x - y).norm() <= 1e-12 * span);
        }
    }
}

/// A damped run above the parallel thresholds: the same bits on one thread and two.
#[test]
fn damped_run_is_the_same_bits_on_one_and_two_threads() {
    let (state, grid) = crystal(70, tsuji(0.7), true, 3);
    assert!(state.len() >= dem_core::PARALLEL_MIN_PARTICLES);
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let mut sim =
                    Simulation::new(state.clone(), grid.clone(), VelocityVerlet::new(), 2e-8)
                        .unwrap();
                sim.run(30, &mut ()).unwrap();
                (bits(sim.state()), sim.stats().dissipated_energy.to_bits())
            })
    };
    let (one, two) = (on(1), on(2));
    assert_ne!(one.0, bits(&state));
    assert!(one.1 != 0);
    assert!(one == two);
}

/// Observed orders on a damped binary collision (Tsuji, e = 0.8, steel, 1 m/s), from the error
/// of the rebound velocity against RK4 at t_c/6400, at t_c/50 .. t_c/400, printed:
///
/// * from first touch (measured 1.17 Verlet, 1.22 RK4, 1.06 Yoshida4; asserted in 1..1.6):
///   the onset, not the schemes:
///   `η ∝ δ^{1/4}` makes the force grow as `t^{1/4}` from the first touch, and the first step's
///   quadrature of it is `O(dt^{5/4})`;
/// * released from a compressed state at rest (the onset left out, the clamp's kink at the end
///   kept): velocity Verlet with the predicted velocity is second order (measured 1.80,
///   asserted > 1.7), with the half-step velocity (LAMMPS's) first (0.98, asserted < 1.2); RK4
///   (2.6, irregular) and Yoshida4 (1.78) are held near 2 by the kink where the clamp switches
///   the force off, and Yoshida4's substeps with the predictor are not symmetric.
#[test]
fn integrator_orders_on_a_damped_collision() {
    let [steel, _, _] = materials();
    let mats = (steel, steel);
    let fractions = [1.0 / 50.0, 1.0 / 100.0, 1.0 / 200.0, 1.0 / 400.0];
    let b = Body::sphere(R, steel).unwrap();
    let k = k_sphere_sphere(steel.effective_modulus(&steel), R, R);
    let squeezed = hertz_impact(k, b.mass / 2.0, 1.0).peak_overlap;
    let orders = |start: (f64, f64)| {
        let reference = collide_from(
            tsuji(0.8),
            RungeKutta4::new(),
            mats,
            start,
            0.0,
            1.0 / 6400.0,
            false,
        )
        .restitution;
        let fit = |make: &dyn Fn(f64) -> Collision| {
            let errs: Vec<f64> = fractions
                .iter()
                .map(|&f| (make(f).restitution - reference).abs())
                .collect();
            (common::fitted_order(&fractions, &errs), errs)
        };
        let law = tsuji(0.8);
        [
            fit(&|f| collide_from(law, VelocityVerlet::new(), mats, start, 0.0, f, false)),
            fit(&|f| collide_from(law, VelocityVerlet::new(), mats, start, 0.0, f, true)),
            fit(&|f| collide_from(law, RungeKutta4::new(), mats, start, 0.0, f, false)),
            fit(&|f| collide_from(law, Yoshida4::new(), mats, start, 0.0, f, false)),
        ]
    };
    let names = ["verlet", "verlet, half-step velocity", "rk4", "yoshida4"];
    let touch = orders((1.0, 0.0));
    let release = orders((0.0, squeezed));
    for (name, ((o1, e1), (o2, e2))) in names.iter().zip(touch.iter().zip(&release)) {
        println!("{name}: from touch order {o1:.2} {e1:?}; released order {o2:.2} {e2:?}");
    }
    for (o, _) in &touch {
        assert!(*o > 1.0 && *o < 1.6, "from touch: {o}");
    }
    assert!(release[0].0 > 1.7, "verlet released: {:?}", release[0]);
    assert!(release[1].0 < 1.2, "half-step released: {:?}", release[1]);
    assert!(release[2].0 > 1.7 && release[3].0 > 1.7);
}

/// A random small lattice under a random damped law, with random velocities.
fn damped_system(
    kind: usize,
    size: usize,
    mats: (usize, usize),
    e: f64,
    kk: bool,
    seed: u64,
) -> (State, ForceModel) {
    let ms = materials();
    let (sm, cm) = (ms[mats.0], ms[mats.1]);
    let mut b = SystemBuilder::new();
    let contacts = match kind {
        0 => {
            let l = Chain {
                n: size * 3,
                radius: R,
            };
            b.add_lattice(&l, Vec2::zeros(), |_, s| {
                Ok(common::body_for(s, s.radius, sm, cm))
            })
            .unwrap();
            l.contacts()
        }
        1 => {
            let l = Hexagonal::new(size, size, R);
            b.add_lattice(&l, Vec2::zeros(), |_, s| {
                Ok(common::body_for(s, s.radius, sm, cm))
            })
            .unwrap();
            l.contacts()
        }
        _ => {
            let l = CenteredSquare::new(size, size, R);
            b.add_lattice(&l, Vec2::zeros(), |_, s| {
                Ok(common::body_for(s, s.radius, sm, cm))
            })
            .unwrap();
            l.contacts()
        }
    };
    let mut s = seed | 1;
    for i in 0..b.len() {
        let v = Vec2::new(uniform(&mut s) - 0.5, uniform(&mut s) - 0.5) * 0.5;
        b.set_velocity(i, v).unwrap();
    }
    if kk {
        let law = Damped::new(
            TensionCutoff(Hertz),
            KuwabaraKono::new(2e-6 * (1.0 - e)).unwrap(),
        );
        b.add_contacts(law, &contacts).unwrap();
    } else {
        b.add_contacts(tsuji(e), &contacts).unwrap();
    }
    b.build()
}

proptest! {
    #![proptest_config(proptest_config(24, "proptest-regressions/dissipation.txt"))]

    /// Over 600 Verlet steps at `t_c/100` of the fastest pair: the kinetic + potential energy
    /// never grows by more than 2e-4 of the initial energy from one step to the next (Verlet's
    /// own oscillation within a collision), kinetic + potential + dissipated stays within 1e-3
    /// of the initial energy, something was dissipated, and the total momentum is kept to
    /// 1e-12 of `Σ m|v|`.
    #[test]
    fn energy_never_grows_and_momentum_is_kept(
        kind in 0usize..3,
        size in 2usize..5,
        mats in (0usize..3, 0usize..3),
        e in 0.3f64..0.99,
        kk: bool,
        seed in any::<u64>(),
    ) {
        let (state, model) = damped_system(kind, size, mats, e, kk, seed);
        let masses: Vec<f64> = state.inv_mass().iter().map(|m| 1.0 / m).collect();
        let dt = model.time_scales(&masses, 0.7).unwrap().dt;
        let p0 = state.momentum();
        let scale = momentum_scale(&state);
        let mut sim = Simulation::new(state, model, VelocityVerlet::new(), dt).unwrap();
        let e0 = sim.energy();
        let mut last = e0;
        for _ in 0..600 {
            sim.step().unwrap();
            let now = sim.energy();
            prop_assert!(now - last <= 2e-4 * e0, "energy grew by {:e} of E0", (now - last) / e0);
            last = now;
        }
        let d = sim.stats().dissipated_energy;
        prop_assert!(d > 0.0);
        let balance = (sim.energy() + d - e0) / e0;
        prop_assert!(balance.abs() < 1e-3, "balance {balance:e}, dissipated {:e}", d / e0);
        let dp = (sim.state().momentum() - p0).norm() / scale;
        prop_assert!(dp <= 1e-12, "momentum drift {dp:e}");
    }
}

/// The clamp: the contact never pulls, even where the dashpot alone would (strong damping, the
/// end of a collision), and the power it reports is never negative.
#[test]
fn the_damped_force_never_pulls() {
    let law = Damped::new(HertzSphereSphere, Tsuji::from_restitution(0.3).unwrap());
    let steel = materials()[0];
    let b = Body::sphere(R, steel).unwrap();
    let p = law.pair_params(&b, &b).unwrap();
    let mut pulled = 0;
    for i in 1..200 {
        let overlap = 1e-7 * i as f64;
        for rate in [-5.0, -1.0, -0.1, 0.0, 0.1, 1.0] {
            let f = law.force_at_rate(&p, overlap, rate);
            assert!(f >= 0.0);
            assert!(law.dissipation_power(&p, overlap, rate) >= 0.0);
            let unclamped = law.force(&p, overlap) + p.c * overlap.powf(0.25) * rate;
            if unclamped < 0.0 {
                pulled += 1;
                assert_eq!(f, 0.0);
            } else {
                assert!((f - unclamped).abs() <= 1e-12 * unclamped.abs().max(1.0));
            }
        }
    }
    assert!(pulled > 0, "the clamp was never reached");
}
