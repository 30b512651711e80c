//! Settling exploration: `cargo run --release -p granular-crystal --example settle_explore -- SYSTEM DIR CLEARANCE SCALE N`
//! Prints the settled state and the leading-pulse peaks of a few members against the free ideal crystal.
use granular_crystal::model::disorder::DisorderSpec;
use granular_crystal::model::scene::Scene;
use granular_crystal::model::settling::{GravityDirection, SettlingSpec};
use granular_crystal::run::crystal::run_crystal;
use granular_crystal::run::settle::{ideal_member, impact, settle_member};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let system = args.get(1).map_or("steel-steel", |s| s.as_str());
    let dir = match args.get(2).map_or("far", |s| s.as_str()) {
        "side" => GravityDirection::Side,
        "corner" => GravityDirection::Corner,
        _ => GravityDirection::Far,
    };
    let clearance: f64 = args.get(3).map_or(0.0, |s| s.parse().unwrap());
    let scale: f64 = args.get(4).map_or(1.0, |s| s.parse().unwrap());
    let n: u64 = args.get(5).map_or(3, |s| s.parse().unwrap());
    let mut scene = Scene::for_system(system).unwrap();
    scene.output.figures = false;
    scene.disorder = Some(DisorderSpec {
        tolerance_scale: scale,
        ..Default::default()
    });
    let env = |k: &str, d: f64| std::env::var(k).ok().map_or(d, |v| v.parse().unwrap());
    let base = SettlingSpec::default();
    scene.settling = Some(SettlingSpec {
        gravity_direction: dir,
        clearance,
        gravity: env("G", base.gravity),
        damping: env("C", base.damping),
        hold: env("HOLD", base.hold),
        ramp: env("RAMP", base.ramp),
        max_time: env("TMAX", base.max_time),
        dt_safety: env("DTS", base.dt_safety),
        kinetic_tolerance: env("KE", base.kinetic_tolerance),
        ..base
    });
    let s = scene.resolve().unwrap();
    let t = std::time::Instant::now();
    let free = run_crystal(&s, None, None).unwrap();
    println!(
        "free ideal: {:.3} s, {} steps",
        t.elapsed().as_secs_f64(),
        free.steps
    );
    let names: Vec<&str> = s.sensors.iter().map(|x| x.name.as_str()).collect();
    let show = |label: &str, run: &granular_crystal::run::crystal::CrystalRun| {
        let p: Vec<String> = run
            .pulses
            .iter()
            .map(|p| p.map_or("-".into(), |p| format!("{:.0}", p.peak)))
            .collect();
        println!("{label:>10}: {}", p.join(" "));
    };
    println!("{:>10}: {}", "sensor", names.join(" "));
    show("free", &free);
    let t = std::time::Instant::now();
    let m = ideal_member(&s).unwrap();
    let ts = t.elapsed().as_secs_f64();
    let (run, _) = impact(&s, &m, None).unwrap();
    println!(
        "ideal settle {:.3}s impact {:.3}s {:?}",
        ts, run.wall_time_s, m.report
    );
    show("ideal-box", &run);
    let (mut p10, mut p7, mut p11, mut tset) = (vec![], vec![], vec![], 0.0);
    for k in 0..n {
        let t = std::time::Instant::now();
        let m = match settle_member(&s, k) {
            Ok(m) => m,
            Err(e) => {
                println!("  m{k}: ERR {}", e.one_line());
                continue;
            }
        };
        tset += t.elapsed().as_secs_f64();
        let (run, _) = impact(&s, &m, None).unwrap();
        let r = &m.report;
        println!(
            "  m{k}: open {} gap {:.1}um pre {} ovl {:.2}um fmax {:.2}N walls {} steps {} t {:.1}ms wall {:.3}s",
            r.open_contacts,
            r.largest_gap_m * 1e6,
            r.precompressed_contacts,
            r.largest_overlap_m * 1e6,
            r.largest_contact_force_n,
            r.loaded_wall_contacts,
            r.settling_steps,
            r.settling_time_s * 1e3,
            r.settling_wall_time_s
        );
        show(&format!("m{k}"), &run);
        let pk = |name: &str| run.pulses[run.sensor(name).unwrap()].map_or(0.0, |p| p.peak);
        p10.push(pk("X8Y10"));
        p7.push(pk("X8Y7"));
        p11.push(pk("X8Y11"));
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let ipk = |name: &str| run.pulses[run.sensor(name).unwrap()].map_or(0.0, |p| p.peak);
    println!(
        "SUMMARY {system} {} clearance {clearance:e} scale {scale}: mean/ideal X8Y10 {:.3} X8Y7 {:.3} X8Y11 {:.3}; settle {:.3}s/member",
        args.get(2).map_or("far", |s| s.as_str()),
        mean(&p10) / ipk("X8Y10"),
        mean(&p7) / ipk("X8Y7"),
        mean(&p11) / ipk("X8Y11"),
        tset / n as f64
    );
}
