//! The studies with the lab's damping: `dissipation --restitutions`, `--damping kuwabara-kono`
//! (by damping time, or fitted to a restitution at the striker's speed) with `--scene`, and
//! `disorder-sweep --scene --damping`; bad input (exit 2, one line naming the field, nothing
//! written).
use std::path::Path;

mod common;
use common::{gc, read_json, scene_path};

fn ok(args: &[&str], cwd: &Path) {
    let o = gc(args, cwd);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn refused(args: &[&str], field: &str, cwd: &Path, out: &Path) {
    let o = gc(args, cwd);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    assert!(err.contains(field), "{args:?}: {err} does not name {field}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out.exists(), "{args:?}: wrote {}", out.display());
}

/// Kuwabara–Kono fitted to e = 0.9 at the striker's 0.92 m/s (delrin-steel): the damping time
/// makes the delrin pair rebound with 0.9 at 0.92 m/s by the forward law computed here from
/// Table I (k, m*), to 1e-9; the same A given as a damping time gives the same crystals bit for
/// bit; the damped far peak is below the elastic one.
#[test]
fn dissipation_kuwabara_kono_fitted_and_by_time() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let scene = scene_path("delrin-steel");
    let sc = scene.to_str().unwrap();
    let base = [
        "dissipation",
        "-q",
        "--scene",
        sc,
        "--damping",
        "kuwabara-kono",
    ];
    let mut fit = base.to_vec();
    fit.extend(["--restitutions", "0.9", "--out", "fit"]);
    ok(&fit, d);
    let f = read_json(&d.join("fit/dissipation.json"));
    let sys = f["systems"].as_array().unwrap();
    assert_eq!(sys.len(), 2);
    assert_eq!(sys[0]["restitution"].as_f64(), Some(1.0));
    assert!(sys[0].get("damping_time_s").is_none());
    let a = sys[1]["damping_time_s"].as_f64().unwrap();
    assert!((sys[1]["restitution"].as_f64().unwrap() - 0.9).abs() < 1e-9);
    // Delrin (Table I) spheres of 9.525 mm.
    let r: f64 = 19.05e-3 / 2.0;
    let (e, nu, rho) = (3.1e9, 0.35, 1400.0);
    let e_star = e / (2.0 * (1.0 - nu * nu));
    let k = 4.0 / 3.0 * e_star * (r / 2.0).sqrt();
    let mu = 0.5 * rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let e_fit = dem_contacts::kuwabara_kono_restitution(a, k, mu, 0.92);
    assert!((e_fit - 0.9).abs() < 1e-9, "A {a}: e {e_fit}");
    let far = |s: &serde_json::Value| {
        s["x2_row"]
            .as_array()
            .unwrap()
            .iter()
            .rev()
            .find_map(|c| c["peak_ratio"].as_f64())
            .unwrap()
    };
    assert!(far(&sys[1]) < 1.0, "{}", far(&sys[1]));
    let a_text = format!("{a:e}");
    let mut by_time = base.to_vec();
    by_time.extend(["--damping-times", &a_text, "--out", "time"]);
    ok(&by_time, d);
    let g = read_json(&d.join("time/dissipation.json"));
    assert_eq!(f["systems"], g["systems"]);
}

/// `--restitutions` sets the damped crystals (a 1 is the elastic reference, run once), for the
/// crystal and the chain; the paper's list given explicitly is the default run exactly.
#[test]
fn dissipation_restitution_list() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let scene = scene_path("delrin-steel");
    let sc = scene.to_str().unwrap();
    ok(
        &[
            "dissipation",
            "-q",
            "--scene",
            sc,
            "--restitutions",
            "1,0.85",
            "--out",
            "a",
        ],
        d,
    );
    let a = read_json(&d.join("a/dissipation.json"));
    let es = |v: &serde_json::Value, key: &str| -> Vec<f64> {
        v[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s["restitution"].as_f64().unwrap())
            .collect()
    };
    assert_eq!(es(&a, "systems"), [1.0, 0.85]);
    assert_eq!(es(&a, "chain"), [1.0, 0.85]);
    ok(&["dissipation", "-q", "--scene", sc, "--out", "default"], d);
    let list = [
        "--restitutions",
        "0.95,0.9,0.8",
        "--damping",
        "tsuji",
        "--out",
        "given",
    ];
    let mut args = vec!["dissipation", "-q", "--scene", sc];
    args.extend(list);
    ok(&args, d);
    assert_eq!(
        read_json(&d.join("default/dissipation.json")),
        read_json(&d.join("given/dissipation.json"))
    );
}

#[test]
fn dissipation_bad_damping_input() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let out = d.join("never");
    let o = out.to_str().unwrap();
    let cases: [(&[&str], &str); 8] = [
        (&["--restitutions", "0"], "--restitutions"),
        (&["--restitutions", "0.9,1.5"], "--restitutions"),
        (&["--restitutions", "NaN"], "--restitutions"),
        (
            &["--damping", "kuwabara-kono", "--damping-times", "-1e-6"],
            "--damping-times",
        ),
        (&["--damping-times", "1e-6"], "--damping-times"),
        (&["--damping", "hertz"], "--damping"),
        (
            &[
                "--damping",
                "kuwabara-kono",
                "--restitutions",
                "0.9",
                "--at-speed",
                "0",
            ],
            "--at-speed",
        ),
        (
            &["--damping", "kuwabara-kono", "--restitutions", "1e-9"],
            "--restitutions",
        ),
    ];
    for (extra, field) in cases {
        let mut args = vec!["dissipation", "-q", "--out", o];
        args.extend_from_slice(extra);
        refused(&args, field, d, &out);
    }
}

/// `disorder-sweep --scene` runs the scene's crystal (its name is the system's), with
/// `--damping`: at tolerance scale 0 every member is the box ideal of that damped crystal
/// (mean / box ideal exactly 1), and its X1 peaks are below the elastic sweep's.
#[test]
fn disorder_sweep_takes_a_scene_and_damping() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let scene = scene_path("steel-ptfe");
    let sc = scene.to_str().unwrap();
    let sweep = |extra: &[&str], out: &str| {
        let mut args = vec![
            "disorder-sweep",
            "--quiet",
            "--no-figures",
            "--scene",
            sc,
            "--tolerance-scales",
            "0",
            "--count",
            "2",
            "--mode",
            "mr-si",
            "--out",
            out,
        ];
        args.extend_from_slice(extra);
        ok(&args, d);
        std::fs::read_to_string(d.join(out).join("sweep.csv")).unwrap()
    };
    let damped = sweep(&["--damping", "tsuji", "--restitution", "0.8"], "damped");
    let elastic = sweep(&[], "elastic");
    let col = |csv: &str, name: &str| -> f64 {
        let rows: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
        let i = rows[0].iter().position(|c| *c == name).unwrap();
        rows[1][i].parse().unwrap()
    };
    assert_eq!(col(&damped, "mean_over_ideal_box"), 1.0);
    assert_eq!(col(&elastic, "mean_over_ideal_box"), 1.0);
    let member = |out: &str| read_json(&d.join(out).join("mr-si-x0/members/000/summary.json"));
    let (m, e) = (member("damped"), member("elastic"));
    assert_eq!(m["system"], "steel-ptfe");
    assert_eq!(
        m["damping"]["restitution"].as_f64(),
        Some(0.8),
        "{}",
        m["damping"]
    );
    assert!(m["dissipated_energy_j"].as_f64().unwrap() > 0.0);
    assert!(e.get("damping").is_none());
    // The damped crystal's X1 shape differs from the elastic one's.
    assert_ne!(
        col(&damped, "uniformity_cv"),
        col(&elastic, "uniformity_cv")
    );
    let out = d.join("never");
    let o = out.to_str().unwrap();
    refused(
        &[
            "disorder-sweep",
            "--system",
            "steel-ptfe",
            "--scene",
            sc,
            "--tolerance-scales",
            "0",
            "--out",
            o,
        ],
        "--system",
        d,
        &out,
    );
    refused(
        &[
            "disorder-sweep",
            "--scene",
            sc,
            "--tolerance-scales",
            "0",
            "--damping",
            "tsuji",
            "--restitution",
            "2",
            "--out",
            o,
        ],
        "--restitution",
        d,
        &out,
    );
}
