//! End-to-end tests of the command-line contract, running the built binary.
use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::{BIN, gc, read_json, scene_path};

const SENSORS: [&str; 11] = [
    "X8Y10", "X8Y7", "X8Y4", "X8Y14", "X12Y10", "X16Y10", "X8Y11", "X4Y10", "X4Y11", "X4Y8", "X6Y6",
];

/// `crystal` writes summary.json and sensors.csv with the contracted keys and columns, plus the
/// figures; the CSV has one row per recorded step.
#[test]
fn crystal_contract() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = gc(
        &[
            "crystal",
            "--system",
            "delrin-ptfe",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = read_json(&out.join("summary.json"));
    for key in [
        "system",
        "integrator",
        "dt_s",
        "t_end_s",
        "steps",
        "wall_time_s",
        "energy_error",
        "front_shape",
        "sensors",
    ] {
        assert!(s.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(s["system"], "delrin-ptfe");
    assert_eq!(s["integrator"], "verlet");
    assert_eq!(s["front_shape"], "triangular");
    assert!(s["energy_error"].as_f64().unwrap() < 1e-3);
    assert!(s["wall_time_s"].as_f64().unwrap() > 0.0);
    let sensors = s["sensors"].as_array().unwrap();
    let names: Vec<&str> = sensors
        .iter()
        .map(|v| v["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, SENSORS);
    for v in sensors {
        for key in [
            "name",
            "x",
            "y",
            "peak_accel_m_s2",
            "peak_time_s",
            "arrival_time_s",
        ] {
            assert!(v.get(key).is_some(), "sensor lacks {key}");
        }
        assert!(v["peak_accel_m_s2"].as_f64().unwrap() > 0.0);
    }
    assert_eq!(sensors[0]["x"], 8);
    assert_eq!(sensors[0]["y"], 10);
    let csv = std::fs::read_to_string(out.join("sensors.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    let mut want = vec!["t_s".to_string()];
    for n in SENSORS {
        want.push(format!("{n}_ax"));
        want.push(format!("{n}_ay"));
    }
    assert_eq!(header, want.join(","));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    let steps = s["steps"].as_u64().unwrap() as usize;
    assert_eq!(
        rows.len(),
        steps + 1,
        "one row per step, the impact included"
    );
    assert!(rows.iter().all(|r| r.len() == want.len()));
    assert_eq!(rows[0][0], 0.0);
    let dt = s["dt_s"].as_f64().unwrap();
    assert!((rows[1][0] - dt).abs() < 1e-12 * dt.max(1.0));
    assert!((rows[steps][0] - s["t_end_s"].as_f64().unwrap()).abs() < 1e-9);
    // The reported X8Y10 peak is the CSV's leading pulse: the first sampled local maximum of |a|
    // reaching half the largest |a| (up to the parabolic refinement, which only raises it slightly).
    let peak = sensors[0]["peak_accel_m_s2"].as_f64().unwrap();
    let m: Vec<f64> = rows.iter().map(|r| r[1].hypot(r[2])).collect();
    let global = m.iter().cloned().fold(0.0, f64::max);
    let i = (1..m.len() - 1)
        .find(|&i| m[i] >= 0.5 * global && m[i] >= m[i - 1] && m[i] > m[i + 1])
        .unwrap();
    let sampled = m[i];
    assert!(
        peak >= sampled * (1.0 - 1e-12) && peak < sampled * 1.01,
        "{peak} vs {sampled}"
    );
    for f in [
        "traces_config1_ax",
        "peaks_x1",
        "peaks_x2",
        "peaks_x3",
        "force_field",
    ] {
        for ext in ["svg", "png"] {
            assert!(
                out.join("figures").join(format!("{f}.{ext}")).is_file(),
                "missing {f}.{ext}"
            );
        }
    }
    assert!(out.join("force_field.csv").is_file());
    // Nothing else is left behind (no staging folders).
    let hidden: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(hidden.is_empty());
}

/// The speed-comparison run of the LAMMPS peer: fixed dt and end time.
#[test]
fn crystal_fixed_dt_and_end_time() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("o");
    let o = gc(
        &[
            "crystal",
            "--system",
            "steel-steel",
            "--dt",
            "1e-6",
            "--t-end",
            "2e-3",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--no-figures",
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = read_json(&out.join("summary.json"));
    assert_eq!(s["steps"], 2000);
    assert_eq!(s["dt_s"].as_f64().unwrap(), 1e-6);
    assert!((s["t_end_s"].as_f64().unwrap() - 2e-3).abs() < 1e-12);
    assert_eq!(s["stop_reason"], "t_end");
    assert!(s["energy_error"].as_f64().unwrap() < 1e-2);
}

/// Each shipped scene reproduces the `crystal` run exactly: identical sensors.csv.
#[test]
fn scene_files_reproduce_crystal_runs() {
    let tmp = tempfile::tempdir().unwrap();
    for system in ["steel-ptfe", "delrin-ptfe", "steel-steel", "delrin-steel"] {
        let a = tmp.path().join(format!("{system}-crystal"));
        let b = tmp.path().join(format!("{system}-scene"));
        let o = gc(
            &[
                "crystal",
                "--system",
                system,
                "--out",
                a.to_str().unwrap(),
                "--quiet",
                "--no-figures",
            ],
            tmp.path(),
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let scene = scene_path(system);
        let o = gc(
            &[
                "run",
                scene.to_str().unwrap(),
                "--out",
                b.to_str().unwrap(),
                "--quiet",
                "--no-figures",
            ],
            tmp.path(),
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let (ca, cb) = (
            std::fs::read(a.join("sensors.csv")).unwrap(),
            std::fs::read(b.join("sensors.csv")).unwrap(),
        );
        assert!(ca == cb, "{system}: sensors.csv differ");
        let (sa, sb) = (
            read_json(&a.join("summary.json")),
            read_json(&b.join("summary.json")),
        );
        assert_eq!(sa["sensors"], sb["sensors"]);
        assert_eq!(sa["dt_s"], sb["dt_s"]);
    }
}

/// `chain` writes the wave speed, the peak force and where they were measured, and chain.csv.
#[test]
fn chain_contract() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("chain");
    let o = gc(
        &[
            "chain",
            "--n",
            "30",
            "--material",
            "steel",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = read_json(&out.join("summary.json"));
    let v = s["wave_speed_m_s"].as_f64().unwrap();
    let f = s["peak_force_n"].as_f64().unwrap();
    assert!(v > 100.0 && v < 2000.0 && f > 0.0);
    assert_eq!(
        s["measured_between"]["contacts"],
        serde_json::json!([10, 20])
    );
    let csv = std::fs::read_to_string(out.join("chain.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("t_s,v0_m_s,v1_m_s"));
    assert!(header.ends_with("f29_30_n"));
    assert_eq!(header.split(',').count(), 1 + 31 + 30);
}

/// A trajectory is written on request, in either format, and reads back with one frame per
/// interval, every particle (striker included) in each.
#[test]
fn trajectory_output() {
    let tmp = tempfile::tempdir().unwrap();
    for (format, file) in [("lammps", "trajectory.dump"), ("extxyz", "trajectory.xyz")] {
        let out = tmp.path().join(format);
        let o = gc(
            &[
                "crystal",
                "--system",
                "steel-steel",
                "--t-end",
                "1e-4",
                "--trajectory",
                format,
                "--trajectory-every",
                "50",
                "--out",
                out.to_str().unwrap(),
                "--quiet",
                "--no-figures",
            ],
            tmp.path(),
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let s = read_json(&out.join("summary.json"));
        let steps = s["steps"].as_u64().unwrap() as usize;
        let path = out.join(file);
        let frames = if format == "lammps" {
            dem_viz::trajectory::read_lammps_dump(&path).unwrap()
        } else {
            dem_viz::trajectory::read_ext_xyz(&path).unwrap()
        };
        assert_eq!(frames.len(), steps / 50 + 1, "{format}");
        let (first, last) = (&frames[0], &frames[frames.len() - 1]);
        assert_eq!(first.x.len(), 20 * 20 + 19 * 19 + 1);
        assert_eq!(first.step, 0);
        // The striker is the last particle: it moves at 0.73 m/s at the impact; nothing is loaded
        // (beyond rounding-level overlaps of the touching lattice, ~1e-19 m).
        assert_eq!(*first.vx.last().unwrap(), 0.73);
        assert!(
            first.force.iter().all(|&f| f < 1e-9),
            "{:?}",
            first.force.iter().cloned().fold(0.0, f64::max)
        );
        assert_eq!(last.step as usize, (steps / 50) * 50);
        assert!(last.force.iter().any(|&f| f > 0.0));
    }
}

/// Runs a bad command and checks: exit code 2, a one-line message naming `field`, no panic and
/// no files in the output folder.
fn bad(args: &[&str], field: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut all: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    if !args.contains(&"--out") && args.first() != Some(&"--quiet") {
        all.push("--out".into());
        all.push(out.to_str().unwrap().into());
    }
    all.push("--quiet".into());
    let refs: Vec<&str> = all.iter().map(|s| s.as_str()).collect();
    let o = gc(&refs, tmp.path());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: not one line: {err}"
    );
    assert!(err.starts_with("error: "), "{err}");
    assert!(
        err.contains(field),
        "{args:?}: message does not name {field}: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    let leftover = std::fs::read_dir(&out).map(|d| d.count()).unwrap_or(0);
    assert_eq!(leftover, 0, "{args:?}: files left in the output folder");
    assert!(
        !tmp.path().join("results").exists(),
        "{args:?}: wrote results/"
    );
}

fn write_scene(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("scene.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn bad_inputs_on_the_command_line() {
    bad(&["crystal", "--system", "steel-wood"], "--system");
    for tol in ["0", "0.2", "-1e-3", "nan", "fast"] {
        bad(
            &["crystal", "--system", "steel-steel", "--accuracy", tol],
            "--accuracy",
        );
    }
    bad(
        &[
            "chain",
            "--n",
            "40",
            "--material",
            "steel",
            "--accuracy",
            "1",
        ],
        "--accuracy",
    );
    bad(
        &[
            "ensemble",
            "--system",
            "steel-steel",
            "--mode",
            "mr-si",
            "--settling",
            "anneal",
        ],
        "--settling",
    );
    bad(
        &[
            "crystal",
            "--system",
            "steel-steel",
            "--integrator",
            "euler",
        ],
        "--integrator",
    );
    bad(
        &["crystal", "--system", "steel-steel", "--dt", "-1e-7"],
        "--dt",
    );
    bad(&["crystal", "--system", "steel-steel", "--dt", "0"], "--dt");
    // A step so small that the run would never finish is refused before anything runs; an
    // absurd striker speed is refused earlier, by the overlap bound (issue 27), naming the speed.
    bad(
        &["crystal", "--system", "steel-steel", "--dt", "1e-15"],
        "dt",
    );
    bad(
        &[
            "crystal",
            "--system",
            "steel-steel",
            "--striker-velocity",
            "1e300",
        ],
        "excitation.striker_velocity: 1e300 m/s is invalid (allowed: at most 27.79 m/s",
    );
    bad(
        &[
            "chain",
            "--n",
            "40",
            "--material",
            "steel",
            "--striker-velocity",
            "1e300",
        ],
        "--striker-velocity: 1e300 m/s is invalid (allowed: at most",
    );
    bad(
        &["crystal", "--system", "steel-steel", "--dt", "NaN"],
        "--dt",
    );
    bad(
        &["crystal", "--system", "steel-steel", "--t-end", "inf"],
        "--t-end",
    );
    bad(
        &["crystal", "--system", "steel-steel", "--t-end", "abc"],
        "--t-end",
    );
    bad(
        &[
            "crystal",
            "--system",
            "steel-steel",
            "--striker-velocity",
            "-0.7",
        ],
        "--striker-velocity",
    );
    bad(
        &["crystal", "--system", "steel-steel", "--sensor", "X21Y5"],
        "--sensor",
    );
    bad(
        &["crystal", "--system", "steel-steel", "--sensor", "X3Y0"],
        "--sensor",
    );
    bad(
        &["crystal", "--system", "steel-steel", "--sensor", "Y3X4"],
        "--sensor",
    );
    bad(
        &["crystal", "--system", "steel-steel", "--ny", "15"],
        "--ny",
    );
    bad(
        &[
            "crystal",
            "--system",
            "steel-steel",
            "--box",
            "--wall-material",
            "wood",
        ],
        "--wall-material",
    );
    bad(
        &["chain", "--n", "30", "--material", "unobtainium"],
        "--material",
    );
    bad(&["chain", "--n", "3", "--material", "steel"], "--n");
    bad(
        &["chain", "--n", "30", "--material", "ptfe"],
        "--striker-velocity",
    );
    bad(
        &[
            "chain",
            "--n",
            "30",
            "--material",
            "steel",
            "--striker-velocity",
            "inf",
        ],
        "--striker-velocity",
    );
    bad(&["crystal"], "--system");
}

#[test]
fn bad_scene_files() {
    let tmp = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(scene_path("steel-steel")).unwrap();
    let cases: Vec<(String, &str)> = vec![
        (
            base.replace("sphere_material = \"steel\"", "sphere_material = \"wood\""),
            "lattice.sphere_material",
        ),
        (base.replace("# dt = 5e-7", "dt = -5e-7"), "run.dt"),
        (base.replace("# t_end = 2e-3", "t_end = nan"), "run.t_end"),
        (
            base.replace("striker_velocity = 0.73", "striker_velocity = -1.0"),
            "excitation.striker_velocity",
        ),
        (
            base.replace("extra = []", "extra = [\"X25Y1\"]"),
            "sensors.extra",
        ),
        (base.replace("nx = 20 ", "nx = 1 "), "lattice.nx"),
        (
            base.replace("[run]", "[run]\naccuracy = 0.5"),
            "run.accuracy",
        ),
        (
            format!("{base}\n[settling]\nmethod = \"anneal\"\n"),
            "method",
        ),
        (
            format!("{base}\n[settling.fire]\nf_inc = 3.0\n"),
            "settling.fire.f_inc",
        ),
        (
            format!("{base}\n[settling.fire]\ndt_max = 1.5\n"),
            "settling.fire.dt_max",
        ),
        (
            base.replace("integrator = \"verlet\"", "integrator = \"leapfrog\""),
            "run.integrator",
        ),
        (
            base.replace("kind = \"free\"", "kind = \"periodic\""),
            "boundaries.kind",
        ),
        (base.replace("nx = 20 ", "nx = \"twenty\" "), "scene"),
        (base.replace("[run]", "[run\n"), "scene"),
        (base.replace("[run]", "[run]\ntimestep = 1e-7"), "timestep"),
        (
            base.replace("name = \"steel-steel\"", "name = \"../escape\""),
            "name",
        ),
        (
            format!(
                "{base}\n[materials.steel]\ndensity = 1.0\nyoungs_modulus = 1.0\npoisson_ratio = 0.3\n"
            ),
            "materials.steel",
        ),
        (
            base.replace(
                "cylinder_material = \"steel\"",
                "cylinder_material = \"rubber\"",
            ) + "\n[materials.rubber]\ndensity = 1100.0\nyoungs_modulus = -1e6\npoisson_ratio = 0.49\n",
            "materials.rubber.youngs_modulus",
        ),
    ];
    for (text, field) in cases {
        let p = write_scene(tmp.path(), &text);
        bad(&["run", p.to_str().unwrap()], field);
    }
    // Missing file.
    bad(
        &["run", tmp.path().join("nope.toml").to_str().unwrap()],
        "scene",
    );
    // A user-defined material is accepted (at 0.5 m/s: at 0.73 m/s a steel sphere would indent
    // a rubber intruder by 6.4 % of its radius, beyond Hertz's small strain, refused since
    // issue 27).
    let ok = base
        .replace(
            "cylinder_material = \"steel\"",
            "cylinder_material = \"rubber\"",
        )
        .replace("striker_velocity = 0.73", "striker_velocity = 0.5")
        .replace("# t_end = 2e-3", "t_end = 1e-4")
        + "\n[materials.rubber]\ndensity = 1100.0\nyoungs_modulus = 5e6\npoisson_ratio = 0.49\n";
    let p = write_scene(tmp.path(), &ok);
    let out = tmp.path().join("ok");
    let o = gc(
        &[
            "run",
            p.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--no-figures",
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn unwritable_output_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("a-file");
    std::fs::write(&file, b"x").unwrap();
    let below = file.join("sub");
    for out in [&file, &below] {
        let o = gc(
            &[
                "crystal",
                "--system",
                "steel-steel",
                "--out",
                out.to_str().unwrap(),
                "--quiet",
            ],
            tmp.path(),
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains("--out"), "{err}");
    }
    assert_eq!(std::fs::read(&file).unwrap(), b"x");
}

/// With no arguments the tool runs the paper's whole study into ./results/ (ideal crystals, MR-SI
/// and SR-MI ensembles of 15, three SR-MI for steel-steel) and prints the table with the ensemble
/// columns; the results do not depend on the number of threads (compared with a one-thread
/// `paper --count 2` run: the ideal crystals and the first two members of every ensemble).
#[test]
fn no_arguments_reproduces_the_paper_independently_of_threads() {
    let tmp = tempfile::tempdir().unwrap();
    let o = gc(&[], tmp.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8_lossy(&o.stdout);
    for (system, shape) in [
        ("steel-ptfe", "directional"),
        ("delrin-ptfe", "triangular"),
        ("steel-steel", "circular"),
        ("delrin-steel", "squared"),
    ] {
        assert!(
            table
                .lines()
                .any(|l| l.starts_with(system) && l.contains(shape)),
            "table lacks {system} {shape}:\n{table}"
        );
        assert!(
            tmp.path()
                .join("results")
                .join(system)
                .join("figures/peaks_x1.svg")
                .is_file()
        );
    }
    assert!(table.contains("X16Y10"));
    assert!(table.contains("MR-SI peak") && table.contains("SR-MI peak"));
    assert!(tmp.path().join("results/front_shapes.png").is_file());
    let ensembles = |system: &str| -> Vec<&'static str> {
        if system == "steel-steel" {
            vec!["mr-si", "sr-mi-r0", "sr-mi-r1", "sr-mi-r2"]
        } else {
            vec!["mr-si", "sr-mi-r0"]
        }
    };
    for system in ["steel-ptfe", "delrin-ptfe", "steel-steel", "delrin-steel"] {
        let dir = tmp.path().join("results").join(system);
        for e in ensembles(system) {
            let j: serde_json::Value = serde_json::from_str(
                &std::fs::read_to_string(dir.join(e).join("ensemble.json")).unwrap(),
            )
            .unwrap();
            assert_eq!(j["count"], 15, "{system} {e}");
        }
        assert!(dir.join("figures/disorder_peaks_x1.png").is_file());
    }
    assert!(
        tmp.path()
            .join("results/steel-steel/figures/disorder_sr_mi_x1.png")
            .is_file()
    );
    let one = tmp.path().join("one-thread");
    let o = Command::new(BIN)
        .args([
            "paper",
            "--no-figures",
            "--quiet",
            "--count",
            "2",
            "--out",
            one.to_str().unwrap(),
        ])
        .env("RAYON_NUM_THREADS", "1")
        .current_dir(tmp.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for system in ["steel-ptfe", "delrin-ptfe", "steel-steel", "delrin-steel"] {
        let a = std::fs::read(tmp.path().join("results").join(system).join("sensors.csv")).unwrap();
        let b = std::fs::read(one.join(system).join("sensors.csv")).unwrap();
        assert!(a == b, "{system}: results depend on the thread count");
        for e in ensembles(system) {
            for k in ["000", "001"] {
                let sensors = |root: &Path| -> serde_json::Value {
                    let p = root.join(system).join(e).join("members").join(k);
                    let v: serde_json::Value = serde_json::from_str(
                        &std::fs::read_to_string(p.join("summary.json")).unwrap(),
                    )
                    .unwrap();
                    v["sensors"].clone()
                };
                assert_eq!(
                    sensors(&tmp.path().join("results")),
                    sensors(&one),
                    "{system} {e} member {k}: results depend on the thread count"
                );
            }
        }
    }
}

/// A run that fails midway (an unstable step: ω dt ≫ 2) exits with 1 and leaves nothing behind,
/// neither in a new folder nor in an existing one.
#[test]
fn failed_run_leaves_no_files() {
    let tmp = tempfile::tempdir().unwrap();
    let fresh = tmp.path().join("fresh");
    let existing = tmp.path().join("existing");
    std::fs::create_dir(&existing).unwrap();
    for out in [&fresh, &existing] {
        let o = gc(
            &[
                "crystal",
                "--system",
                "steel-steel",
                "--dt",
                "5e-5",
                "--trajectory",
                "extxyz",
                "--out",
                out.to_str().unwrap(),
                "--quiet",
            ],
            tmp.path(),
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains("energy"), "{err}");
    }
    assert!(!fresh.exists());
    assert_eq!(std::fs::read_dir(&existing).unwrap().count(), 0);
}
