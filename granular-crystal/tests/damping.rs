//! Contact damping through the command line: the `collision` subcommand against the law it was
//! given (restitution, elastic contact time and overlap), damped crystal and chain summaries
//! (dissipated energy, energy balance, attenuation), an elastic run's summary without damping
//! keys, and bad damping input (exit 2, one line naming the field, nothing written).
use std::path::Path;

mod common;
use common::{gc, read_json};

fn run_ok(args: &[&str], cwd: &Path) {
    let o = gc(args, cwd);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Tsuji at e = 0.8 and 0.5, steel on steel and steel on delrin: the measured restitution is e
/// to 1e-4 (dt = t_c/2000); e = 1 and no damping give the elastic collision: e = 1, peak overlap
/// δ_max and contact time 2.9433 δ_max / v to the step.
#[test]
fn collision_measures_the_restitution_it_was_given() {
    let tmp = tempfile::tempdir().unwrap();
    for (b, e, v) in [
        ("steel", "0.8", "1.0"),
        ("delrin", "0.5", "0.3"),
        ("steel", "1", "0.73"),
    ] {
        let out = tmp.path().join(format!("c-{b}-{e}"));
        run_ok(
            &[
                "collision",
                "--material",
                "steel",
                "--material-b",
                b,
                "--speed",
                v,
                "--damping",
                "tsuji",
                "--restitution",
                e,
                "--out",
                out.to_str().unwrap(),
                "--quiet",
            ],
            tmp.path(),
        );
        let s = read_json(&out.join("summary.json"));
        let e: f64 = e.parse().unwrap();
        let got = s["restitution"].as_f64().unwrap();
        assert!((got - e).abs() < 1e-4, "e {e}: measured {got}");
        // Measured 8e-7 (e = 0.8) and 1.3e-6 (e = 0.5) at dt = t_c/2000.
        assert!(s["energy_error"].as_f64().unwrap() < 1e-5);
        let d = s["dissipated_energy_j"].as_f64().unwrap();
        let e0 = s["initial_energy_j"].as_f64().unwrap();
        // What the rebound lost, (1 − e²) of the kinetic energy, is what was dissipated.
        assert!((d / e0 - (1.0 - e * e)).abs() < 2e-4, "{d} of {e0}");
        let (tc, dm) = (
            s["contact_time_s"].as_f64().unwrap(),
            s["max_overlap_m"].as_f64().unwrap(),
        );
        let (tc0, dm0) = (
            s["elastic_contact_time_s"].as_f64().unwrap(),
            s["elastic_max_overlap_m"].as_f64().unwrap(),
        );
        if e == 1.0 {
            assert!((dm / dm0 - 1.0).abs() < 1e-6, "{dm} vs {dm0}");
            assert!((tc / tc0 - 1.0).abs() < 1e-3, "{tc} vs {tc0}");
        } else {
            assert!(dm < dm0 && tc < tc0);
        }
    }
}

/// A damped crystal: `dissipated_energy_j` and the damping in the summary, the energy balance
/// within the usual target, and the far sensor's leading peak below the elastic one; the
/// elastic run's summary has no damping keys.
#[test]
fn damped_crystal_attenuates_and_accounts_for_the_energy() {
    let tmp = tempfile::tempdir().unwrap();
    let (el, da) = (tmp.path().join("el"), tmp.path().join("da"));
    let base = [
        "crystal",
        "--system",
        "steel-steel",
        "--nx",
        "10",
        "--ny",
        "10",
        "--no-figures",
        "--quiet",
    ];
    let mut a: Vec<&str> = base.to_vec();
    a.extend(["--out", el.to_str().unwrap()]);
    run_ok(&a, tmp.path());
    a.truncate(base.len());
    a.extend([
        "--out",
        da.to_str().unwrap(),
        "--damping",
        "tsuji",
        "--restitution",
        "0.8",
    ]);
    run_ok(&a, tmp.path());
    let (se, sd) = (
        read_json(&el.join("summary.json")),
        read_json(&da.join("summary.json")),
    );
    assert!(se.get("dissipated_energy_j").is_none() && se.get("damping").is_none());
    assert_eq!(sd["damping"]["model"], "tsuji");
    assert!(sd["dissipated_energy_j"].as_f64().unwrap() > 0.0);
    assert!(sd["energy_error"].as_f64().unwrap() < 3e-4);
    let peak = |s: &serde_json::Value, name: &str| {
        s["sensors"]
            .as_array()
            .unwrap()
            .iter()
            .find(|v| v["name"] == name)
            .unwrap()["peak_accel_m_s2"]
            .as_f64()
            .unwrap()
    };
    let far = se["sensors"].as_array().unwrap().last().unwrap()["name"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(peak(&sd, &far) < peak(&se, &far), "{far}");
}

/// Runs a bad command and checks: exit 2, one line naming `field`, nothing written.
fn bad(args: &[&str], field: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut all: Vec<&str> = args.to_vec();
    all.extend(["--out", out.to_str().unwrap(), "--quiet"]);
    let o = gc(&all, tmp.path());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    assert!(err.contains(field), "{args:?}: {err} does not name {field}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out.exists(), "{args:?}: wrote {}", out.display());
}

#[test]
fn bad_damping_input_names_the_field() {
    let c = ["collision", "--material", "steel", "--speed", "1"];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        let mut v = c.to_vec();
        v.extend_from_slice(extra);
        v
    };
    for (extra, field) in [
        (
            &["--damping", "tsuji", "--restitution", "0"][..],
            "--restitution",
        ),
        (
            &["--damping", "tsuji", "--restitution", "1.5"][..],
            "--restitution",
        ),
        (
            &["--damping", "tsuji", "--restitution", "NaN"][..],
            "--restitution",
        ),
        (&["--damping", "tsuji"][..], "--restitution"),
        (
            &["--damping", "kuwabara-kono", "--damping-time", "-1e-6"][..],
            "--damping-time",
        ),
        (&["--damping", "hertz-mindlin"][..], "--damping"),
        (&["--restitution", "0.8"][..], "--restitution"),
        (
            &[
                "--damping",
                "tsuji",
                "--restitution",
                "0.8",
                "--damping-time",
                "1e-6",
            ][..],
            "--damping-time",
        ),
    ] {
        bad(&with(extra), field);
    }
    bad(
        &[
            "chain",
            "--n",
            "20",
            "--material",
            "steel",
            "--precision",
            "f32",
            "--damping",
            "tsuji",
            "--restitution",
            "0.9",
        ],
        "--precision",
    );
    bad(
        &[
            "crystal",
            "--system",
            "steel-steel",
            "--precision",
            "f32",
            "--damping",
            "tsuji",
            "--restitution",
            "0.9",
        ],
        "run.precision",
    );
    bad(
        &[
            "crystal",
            "--system",
            "steel-steel",
            "--damping",
            "tsuji",
            "--restitution",
            "-0.5",
        ],
        "--restitution",
    );
}

/// `[damping]` in a scene file: bad values name the scene's field; a good one runs and reports.
#[test]
fn scene_damping_section() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = |extra: &str| {
        let p = tmp.path().join("scene.toml");
        std::fs::write(
            &p,
            format!(
                "name = \"s\"\n[lattice]\nnx = 8\nny = 8\nsphere_material = \"steel\"\n\
                 cylinder_material = \"steel\"\n[sensors]\npaper = false\nextra = [\"X8Y4\"]\n{extra}"
            ),
        )
        .unwrap();
        p
    };
    for (text, field) in [
        (
            "[damping]\nmodel = \"tsuji\"\nrestitution = 2.0\n",
            "damping.restitution",
        ),
        ("[damping]\nmodel = \"viscous\"\n", "damping.model"),
        (
            "[damping]\nmodel = \"kuwabara-kono\"\n",
            "damping.damping_time_s",
        ),
    ] {
        let p = scene(text);
        bad(&["run", p.to_str().unwrap()], field);
    }
    let p = scene("[damping]\nmodel = \"kuwabara-kono\"\ndamping_time_s = 1e-6\n");
    let out = tmp.path().join("ok");
    run_ok(
        &[
            "run",
            p.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
        tmp.path(),
    );
    let s = read_json(&out.join("summary.json"));
    assert_eq!(s["damping"]["model"], "kuwabara-kono");
    assert!(s["dissipated_energy_j"].as_f64().unwrap() > 0.0);
}

/// An SR-MI ensemble with damping: members settle on the elastic contacts, each impact is damped
/// (the summaries say so and account for the energy), and the resettling after an impact works
/// on the elastic contacts again.
#[test]
fn damped_ensemble_settles_elastic_and_impacts_damped() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("ens");
    run_ok(
        &[
            "ensemble",
            "--system",
            "steel-steel",
            "--mode",
            "sr-mi",
            "--count",
            "2",
            "--no-figures",
            "--damping",
            "tsuji",
            "--restitution",
            "0.9",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
        tmp.path(),
    );
    for m in ["000", "001"] {
        let s = read_json(&out.join("members").join(m).join("summary.json"));
        assert_eq!(s["damping"]["model"], "tsuji", "member {m}");
        assert!(s["dissipated_energy_j"].as_f64().unwrap() > 0.0);
        assert!(s["energy_error"].as_f64().unwrap() < 3e-4);
    }
}

/// The damped automatic step keeps the standing 3e-4 on peaks: steel–PTFE (the worst scene of
/// the damped error models) under Tsuji e = 0.8 at the default step (the damped rule's, 0.682 ×
/// the elastic automatic step) against RK4 at 1/16 of the automatic step (its own error on these
/// peaks is about 2e-6), on the sensors (those of the error models, elastic and damped).
/// Measured 2.78e-4; at the elastic
/// automatic step (the rule before damping was modelled) 4.37e-4, which this test fails.
/// `time_step.predicted_errors` states the model's 2.85e-4.
#[test]
fn damped_automatic_step_keeps_the_standing_accuracy() {
    let tmp = tempfile::tempdir().unwrap();
    let base = [
        "crystal",
        "--system",
        "steel-ptfe",
        "--no-figures",
        "--quiet",
        "--damping",
        "tsuji",
        "--restitution",
        "0.8",
    ];
    let run = |extra: &[&str], dir: &str| {
        let out = tmp.path().join(dir);
        let mut a: Vec<&str> = base.to_vec();
        a.extend(extra);
        a.extend(["--out", out.to_str().unwrap()]);
        run_ok(&a, tmp.path());
        read_json(&out.join("summary.json"))
    };
    let run_default = run(&[], "default");
    let auto = run_default["time_step"]["auto_dt_s"].as_f64().unwrap();
    let ratio = run_default["time_step"]["dt_over_auto"].as_f64().unwrap();
    assert!((ratio - 0.6818).abs() < 1e-3, "dt / dt_auto = {ratio}");
    let predicted = run_default["time_step"]["predicted_errors"]["peaks"]
        .as_f64()
        .unwrap();
    assert!((predicted - 2.85e-4).abs() < 1e-9, "{predicted}");
    let dt = format!("{:e}", auto / 16.0);
    let reference = run(&["--integrator", "rk4", "--dt", &dt], "reference");
    let pulses = |s: &serde_json::Value| {
        let v: Vec<_> = s["sensors"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| (p["peak_accel_m_s2"].as_f64(), p["peak_time_s"].as_f64()))
            .collect();
        v
    };
    let (got, want) = (pulses(&run_default), pulses(&reference));
    assert_eq!(got.len(), want.len());
    let mut worst = 0.0f64;
    for ((g, gt), (w, wt)) in got.iter().zip(&want) {
        let (Some(g), Some(w)) = (g, w) else { continue };
        if let (Some(gt), Some(wt)) = (gt, wt) {
            // The same pulse (the leading-pulse rule did not pick a different one).
            assert!((gt - wt).abs() < 5e-6, "peak times {gt} vs {wt}");
        }
        worst = worst.max((g / w - 1.0).abs());
    }
    println!("largest peak error at the damped automatic step: {worst:.3e}");
    assert!(worst < 3e-4, "largest peak error {worst:e}");
}
