//! The linearisation of `dem_core::linear`: each contact's 2×2 stiffness and a model's Hessian
//! against independent computations (central differences of the forces, which know nothing of
//! the geometric term's algebra) and against closed forms (a compressed pair's transverse
//! softening `−F/d`, a stretched bonded string's transverse stiffness `T/d`).
use dem_contacts::{Hertz, HertzSphereSphere, LinearSpring, TensionCutoff};
use dem_core::Mat2;
use dem_core::linear::DMatrix;
use dem_core::{
    Body, Contact, ForceEval, ForceModel, Geometric, Material, State, SystemBuilder, Vec2, Wall,
};
use dem_lattices::CenteredSquare;

fn steel() -> Material {
    Material::new(8000.0, 193e9, 0.3).unwrap()
}

fn forces(model: &ForceModel, pos: &[Vec2]) -> Vec<Vec2> {
    let mut f = vec![Vec2::zeros(); pos.len()];
    let vel = vec![Vec2::zeros(); pos.len()];
    model.eval_forces(0.0, pos, &vel, &mut f);
    f
}

/// `H` by central differences of the forces, `H_ij = −∂f_i/∂x_j`, with steps `h` (m).
fn fd_hessian(model: &ForceModel, state: &State, h: f64) -> DMatrix<f64> {
    let n = state.len();
    let mut m = DMatrix::zeros(2 * n, 2 * n);
    let mut pos = state.pos().to_vec();
    for j in 0..2 * n {
        let orig = pos[j / 2][j % 2];
        pos[j / 2][j % 2] = orig + h;
        let fp = forces(model, &pos);
        pos[j / 2][j % 2] = orig - h;
        let fm = forces(model, &pos);
        pos[j / 2][j % 2] = orig;
        for i in 0..2 * n {
            m[(i, j)] = -(fp[i / 2][i % 2] - fm[i / 2][i % 2]) / (2.0 * h);
        }
    }
    m
}

/// The largest entry of `a − b` relative to the largest entry of `b`.
fn rel_diff(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax()
}

/// A centered-square crystal with intruders, squeezed by 0.2 % about its centre and jittered so
/// that the contacts point every way, between four walls that touch the edges.
fn squeezed_crystal(grid: bool) -> (State, ForceModel) {
    let r = 0.005;
    let lattice = CenteredSquare::new(4, 3, r);
    let mut b = SystemBuilder::new();
    let delrin = Material::new(1400.0, 3.1e9, 0.35).unwrap();
    let offset = b
        .add_lattice(&lattice, Vec2::zeros(), |_, site| {
            if site.species == 0 {
                Body::sphere(site.radius, steel())
            } else {
                Body::cylinder(site.radius, 2.0 * r, delrin)
            }
        })
        .unwrap();
    let law = TensionCutoff(Hertz);
    if grid {
        b.add_lattice_contacts(law, &lattice, offset).unwrap();
    } else {
        b.add_contacts(law, &dem_core::Lattice::contacts(&lattice))
            .unwrap();
    }
    let n = b.len();
    let walls = vec![
        Wall::new(Vec2::new(-r * 1.002, 0.0), Vec2::new(1.0, 0.0)).unwrap(),
        Wall::new(Vec2::new(7.0 * r * 0.998 + r, 0.0), Vec2::new(-1.0, 0.0)).unwrap(),
    ];
    let spheres: Vec<usize> = (0..n).filter(|&i| b.bodies()[i].radius == r).collect();
    b.add_walls(TensionCutoff(Hertz), walls, steel(), &spheres)
        .unwrap();
    let (mut state, model) = b.build();
    let (_, pos, _, _) = state.kinematics_mut();
    let centre = Vec2::new(3.0 * r, 2.0 * r);
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    for p in pos.iter_mut() {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
        *p = centre + (*p - centre) * 0.998 + Vec2::new(u - 0.5, 0.5 - u * u) * 2e-5;
    }
    (state, model)
}

/// The Hessian (geometric term included) is the derivative of the forces: every contact family
/// of the crystal, open and closed contacts, walls. A wrong sign of the geometric term, or a
/// normal part without its 3/2, moves entries by far more than the tolerance.
#[test]
fn hessian_is_minus_the_force_derivative() {
    for grid in [false, true] {
        let (state, model) = squeezed_crystal(grid);
        let h = model.hessian(&state, Geometric::Included).unwrap();
        let fd = fd_hessian(&model, &state, 1e-10);
        let dense = h.to_dense();
        assert!((&dense - dense.transpose()).amax() == 0.0, "symmetric");
        let err = rel_diff(&dense, &fd);
        assert!(err < 1e-5, "grid {grid}: relative difference {err:e}");
        // The geometric term matters here: left out, the Hessian is not the derivative.
        let normal_only = model
            .hessian(&state, Geometric::Omitted)
            .unwrap()
            .to_dense();
        assert!(rel_diff(&normal_only, &fd) > 1e-3);
    }
}

/// The grid and the contact list give the same Hessian (to rounding) for the same crystal.
#[test]
fn grid_and_list_hessians_agree() {
    let (s1, m1) = squeezed_crystal(false);
    let (s2, m2) = squeezed_crystal(true);
    let h1 = m1.hessian(&s1, Geometric::Included).unwrap().to_dense();
    let h2 = m2.hessian(&s2, Geometric::Included).unwrap().to_dense();
    assert!(rel_diff(&h1, &h2) < 1e-13);
}

/// Two Hertz spheres pressed together along x with force F: the block is
/// `diag(K_n, −F/d)` with `K_n = (3/2) k δ^{1/2}`, the transverse entry negative (a compressed
/// pair is soft across its line, the instability of an unconfined column).
#[test]
fn compressed_pair_block_closed_form() {
    let r = 0.01;
    let a = Body::sphere(r, steel()).unwrap();
    let law = TensionCutoff(HertzSphereSphere);
    let p = law.pair_params(&a, &a).unwrap();
    let delta = 1e-5;
    let d = 2.0 * r - delta;
    let blk = law.pair_stiffness(&p, delta, d, Vec2::new(1.0, 0.0), Geometric::Included);
    let k = p.k;
    let kn = 1.5 * k * delta.sqrt();
    let f = k * delta.powf(1.5);
    assert!((blk[(0, 0)] - kn).abs() <= 1e-12 * kn);
    assert!((blk[(1, 1)] + f / d).abs() <= 1e-12 * f / d);
    assert!(blk[(1, 1)] < 0.0);
    assert_eq!(blk[(0, 1)], 0.0);
    // A rotated pair: the block rotates with it, R diag R^T.
    let th: f64 = 0.7;
    let n = Vec2::new(th.cos(), th.sin());
    let rot = law.pair_stiffness(&p, delta, d, n, Geometric::Included);
    let rm = Mat2::new(th.cos(), -th.sin(), th.sin(), th.cos());
    assert!((rot - rm * blk * rm.transpose()).amax() <= 1e-12 * kn);
    // Open contacts contribute nothing.
    let open = law.pair_stiffness(&p, -1e-6, 2.0 * r + 1e-6, n, Geometric::Included);
    assert_eq!(open, Mat2::zeros());
}

/// A bonded linear-spring string of beads stretched to tension T (negative overlap), fixed at
/// both ends by heavy end beads: the transverse stiffness per bond is `T/d`, so the string's
/// transverse modes are those of a beaded string, `ω_j = 2 √(T/(m d)) sin(jπ/(2(N+1)))`.
#[test]
fn stretched_string_transverse_modes() {
    let (n_free, r, k, stretch) = (7, 0.01, 1e6, 1e-4);
    let mut b = SystemBuilder::new();
    let d = 2.0 * r + stretch;
    let bead = Body::sphere(r, steel()).unwrap();
    let m = bead.mass;
    for i in 0..n_free + 2 {
        let body = if i == 0 || i == n_free + 1 {
            bead.with_mass(1e30).unwrap()
        } else {
            bead
        };
        b.add_particle(body, Vec2::new(i as f64 * d, 0.0), Vec2::zeros(), 0)
            .unwrap();
    }
    let pairs: Vec<[usize; 2]> = (0..n_free + 1).map(|i| [i, i + 1]).collect();
    b.add_contacts(LinearSpring::new(k).unwrap(), &pairs)
        .unwrap();
    let (state, model) = b.build();
    let dm = model
        .dynamical_matrix(&state, Geometric::Included)
        .unwrap()
        .to_dense();
    // The y degrees of freedom of the free beads.
    let idx: Vec<usize> = (1..=n_free).map(|i| 2 * i + 1).collect();
    let sub = DMatrix::from_fn(n_free, n_free, |i, j| dm[(idx[i], idx[j])]);
    let mut w2: Vec<f64> = sub.symmetric_eigenvalues().iter().copied().collect();
    w2.sort_by(f64::total_cmp);
    let tension = k * stretch;
    for (j, w2j) in w2.iter().enumerate() {
        let s = ((j + 1) as f64 * std::f64::consts::PI / (2.0 * (n_free + 1) as f64)).sin();
        let expect = 2.0 * (tension / (m * d)).sqrt() * s;
        assert!(
            (w2j.sqrt() - expect).abs() <= 1e-9 * expect,
            "mode {j}: {} vs {expect}",
            w2j.sqrt()
        );
    }
}

/// A term that couples particles but cannot linearise itself makes the Hessian fail, naming it;
/// a uniform field adds nothing.
#[test]
fn terms_without_a_hessian_are_refused() {
    let r = 0.01;
    let mut b = SystemBuilder::new();
    let s = Body::sphere(r, steel()).unwrap();
    for i in 0..3 {
        b.add_particle(s, Vec2::new(i as f64 * 2.0 * r, 0.0), Vec2::zeros(), 0)
            .unwrap();
    }
    let pairs = [[0, 1], [1, 2]];
    let sites: Vec<Vec2> = b.positions().to_vec();
    let list = dem_core::ContactList::new(TensionCutoff(Hertz), b.bodies(), &pairs).unwrap();
    let disp = dem_contacts::DisplacementContacts::new(&list, &sites).unwrap();
    b.add_term(Box::new(disp));
    b.add_term(Box::new(dem_core::UniformAcceleration {
        acceleration: Vec2::new(0.0, -9.81),
        mass: vec![s.mass; 3],
        ramp: dem_core::Ramp::NONE,
    }));
    let (state, model) = b.build();
    let err = model.hessian(&state, Geometric::Included).unwrap_err();
    assert!(err.to_string().contains("cannot linearise"), "{err}");
}

/// Eigenvalues of a symmetric matrix by cyclic Jacobi rotations (independent of nalgebra's
/// eigen-decomposition), ascending.
fn jacobi_eigenvalues(mut a: Vec<Vec<f64>>) -> Vec<f64> {
    let n = a.len();
    for _sweep in 0..100 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i][j] * a[i][j])
            .sum();
        let scale: f64 = (0..n).map(|i| a[i][i] * a[i][i]).sum();
        if off <= 1e-30 * scale {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                if a[p][q] == 0.0 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for row in a.iter_mut() {
                    let (akp, akq) = (row[p], row[q]);
                    row[p] = c * akp - s * akq;
                    row[q] = s * akp + c * akq;
                }
                let (rp, rq) = (a[p].clone(), a[q].clone());
                for k in 0..n {
                    a[p][k] = c * rp[k] - s * rq[k];
                    a[q][k] = s * rp[k] + c * rq[k];
                }
            }
        }
    }
    let mut w: Vec<f64> = (0..n).map(|i| a[i][i]).collect();
    w.sort_by(f64::total_cmp);
    w
}

/// A steel chain of 12 spheres between two steel walls pressing with F, placed at its
/// equilibrium (every contact carries F: sphere–sphere overlap (F/k_ss)^{2/3}, sphere–wall
/// (F/k_sw)^{2/3}): the library's modes (Hessian → dynamical matrix → dense eigen) against the
/// tridiagonal matrices of the axial (K_ss, K_sw at the ends) and transverse (−F/d per contact,
/// nothing from the walls) motions written here, diagonalised by Jacobi rotations.
#[test]
fn finite_chain_between_walls_modes() {
    use dem_contacts::{HertzSphereWall, k_sphere_flat, k_sphere_sphere};
    let (n, r, f) = (12usize, 9.525e-3, 10.0);
    let s = Body::sphere(r, steel()).unwrap();
    let e = steel().effective_modulus(&steel());
    let (kss, ksw) = (k_sphere_sphere(e, r, r), k_sphere_flat(e, r));
    let (dss, dsw) = ((f / kss).powf(2.0 / 3.0), (f / ksw).powf(2.0 / 3.0));
    let d = 2.0 * r - dss;
    let mut b = SystemBuilder::new();
    for i in 0..n {
        let x = r - dsw + i as f64 * d;
        b.add_particle(s, Vec2::new(x, 0.0), Vec2::zeros(), 0)
            .unwrap();
    }
    let right = 2.0 * (r - dsw) + (n - 1) as f64 * d;
    let pairs: Vec<[usize; 2]> = (1..n).map(|i| [i - 1, i]).collect();
    b.add_contacts(TensionCutoff(HertzSphereSphere), &pairs)
        .unwrap();
    let walls = vec![
        Wall::new(Vec2::zeros(), Vec2::new(1.0, 0.0)).unwrap(),
        Wall::new(Vec2::new(right, 0.0), Vec2::new(-1.0, 0.0)).unwrap(),
    ];
    b.add_walls(TensionCutoff(HertzSphereWall), walls, steel(), &[0, n - 1])
        .unwrap();
    let (state, model) = b.build();
    // The placement is an equilibrium (to rounding of the forces, F ≈ 10 N).
    let fs = forces(&model, state.pos());
    assert!(fs.iter().all(|v| v.norm() < 1e-9 * f), "{fs:?}");
    let dm = model.dynamical_matrix(&state, Geometric::Included).unwrap();
    let modes = dm.lowest_modes_dense(2 * n).unwrap();
    let (kn, kw) = (1.5 * kss * dss.sqrt(), 1.5 * ksw * dsw.sqrt());
    let m = s.mass;
    let tri = |diag: &dyn Fn(usize) -> f64, off: f64| -> Vec<Vec<f64>> {
        (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        if i == j {
                            diag(i) / m
                        } else if i.abs_diff(j) == 1 {
                            -off / m
                        } else {
                            0.0
                        }
                    })
                    .collect()
            })
            .collect()
    };
    let ends = |i: usize| usize::from(i == 0) + usize::from(i == n - 1);
    let axial = tri(&|i| 2.0 * kn - ends(i) as f64 * (kn - kw), kn);
    let g = -f / d;
    let transverse = tri(&|i| (2 - ends(i)) as f64 * g, g);
    let mut w2 = jacobi_eigenvalues(axial);
    w2.extend(jacobi_eigenvalues(transverse));
    w2.sort_by(f64::total_cmp);
    let top = w2.last().unwrap().sqrt();
    // Compared as ω² (a zero mode's ω is the square root of rounding).
    for (j, (w, e2)) in modes.omega.iter().zip(&w2).enumerate() {
        let lib = w.signum() * w * w;
        assert!(
            (lib - e2).abs() <= 1e-10 * top * top,
            "mode {j}: ω² {lib} vs {e2}"
        );
    }
    // The lowest axial mode is positive, and the transverse ones are not (nothing holds them).
    assert!(modes.omega.iter().filter(|w| **w > 1e-6 * top).count() == n);
    assert!(dm.lowest_modes_dense(2 * n + 1).is_err());
}
