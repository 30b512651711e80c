//! Contacts nobody listed (issue 27, item 1): the overlap guard of `Simulation` stops a run in
//! which an unlisted pair overlaps (fixed contact list and grid path alike), the neighbour
//! search (`NeighbourContacts`) finds those contacts and matches a fixed list that lists them,
//! and a loose packing poured into a box conserves momentum and energy as the scheme allows.
mod common;

use common::{R, momentum_scale, steel};
use dem_contacts::{HertzSphereSphere, HertzSphereWall, TensionCutoff};
use dem_core::{
    Body, Checks, DemError, ForceModel, Lattice, Material, Simulation, State, SystemBuilder,
    UniformAcceleration, Vec2, ViscousDamping, Wall,
};
use dem_integrators::VelocityVerlet;
use dem_lattices::CenteredSquare;

/// How the striker's contacts are given.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Striker {
    /// Only the pairs in the list passed along (possibly none).
    Listed,
    /// Found by a neighbour search over the (lattice, striker) species pair.
    Searched,
    /// Every contact, the lattice's too, found by one neighbour search.
    AllSearched,
}

const STRIKER: u32 = 1;
const SPEED: f64 = 0.73;
/// Rows and columns of the square lattice.
const N: usize = 6;
/// The struck row (1-based).
const ROW: usize = 3;

/// A square lattice of steel spheres (a centered square without intruders), its contacts
/// through the grid (`grid`) or a contact list, and a steel striker at `start` moving at
/// `velocity`, whose contacts with the spheres `listed` (lattice indices) are listed, or searched.
fn striker_scene(
    grid: bool,
    start: Vec2,
    velocity: Vec2,
    striker: Striker,
    listed: &[usize],
) -> (State, ForceModel, usize) {
    let lattice = CenteredSquare {
        intruders: false,
        ..CenteredSquare::new(N, N, R)
    };
    let law = TensionCutoff(HertzSphereSphere);
    let ball = Body::sphere(R, steel()).unwrap();
    let mut b = SystemBuilder::new();
    let offset = b
        .add_lattice(&lattice, Vec2::zeros(), |_, _| Ok(ball))
        .unwrap();
    let s = b.add_particle(ball, start, velocity, STRIKER).unwrap();
    match striker {
        Striker::AllSearched => b
            .add_neighbour_contacts(law, &[(0, 0), (0, STRIKER)], 0.1 * R)
            .unwrap(),
        _ if grid => b.add_lattice_contacts(law, &lattice, offset).unwrap(),
        _ => b.add_contacts(law, &lattice.contacts()).unwrap(),
    }
    match striker {
        Striker::Listed if !listed.is_empty() => {
            let pairs: Vec<[usize; 2]> = listed.iter().map(|&p| [p, s]).collect();
            b.add_contacts(law, &pairs).unwrap();
        }
        Striker::Searched => b
            .add_neighbour_contacts(law, &[(0, STRIKER)], 0.1 * R)
            .unwrap(),
        _ => {}
    }
    let (state, model) = b.build();
    (state, model, s)
}

fn sphere(x: usize, y: usize) -> usize {
    (x - 1) * N + (y - 1)
}

/// Head-on: the striker 50 µm left of the edge sphere X1Y3, moving straight at it.
fn head_on() -> (Vec2, Vec2) {
    let y = (ROW - 1) as f64 * 2.0 * R;
    (Vec2::new(-2.0 * R - 5e-5, y), Vec2::new(SPEED, 0.0))
}

/// Oblique: 50 µm off, 1.2 R above row 3's centre line, so it strikes X1Y3 and X1Y4 off-centre
/// and in either order of listing one of them overlaps the other.
fn oblique() -> (Vec2, Vec2) {
    let y = (ROW - 1) as f64 * 2.0 * R + 1.2 * R;
    let x = -(4.0 * R * R - 0.64 * R * R).sqrt() - 5e-5;
    let dir = Vec2::new(1.0, 0.1).normalize();
    (Vec2::new(x, y), dir * SPEED)
}

/// 250 µs at a step of t_c / 100 (the approach takes 68 µs, the collision about 64 µs).
fn run(state: State, model: ForceModel, checks: Checks) -> Result<State, DemError> {
    let dt = 63.6e-6 / 100.0;
    let mut sim = Simulation::new(state, model, VelocityVerlet::new(), dt)?.with_checks(checks)?;
    sim.run((250e-6 / dt) as u64, &mut ())?;
    Ok(sim.state().clone())
}

fn expect_unlisted(result: Result<State, DemError>, pair: (usize, usize), what: &str) -> f64 {
    match result {
        Err(DemError::UnlistedOverlap {
            a,
            b,
            overlap,
            time,
            ..
        }) => {
            assert_eq!((a, b), pair, "{what}: the pair named");
            assert!(overlap > 0.0 && time > 0.0, "{what}: {overlap} at {time}");
            // Seen within a step or two of forming (the striker moves 0.46 µm a step).
            assert!(
                overlap < 2e-6,
                "{what}: found late, at an overlap of {overlap:e} m"
            );
            let msg = DemError::UnlistedOverlap {
                a,
                b,
                overlap,
                time,
                step: 1,
            }
            .to_string();
            assert!(
                msg.contains(&format!("particles {a} and {b}"))
                    && msg.contains("NeighbourContacts")
            );
            overlap
        }
        other => panic!("{what}: expected an unlisted overlap of {pair:?}, got {other:?}"),
    }
}

/// The striker launched at the edge sphere X1Y3 with its pair not listed flew through it and
/// the run returned `Ok`; the guard stops it, with the fixed list and with the grid path.
#[test]
fn unlisted_head_on_striker_is_an_error() {
    let (start, v) = head_on();
    for grid in [false, true] {
        let (state, model, s) = striker_scene(grid, start, v, Striker::Listed, &[]);
        let what = if grid { "grid" } else { "list" };
        expect_unlisted(
            run(state, model, Checks::default()),
            (sphere(1, ROW), s),
            what,
        );
    }
    // Without the guard the run "succeeds": the striker passes into the crystal untouched.
    let (state, model, s) = striker_scene(false, start, v, Striker::Listed, &[]);
    let off = Checks {
        overlap_guard: false,
        ..Checks::default()
    };
    let end = run(state, model, off).unwrap();
    assert!(
        (end.vel()[s].x - SPEED).abs() < 1e-12,
        "nothing pushed back"
    );
}

/// The oblique striker with only its pair with X1Y3 listed overlaps X1Y4, which nobody listed.
#[test]
fn oblique_striker_overlapping_an_unlisted_neighbour_is_an_error() {
    let (start, v) = oblique();
    for grid in [false, true] {
        let (state, model, s) = striker_scene(grid, start, v, Striker::Listed, &[sphere(1, ROW)]);
        let what = if grid { "grid" } else { "list" };
        expect_unlisted(
            run(state, model, Checks::default()),
            (sphere(1, ROW + 1), s),
            what,
        );
    }
}

fn max_difference(a: &State, b: &State) -> (f64, f64) {
    let dx = (a.pos().iter().zip(b.pos()))
        .map(|(p, q)| (p - q).norm())
        .fold(0.0, f64::max);
    let dv = (a.vel().iter().zip(b.vel()))
        .map(|(p, q)| (p - q).norm())
        .fold(0.0, f64::max);
    (dx, dv)
}

/// With the neighbour search (over the striker's species pair, or over every pair, the
/// lattice's too) both strikes match a fixed-list run that lists the striker's pairs, to 1e-12
/// relative in positions (of R) and velocities (of the striker speed); the striker came back.
#[test]
fn searched_strikes_match_the_listed_ones() {
    for (name, (start, v), touched) in [
        ("head-on", head_on(), vec![sphere(1, ROW)]),
        (
            "oblique",
            oblique(),
            vec![sphere(1, ROW), sphere(1, ROW + 1)],
        ),
    ] {
        for grid in [false, true] {
            let (state, model, s) = striker_scene(grid, start, v, Striker::Listed, &touched);
            let reference = run(state, model, Checks::default()).unwrap();
            let vs = reference.vel()[s];
            assert!(
                (vs - v).norm() > 0.3 * SPEED,
                "{name}: the striker struck, {vs:?}"
            );
            for striker in [Striker::Searched, Striker::AllSearched] {
                let (state, model, _) = striker_scene(grid, start, v, striker, &[]);
                let searched = run(state, model, Checks::default()).unwrap();
                let (dx, dv) = max_difference(&reference, &searched);
                assert!(
                    dx <= 1e-12 * R && dv <= 1e-12 * SPEED,
                    "{name}, grid {grid}, {striker:?}: |dx| {dx:e} m, |dv| {dv:e} m/s"
                );
            }
        }
    }
}

/// The guard sweeps rarely where nothing approaches: the strike with its pairs listed (the
/// lattice's diagonal neighbours 0.83 R apart) takes its 314 steps with few sweeps.
#[test]
fn the_guard_sweeps_rarely_in_a_listed_lattice() {
    let (start, v) = head_on();
    let (state, model, _) = striker_scene(true, start, v, Striker::Listed, &[sphere(1, ROW)]);
    let dt = 63.6e-6 / 100.0;
    let mut sim = Simulation::new(state, model, VelocityVerlet::new(), dt).unwrap();
    sim.run(314, &mut ()).unwrap();
    // Energy bound √(2·2E/m) = 1.03 m/s for every particle; budget 0.41 R: 6 steps in 10^4.
    assert!(sim.overlap_sweeps() <= 3, "{} sweeps", sim.overlap_sweeps());
}

/// A light fast bead aimed through a heavy sphere nobody listed: the guard's budget must see it
/// inside the sphere (it takes 2200 steps to cross, the approach from 50 mm 5000 steps), never
/// let it through between two sweeps.
#[test]
fn a_fast_pass_through_is_not_missed_between_sweeps() {
    let mut b = SystemBuilder::new();
    let big = Body::sphere(0.01, steel()).unwrap();
    let bead = Body::sphere(0.001, steel()).unwrap();
    b.add_particle(big, Vec2::zeros(), Vec2::zeros(), 0)
        .unwrap();
    let p = b
        .add_particle(bead, Vec2::new(-0.061, 0.002), Vec2::new(10.0, 0.0), 0)
        .unwrap();
    let (state, model) = b.build();
    let mut sim = Simulation::new(state, model, VelocityVerlet::new(), 1e-6).unwrap();
    match sim.run(20_000, &mut ()) {
        Err(DemError::UnlistedOverlap {
            a: 0, b, overlap, ..
        }) => {
            assert_eq!(b, p);
            assert!(overlap < 2e-5, "found late: {overlap:e} m");
        }
        other => panic!("expected the pass-through found, got {other:?}"),
    }
    // Speed bound (no energy bound under a field): the same with gravity switched on.
    let mut b = SystemBuilder::new();
    b.add_particle(big, Vec2::zeros(), Vec2::zeros(), 0)
        .unwrap();
    b.add_particle(bead, Vec2::new(-0.061, 0.002), Vec2::new(10.0, 0.0), 0)
        .unwrap();
    let g = UniformAcceleration {
        acceleration: Vec2::new(0.0, -9.81),
        mass: b.masses(),
        ramp: dem_core::Ramp::NONE,
    };
    b.add_term(Box::new(g));
    let (state, model) = b.build();
    let mut sim = Simulation::new(state, model, VelocityVerlet::new(), 1e-6).unwrap();
    let err = sim.run(20_000, &mut ()).unwrap_err();
    assert!(
        matches!(err, DemError::UnlistedOverlap { a: 0, overlap, .. } if overlap < 2e-5),
        "{err:?}"
    );
}

/// A searched species pair cannot also be listed (it would be counted twice), in either order,
/// and a law that pulls cannot be searched.
#[test]
fn searched_pairs_are_not_listed_twice() {
    let (start, v) = head_on();
    let (state, _, _) = striker_scene(false, start, v, Striker::Listed, &[]);
    let ball = Body::sphere(R, steel()).unwrap();
    let mut b = SystemBuilder::new();
    for (i, p) in state.pos().iter().enumerate() {
        b.add_particle(ball, *p, Vec2::zeros(), state.species()[i])
            .unwrap();
    }
    let law = TensionCutoff(HertzSphereSphere);
    b.add_contacts(law, &[[0, 1]]).unwrap();
    let err = b.add_neighbour_contacts(law, &[(0, 0)], 1e-3).unwrap_err();
    assert_eq!(err, DemError::DuplicateContact { a: 0, b: 1 });
    b.add_neighbour_contacts(law, &[(0, STRIKER)], 1e-3)
        .unwrap();
    let s = state.len() - 1;
    let err = b.add_contacts(law, &[[2, s]]).unwrap_err();
    assert_eq!(err, DemError::DuplicateContact { a: 2, b: s });
    assert!(
        b.add_neighbour_contacts(law, &[(STRIKER, 0)], 1e-3)
            .is_err()
    );
    let err = b
        .add_neighbour_contacts(HertzSphereSphere, &[(1, 1)], 1e-3)
        .unwrap_err();
    assert!(matches!(err, DemError::NotCompressive { .. }), "{err:?}");
    // The automatic step sees the searched pairs (their extreme bodies).
    let scales = b.time_scales(SPEED).unwrap();
    assert!(
        (scales.t_contact_min - 63.6e-6).abs() < 0.5e-6,
        "{scales:?}"
    );
}

/// A rubber-like material, so that a pour takes thousands of steps, not millions.
fn rubber() -> Material {
    Material::new(1100.0, 2e7, 0.45).unwrap()
}

const WIDTH: f64 = 0.1;

/// Disks of radii 2 and 2.6 mm (alternating, so that they do not crystallise) in a loose grid
/// 18 wide and 17 high (0.2 mm or more apart) above the floor of a 10 cm box, with small
/// random velocities.
fn pour_start() -> (Vec<Body>, Vec<Vec2>, Vec<Vec2>) {
    let mut seed = 2012u64;
    let mut uniform = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut bodies, mut pos, mut vel) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..17 {
        for i in 0..18 {
            let r = if (i + j) % 2 == 0 { 0.002 } else { 0.0026 };
            bodies.push(Body::sphere(r, rubber()).unwrap());
            let x = 0.004 + i as f64 * 0.005 + 0.0001 * uniform();
            let y = 0.003 + j as f64 * 0.0055;
            pos.push(Vec2::new(x, y));
            vel.push(Vec2::new(uniform() - 0.5, uniform() - 0.5) * 0.2);
        }
    }
    (bodies, pos, vel)
}

/// The disks, their neighbour search and (`box_and_gravity`) the floor, side walls and gravity.
fn packing(
    bodies: &[Body],
    pos: &[Vec2],
    vel: &[Vec2],
    box_and_gravity: bool,
) -> (State, ForceModel) {
    let mut b = SystemBuilder::new();
    for ((body, p), v) in bodies.iter().zip(pos).zip(vel) {
        b.add_particle(*body, *p, *v, 0).unwrap();
    }
    b.add_neighbour_contacts(TensionCutoff(HertzSphereSphere), &[(0, 0)], 4e-4)
        .unwrap();
    if box_and_gravity {
        let walls = vec![
            Wall::new(Vec2::zeros(), Vec2::new(0.0, 1.0)).unwrap(),
            Wall::new(Vec2::zeros(), Vec2::new(1.0, 0.0)).unwrap(),
            Wall::new(Vec2::new(WIDTH, 0.0), Vec2::new(-1.0, 0.0)).unwrap(),
        ];
        let all: Vec<usize> = (0..bodies.len()).collect();
        b.add_walls(TensionCutoff(HertzSphereWall), walls, rubber(), &all)
            .unwrap();
        let g = UniformAcceleration {
            acceleration: Vec2::new(0.0, -9.81),
            mass: b.masses(),
            ramp: dem_core::Ramp::NONE,
        };
        b.add_term(Box::new(g));
        // A little air drag, so that the pour comes to a packing rather than a gas.
        let drag = ViscousDamping {
            rate: 30.0,
            mass: b.masses(),
            ramp: dem_core::Ramp::NONE,
        };
        b.add_term(Box::new(drag));
    }
    b.build()
}

/// 306 disks poured into the box for 150 ms (air drag 30/s): a loose packing, still settling,
/// contacts forming and breaking; the state it leaves.
fn poured() -> (Vec<Body>, State) {
    let (bodies, pos, vel) = pour_start();
    let (state, model) = packing(&bodies, &pos, &vel, true);
    let mut sim = Simulation::new(state, model, VelocityVerlet::new(), 2e-6).unwrap();
    sim.run(75_000, &mut ()).unwrap();
    let state = sim.state().clone();
    let (_, model, _) = sim.into_parts();
    let search = model
        .find::<dem_core::NeighbourContacts<TensionCutoff<HertzSphereSphere>>>()
        .unwrap();
    assert!(search.rebuilds() > 20, "{} rebuilds", search.rebuilds());
    let touching = (search.candidates().iter())
        .filter(|&&[a, b]| {
            (state.pos()[a] - state.pos()[b]).norm() < bodies[a].radius + bodies[b].radius
        })
        .count();
    // Still agitated (a mean speed of 0.1 m/s at the end): a loose packing whose contacts
    // keep forming and breaking, which is what the free run below needs.
    assert!(touching > 60, "only {touching} contacts in the packing");
    let inside =
        state.pos().iter().zip(&bodies).all(|(p, b)| {
            p.y > 0.5 * b.radius && p.x > 0.5 * b.radius && p.x < WIDTH - 0.5 * b.radius
        });
    assert!(inside, "every disk stays in the box");
    (bodies, state)
}

/// The largest relative energy error over 5 ms from the poured state, without walls and
/// gravity, at step `dt`; with the momentum drift relative to Σ m|v|.
fn free_packing(bodies: &[Body], start: &State, dt: f64) -> (f64, f64) {
    let (state, model) = packing(bodies, start.pos(), start.vel(), false);
    let p0 = state.momentum();
    let scale = momentum_scale(&state);
    let e0 = model.total_energy(&state);
    let mut sim = Simulation::new(state, model, VelocityVerlet::new(), dt).unwrap();
    let mut worst: f64 = 0.0;
    let steps = (5e-3 / dt).round() as u64;
    for _ in 0..20 {
        sim.run(steps / 20, &mut ()).unwrap();
        worst = worst.max((sim.energy() - e0).abs() / e0);
    }
    let dp = (sim.state().momentum() - p0).norm() / scale;
    (worst, dp)
}

/// Without walls and gravity the poured packing conserves momentum to rounding (Newton's third
/// law in every searched contact, 1e-13 of Σ m|v|) and its energy to velocity Verlet's bound:
/// second order, the error at half the step a quarter (ratio 3–5), and below 1e-4 at 2 µs.
#[test]
fn a_poured_packing_conserves_momentum_and_energy() {
    let (bodies, state) = poured();
    let (e_coarse, dp_coarse) = free_packing(&bodies, &state, 2e-6);
    let (e_fine, dp_fine) = free_packing(&bodies, &state, 1e-6);
    assert!(
        dp_coarse < 1e-13 && dp_fine < 1e-13,
        "momentum {dp_coarse:e} {dp_fine:e}"
    );
    let ratio = e_coarse / e_fine;
    assert!(
        e_coarse < 1e-4 && (3.0..5.0).contains(&ratio),
        "energy error {e_coarse:e} at 2 µs, {e_fine:e} at 1 µs (ratio {ratio})"
    );
}

/// The neighbour search gives the same bits on 1 and 3 threads.
#[test]
fn the_search_is_the_same_on_any_thread_count() {
    let (bodies, pos, vel) = pour_start();
    let on = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let (state, model) = packing(&bodies, &pos, &vel, true);
            let mut sim = Simulation::new(state, model, VelocityVerlet::new(), 2e-6).unwrap();
            sim.run(3000, &mut ()).unwrap();
            sim.state().clone()
        })
    };
    let (one, three) = (on(1), on(3));
    let bits = |s: &State| -> Vec<u64> {
        (s.pos().iter().chain(s.vel()))
            .flat_map(|v| [v.x.to_bits(), v.y.to_bits()])
            .collect()
    };
    assert_eq!(bits(&one), bits(&three));
}

/// Through the pour, every 50 steps, the searched contacts give the forces of a contact list of
/// all 46,665 pairs (to 1e-12 of the largest force: the sums differ only in their order), so
/// no contact is missed however the particles move between rebuilds.
#[test]
fn the_search_finds_every_contact_of_the_pour() {
    let (bodies, pos, vel) = pour_start();
    let (state, model) = packing(&bodies, &pos, &vel, true);
    let n = bodies.len();
    let all: Vec<[usize; 2]> = (0..n)
        .flat_map(|a| (a + 1..n).map(move |b| [a, b]))
        .collect();
    let everything =
        dem_core::ContactList::new(TensionCutoff(HertzSphereSphere), &bodies, &all).unwrap();
    let mut sim = Simulation::new(state, model, VelocityVerlet::new(), 2e-6).unwrap();
    let mut compared = 0;
    for _ in 0..800 {
        sim.run(50, &mut ()).unwrap();
        let s = sim.state();
        let search = (sim.model())
            .find::<dem_core::NeighbourContacts<TensionCutoff<HertzSphereSphere>>>()
            .unwrap();
        let (mut f1, mut f2) = (vec![Vec2::zeros(); n], vec![Vec2::zeros(); n]);
        dem_core::ForceTerm::accumulate(search, 0.0, s.pos(), s.vel(), &mut f1);
        dem_core::ForceTerm::accumulate(&everything, 0.0, s.pos(), s.vel(), &mut f2);
        let scale = f2.iter().map(|f| f.norm()).fold(0.0, f64::max);
        let worst = (f1.iter().zip(&f2))
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(
            worst <= 1e-12 * scale,
            "t = {}: force differs by {worst:e} N of {scale:e} N",
            s.time()
        );
        compared += usize::from(scale > 0.0);
    }
    assert!(compared > 700, "{compared} states with contacts");
}

/// A lattice whose every particle moves (a hot packing, the `scaling` benchmark): the energy
/// bound assumes all the energy could gather in one particle, so it grows as `√N` and would
/// sweep every ~100 steps here; the guard then bounds the speeds step by step instead and
/// sweeps a few times in 1,000 steps. (With the energy bound kept whatever its budget, this run
/// sweeps 7 times.)
#[test]
fn every_particle_moving_takes_the_per_step_speed_bound() {
    let lattice = CenteredSquare::square(30, 30, R);
    let law = TensionCutoff(HertzSphereSphere);
    let ball = Body::sphere(R, steel()).unwrap();
    let mut b = SystemBuilder::new();
    let offset = b
        .add_lattice(&lattice, Vec2::zeros(), |_, _| Ok(ball))
        .unwrap();
    b.add_lattice_contacts(law, &lattice, offset).unwrap();
    // Deterministic velocities, each component in [-1, 1] m/s.
    for k in 0..lattice.sites().len() {
        let x = k as f64;
        let v = Vec2::new((1.7 * x).sin(), (2.3 * x + 0.5).cos());
        b.set_velocity(offset + k, v).unwrap();
    }
    let dt = b.time_scales(1.0).unwrap().dt;
    let (state, model) = b.build();
    let mut sim = Simulation::new(state, model, VelocityVerlet::new(), dt).unwrap();
    for _ in 0..1000 {
        sim.step().unwrap();
    }
    assert!(
        sim.overlap_sweeps() <= 3,
        "{} sweeps in 1,000 steps",
        sim.overlap_sweeps()
    );
}
