//! Physical sense at the command line (issue 27, items 4 and 6): strikes beyond Hertz's small
//! strain are refused, values far outside engineering solids warn (and with `--strict` are
//! refused), `collision` never reports a pass-through, a run whose sensors never saw a pulse
//! fails, and a scene section a subcommand cannot run is refused.
use std::path::{Path, PathBuf};

mod common;
use common::{gc, read_json};
use granular_crystal::model::collision::CollisionSpec;
use granular_crystal::model::materials::MaterialTable;
use granular_crystal::run::collision::run_collision;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs and expects exit `code`; returns stderr.
fn expect(args: &[&str], cwd: &Path, code: i32) -> String {
    let o = gc(args, cwd);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {e}");
    e
}

/// A user's material with the issue's slips (GPa, g/cm³ for Pa, kg/m³).
const SLIPPED_MATERIAL: &str = r#"name = "slip"
[materials.mine]
density = 1.14
youngs_modulus = 2.7
poisson_ratio = 0.35
[lattice]
sphere_material = "mine"
cylinder_material = "ptfe"
[excitation]
striker_velocity = 0.92
"#;

/// The issue's four slips: each is refused or warns, with the unit that explains it; with
/// `--strict` the warning is refused before anything runs.
#[test]
fn the_issues_unit_slips_warn_or_are_refused() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    // sphere_radius = 9.525 (mm): a warning, refused under --strict.
    let r = write(
        d,
        "r.toml",
        "name = \"r\"\n[lattice]\nsphere_material = \"steel\"\ncylinder_material = \"ptfe\"\nsphere_radius = 9.525\n",
    );
    let e = expect(
        &["run", r.to_str().unwrap(), "--strict", "--out", "o"],
        d,
        2,
    );
    assert!(
        e.contains("--strict") && e.contains("lattice.sphere_radius = 9.525 m"),
        "{e}"
    );
    assert!(e.contains("did you mean 9.525 mm (= 0.009525 m)"), "{e}");
    assert!(!d.join("o").join("summary.json").exists());
    // youngs_modulus = 2.7, density = 1.14: the strike is refused, the slips named.
    let m = write(d, "m.toml", SLIPPED_MATERIAL);
    let e = expect(&["run", m.to_str().unwrap(), "--out", "o"], d, 2);
    assert!(
        e.contains("excitation.striker_velocity: 0.92 m/s is invalid"),
        "{e}"
    );
    assert!(e.contains("did you mean 2.7 GPa (= 2.7e9 Pa)"), "{e}");
    assert!(
        e.contains("did you mean 1.14 g/cm^3 (= 1140 kg/m^3)"),
        "{e}"
    );
    // striker_velocity = 920 (mm/s): refused, with the largest speed allowed and the slip.
    let e = expect(
        &[
            "crystal",
            "--system",
            "delrin-ptfe",
            "--striker-velocity",
            "920",
            "--out",
            "o",
        ],
        d,
        2,
    );
    assert!(
        e.contains("at most 3.988 m/s") && e.contains("sphere-cylinder"),
        "{e}"
    );
    assert!(e.contains("did you mean 920 mm/s (= 0.92 m/s)"), "{e}");
    // A speed far below any impact warns (no unit slip explains it); --strict refuses it.
    let s = write(
        d,
        "s.toml",
        &SLIPPED_MATERIAL
            .replace("density = 1.14", "density = 1140")
            .replace("youngs_modulus = 2.7", "youngs_modulus = 2.7e9")
            .replace("striker_velocity = 0.92", "striker_velocity = 0.00002"),
    );
    let o = gc(&["run", s.to_str().unwrap(), "--strict"], d);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("excitation.striker_velocity = 2e-5 m/s is far outside"),
        "{e}"
    );
    assert!(!e.contains("did you mean"), "{e}");
}

/// A strike just below the stated limit runs, just above it is refused (the limit of
/// steel–PTFE, 3.776 m/s, from the sphere–cylinder contact at 5 % of the cylinder's radius).
#[test]
fn the_overlap_bound_is_where_it_says() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let base = [
        "crystal",
        "--system",
        "steel-ptfe",
        "--t-end",
        "2e-6",
        "--no-figures",
        "--quiet",
        "--strict",
        "--out",
        "o",
        "--striker-velocity",
    ];
    let with = |v: &'static str| {
        let mut a = base.to_vec();
        a.push(v);
        a
    };
    let e = expect(&with("3.8"), d, 2);
    assert!(e.contains("at most 3.776 m/s"), "{e}");
    assert!(
        e.contains("overlaps by") && e.contains("% of the smaller radius"),
        "{e}"
    );
    expect(&with("3.75"), d, 0);
    let s = read_json(&d.join("o").join("summary.json"));
    // Only the note that the 2 µs run saw no pulse yet: nothing about the speed.
    let w = s["warnings"].as_array().unwrap();
    assert!(
        w.len() == 1 && w[0].as_str().unwrap().contains("saw no pulse"),
        "{w:?}"
    );
}

/// The paper's four systems at their speeds, and a rubber-like crystal, raise nothing (exit 0
/// under --strict, `warnings` empty); a time-capped run names the sensors the wave has not
/// reached yet, and their values are null (no NaN in any file or the table).
#[test]
fn the_paper_and_rubber_raise_nothing_and_silent_sensors_are_named() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    for sys in ["steel-ptfe", "delrin-ptfe", "steel-steel", "delrin-steel"] {
        let o = gc(
            &[
                "crystal",
                "--system",
                sys,
                "--t-end",
                "2e-6",
                "--no-figures",
                "--strict",
                "--out",
                sys,
            ],
            d,
        );
        let e = stderr(&o);
        assert!(o.status.success(), "{sys}: {e}");
        // One line: the run-time note (2 µs is before any arrival), no input warning.
        assert_eq!(e.lines().count(), 1, "{sys}: {e}");
        assert!(
            e.contains("saw no pulse") && !e.contains("far outside"),
            "{sys}: {e}"
        );
        let s = read_json(&d.join(sys).join("summary.json"));
        // After 2 µs the wave has reached no sensor: each is named once, null, and said why.
        let w = s["warnings"].as_array().unwrap();
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].as_str().unwrap().contains("X16Y10"), "{w:?}");
        assert!(w[0].as_str().unwrap().contains("silence floor"), "{w:?}");
        for v in s["sensors"].as_array().unwrap() {
            assert!(v["peak_accel_m_s2"].is_null(), "{v}");
        }
        let table = String::from_utf8_lossy(&o.stdout);
        assert!(!table.to_lowercase().contains("nan"), "{table}");
        assert!(table.contains("warning: "), "{table}");
        for f in ["summary.json", "sensors.csv", "force_field.csv"] {
            let text = std::fs::read_to_string(d.join(sys).join(f)).unwrap();
            assert!(!text.to_lowercase().contains("nan"), "{sys}/{f}");
        }
    }
    let rubber = write(
        d,
        "rubber.toml",
        "name = \"rubber\"\n[materials.rubber]\ndensity = 1100\nyoungs_modulus = 5e6\n\
         poisson_ratio = 0.49\n[lattice]\nsphere_material = \"rubber\"\ncylinder_material = \"rubber\"\n\
         [excitation]\nstriker_velocity = 0.05\n[run]\nt_end = 1e-5\n[output]\nfigures = false\n",
    );
    let e = expect(
        &["run", rubber.to_str().unwrap(), "--strict", "--out", "r"],
        d,
        0,
    );
    assert!(!e.contains("far outside"), "{e}");
}

/// The default run (paper's rule, no end time) of every system: no warning at all, and the
/// stopping rule fires.
#[test]
fn default_crystal_raises_no_warning() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let o = gc(
        &[
            "crystal",
            "--system",
            "steel-steel",
            "--no-figures",
            "--strict",
            "--quiet",
            "--out",
            "o",
        ],
        d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    let s = read_json(&d.join("o").join("summary.json"));
    assert_eq!(s["warnings"], serde_json::json!([]));
    assert_eq!(s["stop_reason"], "pulse passed");
}

/// No pulse at the watched sensors before the cap is a failure (exit 1): the message names the
/// sensor and why, and nothing is written.
#[test]
fn no_pulse_before_the_cap_is_a_failure() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    // A 9.525 m sphere: the pulse needs ~0.6 s to cross, the cap is 0.05 s.
    let r = write(
        d,
        "r.toml",
        "name = \"r\"\n[lattice]\nsphere_material = \"steel\"\ncylinder_material = \"ptfe\"\nsphere_radius = 9.525\n[output]\nfigures = false\n",
    );
    let e = expect(&["run", r.to_str().unwrap(), "--out", "o"], d, 1);
    assert!(e.contains("warning: r: lattice.sphere_radius"), "{e}");
    assert!(e.contains("error: no pulse: sensor(s) X16Y10"), "{e}");
    assert!(
        e.contains("0.05 s cap") && e.contains("silence floor"),
        "{e}"
    );
    assert!(!d.join("o").join("summary.json").exists());
    assert!(!d.join("o").join("sensors.csv").exists());
}

/// `collision` at the issue's 920 m/s is refused (exit 2) before it runs; the library run
/// detects the pass-through itself; an elastic collision reports a restitution in [0, 1]
/// (the integrator's excess over 1 kept apart).
#[test]
fn collision_refuses_a_pass_through_and_keeps_restitution_in_range() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let e = expect(
        &[
            "collision",
            "--material",
            "delrin",
            "--material-b",
            "ptfe",
            "--speed",
            "920",
        ],
        d,
        2,
    );
    assert!(
        e.contains("--speed: 920 m/s is invalid") && e.contains("at most"),
        "{e}"
    );
    assert!(!e.contains("restitution -"), "{e}");
    let table = MaterialTable::default();
    let spec = |speed: f64| CollisionSpec {
        names: ["delrin".into(), "ptfe".into()],
        materials: [
            table.get("a", "delrin").unwrap(),
            table.get("b", "ptfe").unwrap(),
        ],
        geometry: granular_crystal::model::collision::Geometry::SphereSphere,
        radius: 19.05e-3 / 2.0,
        speed,
        damping: None,
    };
    let err = run_collision(&spec(920.0)).unwrap_err().to_string();
    assert!(err.contains("passed through each other"), "{err}");
    let r = run_collision(&spec(0.92)).unwrap();
    assert!((0.0..=1.0).contains(&r.restitution), "{}", r.restitution);
    assert!(r.restitution_measured > 1.0 && r.restitution_measured < 1.0 + 1e-6);
    assert_eq!(r.restitution, 1.0);
    let o = gc(
        &[
            "collision",
            "--material",
            "steel",
            "--speed",
            "0.73",
            "--strict",
            "--out",
            "c",
        ],
        d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let s = read_json(&d.join("c").join("summary.json"));
    assert_eq!(s["restitution"], 1.0);
    assert_eq!(s["warnings"], serde_json::json!([]));
}

/// A scene section a subcommand cannot run is refused, naming the section and the subcommand.
#[test]
fn sections_a_subcommand_cannot_run_are_refused() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let base =
        "name = \"p\"\n[lattice]\nsphere_material = \"steel\"\ncylinder_material = \"ptfe\"\n";
    let traj = write(
        d,
        "t.toml",
        &format!("{base}[output]\ntrajectory = {{ format = \"extxyz\", every = 20 }}\n"),
    );
    let times = write(
        d,
        "f.toml",
        &format!("{base}[output]\nforce_field_times = [1e-4]\n"),
    );
    let sensors = write(
        d,
        "s.toml",
        &format!("{base}[sensors]\nextra = [\"X10Y10\"]\n"),
    );
    let lead = write(d, "l.toml", &format!("{base}[pulse]\nlead = \"first\"\n"));
    let p = |f: &PathBuf| f.to_str().unwrap().to_string();
    let map = |flag: &str, f: &PathBuf| {
        vec![
            "regime-map".to_string(),
            "--mass-ratios".into(),
            "0.1".into(),
            "--stiffness-ratios".into(),
            "1".into(),
            "--size".into(),
            "8".into(),
            flag.into(),
            p(f),
        ]
    };
    let mut cases: Vec<(Vec<String>, &str, &str)> = vec![
        (
            vec!["extended".into(), "--scene".into(), p(&traj)],
            "output.trajectory",
            "`extended`",
        ),
        (
            vec!["regime".into(), "--scene".into(), p(&traj)],
            "output.trajectory",
            "`regime`",
        ),
        (
            vec!["extended".into(), "--scene".into(), p(&times)],
            "output.force_field_times",
            "--field-times",
        ),
        (
            vec!["regime".into(), "--scene".into(), p(&sensors)],
            "sensors",
            "`regime`",
        ),
        (map("--scene", &sensors), "sensors", "`regime-map`"),
        (
            vec!["extended".into(), "--scene".into(), p(&lead)],
            "pulse",
            "`extended`",
        ),
        (
            map("--mark-scene", &traj),
            "output.trajectory",
            "`regime-map --mark-scene`",
        ),
        (
            vec![
                "ensemble".into(),
                "--scene".into(),
                p(&traj),
                "--mode".into(),
                "mr-si".into(),
                "--count".into(),
                "1".into(),
            ],
            "output.trajectory",
            "`ensemble`",
        ),
        (
            vec!["dissipation".into(), "--scene".into(), p(&times)],
            "output.force_field_times",
            "`dissipation`",
        ),
    ];
    let settling = write(
        d,
        "g.toml",
        &format!("{base}[settling]\nmethod = \"fire\"\n"),
    );
    cases.push((
        vec!["run".into(), p(&settling)],
        "settling",
        "`run` of a scene without [disorder]",
    ));
    cases.push((
        vec!["dissipation".into(), "--scene".into(), p(&settling)],
        "settling",
        "`dissipation`",
    ));
    for (args, field, who) in cases {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let e = expect(&a, d, 2);
        assert!(e.contains(&format!("error: {field}: ")), "{a:?}: {e}");
        assert!(e.contains(who), "{a:?}: {e}");
    }
}
