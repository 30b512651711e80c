//! Helpers shared by the integration tests: the paper's materials and geometry, system assembly,
//! and small numerical tools. Each test file uses a different subset of them.
#![allow(dead_code)]

use dem_contacts::{Hertz, TensionCutoff};
use dem_core::{Body, ForceModel, Lattice, Material, Site, State, SystemBuilder, Vec2};
use dem_lattices::{CYLINDER, CenteredSquare};

/// Nominal sphere radius of the paper, m.
pub const R: f64 = 9.525e-3;

/// Stainless steel 316 (Table I).
pub fn steel() -> Material {
    Material::new(8000.0, 193e9, 0.30).unwrap()
}
/// Delrin (Table I).
pub fn delrin() -> Material {
    Material::new(1400.0, 3.1e9, 0.35).unwrap()
}
/// PTFE (Table I).
pub fn ptfe() -> Material {
    Material::new(2200.0, 0.5e9, 0.46).unwrap()
}

/// The three materials, for random choice.
pub fn materials() -> [Material; 3] {
    [steel(), delrin(), ptfe()]
}

/// Intruder radius `(√2 − 1) R`.
pub fn intruder_radius(r: f64) -> f64 {
    (std::f64::consts::SQRT_2 - 1.0) * r
}

/// The body of a lattice site: spheres for species 0, cylinders of height `2R` for [`CYLINDER`].
pub fn body_for(site: &Site, radius: f64, sphere: Material, cylinder: Material) -> Body {
    if site.species == CYLINDER {
        Body::cylinder(radius, 2.0 * R, cylinder).unwrap()
    } else {
        Body::sphere(radius, sphere).unwrap()
    }
}

/// Assembles any lattice with one `TensionCutoff(Hertz)` list over its contacts; `radius_of(s, site)`
/// gives each site's radius and `vel_of(s)` its velocity.
pub fn hertz_system<L: Lattice>(
    lattice: &L,
    sphere: Material,
    cylinder: Material,
    mut radius_of: impl FnMut(usize, &Site) -> f64,
    mut vel_of: impl FnMut(usize) -> Vec2,
) -> (State, ForceModel) {
    let mut b = SystemBuilder::new();
    b.add_lattice(lattice, Vec2::zeros(), |s, site| {
        Ok(body_for(site, radius_of(s, site), sphere, cylinder))
    })
    .unwrap();
    for s in 0..b.len() {
        b.set_velocity(s, vel_of(s)).unwrap();
    }
    b.add_contacts(TensionCutoff(Hertz), &lattice.contacts())
        .unwrap();
    b.build()
}

/// The ideal centered-square crystal (steel spheres, `cyl` cylinders) at rest.
pub fn crystal(nx: usize, ny: usize, cyl: Material) -> (CenteredSquare, State, ForceModel) {
    let lat = CenteredSquare::new(nx, ny, R);
    let (s, m) = hertz_system(&lat, steel(), cyl, |_, site| site.radius, |_| Vec2::zeros());
    (lat, s, m)
}

/// `Σ m |v|`: the scale against which momentum errors are relative (the total momentum itself may
/// be close to zero).
pub fn momentum_scale(state: &State) -> f64 {
    state
        .vel()
        .iter()
        .zip(state.inv_mass())
        .map(|(v, im)| v.norm() / im)
        .sum()
}

/// Observed convergence order from errors at steps `dt` and `dt/2`.
pub fn order(err_coarse: f64, err_fine: f64) -> f64 {
    (err_coarse / err_fine).log2()
}

/// Complete elliptic integrals `K(m)`, `E(m)` of **parameter** `m = e²` by the arithmetic–geometric
/// mean (Abramowitz & Stegun 17.6), independent of the `ellip` crate the library uses:
/// `K = π / (2 a_∞)`, `E = K (1 − Σ_{n≥0} 2^{n−1} c_n²)`.
pub fn agm_k_e(m: f64) -> (f64, f64) {
    let (mut a, mut b) = (1.0_f64, (1.0 - m).sqrt());
    let mut c = m.sqrt();
    let mut sum = 0.5 * m;
    let mut pow = 0.5;
    for _ in 0..64 {
        let a_next = 0.5 * (a + b);
        // c_{n+1} = c_n² / (4 a_{n+1}) is exact algebra, and unlike (a − b)/2 it does not stall at
        // the rounding floor (a stalled c times 2^n would corrupt E).
        c = c * c / (4.0 * a_next);
        b = (a * b).sqrt();
        a = a_next;
        pow *= 2.0;
        let term = pow * c * c;
        sum += term;
        if term <= 1e-18 * sum {
            break;
        }
    }
    let k = std::f64::consts::PI / (2.0 * a);
    (k, k * (1.0 - sum))
}

/// Proptest settings: `cases` cases, failures persisted to `tests/proptest-regressions/<file>`
/// (ignored by git: commit a case only when it found a real bug)
/// (integration tests have no `lib.rs` next to them, so proptest's default location cannot be
/// found; cargo runs tests from the package directory `tests/`).
pub fn proptest_config(cases: u32, file: &'static str) -> proptest::test_runner::Config {
    proptest::test_runner::Config {
        cases,
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct(file),
        )),
        ..proptest::test_runner::Config::default()
    }
}

/// `I = ∫₀¹ dx / √(1 − x^{5/2})`, the integral of the Hertz collision time
/// `t_c = 2 (δ_max / v) I`, by composite Simpson after the substitution `x = 1 − s²`
/// (which removes the inverse-square-root singularity at `x = 1`; the integrand
/// `2s / √(1 − (1 − s²)^{5/2})` is then bounded, tending to `2/√(5/2)` at `s = 0`).
pub fn hertz_collision_integral(intervals: usize) -> f64 {
    let n = intervals + intervals % 2;
    let f = |s: f64| {
        if s == 0.0 {
            2.0 / 2.5f64.sqrt()
        } else {
            // 1 − (1 − s²)^{5/2} without cancellation at small s.
            2.0 * s / (-(2.5 * (-s * s).ln_1p()).exp_m1()).sqrt()
        }
    };
    let h = 1.0 / n as f64;
    let mut sum = f(0.0) + f(1.0);
    for i in 1..n {
        let w = if i % 2 == 1 { 4.0 } else { 2.0 };
        sum += w * f(i as f64 * h);
    }
    sum * h / 3.0
}

/// Least-squares slope of `log(err)` against `log(dt)`: the observed order over several steps.
pub fn fitted_order(dts: &[f64], errs: &[f64]) -> f64 {
    let xs: Vec<f64> = dts.iter().map(|d| d.ln()).collect();
    let ys: Vec<f64> = errs.iter().map(|e| e.ln()).collect();
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}
