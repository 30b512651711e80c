//! Time integration agrees with the linear analysis: a small-amplitude, long-wavelength pulse in
//! a precompressed steel chain (pressed between two walls, started at its exact equilibrium)
//! travels at the long-wave speed of the chain's band structure (`dem_core::bloch`), within 1 %
//! (measured: see the assertion's message).
use dem_contacts::{Hertz, HertzSphereSphere, HertzSphereWall, TensionCutoff};
use dem_contacts::{k_sphere_flat, k_sphere_sphere};
use dem_core::{
    Body, Geometric, Lattice, Material, PeriodicModel, Simulation, SystemBuilder, Vec2, Wall,
};
use dem_integrators::VelocityVerlet;
use dem_lattices::Chain;

#[test]
fn small_pulse_travels_at_the_long_wave_speed() {
    let (n, r, f) = (600usize, 9.525e-3, 10.0);
    let steel = Material::new(8000.0, 193e9, 0.3).unwrap();
    let s = Body::sphere(r, steel).unwrap();
    let e = steel.effective_modulus(&steel);
    let (kss, ksw) = (k_sphere_sphere(e, r, r), k_sphere_flat(e, r));
    let (dss, dsw) = ((f / kss).powf(2.0 / 3.0), (f / ksw).powf(2.0 / 3.0));
    let a = 2.0 * r - dss;

    // The long-wave speed from the band structure of the periodic chain under the same F.
    let cell = Chain { n: 1, radius: r }
        .unit_cell()
        .unwrap()
        .scaled(a / (2.0 * r));
    let pm = PeriodicModel::new(cell, &[s], &TensionCutoff(Hertz), Geometric::Included).unwrap();
    let q = 1e-4 * std::f64::consts::PI / a;
    let c = pm.frequencies(Vec2::new(q, 0.0)).unwrap()[0] / q;

    // The finite chain at its equilibrium, a Gaussian velocity pulse of width 20 spheres
    // centred on sphere 100, amplitude 1e-5 m/s (strain ~ 1e-4 of the static overlap).
    let (i0, w, v0) = (100.0, 20.0, 1e-5);
    let mut b = SystemBuilder::new();
    for i in 0..n {
        let x = r - dsw + i as f64 * a;
        let v = v0 * (-((i as f64 - i0) / w).powi(2)).exp();
        b.add_particle(s, Vec2::new(x, 0.0), Vec2::new(v, 0.0), 0)
            .unwrap();
    }
    let right = 2.0 * (r - dsw) + (n - 1) as f64 * a;
    let pairs: Vec<[usize; 2]> = (1..n).map(|i| [i - 1, i]).collect();
    b.add_contacts(TensionCutoff(HertzSphereSphere), &pairs)
        .unwrap();
    let walls = vec![
        Wall::new(Vec2::zeros(), Vec2::new(1.0, 0.0)).unwrap(),
        Wall::new(Vec2::new(right, 0.0), Vec2::new(-1.0, 0.0)).unwrap(),
    ];
    b.add_walls(TensionCutoff(HertzSphereWall), walls, steel, &[0, n - 1])
        .unwrap();
    let (state, model) = b.build();
    let kk = 1.5 * kss * dss.sqrt();
    let omega_max = 2.0 * (kk / s.mass).sqrt();
    let dt = 0.02 * 2.0 / omega_max;
    let mut sim = Simulation::new(state, model, VelocityVerlet::default(), dt).unwrap();

    // Peak times of the right-going pulse at two spheres, before the wall's echo can arrive
    // (it has 2·i0 spheres further to go).
    let probes = [200usize, 450];
    let t_end = (probes[1] as f64 - i0 + 3.0 * w) * a / c;
    let mut series: Vec<Vec<(f64, f64)>> = vec![Vec::new(); 2];
    while sim.state().time() < t_end {
        sim.step().unwrap();
        for (k, &p) in probes.iter().enumerate() {
            series[k].push((sim.state().time(), sim.state().vel()[p].x));
        }
    }
    let peak_time = |s: &[(f64, f64)]| -> f64 {
        let k = (1..s.len() - 1)
            .max_by(|&i, &j| s[i].1.total_cmp(&s[j].1))
            .unwrap();
        // A parabola through the three samples around the largest.
        let (y0, y1, y2) = (s[k - 1].1, s[k].1, s[k + 1].1);
        s[k].0 + 0.5 * dt * (y0 - y2) / (y0 - 2.0 * y1 + y2)
    };
    let (t1, t2) = (peak_time(&series[0]), peak_time(&series[1]));
    let measured = (probes[1] - probes[0]) as f64 * a / (t2 - t1);
    let rel = (measured - c) / c;
    eprintln!("pulse speed {measured} m/s, long-wave speed {c} m/s: {rel:+.2e}");
    assert!(
        rel.abs() < 0.01,
        "pulse speed {measured} m/s vs long-wave speed {c} m/s: {rel:+.2e}"
    );
    // Tighter than the 1 %: a 20-sphere pulse disperses by ~(qa)²/24.
    assert!(rel.abs() < 1e-3, "{rel:+.2e}");
}
