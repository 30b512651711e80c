//! Static equilibrium under walls (`dem_core::statics`): a chain and a square packing against
//! their closed forms (every contact carries the wall's force per row, δ = (F/k)^{2/3}); a
//! centered-square crystal with intruders, whose edges make the uniform squeeze no equilibrium,
//! checked for force balance at every particle by an independent evaluation (the walls fixed
//! where the solver left them), the loads carried by the walls, and the same equilibrium from
//! two different starting guesses.
use dem_contacts::{
    Hertz, HertzSphereSphere, HertzSphereWall, TensionCutoff, k_sphere_flat, k_sphere_sphere,
};
use dem_core::statics::{self, Equilibrium};
use dem_core::{
    Body, ForceEval, ForceModel, Lattice, Material, PressedWalls, State, StaticOptions,
    SystemBuilder, Vec2, Wall, WallLoad, WallPair,
};
use dem_lattices::{CYLINDER, CenteredSquare};

const R: f64 = 9.525e-3;

fn steel() -> Material {
    Material::new(8000.0, 193e9, 0.3).unwrap()
}

fn ptfe() -> Material {
    Material::new(2200.0, 1.46e9, 0.46).unwrap()
}

fn forces(model: &ForceModel, pos: &[Vec2]) -> Vec<Vec2> {
    let mut f = vec![Vec2::zeros(); pos.len()];
    let vel = vec![Vec2::zeros(); pos.len()];
    model.eval_forces(0.0, pos, &vel, &mut f);
    f
}

fn options(f: f64) -> StaticOptions {
    StaticOptions {
        tolerance: 1e-9 * f,
        max_steps: 50,
    }
}

/// `n` steel spheres on the x axis between two walls pushing with `f`, first guessed with the
/// overlaps of a force `guess` (only x free: a straight chain is unstable across).
fn chain(n: usize, f: f64, guess: f64) -> (Equilibrium, f64, f64) {
    let s = Body::sphere(R, steel()).unwrap();
    let e = steel().effective_modulus(&steel());
    let (kss, ksw) = (k_sphere_sphere(e, R, R), k_sphere_flat(e, R));
    let (dss, dsw) = ((guess / kss).powf(2.0 / 3.0), (guess / ksw).powf(2.0 / 3.0));
    let mut b = SystemBuilder::new();
    for i in 0..n {
        let x = r_pos(i, dss);
        b.add_particle(s, Vec2::new(x, 0.0), Vec2::zeros(), 0)
            .unwrap();
    }
    let pairs: Vec<[usize; 2]> = (1..n).map(|i| [i - 1, i]).collect();
    b.add_contacts(TensionCutoff(HertzSphereSphere), &pairs)
        .unwrap();
    let bodies = b.bodies().to_vec();
    let (state, model) = b.build();
    let centre = Vec2::new(r_pos(n - 1, dss) / 2.0, 0.0);
    let walls = PressedWalls::new(
        TensionCutoff(HertzSphereWall),
        &bodies,
        vec![WallPair {
            centre,
            normal: Vec2::new(1.0, 0.0),
            half_width: centre.x + R - dsw,
            load: WallLoad::Force(f),
        }],
        &Body::wall(steel()).unwrap(),
        &[0, n - 1],
    )
    .unwrap();
    let free: Vec<bool> = (0..2 * n).map(|d| d % 2 == 0).collect();
    let eq = statics::solve(&model, &state, &free, &walls, options(f)).unwrap();
    (eq, kss, ksw)
}

fn r_pos(i: usize, dss: f64) -> f64 {
    i as f64 * (2.0 * R - dss)
}

#[test]
fn chain_between_pressing_walls_closed_form() {
    let (n, f) = (15, 10.0);
    for guess in [2.0, 40.0] {
        let (eq, kss, ksw) = chain(n, f, guess);
        assert!(eq.residual() <= 1e-9 * f, "{}", eq.residual());
        let x = eq.state.pos();
        let dss = (f / kss).powf(2.0 / 3.0);
        for i in 1..n {
            let overlap = 2.0 * R - (x[i].x - x[i - 1].x);
            assert!(
                (overlap - dss).abs() <= 1e-9 * dss,
                "guess {guess}: contact {i}: {overlap} against {dss}"
            );
        }
        let dsw = (f / ksw).powf(2.0 / 3.0);
        let [w0, w1] = eq.walls[0];
        let o0 = R - (x[0] - w0.point).dot(&w0.normal);
        let o1 = R - (x[n - 1] - w1.point).dot(&w1.normal);
        for o in [o0, o1] {
            assert!(
                (o - dsw).abs() <= 1e-9 * dsw,
                "wall overlap {o} against {dsw}"
            );
        }
        for w in eq.wall_forces[0] {
            assert!((w - f).abs() <= 1e-9 * f, "{w}");
        }
        assert!(eq.steps <= 20, "{} Newton steps", eq.steps);
    }
}

/// A centered-square crystal (with or without intruders) pressed on its four sides by walls
/// pushing `f` per row or column, started from a uniform squeeze with the sphere–sphere overlap of
/// a force `guess`, every particle moved by `jitter` (m) in a fixed pattern.
struct Pressed {
    lattice: CenteredSquare,
    model: ForceModel,
    state: State,
    walls: PressedWalls<TensionCutoff<HertzSphereWall>>,
    edge: Vec<usize>,
}

fn pressed(nx: usize, ny: usize, intruders: bool, f: f64, guess: f64, jitter: f64) -> Pressed {
    let lattice = CenteredSquare {
        intruders,
        ..CenteredSquare::new(nx, ny, R)
    };
    let e = steel().effective_modulus(&steel());
    let (kss, ksw) = (k_sphere_sphere(e, R, R), k_sphere_flat(e, R));
    let dss = (guess / kss).powf(2.0 / 3.0);
    let dsw = (guess / ksw).powf(2.0 / 3.0);
    let sites = lattice.sites();
    let lo = sites
        .iter()
        .fold(Vec2::repeat(f64::MAX), |m, s| m.inf(&s.position));
    let hi = sites
        .iter()
        .fold(Vec2::repeat(f64::MIN), |m, s| m.sup(&s.position));
    let centre = (lo + hi) / 2.0;
    let squeeze = (2.0 * R - dss) / (2.0 * R);
    let mut b = SystemBuilder::new();
    for (i, s) in sites.iter().enumerate() {
        let body = if s.species == CYLINDER {
            Body::cylinder(s.radius, 2.0 * R, ptfe()).unwrap()
        } else {
            Body::sphere(s.radius, steel()).unwrap()
        };
        let wobble = Vec2::new(((i * 7) % 5) as f64 - 2.0, ((i * 3) % 7) as f64 - 3.0) * jitter;
        let x = centre + (s.position - centre) * squeeze + wobble;
        b.add_particle(body, x, Vec2::zeros(), s.species).unwrap();
    }
    b.add_contacts(TensionCutoff(Hertz), &lattice.contacts())
        .unwrap();
    let bodies = b.bodies().to_vec();
    let (state, model) = b.build();
    let half = (hi - lo) / 2.0 * squeeze + Vec2::repeat(R - dsw);
    let pair = |normal: Vec2, h: f64, rows: usize| WallPair {
        centre,
        normal,
        half_width: h,
        load: WallLoad::Force(f * rows as f64),
    };
    let edge: Vec<usize> = (1..=nx)
        .flat_map(|x| (1..=ny).map(move |y| (x, y)))
        .filter(|&(x, y)| x == 1 || x == nx || y == 1 || y == ny)
        .map(|(x, y)| lattice.sphere_index(x, y).unwrap())
        .collect();
    let walls = PressedWalls::new(
        TensionCutoff(HertzSphereWall),
        &bodies,
        vec![
            pair(Vec2::new(1.0, 0.0), half.x, ny),
            pair(Vec2::new(0.0, 1.0), half.y, nx),
        ],
        &Body::wall(steel()).unwrap(),
        &edge,
    )
    .unwrap();
    Pressed {
        lattice,
        model,
        state,
        walls,
        edge,
    }
}

fn solve(p: &Pressed, f: f64) -> Equilibrium {
    let free = vec![true; 2 * p.state.len()];
    statics::solve(&p.model, &p.state, &free, &p.walls, options(f)).unwrap()
}

/// The net forces at the equilibrium, evaluated independently: the model plus a fixed
/// `WallList` at the walls the solver returned.
fn net_forces(p: &Pressed, eq: &Equilibrium) -> Vec<Vec2> {
    let mut f = forces(&p.model, eq.state.pos());
    let walls: Vec<Wall> = eq.walls.iter().flatten().copied().collect();
    let mut b = SystemBuilder::new();
    for (i, &x) in eq.state.pos().iter().enumerate() {
        let body = if eq.state.species()[i] == CYLINDER {
            Body::cylinder(eq.state.radius()[i], 2.0 * R, ptfe()).unwrap()
        } else {
            Body::sphere(eq.state.radius()[i], steel()).unwrap()
        };
        b.add_particle(body, x, Vec2::zeros(), 0).unwrap();
    }
    b.add_walls(TensionCutoff(HertzSphereWall), walls, steel(), &p.edge)
        .unwrap();
    let (s, m) = b.build();
    for (a, w) in f.iter_mut().zip(forces(&m, s.pos())) {
        *a += w;
    }
    f
}

#[test]
fn square_packing_under_walls_is_the_uniform_squeeze() {
    // Without intruders every contact of a row (or column) carries the wall's F: the closed form.
    let (nx, ny, f) = (6, 5, 10.0);
    let p = pressed(nx, ny, false, f, 3.0, 0.0);
    let eq = solve(&p, f);
    assert!(eq.residual() <= 1e-9 * f);
    let e = steel().effective_modulus(&steel());
    let dss = (f / k_sphere_sphere(e, R, R)).powf(2.0 / 3.0);
    let x = eq.state.pos();
    for [a, b] in p.lattice.contacts() {
        let overlap = 2.0 * R - (x[b] - x[a]).norm();
        assert!(
            (overlap - dss).abs() <= 1e-8 * dss,
            "{a}-{b}: {overlap} vs {dss}"
        );
    }
    for (k, rows) in [ny, nx].into_iter().enumerate() {
        for w in eq.wall_forces[k] {
            assert!((w - f * rows as f64).abs() <= 1e-9 * f, "{w}");
        }
    }
}

#[test]
fn centered_square_equilibrium_balanced_and_unique() {
    let (nx, ny, f) = (7, 6, 10.0);
    let a = pressed(nx, ny, true, f, 10.0, 0.0);
    let b = pressed(nx, ny, true, f, 30.0, 2e-6);
    let (ea, eb) = (solve(&a, f), solve(&b, f));
    for (p, eq) in [(&a, &ea), (&b, &eb)] {
        let net = net_forces(p, eq);
        let worst = net.iter().map(|v| v.norm()).fold(0.0, f64::max);
        assert!(worst <= 1e-9 * f, "largest net force {worst} N");
        for (k, rows) in [ny, nx].into_iter().enumerate() {
            for w in eq.wall_forces[k] {
                assert!((w - f * rows as f64).abs() <= 1e-9 * f, "{w}");
            }
        }
    }
    // The same equilibrium from both guesses: positions to a small fraction of the overlaps.
    let dss = 2.0 * R - (ea.state.pos()[1] - ea.state.pos()[0]).norm();
    for (xa, xb) in ea.state.pos().iter().zip(eb.state.pos()) {
        assert!((xa - xb).norm() <= 1e-9 * dss, "{xa} vs {xb}");
    }
    for (ha, hb) in ea.half_widths.iter().zip(&eb.half_widths) {
        assert!((ha - hb).abs() <= 1e-9 * dss);
    }
    // And it is not the uniform squeeze: the edges make the overlaps vary (by 0.13 % here), far
    // beyond what the residual allows (an overlap error of about 1e-9 of the overlap).
    let x = ea.state.pos();
    let overlaps: Vec<f64> = (a.lattice.contacts().iter())
        .filter(|[i, j]| a.state.species()[*i] != CYLINDER && a.state.species()[*j] != CYLINDER)
        .map(|&[i, j]| 2.0 * R - (x[j] - x[i]).norm())
        .collect();
    let (lo, hi) = overlaps
        .iter()
        .fold((f64::MAX, 0.0f64), |(l, h), &o| (l.min(o), h.max(o)));
    assert!(
        hi > (1.0 + 1e-4) * lo,
        "sphere–sphere overlaps {lo} .. {hi}"
    );
}

#[test]
fn bad_loads_and_lengths_refused() {
    let bodies = [Body::sphere(R, steel()).unwrap()];
    let wall = Body::wall(steel()).unwrap();
    for bad in [0.0, -1.0, f64::NAN] {
        let e = PressedWalls::new(
            TensionCutoff(HertzSphereWall),
            &bodies,
            vec![WallPair {
                centre: Vec2::zeros(),
                normal: Vec2::new(1.0, 0.0),
                half_width: R,
                load: WallLoad::Force(bad),
            }],
            &wall,
            &[0],
        );
        assert!(e.unwrap_err().to_string().contains("wall load"));
    }
    let p = pressed(3, 3, true, 1.0, 1.0, 0.0);
    let e = statics::solve(&p.model, &p.state, &[true; 3], &p.walls, options(1.0));
    assert!(e.unwrap_err().to_string().contains("free coordinates"));
}
