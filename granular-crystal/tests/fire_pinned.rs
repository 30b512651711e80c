//! FIRE pinned (issue 30, item 5): `run::fire::relax` against an independent implementation of
//! the FIRE rules written here from the module's documentation (mixing `v ← (1 − α) v + α |v|
//! F/|F|` for `P > 0`, and for `P ≤ 0` the back-step `x ← x − v dt/2`, `v ← 0`, `dt ← f_dec dt`,
//! `α ← α_start`; then one velocity-Verlet step), on an anisotropic quadratic well whose minimum
//! is known (the origin); the steps to the tolerance pinned; a small Hertz chain in a box relaxed
//! to its equilibrium found by bisection; and a relaxation that cannot end ends with an error
//! within its step cap (fail fast, not hang).
// The reference is written index by index, as the rules are stated.
#![allow(clippy::needless_range_loop)]
use dem_contacts::{HertzSphereSphere, HertzSphereWall, TensionCutoff};
use dem_core::{Body, Contact, ForceEval, Material, State, SystemBuilder, Vec2, Wall};
use granular_crystal::AppError;
use granular_crystal::model::fire::FireSpec;
use granular_crystal::run::fire::{Rest, relax, step_cap};

/// `F_i = −(kx x, ky y)` on every particle: minimum at the origin, energy `½ (kx x² + ky y²)`.
struct Well {
    kx: f64,
    ky: f64,
}

impl ForceEval for Well {
    fn eval_forces(&self, _t: f64, pos: &[Vec2], _vel: &[Vec2], out: &mut [Vec2]) {
        for (f, p) in out.iter_mut().zip(pos) {
            *f = Vec2::new(-self.kx * p.x, -self.ky * p.y);
        }
    }
}

fn steel() -> Material {
    Material::new(8000.0, 200e9, 0.3).unwrap()
}

/// Two particles of masses 2 and 0.5 kg in the well, at rest off its minimum.
fn well_state() -> State {
    let mut b = SystemBuilder::new();
    for (m, p) in [(2.0, Vec2::new(1.0, 0.5)), (0.5, Vec2::new(-0.3, 0.8))] {
        let body = Body::sphere(0.01, steel()).unwrap().with_mass(m).unwrap();
        b.add_particle(body, p, Vec2::zeros(), 0).unwrap();
    }
    b.build().0
}

const WELL: Well = Well { kx: 4.0, ky: 1.0 };
/// Velocity Verlet's bound 2/ω for the stiffer particle (ω² = 4 / 0.5): 1/√2 s.
const BOUND: f64 = std::f64::consts::FRAC_1_SQRT_2;

fn rest(max_steps: u64, kinetic_tolerance: f64, force_tolerance: f64) -> Rest {
    Rest {
        energy_scale: 1.0,
        force_scale: 1.0,
        kinetic_tolerance,
        force_tolerance,
        max_time: 1e9,
        max_steps,
        check_every: 1,
    }
}

/// One step of the reference: returns whether it was a restart.
struct Reference {
    x: Vec<[f64; 2]>,
    v: Vec<[f64; 2]>,
    m: Vec<f64>,
    dt: f64,
    alpha: f64,
    downhill: u32,
}

fn force(x: &[[f64; 2]]) -> Vec<[f64; 2]> {
    x.iter()
        .map(|p| [-WELL.kx * p[0], -WELL.ky * p[1]])
        .collect()
}

impl Reference {
    fn new(s: &State, dt0: f64) -> Self {
        Reference {
            x: s.pos().iter().map(|p| [p.x, p.y]).collect(),
            v: vec![[0.0; 2]; s.len()],
            m: s.inv_mass().iter().map(|w| 1.0 / w).collect(),
            dt: dt0.min(BOUND),
            alpha: 0.1,
            downhill: 0,
        }
    }

    fn step(&mut self) -> bool {
        let fs = FireSpec::default();
        let f = force(&self.x);
        let p: f64 = (0..self.x.len())
            .map(|i| f[i][0] * self.v[i][0] + f[i][1] * self.v[i][1])
            .sum();
        let norm = |a: &[[f64; 2]]| {
            a.iter()
                .map(|q| q[0] * q[0] + q[1] * q[1])
                .sum::<f64>()
                .sqrt()
        };
        let restart = p <= 0.0;
        if !restart {
            let (vn, fnorm) = (norm(&self.v), norm(&f));
            for i in 0..self.x.len() {
                for d in 0..2 {
                    self.v[i][d] =
                        (1.0 - self.alpha) * self.v[i][d] + self.alpha * vn * f[i][d] / fnorm;
                }
            }
            self.downhill += 1;
            if self.downhill > fs.n_min {
                self.dt = (self.dt * fs.f_inc).min(BOUND);
                self.alpha *= fs.f_alpha;
            }
        } else {
            for i in 0..self.x.len() {
                for d in 0..2 {
                    self.x[i][d] -= 0.5 * self.dt * self.v[i][d];
                }
            }
            self.v = vec![[0.0; 2]; self.x.len()];
            self.downhill = 0;
            self.dt *= fs.f_dec;
            self.alpha = fs.alpha_start;
        }
        let f = force(&self.x);
        for i in 0..self.x.len() {
            for d in 0..2 {
                self.v[i][d] += 0.5 * self.dt * f[i][d] / self.m[i];
                self.x[i][d] += self.dt * self.v[i][d];
            }
        }
        let f = force(&self.x);
        for i in 0..self.x.len() {
            for d in 0..2 {
                self.v[i][d] += 0.5 * self.dt * f[i][d] / self.m[i];
            }
        }
        restart
    }
}

/// The first 80 steps, each against the reference to 1e-12: they include restarts from a moving
/// state (so the back-step and the velocity reset matter), steps past `n_min` downhill (so the
/// growth of the step and the decay of α matter) and steering with α > 0 (the mixing).
#[test]
fn first_steps_follow_the_fire_rules() {
    let dt0 = 0.05;
    let mut reference = Reference::new(&well_state(), dt0);
    let (mut moving_restarts, mut grown) = (0, 0);
    for k in 1..=80u64 {
        let moving = reference.v.iter().any(|v| v[0] != 0.0 || v[1] != 0.0);
        let dt_before = reference.dt;
        if reference.step() && moving {
            moving_restarts += 1;
        }
        if reference.dt > dt_before {
            grown += 1;
        }
        let mut s = well_state();
        let r = relax(
            &WELL,
            &mut s,
            &FireSpec::default(),
            &rest(k, 0.0, 0.0),
            dt0,
            |_| BOUND,
            0,
        );
        assert!(
            matches!(r, Err(AppError::NotSettled(ref m)) if m.contains(&format!("after {k} FIRE steps"))),
            "step {k}: {r:?}"
        );
        for i in 0..2 {
            let (x, v) = (s.pos()[i], s.vel()[i]);
            let (xr, vr) = (reference.x[i], reference.v[i]);
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + b.abs());
            assert!(
                close(x.x, xr[0]) && close(x.y, xr[1]) && close(v.x, vr[0]) && close(v.y, vr[1]),
                "step {k}, particle {i}: relax {x:?} {v:?}, the FIRE rules {xr:?} {vr:?}"
            );
        }
    }
    assert!(
        moving_restarts >= 2,
        "{moving_restarts} restarts from a moving state"
    );
    assert!(grown >= 5, "the step grew {grown} times");
}

/// The steps to the tolerance (kinetic energy < 1e-20 J, force < 1e-10 N) from the same start:
/// the reference's count (±2, a test at the threshold may fall on either side of a step), and
/// pinned within ±10 % of 247, the count when this test was written; the state is then at the
/// minimum.
#[test]
fn steps_to_tolerance_are_pinned() {
    let (ke, ft) = (1e-20, 1e-10);
    let mut reference = Reference::new(&well_state(), 0.05);
    let mut n_ref = 0u64;
    loop {
        reference.step();
        n_ref += 1;
        let f = force(&reference.x);
        let fmax = f.iter().map(|q| q[0].hypot(q[1])).fold(0.0, f64::max);
        let k: f64 = (0..2)
            .map(|i| 0.5 * reference.m[i] * (reference.v[i][0].powi(2) + reference.v[i][1].powi(2)))
            .sum();
        if k < ke && fmax < ft {
            break;
        }
        assert!(n_ref < 100_000, "the reference does not converge");
    }
    let mut s = well_state();
    let r = relax(
        &WELL,
        &mut s,
        &FireSpec::default(),
        &rest(1_000_000, ke, ft),
        0.05,
        |_| BOUND,
        0,
    )
    .unwrap();
    println!("FIRE: {} steps, the reference {n_ref}", r.steps);
    assert!(r.steps.abs_diff(n_ref) <= 2, "{} against {n_ref}", r.steps);
    assert!(
        (222..=272).contains(&r.steps),
        "{} steps, pinned at 247 ± 10 %",
        r.steps
    );
    for p in s.pos() {
        assert!(p.norm() < 1e-10, "{p:?} is not the minimum");
    }
}

/// A constant push: the power stays positive, the step grows to its largest, nothing is ever at
/// rest.
struct Push;

impl ForceEval for Push {
    fn eval_forces(&self, _t: f64, _pos: &[Vec2], _vel: &[Vec2], out: &mut [Vec2]) {
        out.fill(Vec2::new(1e-3, 0.0));
    }
}

/// Without a way to end (a push, tolerances of zero), the relaxation ends at its step cap with an error
/// that names it, after exactly the cap (a multiple of the check interval); and `step_cap` is the
/// steps to `max_time` at the starting step.
#[test]
fn a_relaxation_that_cannot_end_fails_at_its_step_cap() {
    let mut s = well_state();
    let r = relax(
        &Push,
        &mut s,
        &FireSpec::default(),
        &rest(5000, 0.0, 0.0),
        0.05,
        |_| BOUND,
        7,
    );
    match r {
        Err(AppError::NotSettled(m)) => {
            assert!(
                m.contains("realization 7") && m.contains("after 5000 FIRE steps"),
                "{m}"
            );
            assert!(m.contains("step cap 5000"), "{m}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(step_cap(0.01, 1e-6, 0.5), 490_000);
    assert_eq!(step_cap(0.5, 1e-6, 0.5), 1);
    assert_eq!(step_cap(0.0, 0.0, 0.5), 1);
}

/// A force against the motion (`+1 N` along x at rest, `−1 N` once moving along +x): each
/// velocity-Verlet step ends at rest again, so the power is never positive and every step
/// restarts and halves the step. The relaxation must end with an error (the collapsed step)
/// within a few dozen steps, whatever its step cap, instead of crawling on for ever.
struct Opposing;

impl ForceEval for Opposing {
    fn eval_forces(&self, _t: f64, _pos: &[Vec2], vel: &[Vec2], out: &mut [Vec2]) {
        for (f, v) in out.iter_mut().zip(vel) {
            *f = Vec2::new(if v.x > 0.0 { -1.0 } else { 1.0 }, 0.0);
        }
    }
}

#[test]
fn a_collapsing_step_fails_fast() {
    let mut s = well_state();
    let r = relax(
        &Opposing,
        &mut s,
        &FireSpec::default(),
        &rest(u64::MAX, 0.0, 0.0),
        0.05,
        |_| BOUND,
        3,
    );
    match r {
        Err(AppError::NotSettled(m)) => {
            assert!(
                m.contains("realization 3") && m.contains("collapsed"),
                "{m}"
            );
            let steps: u64 = m
                .split("after ")
                .nth(1)
                .unwrap()
                .split(' ')
                .next()
                .unwrap()
                .parse()
                .unwrap();
            // 0.05 · 2^-k < 1e-12 · 0.7071: k = 36.
            assert!(steps <= 40, "{steps} steps: {m}");
        }
        other => panic!("{other:?}"),
    }
}

/// Two equal steel spheres (R = 5 mm) in a box of width 4R − Δ (Δ = 2 µm): by symmetry the two
/// wall overlaps are equal, and the one force through the chain gives `k_w δ_w^{3/2} = k_s
/// δ_s^{3/2}` with `2 δ_w + δ_s = Δ`, solved here by bisection. FIRE, from the spheres displaced
/// off it, ends within 1e-4 of each overlap.
#[test]
fn a_hertz_chain_in_a_box_relaxes_to_its_equilibrium() {
    let r = 0.005;
    let delta = 2e-6;
    let width = 4.0 * r - delta;
    let sphere = Body::sphere(r, steel()).unwrap();
    let wall = Body::wall(steel()).unwrap();
    let ks = HertzSphereSphere.pair_params(&sphere, &sphere).unwrap().k;
    let kw = HertzSphereWall.pair_params(&sphere, &wall).unwrap().k;
    // k_w δ_w^{3/2} = k_s (Δ − 2 δ_w)^{3/2}: increasing minus decreasing in δ_w.
    let (mut lo, mut hi) = (0.0, delta / 2.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if kw * mid.powf(1.5) > ks * (delta - 2.0 * mid).powf(1.5) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let dw = 0.5 * (lo + hi);
    let ds = delta - 2.0 * dw;

    let mut b = SystemBuilder::new();
    let a0 = b
        .add_particle(sphere, Vec2::new(r - 0.3 * dw, 0.0), Vec2::zeros(), 0)
        .unwrap();
    let a1 = b
        .add_particle(
            sphere,
            Vec2::new(width - r + 0.2 * dw, 0.0),
            Vec2::zeros(),
            0,
        )
        .unwrap();
    b.add_contacts(TensionCutoff(HertzSphereSphere), &[[a0, a1]])
        .unwrap();
    let walls = vec![
        Wall::new(Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0)).unwrap(),
        Wall::new(Vec2::new(width, 0.0), Vec2::new(-1.0, 0.0)).unwrap(),
    ];
    b.add_walls(TensionCutoff(HertzSphereWall), walls, steel(), &[a0, a1])
        .unwrap();
    let (mut state, model) = b.build();
    let force = ks * ds.powf(1.5);
    let m = 1.0 / state.inv_mass()[0];
    // ω² of the stiffer, wall contact at the equilibrium overlap: k_eff = 1.5 k δ^{1/2}.
    let bound = 2.0 / (1.5 * kw * (2.0 * dw).sqrt() / m).sqrt();
    let rest = Rest {
        energy_scale: force * dw,
        force_scale: force,
        kinetic_tolerance: 1e-16,
        force_tolerance: 1e-8,
        max_time: 1.0,
        max_steps: 1_000_000,
        check_every: 10,
    };
    let out = relax(
        &model,
        &mut state,
        &FireSpec::default(),
        &rest,
        0.1 * bound,
        |_| bound,
        0,
    )
    .unwrap();
    let p = state.pos();
    let got_w = [r - p[0].x, p[1].x - (width - r)];
    let got_s = 2.0 * r - (p[1].x - p[0].x);
    println!("{out:?}: wall overlaps {got_w:?} against {dw}, sphere {got_s} against {ds}");
    for g in got_w {
        assert!((g / dw - 1.0).abs() < 1e-4, "wall overlap {g} against {dw}");
    }
    assert!(
        (got_s / ds - 1.0).abs() < 1e-4,
        "sphere overlap {got_s} against {ds}"
    );
}
