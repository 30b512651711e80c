//! Energy behaviour and convergence orders.
//!
//! * Velocity Verlet on a statically pre-compressed crystal in a box (a smooth Hamiltonian system:
//!   every contact stays closed, which the test checks): the energy error is bounded (no drift over
//!   a long run) and scales as dt².
//! * RK4 and Verlet on a two-body linear spring against the exact harmonic solution: orders 4 and 2.
//! * A head-on Hertz collision of two spheres (contact opens and closes): the orders measured
//!   against the exact post-collision motion; RK4 loses order because `δ^{3/2}` has an unbounded
//!   second derivative at contact onset. Run with `-- --nocapture` to see the measured numbers.
mod common;

use common::{R, fitted_order, order, steel};
use dem_contacts::{Hertz, HertzSphereWall, LinearSpring, TensionCutoff, k_sphere_sphere};
use dem_core::{
    Body, ContactList, EnergyTrace, ForceModel, Integrator, Lattice, Observer, Simulation, State,
    SystemBuilder, Vec2, Wall,
};
use dem_integrators::{RungeKutta4, VelocityVerlet, Yoshida4};
use dem_lattices::CenteredSquare;

/// Static pre-compression: positions scaled by `1 − S` (sphere–sphere overlap `2RS` ≈ 3.8 µm).
const S: f64 = 2e-4;

/// A 4 × 4 steel–steel crystal with intruders, uniformly pre-compressed and held by four walls,
/// with small deterministic velocities (5 mm/s at most). The uniform compression is not exactly
/// the static equilibrium (wall and cylinder contacts are stiffer or softer), so the crystal also
/// vibrates about it; the amplitudes stay below the static overlaps and no contact opens, which
/// [`Recorder`] checks.
fn compressed_box() -> (State, ForceModel) {
    let lat = CenteredSquare::new(4, 4, R);
    let mut b = SystemBuilder::new();
    for (i, site) in lat.sites().iter().enumerate() {
        let body = common::body_for(site, site.radius, steel(), steel());
        let v = Vec2::new((1.7 * i as f64).sin(), (2.3 * i as f64 + 0.4).cos()) * 5e-3;
        b.add_particle(body, site.position * (1.0 - S), v, site.species)
            .unwrap();
    }
    b.add_contacts(TensionCutoff(Hertz), &lat.contacts())
        .unwrap();
    let far = 3.0 * 2.0 * R * (1.0 - S);
    let inset = R - 2.0 * R * S;
    let walls = vec![
        Wall::new(Vec2::new(-inset, 0.0), Vec2::new(1.0, 0.0)).unwrap(),
        Wall::new(Vec2::new(far + inset, 0.0), Vec2::new(-1.0, 0.0)).unwrap(),
        Wall::new(Vec2::new(0.0, -inset), Vec2::new(0.0, 1.0)).unwrap(),
        Wall::new(Vec2::new(0.0, far + inset), Vec2::new(0.0, -1.0)).unwrap(),
    ];
    let spheres: Vec<usize> = (0..lat.n_spheres()).collect();
    b.add_walls(TensionCutoff(HertzSphereWall), walls, steel(), &spheres)
        .unwrap();
    b.build()
}

/// Energy trace plus the smallest contact overlap seen (to prove no contact opened).
struct Recorder {
    trace: EnergyTrace,
    min_overlap: f64,
}

impl Observer for Recorder {
    fn wants(&self, step: u64) -> bool {
        self.trace.wants(step)
    }
    fn observe(&mut self, step: u64, state: &State, forces: &[Vec2], model: &ForceModel) {
        self.trace.observe(step, state, forces, model);
        let list = model
            .find::<ContactList<TensionCutoff<Hertz>>>()
            .expect("the crystal's contact list");
        for c in 0..list.len() {
            self.min_overlap = self.min_overlap.min(list.overlap(c, state.pos()));
        }
    }
}

/// Runs the compressed box for `steps` of `dt`, recording every `every` steps: the absolute
/// energy errors `|E − E₀|` relative to the initial kinetic energy (the energy that moves; the
/// stored static energy is ~10³ times larger and would hide the error scale), and the minimum overlap.
fn box_run<I: Integrator>(integ: I, dt: f64, steps: u64, every: u64) -> (Vec<f64>, f64) {
    let (state, model) = compressed_box();
    let ke0 = state.kinetic_energy();
    let mut sim = Simulation::new(state, model, integ, dt).unwrap();
    let mut rec = Recorder {
        trace: EnergyTrace::new(every),
        min_overlap: f64::INFINITY,
    };
    sim.run(steps, &mut rec).unwrap();
    let t = &rec.trace;
    let e0 = t.kinetic[0] + t.potential[0];
    let errs = (0..t.times.len())
        .map(|i| (t.kinetic[i] + t.potential[i] - e0).abs() / ke0)
        .collect();
    (errs, rec.min_overlap)
}

/// A list of numbers in scientific notation, 3 decimals.
fn sci(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:.3e}")).collect();
    format!("[{}]", items.join(", "))
}

fn max_of(v: &[f64]) -> f64 {
    v.iter().copied().fold(0.0, f64::max)
}

#[test]
fn verlet_energy_error_is_bounded_without_drift() {
    // 200 000 steps of 1 µs: 0.2 s, several hundred periods of the slowest vibration.
    let (errs, min_overlap) = box_run(VelocityVerlet::new(), 1e-6, 200_000, 10);
    let q = errs.len() / 4;
    let (first, last) = (max_of(&errs[..q]), max_of(&errs[errs.len() - q..]));
    println!(
        "Verlet, compressed box, dt = 1 µs, 2e5 steps: max |ΔE|/KE₀ first quarter {first:.3e}, \
         last quarter {last:.3e} (ratio {:.3}); min overlap {min_overlap:.3e} m",
        last / first
    );
    assert!(
        min_overlap > 0.1 * 2.0 * R * S,
        "a contact nearly opened: {min_overlap:e}"
    );
    assert!(first > 0.0 && first < 1e-2);
    // No drift: the error envelope of the last quarter is that of the first.
    assert!(
        last < 1.5 * first && first < 1.5 * last,
        "{first:e} vs {last:e}"
    );

    // RK4, for contrast: not symplectic, its energy drifts linearly in time, so the worst error of
    // the last quarter (at t = T) is about 4 times that of the first (at t = T/4).
    let (errs, _) = box_run(RungeKutta4::new(), 1e-6, 200_000, 10);
    let (f4, l4) = (max_of(&errs[..q]), max_of(&errs[errs.len() - q..]));
    println!(
        "RK4, same run: first quarter {f4:.3e}, last quarter {l4:.3e} (ratio {:.3})",
        l4 / f4
    );
    assert!(
        (3.0..=5.0).contains(&(l4 / f4)),
        "RK4 drift ratio {}",
        l4 / f4
    );
}

#[test]
fn energy_error_orders_on_the_compressed_box() {
    // Max energy error over the same 10 ms for dt = 2, 1, 0.5, 0.25 µs.
    let t_end: f64 = 1e-2;
    let dts = [2e-6, 1e-6, 5e-7, 2.5e-7];
    let mut ev = Vec::new();
    let mut e4 = Vec::new();
    for dt in dts {
        let n = (t_end / dt).round() as u64;
        let every = n / 2000;
        ev.push(max_of(&box_run(VelocityVerlet::new(), dt, n, every).0));
        e4.push(max_of(&box_run(RungeKutta4::new(), dt, n, every).0));
    }
    let pv: Vec<f64> = (1..dts.len()).map(|i| order(ev[i - 1], ev[i])).collect();
    let p4: Vec<f64> = (1..dts.len()).map(|i| order(e4[i - 1], e4[i])).collect();
    println!("compressed box, max |ΔE|/KE₀ over 10 ms, dt = {dts:?}");
    let ev_s = sci(&ev);
    println!(
        "  Verlet {ev_s}: orders {pv:.3?}, fitted {:.3}",
        fitted_order(&dts, &ev)
    );
    let e4_s = sci(&e4);
    println!(
        "  RK4    {e4_s}: orders {p4:.3?}, fitted {:.3}",
        fitted_order(&dts, &e4)
    );
    for p in &pv {
        assert!((1.8..=2.2).contains(p), "Verlet energy order {p}");
    }
    // RK4 is not symplectic: its energy error is a drift, O(dt⁵) per unit time on an oscillator
    // (per step |R(iωdt)|² = 1 − (ωdt)⁶/72), one order above its O(dt⁴) state error.
    for p in &p4 {
        assert!(
            (4.5..=5.5).contains(p),
            "RK4 energy order on a smooth system {p}"
        );
    }
}

/// Two steel spheres joined by a linear spring `k`, sphere 0 moving at `v0` towards sphere 1.
/// Relative coordinate: overlap `δ(t) = (v0/ω) sin ωt`, `ω = √(k/m*)`, `m* = m/2`; the centre of
/// mass moves at `v0/2`. Returns the error of `(δ, δ̇/ω)` at `t_end`, relative to the amplitude.
fn spring_error<I: Integrator>(integ: I, dt: f64, t_end: f64) -> f64 {
    let k = 1e6;
    let v0 = 0.5;
    let s = Body::sphere(R, steel()).unwrap();
    let mut b = SystemBuilder::new();
    b.add_particle(s, Vec2::zeros(), Vec2::new(v0, 0.0), 0)
        .unwrap();
    b.add_particle(s, Vec2::new(2.0 * R, 0.0), Vec2::zeros(), 0)
        .unwrap();
    b.add_contacts(LinearSpring::new(k).unwrap(), &[[0, 1]])
        .unwrap();
    let (state, model) = b.build();
    let m = s.mass;
    let w = (k / (0.5 * m)).sqrt();
    let mut sim = Simulation::new(state, model, integ, dt).unwrap();
    sim.run((t_end / dt).round() as u64, &mut ()).unwrap();
    let st = sim.state();
    let t = st.time();
    let amp = v0 / w;
    let delta = 2.0 * R - (st.pos()[1] - st.pos()[0]).norm();
    let rate = st.vel()[0].x - st.vel()[1].x;
    let (d_ex, r_ex) = (amp * (w * t).sin(), v0 * (w * t).cos());
    ((delta - d_ex).powi(2) + ((rate - r_ex) / w).powi(2)).sqrt() / amp
}

#[test]
fn spring_orders_against_the_exact_solution() {
    // ω = √(k/m*) ≈ 8.3e3 /s; ω·dt from 0.2 down to 0.025; 12 periods.
    let w = (1e6 / (0.5 * Body::sphere(R, steel()).unwrap().mass)).sqrt();
    let t_end = 12.0 * 2.0 * std::f64::consts::PI / w;
    let dts: Vec<f64> = (0..4).map(|i| 0.2 / w / 2f64.powi(i)).collect();
    // Round t_end to a whole number of the coarsest step (so every dt lands on it exactly).
    let t_end = (t_end / dts[0]).round() * dts[0];
    let ev: Vec<f64> = dts
        .iter()
        .map(|&dt| spring_error(VelocityVerlet::new(), dt, t_end))
        .collect();
    let e4: Vec<f64> = dts
        .iter()
        .map(|&dt| spring_error(RungeKutta4::new(), dt, t_end))
        .collect();
    let ey: Vec<f64> = dts
        .iter()
        .map(|&dt| spring_error(Yoshida4::new(), dt, t_end))
        .collect();
    let pv: Vec<f64> = (1..4).map(|i| order(ev[i - 1], ev[i])).collect();
    let p4: Vec<f64> = (1..4).map(|i| order(e4[i - 1], e4[i])).collect();
    let py: Vec<f64> = (1..4).map(|i| order(ey[i - 1], ey[i])).collect();
    println!("linear spring, state error at 12 periods, ω·dt = 0.2 / 2^i:");
    let ev_s = sci(&ev);
    println!("  Verlet   {ev_s}: orders {pv:.3?}");
    let e4_s = sci(&e4);
    println!("  RK4      {e4_s}: orders {p4:.3?}");
    let ey_s = sci(&ey);
    println!("  Yoshida4 {ey_s}: orders {py:.3?}");
    // Theory ± 0.3 (the tolerance); each pair of steps is checked, not only a fit. The
    // theory is each integrator's declared `order()` (2, 4, 4), which callers read.
    let declared = [
        ("Verlet", &pv, VelocityVerlet::new().order()),
        ("RK4", &p4, RungeKutta4::new().order()),
        ("Yoshida4", &py, Yoshida4::new().order()),
    ];
    for (name, measured, theory) in declared {
        assert!([2, 4].contains(&theory), "{name} declares order {theory}");
        for p in measured {
            assert!(
                (p - f64::from(theory)).abs() <= 0.3,
                "{name} order {p}, declared {theory}"
            );
        }
    }
}

/// Head-on Hertz collision: sphere 0 at `v0` on sphere 1 at rest, a gap `gap` apart. Returns
/// `(velocity error / v0, position error / δ_max)` at `t_end`, after the collision, against the
/// exact motion: contact from `t_on = gap/v0` for `t_c`, then the spheres have exchanged
/// velocities and sphere 1 leaves from `x₁ = 2R + gap + v0 t_c / 2` (the centre of mass moves at
/// `v0/2` throughout).
fn collision_error<I: Integrator>(integ: I, dt: f64, gap: f64, t_end: f64) -> (f64, f64) {
    let v0 = 0.73;
    let s = Body::sphere(R, steel()).unwrap();
    let mut b = SystemBuilder::new();
    b.add_particle(s, Vec2::zeros(), Vec2::new(v0, 0.0), 0)
        .unwrap();
    b.add_particle(s, Vec2::new(2.0 * R + gap, 0.0), Vec2::zeros(), 0)
        .unwrap();
    b.add_contacts(TensionCutoff(Hertz), &[[0, 1]]).unwrap();
    let (state, model) = b.build();
    let k = k_sphere_sphere(steel().effective_modulus(&steel()), R, R);
    let m_star = 0.5 * s.mass;
    let d_max = (5.0 * m_star * v0 * v0 / (4.0 * k)).powf(0.4);
    let t_c = 2.0 * d_max / v0 * common::hertz_collision_integral(200_000);
    let mut sim = Simulation::new(state, model, integ, dt).unwrap();
    sim.run((t_end / dt).round() as u64, &mut ()).unwrap();
    let st = sim.state();
    let t = st.time();
    let t_on = gap / v0;
    let x1 = 2.0 * R + gap + 0.5 * v0 * t_c + v0 * (t - t_on - t_c);
    let dv = (st.vel()[1].x - v0).abs() + st.vel()[0].x.abs();
    (dv / v0, (st.pos()[1].x - x1).abs() / d_max)
}

/// Errors of a collision at step `dt`, as the largest over 8 phases of the contact onset within a
/// step (`gap = v0·dt·j/8`): where the non-smooth onset and release fall inside a step changes the
/// error's coefficient erratically, and only its envelope has a clean order.
fn collision_envelope(method: &str, dt: f64) -> (f64, f64) {
    let t_end = 1.2e-4;
    (0..8)
        .map(|j| {
            let gap = 0.73 * dt * j as f64 / 8.0;
            match method {
                "RK4" => collision_error(RungeKutta4::new(), dt, gap, t_end),
                "Yoshida4" => collision_error(Yoshida4::new(), dt, gap, t_end),
                _ => collision_error(VelocityVerlet::new(), dt, gap, t_end),
            }
        })
        .fold((0.0, 0.0), |(a, b), (v, p)| {
            (f64::max(a, v), f64::max(b, p))
        })
}

#[test]
fn hertz_collision_orders() {
    // t_c ≈ 63.6 µs; dt from 0.4 µs (160 steps per contact) down to 25 ns (2500 steps).
    let dts: Vec<f64> = (0..5).map(|i| 4e-7 / 2f64.powi(i)).collect();
    let mut fitted = Vec::new();
    for name in ["Verlet", "RK4", "Yoshida4"] {
        let errs: Vec<(f64, f64)> = dts.iter().map(|&dt| collision_envelope(name, dt)).collect();
        let ve: Vec<f64> = errs.iter().map(|e| e.0).collect();
        let pe: Vec<f64> = errs.iter().map(|e| e.1).collect();
        let pv: Vec<f64> = (1..dts.len()).map(|i| order(ve[i - 1], ve[i])).collect();
        let pp: Vec<f64> = (1..dts.len()).map(|i| order(pe[i - 1], pe[i])).collect();
        let (fv, fp) = (fitted_order(&dts, &ve), fitted_order(&dts, &pe));
        let (dts_s, ve_s, pe_s) = (sci(&dts), sci(&ve), sci(&pe));
        println!("Hertz collision, {name} (max over 8 onset phases): dt = {dts_s}");
        println!("  velocity error / v0   {ve_s}: orders {pv:.2?}, fitted {fv:.3}");
        println!("  position error / δmax {pe_s}: orders {pp:.2?}, fitted {fp:.3}");
        fitted.push((fv, fp));
    }
    let ((vv, vp), (rv, rp), (yv, yp)) = (fitted[0], fitted[1], fitted[2]);
    // Verlet: the trajectory (release time) error is second order, as on smooth problems; the
    // velocity error is smaller and of higher order (its O(dt²) part cancels over a symmetric,
    // time-reversible collision).
    assert!((1.8..=2.2).contains(&vp), "Verlet position order {vp}");
    assert!(vv >= 1.8, "Verlet velocity order {vv}");
    // RK4 loses its fourth order: a step straddling onset or release integrates a force ~ s^{3/2}_+
    // (unbounded second derivative), a local error O(dt^{5/2}) that dominates. Measured ≈ 2.8.
    for p in [rv, rp] {
        assert!(
            (2.3..=3.5).contains(&p),
            "RK4 order on the Hertz collision {p}"
        );
    }
    // The symplectic fourth-order composition loses order the same way (its substeps straddle
    // onset and release like RK4's stages do).
    for p in [yv, yp] {
        assert!(
            (2.3..=3.5).contains(&p),
            "Yoshida4 order on the Hertz collision {p}"
        );
    }
}
