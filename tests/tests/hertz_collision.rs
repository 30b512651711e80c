//! Analytic check: a head-on Hertz collision of two equal steel spheres (R = 9.525 mm), sphere 0
//! moving at v = 0.73 m/s onto sphere 1 at rest (v is the relative approach speed), reproduces
//! `δ_max = (5 m* v² / (4k))^{2/5}` (`m* = m/2`), the contact time `t_c = 2 (δ_max/v) ∫₀¹ dx/√(1 − x^{5/2})`
//! (≈ 2.9433 δ_max/v) and restitution 1, with both integrators at dt = 10 ns (≈ 6 400 steps per
//! contact). The contact time is measured between the interpolated zero crossings of the overlap.
mod common;

use common::{R, hertz_collision_integral, steel};
use dem_contacts::{HertzSphereSphere, TensionCutoff, k_sphere_sphere};
use dem_core::{Body, ForceModel, Integrator, Observer, Simulation, State, SystemBuilder, Vec2};
use dem_integrators::{RungeKutta4, VelocityVerlet};

const V: f64 = 0.73;
const DT: f64 = 1e-8;

/// Records the overlap of the pair at every step.
#[derive(Default)]
struct OverlapProbe {
    t: Vec<f64>,
    delta: Vec<f64>,
}

impl Observer for OverlapProbe {
    fn wants(&self, _step: u64) -> bool {
        true
    }
    fn observe(&mut self, _step: u64, s: &State, _f: &[Vec2], _m: &ForceModel) {
        self.t.push(s.time());
        self.delta.push(2.0 * R - (s.pos()[1] - s.pos()[0]).norm());
    }
}

struct Measured {
    delta_max: f64,
    contact_time: f64,
    restitution: f64,
}

fn collide<I: Integrator>(integ: I) -> Measured {
    let s = Body::sphere(R, steel()).unwrap();
    let mut b = SystemBuilder::new();
    // Start a little apart (10.37 steps of travel), so that the onset falls inside a step and is
    // interpolated like the release.
    let gap = V * 10.37 * DT;
    b.add_particle(s, Vec2::zeros(), Vec2::new(V, 0.0), 0)
        .unwrap();
    b.add_particle(s, Vec2::new(2.0 * R + gap, 0.0), Vec2::zeros(), 0)
        .unwrap();
    b.add_contacts(TensionCutoff(HertzSphereSphere), &[[0, 1]])
        .unwrap();
    let (state, model) = b.build();
    let mut sim = Simulation::new(state, model, integ, DT).unwrap();
    let mut probe = OverlapProbe::default();
    sim.run_until(1e-4, &mut probe).unwrap();
    let (t, d) = (&probe.t, &probe.delta);

    // Zero crossings by linear interpolation (δ is linear in t to O((t − t₀)^{7/2}) there).
    let first = d.iter().position(|&x| x > 0.0).expect("contact");
    let last = d.iter().rposition(|&x| x > 0.0).expect("contact");
    assert!(
        first > 0 && last + 1 < d.len(),
        "the run covers the whole contact"
    );
    let cross = |i: usize, j: usize| t[i] + (t[j] - t[i]) * (0.0 - d[i]) / (d[j] - d[i]);
    let t_on = cross(first - 1, first);
    let t_off = cross(last, last + 1);

    // Maximum: the largest sample refined by the parabola through it and its neighbours.
    let (im, _) = d
        .iter()
        .enumerate()
        .fold((0, f64::MIN), |a, (i, &x)| if x > a.1 { (i, x) } else { a });
    let (a, b0, c) = (d[im - 1], d[im], d[im + 1]);
    let delta_max = b0 + (a - c).powi(2) / (8.0 * (2.0 * b0 - a - c));

    let v_after = sim.state().vel();
    Measured {
        delta_max,
        contact_time: t_off - t_on,
        restitution: (v_after[1].x - v_after[0].x) / V,
    }
}

#[test]
fn collision_integral_is_converged() {
    let i1 = hertz_collision_integral(200_000);
    let i2 = hertz_collision_integral(400_000);
    println!("∫₀¹ dx/√(1 − x^(5/2)) = {i1:.14} (2I = {:.12})", 2.0 * i1);
    assert!((i1 - i2).abs() < 1e-12, "{i1} vs {i2}");
    // The closed form (2/5)·B(2/5, 1/2) = 1.4716375921623… (from Γ(2/5), Γ(1/2), Γ(9/10)).
    assert!((i1 - 1.471_637_592_162_35).abs() < 1e-11);
    // The library's contact-time factor (physics.md's 2.9433) is 2I rounded to 5 digits.
    assert_eq!(
        dem_contacts::HERTZ_CONTACT_TIME,
        (2.0 * i1 * 1e4).round() / 1e4,
        "HERTZ_CONTACT_TIME is not 2I = {} rounded to 5 digits",
        2.0 * i1
    );
}

fn check<I: Integrator>(integ: I) {
    let name = integ.name();
    let s = Body::sphere(R, steel()).unwrap();
    let k = k_sphere_sphere(steel().effective_modulus(&steel()), R, R);
    let m_star = 0.5 * s.mass;
    let delta_max = (5.0 * m_star * V * V / (4.0 * k)).powf(0.4);
    let t_exact = 2.0 * delta_max / V * hertz_collision_integral(200_000);
    let t_rounded = 2.9433 * delta_max / V;
    let m = collide(integ);
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    println!(
        "{name}, dt = {DT:e} s: δ_max = {:.8e} m (theory {delta_max:.8e}, rel {:.2e}); \
         t_c = {:.8e} s (exact {t_exact:.8e}, rel {:.2e}; vs 2.9433 δ_max/v rel {:.2e}); \
         restitution {:.10} (|e − 1| = {:.2e})",
        m.delta_max,
        rel(m.delta_max, delta_max),
        m.contact_time,
        rel(m.contact_time, t_exact),
        rel(m.contact_time, t_rounded),
        m.restitution,
        (m.restitution - 1.0).abs()
    );
    // The brief's tolerance, 1e-4 relative, at dt = 10 ns.
    assert!(rel(m.delta_max, delta_max) < 1e-4, "{name} δ_max");
    assert!(
        rel(m.contact_time, t_rounded) < 1e-4,
        "{name} t_c vs 2.9433"
    );
    assert!((m.restitution - 1.0).abs() < 1e-4, "{name} restitution");
    // Tighter, against the exact integral: the errors left are O(dt²) ≈ (dt/t_c)² ~ 1e-8.
    assert!(rel(m.contact_time, t_exact) < 1e-6, "{name} t_c vs exact");
    assert!(rel(m.delta_max, delta_max) < 1e-6, "{name} δ_max tight");
    assert!(
        (m.restitution - 1.0).abs() < 1e-6,
        "{name} restitution tight"
    );
    // And physics.md's rounded numbers: δ_max ≈ 15.8 µm, t_c ≈ 63.6 µs.
    assert!((m.delta_max - 15.8e-6).abs() <= 0.05e-6);
    assert!((m.contact_time - 63.6e-6).abs() <= 0.05e-6);
}

#[test]
fn verlet_reproduces_hertz_collision() {
    check(VelocityVerlet::new());
}

#[test]
fn rk4_reproduces_hertz_collision() {
    check(RungeKutta4::new());
}
