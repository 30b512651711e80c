//! Issue 21: one scene model for every subcommand, ratios and provenance in every summary, the
//! user's point on the map, help that names only its own options.
use clap::CommandFactory;
use granular_crystal::cli::Cli;

/// Every `--flag` a subcommand's long help names is one of that subcommand's own options (or a
/// global one): `run --help` and `paper --help` once described `--dt` and `--t-end`, which only
/// `crystal` has.
#[test]
fn help_names_only_own_options() {
    fn walk(cmd: &mut clap::Command, path: &str, global: &[String], bad: &mut Vec<String>) {
        let own: Vec<String> = cmd
            .get_arguments()
            .filter_map(|a| a.get_long().map(|l| format!("--{l}")))
            .chain(global.iter().cloned())
            .chain(["--help".to_string(), "--version".to_string()])
            .collect();
        let help = cmd.render_long_help().to_string();
        let bytes = help.as_bytes();
        let mut i = 0;
        while let Some(k) = help[i..].find("--") {
            let start = i + k;
            let mut end = start + 2;
            while end < bytes.len() && (bytes[end].is_ascii_alphanumeric() || bytes[end] == b'-') {
                end += 1;
            }
            let flag = help[start..end].trim_end_matches('-');
            if flag.len() > 2 && !own.iter().any(|o| o == flag) {
                bad.push(format!("{path}: {flag}"));
            }
            i = end;
        }
        let names: Vec<String> = cmd
            .get_subcommands()
            .map(|s| s.get_name().to_string())
            .collect();
        for n in names {
            let sub = cmd.find_subcommand_mut(&n).expect("listed");
            walk(sub, &format!("{path} {n}"), global, bad);
        }
    }
    let mut cmd = Cli::command();
    cmd.build();
    let global = vec!["--quiet".to_string()];
    let mut bad = Vec::new();
    walk(&mut cmd, "granular-crystal", &global, &mut bad);
    bad.sort();
    bad.dedup();
    assert!(
        bad.is_empty(),
        "help names options its command lacks: {bad:#?}"
    );
}

mod common;
use common::{gc, read_json, scene_path};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The brass spheres and aluminium cylinders of issue 21, as a user writes them.
const BRASS_AL: &str = r#"name = "brass-aluminium"
[materials.brass]
density = 8500.0
youngs_modulus = 100e9
poisson_ratio = 0.34
[materials.aluminium]
density = 2700.0
youngs_modulus = 70e9
poisson_ratio = 0.33
[lattice]
sphere_material = "brass"
cylinder_material = "aluminium"
[excitation]
striker_velocity = 0.73
"#;

/// The paper's steel-ptfe pair under user names with the built-ins' numbers (Table I).
const MY_STEEL_PTFE: &str = r#"name = "my-steel-ptfe"
[materials.mysteel]
density = 8000.0
youngs_modulus = 193e9
poisson_ratio = 0.30
[materials.myptfe]
density = 2200.0
youngs_modulus = 0.5e9
poisson_ratio = 0.46
[lattice]
sphere_material = "mysteel"
cylinder_material = "myptfe"
[excitation]
striker_velocity = 0.73
"#;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn ok(args: &[&str], cwd: &Path) -> String {
    let o = gc(args, cwd);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Exit 2 and one stderr line naming `field`.
fn refused(args: &[&str], cwd: &Path, field: &str) {
    let o = gc(args, cwd);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
    assert!(err.contains(field), "{args:?}: {err} does not name {field}");
    assert!(!err.contains("panicked"), "{err}");
}

/// The physics of a summary: every key but the run's name, timing and provenance labels.
fn physics(mut v: Value) -> Value {
    if let Value::Object(m) = &mut v {
        for k in [
            "scene",
            "system",
            "wall_time_s",
            "scene_as_run",
            "materials",
        ] {
            m.remove(k);
        }
    }
    v
}

/// `extended --scene FILE` runs the crystal `--system` runs (built-in names or the same numbers
/// under a user's names: identical to the last bit), and `regime --scene` answers in one line
/// with the run's regime and front.
#[test]
fn extended_and_regime_take_a_scene_file() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let mine = write(d, "mine.toml", MY_STEEL_PTFE);
    let base = ["extended", "--size", "16", "--no-figures", "-q"];
    let run = |extra: &[&str], out: &str| {
        let mut a: Vec<&str> = base.to_vec();
        a.extend_from_slice(extra);
        a.extend_from_slice(&["--out", out]);
        ok(&a, d);
        read_json(&d.join(out).join("summary.json"))
    };
    let flags = run(&["--system", "steel-ptfe"], "flags");
    let file = run(
        &["--scene", scene_path("steel-ptfe").to_str().unwrap()],
        "file",
    );
    let user = run(&["--scene", mine.to_str().unwrap()], "user");
    assert_eq!(physics(flags.clone()), physics(file));
    assert_eq!(physics(flags.clone()), physics(user.clone()));
    assert_eq!(
        user["scene_as_run"]["materials"]["sphere"]["name"],
        "mysteel"
    );
    // The ratios, against Table I by hand: 1.5 (sqrt2-1)^2 * 2200/8000 and 0.5/193.
    let m = 1.5 * (2f64.sqrt() - 1.0).powi(2) * 2200.0 / 8000.0;
    let m_got = flags["mass_ratio"].as_f64().unwrap();
    assert!((m_got / m - 1.0).abs() < 1e-12, "{m_got} vs {m}");
    let r = flags["cylinder_radius_m"].as_f64().unwrap();
    assert!((r / ((2f64.sqrt() - 1.0) * 9.525e-3) - 1.0).abs() < 1e-12);

    let brass = write(d, "brass.toml", BRASS_AL);
    let line = ok(
        &[
            "regime",
            "--scene",
            brass.to_str().unwrap(),
            "--size",
            "16",
            "--out",
            "rb",
        ],
        d,
    );
    assert_eq!(line.trim().lines().count(), 1, "{line}");
    let s = read_json(&d.join("rb/summary.json"));
    let regime = s["regime"].as_str().unwrap();
    let front = s["front_shape"].as_str().unwrap();
    assert!(
        line.starts_with("brass-aluminium: mass_ratio 0.0817"),
        "{line}"
    );
    assert!(
        line.contains(&format!("regime {regime}, front {front}")),
        "{line}"
    );
    assert!(line.contains("nearest regime threshold: "), "{line}");
}

/// What the extended crystal cannot run, a bad mark, an unknown material: exit 2, one line
/// naming the field.
#[test]
fn scene_and_mark_bad_inputs() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let with = |extra: &str| write(d, "s.toml", &format!("{BRASS_AL}{extra}"));
    let cases: [(&str, &str); 3] = [
        (
            "[disorder]\nsphere_tolerance = 1e-5\ncylinder_tolerance = 1e-5\n",
            "disorder",
        ),
        ("[boundaries]\nkind = \"box\"\n", "boundaries.kind"),
        ("[run]\nintegrator = \"rk4\"\n", "run.integrator"),
    ];
    for (extra, field) in cases {
        let f = with(extra);
        let file = f.to_str().unwrap();
        refused(&["extended", "--scene", file, "--size", "8"], d, field);
        // `regime` reads only the pair: the crystal's own choices are left aside.
        ok(&["regime", "--scene", file, "--size", "8", "--out", "r"], d);
    }
    let unknown = write(
        d,
        "u.toml",
        &BRASS_AL.replace(
            "cylinder_material = \"aluminium\"",
            "cylinder_material = \"alu\"",
        ),
    );
    for cmd in ["extended", "regime"] {
        refused(
            &[cmd, "--scene", unknown.to_str().unwrap()],
            d,
            "lattice.cylinder_material",
        );
    }
    let map = [
        "regime-map",
        "--mass-ratios",
        "0.1",
        "--stiffness-ratios",
        "1",
        "--size",
        "8",
    ];
    for bad in ["x", "x=1", "=1,2", "x=1,-2", "x=nan,1", "x=1,inf", "x=a,b"] {
        let mut a = map.to_vec();
        a.extend_from_slice(&["--mark", bad]);
        refused(&a, d, "--mark");
    }
    let mut a = map.to_vec();
    a.extend_from_slice(&["--mark-scene", unknown.to_str().unwrap()]);
    refused(&a, d, "lattice.cylinder_material");
    refused(
        &[
            "ensemble",
            "--scene",
            with("").to_str().unwrap(),
            "--mode",
            "mr-si",
        ],
        d,
        "disorder.sphere_tolerance",
    );
}

/// `regime-map --scene FILE` over a user's spheres with steel's numbers gives the points of
/// `--sphere-material steel`; marks change no point.
#[test]
fn regime_map_takes_a_scene_file_and_marks() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let mine = write(d, "mine.toml", MY_STEEL_PTFE);
    let brass = write(d, "brass.toml", BRASS_AL);
    let map = [
        "regime-map",
        "--mass-ratios",
        "0.1,1",
        "--stiffness-ratios",
        "0.5",
        "--size",
        "12",
        "--no-figures",
        "-q",
    ];
    let mut a = map.to_vec();
    a.extend_from_slice(&["--out", "flags"]);
    ok(&a, d);
    let mut b = map.to_vec();
    b.extend_from_slice(&[
        "--out",
        "file",
        "--scene",
        mine.to_str().unwrap(),
        "--mark",
        "me=0.3,0.5",
        "--mark-scene",
        brass.to_str().unwrap(),
    ]);
    ok(&b, d);
    let csv = |dir: &str| std::fs::read_to_string(d.join(dir).join("regime_map.csv")).unwrap();
    // The CSV holds ratios, labels and metrics (no timing): equal to the last digit.
    assert_eq!(csv("flags"), csv("file"));
    let spec = read_json(&d.join("file/map.json"));
    assert_eq!(spec["sphere_material"], "mysteel");
    assert_eq!(spec["sphere"]["density"], 8000.0);
    // A built-in map's map.json has no `sphere` key (older folders resume).
    assert!(read_json(&d.join("flags/map.json")).get("sphere").is_none());
}

/// `ensemble --scene FILE` and `paper --scene FILE` run what `--system` runs.
#[test]
fn ensemble_and_paper_take_a_scene_file() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let file = scene_path("delrin-ptfe");
    let e = [
        "ensemble",
        "--mode",
        "mr-si",
        "--count",
        "1",
        "--no-figures",
        "-q",
    ];
    let mut a = e.to_vec();
    a.extend_from_slice(&["--system", "delrin-ptfe", "--out", "ef"]);
    ok(&a, d);
    let mut b = e.to_vec();
    b.extend_from_slice(&["--scene", file.to_str().unwrap(), "--out", "es"]);
    ok(&b, d);
    for job in ["members/000", "ideal-box", "ideal"] {
        let f = read_json(&d.join("ef").join(job).join("summary.json"));
        let s = read_json(&d.join("es").join(job).join("summary.json"));
        let strip = |mut v: Value| {
            v = physics(v);
            if let Value::Object(m) = &mut v {
                m.remove("settled");
            }
            v
        };
        assert_eq!(strip(f.clone()), strip(s), "{job}");
        let boxed = job != "ideal";
        assert_eq!(f["boundaries"], if boxed { "box" } else { "free" }, "{job}");
        assert_eq!(f.get("box").is_some(), boxed, "{job}");
    }
    ok(
        &["paper", "--ideal-only", "--no-figures", "-q", "--out", "pf"],
        d,
    );
    ok(
        &[
            "paper",
            "--ideal-only",
            "--no-figures",
            "-q",
            "--out",
            "ps",
            "--scene",
            file.to_str().unwrap(),
        ],
        d,
    );
    let f = read_json(&d.join("pf/delrin-ptfe/summary.json"));
    let s = read_json(&d.join("ps/delrin-ptfe/summary.json"));
    assert_eq!(physics(f), physics(s));
    assert!(!d.join("ps/steel-steel").exists());
}

/// The summary's mass ratio is the assembled crystal's own m_c/m_s (an independent route: the
/// bodies' masses), for a user's pair.
#[test]
fn mass_ratio_is_the_assembled_masses_ratio() {
    use granular_crystal::model::scene::Scene;
    let scene = Scene::from_toml(BRASS_AL, "brass")
        .unwrap()
        .resolve()
        .unwrap();
    let a = granular_crystal::model::assemble::assemble(&scene).unwrap();
    let inv = a.state.inv_mass();
    let species = a.state.species();
    let mass = |sp: u32| 1.0 / inv[species.iter().position(|&s| s == sp).unwrap()];
    let (ms, mc) = (mass(dem_lattices::SPHERE), mass(dem_lattices::CYLINDER));
    let q =
        granular_crystal::model::ratios::Ratios::of(&scene.sphere, &scene.cylinder, scene.radius);
    assert!(
        (q.mass_ratio / (mc / ms) - 1.0).abs() < 1e-12,
        "{} vs {}",
        q.mass_ratio,
        mc / ms
    );
    assert_eq!(q.stiffness_ratio, 70.0 / 100.0);
}

/// `dissipation --scene FILE` gives the `--system`-less study's entries of that system, and
/// refuses a scene with its own damping.
#[test]
fn dissipation_takes_a_scene_file() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    ok(&["dissipation", "-q", "--out", "all"], d);
    let file = scene_path("delrin-steel");
    ok(
        &[
            "dissipation",
            "-q",
            "--out",
            "one",
            "--scene",
            file.to_str().unwrap(),
        ],
        d,
    );
    let all = read_json(&d.join("all/dissipation.json"));
    let one = read_json(&d.join("one/dissipation.json"));
    let of = |v: &Value| -> Vec<Value> {
        v["systems"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|s| s["system"] == "delrin-steel")
            .cloned()
            .collect()
    };
    assert_eq!(of(&all).len(), 4);
    assert_eq!(of(&all), of(&one));
    assert_eq!(all["chain"], one["chain"]);
    let damped = write(
        d,
        "damped.toml",
        &format!("{BRASS_AL}[damping]\nmodel = \"tsuji\"\nrestitution = 0.9\n"),
    );
    refused(
        &[
            "dissipation",
            "--scene",
            damped.to_str().unwrap(),
            "--out",
            "x",
        ],
        d,
        "damping",
    );
    assert!(!d.join("x").exists());
}

/// The chain's summary says how it was made too (the crystal's and the extended crystal's are
/// checked above through `scene_as_run`'s material names).
#[test]
fn chain_summary_carries_its_scene() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    ok(
        &[
            "chain",
            "--n",
            "12",
            "--material",
            "delrin",
            "--out",
            "c",
            "-q",
        ],
        d,
    );
    let s = read_json(&d.join("c/summary.json"));
    let m = &s["scene_as_run"]["materials"]["sphere"];
    assert_eq!(m["name"], "delrin");
    assert_eq!(m["density_kg_m3"], 1400.0);
    assert_eq!(s["scene_as_run"]["lattice"]["n"], 12);
    assert_eq!(s["scene_as_run"]["run"]["dt_s"], "automatic");
}
