//! The structured-lattice force term ([`GridContacts`]) against the plain contact list over the
//! same pairs: the same contacts, the same forces to rounding, the same trajectories over 100
//! steps to 1e-12, and bit-identical forces for any thread count.
use dem_contacts::{Hertz, TensionCutoff};
use dem_core::{
    Body, ForceEval, ForceModel, GridContacts, Lattice, Material, Simulation, Site, State,
    SystemBuilder, Vec2,
};
use dem_integrators::VelocityVerlet;
use dem_lattices::CenteredSquare;
use std::collections::BTreeSet;

fn unordered(pairs: &[[usize; 2]]) -> BTreeSet<(usize, usize)> {
    pairs.iter().map(|&[a, b]| (a.min(b), a.max(b))).collect()
}

/// A small deterministic generator (xorshift), uniform in [0, 1).
fn uniform(seed: &mut u64) -> f64 {
    *seed ^= *seed << 13;
    *seed ^= *seed >> 7;
    *seed ^= *seed << 17;
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

/// The crystal with every position displaced by up to `jitter × R` (so that some contacts are
/// compressed, some open) and random velocities; `grid` chooses the force term.
fn crystal(n: usize, intruders: bool, jitter: f64, grid: bool, seed: u64) -> (State, ForceModel) {
    let (state, model, _) = crystal_bodies(n, intruders, jitter, grid, seed);
    (state, model)
}

/// [`crystal`], with every particle's body.
fn crystal_bodies(
    n: usize,
    intruders: bool,
    jitter: f64,
    grid: bool,
    seed: u64,
) -> (State, ForceModel, Vec<Body>) {
    let r = 0.00476;
    let lattice = CenteredSquare {
        intruders,
        ..CenteredSquare::new(n, n + 3, r)
    };
    let steel = Material::new(8000.0, 193e9, 0.3).unwrap();
    let delrin = Material::new(1400.0, 2.5e9, 0.35).unwrap();
    let body = |site: &Site, _: &mut u64| {
        if site.species == 0 {
            Body::sphere(site.radius, steel)
        } else {
            Body::cylinder(site.radius, 2.0 * r, delrin)
        }
    };
    jittered(&lattice, body, grid, seed, jitter * r)
}

/// `lattice` of the bodies `body` gives (drawing from the generator state it is handed), its
/// Hertz contacts through the grid (`grid`) or the contact list, every position then displaced
/// by up to `jitter` (m) and random velocities, all from the generator seeded with `seed`; with
/// every particle's body.
fn jittered(
    lattice: &CenteredSquare,
    mut body: impl FnMut(&Site, &mut u64) -> dem_core::Result<Body>,
    grid: bool,
    seed: u64,
    jitter: f64,
) -> (State, ForceModel, Vec<Body>) {
    let mut b = SystemBuilder::new();
    let mut s = seed;
    let offset = b
        .add_lattice(lattice, Vec2::zeros(), |_, site| body(site, &mut s))
        .unwrap();
    let law = TensionCutoff(Hertz);
    if grid {
        b.add_lattice_contacts(law, lattice, offset).unwrap();
    } else {
        b.add_contacts(law, &lattice.contacts()).unwrap();
    }
    let bodies = b.bodies().to_vec();
    let (mut state, model) = b.build();
    let (_, pos, vel, _) = state.kinematics_mut();
    for (p, v) in pos.iter_mut().zip(vel.iter_mut()) {
        *p += Vec2::new(uniform(&mut s) - 0.5, uniform(&mut s) - 0.5) * jitter;
        *v = Vec2::new(uniform(&mut s) - 0.5, uniform(&mut s) - 0.5) * 0.1;
    }
    (state, model, bodies)
}

fn forces(model: &ForceModel, state: &State) -> Vec<Vec2> {
    let mut f = vec![Vec2::zeros(); state.len()];
    model.eval_forces(0.0, state.pos(), state.vel(), &mut f);
    f
}

#[test]
fn grid_contacts_are_the_lattice_contacts() {
    for (nx, ny) in [(1, 1), (1, 4), (2, 2), (3, 5), (6, 4), (20, 20)] {
        for intruders in [true, false] {
            let lattice = CenteredSquare {
                intruders,
                ..CenteredSquare::new(nx, ny, 0.005)
            };
            let grid = lattice.grid().expect("centered square is regular");
            let from_grid = grid.contacts();
            assert_eq!(from_grid.len(), lattice.contacts().len(), "{nx}x{ny}");
            assert_eq!(unordered(&from_grid), unordered(&lattice.contacts()));
        }
    }
}

/// Forces of the grid term and of the contact list agree to 1e-13 of the largest force: the
/// per-contact arithmetic is the same, only the order of each particle's sum differs.
#[test]
fn grid_forces_match_the_contact_list() {
    for (n, intruders) in [(12, true), (9, false), (40, true)] {
        let (state, list) = crystal(n, intruders, 2e-3, false, 7 + n as u64);
        let (state_g, grid) = crystal(n, intruders, 2e-3, true, 7 + n as u64);
        assert!(grid.find::<GridContacts<TensionCutoff<Hertz>>>().is_some());
        assert_eq!(state.pos(), state_g.pos());
        let (fl, fg) = (forces(&list, &state), forces(&grid, &state));
        let scale = fl.iter().map(|f| f.norm()).fold(0.0, f64::max);
        assert!(scale > 0.0);
        let worst = fl
            .iter()
            .zip(&fg)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(worst <= 1e-13 * scale, "{worst:e} of {scale:e}");
        let (el, eg) = (list.potential_energy(&state), grid.potential_energy(&state));
        assert!((el - eg).abs() <= 1e-13 * el, "{el} {eg}");
        let (cl, cg) = (
            list.compressive_force(&state),
            grid.compressive_force(&state),
        );
        for (a, b) in cl.iter().zip(&cg) {
            assert!((a - b).abs() <= 1e-13 * scale);
        }
    }
}

/// A crystal of mixed, disordered bodies: every sphere and cylinder radius off by up to
/// ±0.2 %, spheres steel or delrin and cylinders PTFE or steel at random, so that no two bonds of
/// a family need share their constants; `vary = (spheres, cylinders)` says which species are
/// mixed (the other is nominal steel). Positions jittered as in [`crystal`].
fn mixed_crystal(n: usize, vary: (bool, bool), grid: bool, seed: u64) -> (State, ForceModel) {
    let (state, model, _) = mixed_bodies(n, vary, grid, seed);
    (state, model)
}

/// [`mixed_crystal`], with every particle's body.
fn mixed_bodies(
    n: usize,
    vary: (bool, bool),
    grid: bool,
    seed: u64,
) -> (State, ForceModel, Vec<Body>) {
    let r = 0.00476;
    let lattice = CenteredSquare::new(n, n + 2, r);
    let steel = Material::new(8000.0, 193e9, 0.3).unwrap();
    let delrin = Material::new(1400.0, 3.1e9, 0.35).unwrap();
    let ptfe = Material::new(2200.0, 0.5e9, 0.46).unwrap();
    let body = |site: &Site, s: &mut u64| {
        let mixed = if site.species == 0 { vary.0 } else { vary.1 };
        let (u, coin) = (uniform(s), uniform(s) < 0.5);
        let radius = site.radius * if mixed { 1.0 + 4e-3 * (u - 0.5) } else { 1.0 };
        let coin = coin || !mixed;
        if site.species == 0 {
            Body::sphere(radius, if coin { steel } else { delrin })
        } else {
            Body::cylinder(radius, 2.0 * r, if coin { steel } else { ptfe })
        }
    };
    jittered(&lattice, body, grid, seed, 2e-3 * r)
}

/// The grid with per-bond constants (disordered radii, two materials per species) against the
/// contact list over the same pairs: forces, potential energy and the eq. 3 compressive-force
/// field to 1e-13, and the automatic time scales (every bond's binary collision) to the bit. Mixed
/// spheres, mixed cylinders, and both (a family is uniform only when both its ends are).
#[test]
fn grid_with_per_bond_constants_matches_the_contact_list() {
    let cases = [
        (9, (true, true), 3),
        (24, (true, true), 17),
        (9, (true, false), 5),
        (9, (false, true), 8),
    ];
    for (n, vary, seed) in cases {
        let (state, list) = mixed_crystal(n, vary, false, seed);
        let (state_g, grid) = mixed_crystal(n, vary, true, seed);
        assert!(grid.find::<GridContacts<TensionCutoff<Hertz>>>().is_some());
        assert_eq!(state.pos(), state_g.pos());
        let (fl, fg) = (forces(&list, &state), forces(&grid, &state));
        let scale = fl.iter().map(|f| f.norm()).fold(0.0, f64::max);
        let worst = fl
            .iter()
            .zip(&fg)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(worst <= 1e-13 * scale, "forces: {worst:e} of {scale:e}");
        let (el, eg) = (list.potential_energy(&state), grid.potential_energy(&state));
        assert!(
            el > 0.0 && (el - eg).abs() <= 1e-13 * el,
            "energy {el} vs {eg}"
        );
        let (cl, cg) = (
            list.compressive_force(&state),
            grid.compressive_force(&state),
        );
        let field = cl.iter().cloned().fold(0.0, f64::max);
        for (i, (a, b)) in cl.iter().zip(&cg).enumerate() {
            assert!(
                (a - b).abs() <= 1e-13 * field,
                "eq. 3 field at {i}: {a} vs {b}"
            );
        }
        let masses: Vec<f64> = state.inv_mass().iter().map(|w| 1.0 / w).collect();
        let (tl, tg) = (
            list.time_scales(&masses, 0.5).unwrap(),
            grid.time_scales(&masses, 0.5).unwrap(),
        );
        assert_eq!(tl, tg, "time scales");
    }
}

/// Bit-identical forces on 1, 2, 3 and 4 threads (the lattice is above the parallel threshold).
#[test]
fn grid_forces_are_the_same_bits_for_any_thread_count() {
    let (state, grid) = crystal(70, true, 2e-3, true, 11);
    assert!(state.len() >= dem_core::PARALLEL_MIN_PARTICLES);
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| forces(&grid, &state))
    };
    let one = on(1);
    for threads in [2, 3, 4] {
        let f = on(threads);
        for (a, b) in one.iter().zip(&f) {
            assert_eq!(
                (a.x.to_bits(), a.y.to_bits()),
                (b.x.to_bits(), b.y.to_bits()),
                "{threads} threads"
            );
        }
    }
}

/// 100 velocity Verlet steps of a compressed, moving crystal: positions agree with the contact
/// list's run to 1e-12 of the distance travelled, energies to 1e-12.
#[test]
fn grid_trajectory_matches_the_contact_list_over_100_steps() {
    let (state, list) = crystal(30, true, 2e-3, false, 5);
    let (_, grid) = crystal(30, true, 2e-3, true, 5);
    let start = state.pos().to_vec();
    let run = |model: ForceModel| {
        let mut sim = Simulation::new(state.clone(), model, VelocityVerlet::new(), 2e-8).unwrap();
        sim.run(100, &mut ()).unwrap();
        let e = sim.model().total_energy(sim.state());
        (sim.state().pos().to_vec(), e)
    };
    let ((pl, el), (pg, eg)) = (run(list), run(grid));
    let travel = pl
        .iter()
        .zip(&start)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    assert!(travel > 0.0);
    let worst = pl
        .iter()
        .zip(&pg)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    assert!(worst <= 1e-12 * travel, "{worst:e} of {travel:e}");
    assert!((el - eg).abs() <= 1e-12 * el.abs(), "{el} {eg}");
}

/// A window of the grid is the sub-lattice of its members: its contacts are exactly the
/// lattice's contacts among them.
#[test]
fn grid_window_is_the_sub_lattice() {
    let lattice = CenteredSquare::new(10, 8, 0.005);
    let grid = lattice.grid().unwrap();
    let (sub, members) = grid.window(&[(2..7, 1..6), (2..6, 1..5)]);
    let inside: BTreeSet<usize> = members.iter().copied().collect();
    assert!(members.windows(2).all(|w| w[0] < w[1]));
    let expected: BTreeSet<(usize, usize)> = unordered(&lattice.contacts())
        .into_iter()
        .filter(|(a, b)| inside.contains(a) && inside.contains(b))
        .collect();
    let got: BTreeSet<(usize, usize)> = sub
        .contacts()
        .iter()
        .map(|&[a, b]| (members[a].min(members[b]), members[a].max(members[b])))
        .collect();
    assert_eq!(got, expected);
    assert_eq!(sub.contacts().len(), expected.len());
}

/// A window cut from a grid term ([`GridContacts::window`], the active set's growth) is the term
/// [`GridContacts::new`] builds over the window's own bodies: the same forces and potential
/// energy to the bit and the same time scales, for per-bond constants (mixed, disordered
/// crystals) and for a uniform crystal, with windows off-centre and clipped at the edges.
#[test]
fn grid_window_term_is_the_term_built_from_the_window_bodies() {
    type Law = TensionCutoff<Hertz>;
    type Make = fn(u64) -> (State, ForceModel, Vec<Body>);
    let cases: [(Make, u64); 3] = [
        (|seed| mixed_bodies(24, (true, true), true, seed), 31),
        (|seed| mixed_bodies(17, (false, true), true, seed), 32),
        (|seed| crystal_bodies(20, true, 2e-3, true, seed), 33),
    ];
    let windows = [
        [(3..15, 2..19), (3..14, 2..18)],
        [(0..40, 0..40), (5..40, 0..7)],
        [(7..8, 4..30), (6..8, 4..30)],
    ];
    for (make, seed) in cases {
        let (state, model, all_bodies) = make(seed);
        let parent = model.find::<GridContacts<Law>>().expect("a grid term");
        for w in &windows {
            let (term, members) = parent.window(w);
            let sub_state = state.subset(&members);
            assert_eq!(
                sub_state.pos(),
                &members.iter().map(|&i| state.pos()[i]).collect::<Vec<_>>()[..]
            );
            let (sub_structure, same_members) = parent.structure().window(w);
            assert_eq!(members, same_members);
            let bodies: Vec<Body> = members.iter().map(|&i| all_bodies[i]).collect();
            let rebuilt = GridContacts::new(*parent.law(), &bodies, sub_structure).unwrap();
            let (mut cut, mut built) = (ForceModel::new(), ForceModel::new());
            cut.push(Box::new(term));
            built.push(Box::new(rebuilt));
            let bits = |f: Vec<Vec2>| -> Vec<u64> {
                f.iter()
                    .flat_map(|v| [v.x.to_bits(), v.y.to_bits()])
                    .collect()
            };
            assert_eq!(
                bits(forces(&cut, &sub_state)),
                bits(forces(&built, &sub_state)),
                "{w:?}"
            );
            assert_eq!(
                cut.potential_energy(&sub_state).to_bits(),
                built.potential_energy(&sub_state).to_bits()
            );
            let masses: Vec<f64> = sub_state.inv_mass().iter().map(|m| 1.0 / m).collect();
            assert_eq!(
                format!("{:?}", cut.time_scales(&masses, 0.5).unwrap()),
                format!("{:?}", built.time_scales(&masses, 0.5).unwrap())
            );
        }
    }
}

/// A whole velocity Verlet run of a lattice above both parallel thresholds (forces and
/// updates): the same bits on 1, 2, 3, 4 and 8 threads (8 oversubscribes a small machine, which
/// only slows it down).
#[test]
fn verlet_run_is_the_same_bits_for_any_thread_count() {
    let (state, grid) = crystal(70, true, 2e-3, true, 3);
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let mut sim =
                    Simulation::new(state.clone(), grid.clone(), VelocityVerlet::new(), 2e-8)
                        .unwrap();
                sim.run(50, &mut ()).unwrap();
                sim.state().clone()
            })
    };
    let bits = |s: &State| -> Vec<u64> {
        s.pos()
            .iter()
            .chain(s.vel())
            .flat_map(|v| [v.x.to_bits(), v.y.to_bits()])
            .collect()
    };
    let one = bits(&run(1));
    for threads in [2, 3, 4, 8] {
        assert!(
            bits(&run(threads)) == one,
            "{threads} threads differ from one"
        );
    }
}

/// The model without its staged evaluation: velocity Verlet then runs its three passes (kick and
/// drift, forces, kick) instead of the grid's single sweep.
struct Unstaged<'m>(&'m ForceModel);

impl ForceEval for Unstaged<'_> {
    fn eval_forces(&self, t: f64, pos: &[Vec2], vel: &[Vec2], out: &mut [Vec2]) {
        self.0.eval_forces(t, pos, vel, out);
    }
}

fn state_bits(s: &State) -> Vec<u64> {
    s.pos()
        .iter()
        .chain(s.vel())
        .flat_map(|v| [v.x.to_bits(), v.y.to_bits()])
        .collect()
}

/// `steps` velocity Verlet steps on `threads` threads, staged through the grid's sweep or not.
fn verlet_steps(
    state: &State,
    model: &ForceModel,
    steps: usize,
    threads: usize,
    staged: bool,
) -> State {
    use dem_core::Integrator;
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| {
            let (mut s, mut vv) = (state.clone(), VelocityVerlet::new());
            for _ in 0..steps {
                if staged {
                    vv.step(model, &mut s, 2e-8);
                } else {
                    vv.step(&Unstaged(model), &mut s, 2e-8);
                }
            }
            s
        })
}

/// The grid's staged sweep (each column advanced just before it is read, completed just after
/// its last bond) gives the same bits as the three separate passes, on one band and on several.
#[test]
fn staged_verlet_steps_are_the_three_pass_steps_bit_for_bit() {
    for (n, seed) in [(40, 21), (70, 22)] {
        let (state, grid) = crystal(n, true, 2e-3, true, seed);
        assert!(state.len() >= dem_core::STAGED_MIN_PARTICLES);
        let reference = state_bits(&verlet_steps(&state, &grid, 30, 1, false));
        assert_ne!(reference, state_bits(&state));
        for threads in [1, 2, 3] {
            let got = state_bits(&verlet_steps(&state, &grid, 30, threads, true));
            assert!(got == reference, "{n} × {n}, {threads} threads");
        }
    }
}

/// Particles outside the grid's blocks (here a free one placed before the lattice) are advanced
/// by the staged step too, exactly as by the three passes.
#[test]
fn staged_verlet_steps_cover_particles_outside_the_grid() {
    let r = 0.00476;
    let lattice = CenteredSquare::new(50, 45, r);
    let steel = Material::new(8000.0, 193e9, 0.3).unwrap();
    let mut b = SystemBuilder::new();
    let free = Body::sphere(r, steel).unwrap();
    b.add_particle(free, Vec2::new(-1.0, -1.0), Vec2::zeros(), 0)
        .unwrap();
    let offset = b
        .add_lattice(&lattice, Vec2::zeros(), |_, site| {
            Body::sphere(site.radius, steel)
        })
        .unwrap();
    assert_eq!(offset, 1);
    b.add_lattice_contacts(TensionCutoff(Hertz), &lattice, offset)
        .unwrap();
    let (mut state, model) = b.build();
    assert!(state.len() >= dem_core::STAGED_MIN_PARTICLES);
    assert!(model.find::<GridContacts<TensionCutoff<Hertz>>>().is_some());
    let mut seed = 9;
    for v in state.kinematics_mut().2.iter_mut() {
        *v = Vec2::new(uniform(&mut seed) - 0.5, uniform(&mut seed) - 0.5) * 0.1;
    }
    let reference = verlet_steps(&state, &model, 20, 1, false);
    let staged = verlet_steps(&state, &model, 20, 1, true);
    assert_ne!(reference.pos()[0], state.pos()[0]);
    assert!(state_bits(&staged) == state_bits(&reference));
}
