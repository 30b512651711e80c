//! Settling compared: damped dynamics against FIRE on members `0..N` of seed 0 of each system
//! (normal tolerances, default `[settling]` otherwise), and the ideal reference in the box.
//! Prints one line per member and method, then the means per system.
//!
//! `cargo run --release -p granular-crystal --example settle_compare -- [N] [SYSTEM...]`
use granular_crystal::model::disorder::DisorderSpec;
use granular_crystal::model::fire::SettlingMethod;
use granular_crystal::model::scene::Scene;
use granular_crystal::model::settling::SettlingSpec;
use granular_crystal::run::settle::{SettledReport, ideal_member, settle_member};

fn scene(system: &str, method: SettlingMethod) -> granular_crystal::model::scene::Resolved {
    let mut s = Scene::for_system(system).expect("a paper system");
    s.disorder = Some(DisorderSpec::default());
    // Overrides for trying parameters: FIRE_DT_MAX, FIRE_N_MIN, FIRE_F_INC, FIRE_ALPHA,
    // FIRE_F_ALPHA, FORCE_TOL, KINETIC_TOL.
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok());
    let mut st = SettlingSpec {
        method,
        ..SettlingSpec::default()
    };
    if method == SettlingMethod::Fire {
        let f = &mut st.fire;
        f.dt_max = env("FIRE_DT_MAX").unwrap_or(f.dt_max);
        f.n_min = env("FIRE_N_MIN").map_or(f.n_min, |v| v as u32);
        f.f_inc = env("FIRE_F_INC").unwrap_or(f.f_inc);
        f.alpha_start = env("FIRE_ALPHA").unwrap_or(f.alpha_start);
        f.f_alpha = env("FIRE_F_ALPHA").unwrap_or(f.f_alpha);
        st.force_tolerance = env("FORCE_TOL").unwrap_or(st.force_tolerance);
        st.kinetic_tolerance = env("KINETIC_TOL").unwrap_or(st.kinetic_tolerance);
    }
    s.settling = Some(st);
    s.resolve().expect("valid")
}

fn line(label: &str, r: &SettledReport) {
    println!(
        "{label:>7} {:>3} steps {:>6} t {:>7.2} ms wall {:>7.3} s open {:>3} gap {:>7.4} um pre {:>3} \
         ovl {:>7.4} um resid {:.2e} ke {:.2e}",
        r.realization,
        r.settling_steps,
        r.settling_time_s * 1e3,
        r.settling_wall_time_s,
        r.open_contacts,
        r.largest_gap_m * 1e6,
        r.precompressed_contacts,
        r.largest_overlap_m * 1e6,
        r.residual_force_rel,
        r.kinetic_energy_rel
    );
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: u64 = args.first().and_then(|a| a.parse().ok()).unwrap_or(15);
    let systems: Vec<&str> = if args.len() > 1 {
        args[1..].iter().map(|s| s.as_str()).collect()
    } else {
        vec!["steel-ptfe", "delrin-ptfe", "steel-steel", "delrin-steel"]
    };
    for system in systems {
        println!("== {system}");
        let methods = if std::env::var("ONLY_FIRE").is_ok() {
            vec![SettlingMethod::Fire]
        } else {
            vec![SettlingMethod::Damped, SettlingMethod::Fire]
        };
        for method in methods {
            let s = scene(system, method);
            let ideal = ideal_member(&s).expect("settles");
            line(&format!("{}-id", &method.name()[..1]), &ideal.report);
            let mut sum = [0.0f64; 7];
            for k in 0..n {
                let m = settle_member(&s, k).expect("settles");
                let r = &m.report;
                line(method.name(), r);
                for (acc, v) in sum.iter_mut().zip([
                    r.settling_steps as f64,
                    r.settling_wall_time_s,
                    r.open_contacts as f64,
                    r.largest_gap_m * 1e6,
                    r.precompressed_contacts as f64,
                    r.largest_overlap_m * 1e6,
                    r.residual_force_rel,
                ]) {
                    *acc += v / n as f64;
                }
            }
            println!(
                "MEAN {system} {}: steps {:.0} wall {:.3} s open {:.1} gap {:.4} um pre {:.1} ovl {:.4} um resid {:.2e}",
                method.name(),
                sum[0],
                sum[1],
                sum[2],
                sum[3],
                sum[4],
                sum[5],
                sum[6]
            );
        }
    }
}
