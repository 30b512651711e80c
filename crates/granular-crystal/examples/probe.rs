use granular_crystal::{runner::run_crystal, scene::{Scene, IntegratorKind}};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let sys = &args[1];
    let integ = &args[2];
    let factor: f64 = args[3].parse().unwrap();
    let mut sc = Scene::for_system(sys).unwrap().resolve().unwrap();
    sc.integrator = IntegratorKind::parse("x", integ).unwrap();
    if let Some(te) = std::env::var("TEND").ok() { sc.t_end = Some(te.parse().unwrap()); }
    let r0 = run_crystal(&sc, None, None).unwrap();
    println!("{sys} {integ} dt={:.3e} wmax={:.3e} tc={:.3e} t_end={:.3e} steps={} wall={:.3} E={:.2e} stop={} front={:?}",
        r0.dt, r0.scales.omega_max, r0.scales.t_contact_min, r0.t_end, r0.steps, r0.wall_time_s, r0.energy_error, r0.stop_reason, r0.front);
    if factor > 0.0 {
        sc.dt = Some(r0.dt * factor);
        sc.t_end = Some(r0.t_end);
        let r1 = run_crystal(&sc, None, None).unwrap();
        let mut worst: f64 = 0.0;
        let mut worst_a: f64 = 0.0;
        for (k, s) in sc.sensors.iter().enumerate() {
            let (a, b) = (r0.pulses[k].unwrap(), r1.pulses[k].unwrap());
            let rel = ((a.peak - b.peak) / b.peak).abs();
            worst = worst.max(rel);
            worst_a = worst_a.max(((a.arrival_time - b.arrival_time)/b.arrival_time).abs());
            println!("  {} peak {:.6e} t {:.5e} arr {:.5e} | rel {:.2e}", s.name, a.peak, a.peak_time, a.arrival_time, rel);
        }
        println!("  worst peak rel {worst:.2e} arrival rel {worst_a:.2e}");
    } else {
        for (k, s) in sc.sensors.iter().enumerate() {
            println!("  {} {:?}", s.name, r0.pulses[k]);
        }
        let col: Vec<String> = r0.column.iter().map(|p| format!("{:.0}", p.map_or(0.0, |p| p.peak))).collect();
        println!("  col {}", col.join(" "));
    }
}
