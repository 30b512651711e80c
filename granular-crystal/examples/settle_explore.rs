//! Settling exploration: `cargo run --release -p granular-crystal --example settle_explore -- SYSTEM DIR CLEARANCE SCALE N`
//! Prints the settled state and the leading-pulse peaks of a few members against the free ideal crystal.
use granular_crystal::disorder::DisorderSpec;
use granular_crystal::runner::run_crystal;
use granular_crystal::scene::Scene;
use granular_crystal::settle::{
    GravityDirection, SettlingSpec, ideal_member, impact, settle_member,
};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let system = args.get(1).map_or("steel-steel", |s| s.as_str());
    let dir = match args.get(2).map_or("far", |s| s.as_str()) {
        "side" => GravityDirection::Side,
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
    scene.settling = Some(SettlingSpec {
        gravity_direction: dir,
        clearance,
        ..Default::default()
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
    let show = |label: &str, run: &granular_crystal::runner::CrystalRun| {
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
    for k in 0..n {
        let t = std::time::Instant::now();
        let m = settle_member(&s, k).unwrap();
        let ts = t.elapsed().as_secs_f64();
        let (run, _) = impact(&s, &m, None).unwrap();
        println!(
            "member {k} settle {:.3}s impact {:.3}s (t_end {:.2e}, {} steps) {:?}",
            ts, run.wall_time_s, run.t_end, run.steps, m.report
        );
        show(&format!("m{k}"), &run);
    }
}
