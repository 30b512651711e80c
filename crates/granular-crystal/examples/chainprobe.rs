use granular_crystal::chain::*;
use granular_crystal::scene::IntegratorKind;
use dem_core::Material;
fn main() {
    let n: usize = std::env::args().nth(1).unwrap().parse().unwrap();
    let v: f64 = std::env::args().nth(2).unwrap().parse().unwrap();
    let m = Material::new(8000.0, 193e9, 0.3).unwrap();
    let s = ChainSpec { n, material_name: "steel".into(), material: m, radius: 9.525e-3, velocity: v, integrator: IntegratorKind::Verlet, dt: None };
    let r = run_chain(&s, None).unwrap();
    let a = 2.0*9.525e-3; let e = 193e9; let nu2 = 1.0-0.09; let rho = 8000.0;
    let brief = 0.9314*(4.0*e*e*r.peak_force/(a*a*a*rho*rho*rho*nu2*nu2)).powf(1.0/6.0);
    let brief2 = 0.9314*(4.0*e*e*r.peak_force/(a*a*rho*rho*rho*nu2*nu2)).powf(1.0/6.0);
    println!("n={n} dt={:.3e} steps={} t_end={:.3e} E={:.2e} V={:.4} F={:.4} spread={:.2e} theory={:.4} ratio={:.5} brief(a3)={:.4} brief(a2)={:.4}", r.dt, r.steps, r.t_end, r.energy_error, r.wave_speed, r.peak_force, r.peak_force_spread, r.theory_speed, r.wave_speed/r.theory_speed, brief, brief2);
}
