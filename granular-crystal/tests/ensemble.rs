//! The `ensemble` command and `run` with a `[disorder]` section: the output contract, statistics
//! against the members' own files, thread-count independence, resume after an interruption,
//! refusal of changed parameters, and bad input. Small counts keep the suite short; the lattice is
//! the paper's 20 × 20 (the ensembles always run at full size).
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{BIN, read_json, scene_path};

fn gc_env(args: &[&str], threads: Option<&str>) -> Output {
    let mut c = Command::new(BIN);
    c.args(args);
    if let Some(t) = threads {
        c.env("RAYON_NUM_THREADS", t);
    }
    c.output().expect("binary runs")
}

fn gc(args: &[&str]) -> Output {
    gc_env(args, None)
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "exit {:?}: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
}

fn ensemble_args<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec!["ensemble", "--quiet", "--no-figures", "--out", out];
    v.extend_from_slice(extra);
    v
}

/// The statistics' inputs, per sensor: (peak, arrival rel) of every member, read from the
/// members' summaries.
fn member_values(dir: &Path, count: usize, sensor: &str) -> Vec<(f64, f64)> {
    (0..count)
        .map(|k| {
            let s = read_json(&dir.join(format!("members/{k:03}/summary.json")));
            let e = s["sensors"]
                .as_array()
                .unwrap()
                .iter()
                .find(|e| e["name"] == sensor)
                .unwrap()
                .clone();
            (
                e["peak_accel_m_s2"].as_f64().unwrap(),
                e["arrival_rel_x8y10_s"].as_f64().unwrap(),
            )
        })
        .collect()
}

fn sensor<'a>(e: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    e["sensors"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == name)
        .unwrap_or_else(|| panic!("no sensor {name}"))
}

/// MR-SI: ensemble.json and the members' summaries carry the contracted keys; each sensor's mean,
/// sample std, min and max equal an independent computation from the members' own summaries
/// (relative 1e-12); members differ from each other (the disorder is there).
#[test]
fn mr_si_contract_and_statistics() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("mr");
    let o = gc(&ensemble_args(
        out.to_str().unwrap(),
        &[
            "--system",
            "steel-steel",
            "--mode",
            "mr-si",
            "--count",
            "3",
            "--seed",
            "7",
        ],
    ));
    ok(&o);
    let e = read_json(&out.join("ensemble.json"));
    assert_eq!(e["system"], "steel-steel");
    assert_eq!(e["mode"], "mr-si");
    assert_eq!(e["count"], 3);
    assert_eq!(e["seed"], 7);
    assert_eq!(e["distribution"], "normal");
    let sensors = e["sensors"].as_array().unwrap();
    assert_eq!(sensors.len(), 11);
    for s in sensors {
        for k in [
            "name",
            "x",
            "y",
            "peak_accel_mean_m_s2",
            "peak_accel_std_m_s2",
            "arrival_rel_mean_s",
            "arrival_rel_std_s",
            "ideal_peak_accel_m_s2",
            "ideal_box_peak_accel_m_s2",
        ] {
            assert!(s.get(k).is_some(), "sensor entry lacks {k}");
        }
    }
    let ideal_keys: Vec<String> = read_json(&out.join("ideal/summary.json"))
        .as_object()
        .unwrap()
        .keys()
        .cloned()
        .collect();
    for k in 0..3 {
        let m = read_json(&out.join(format!("members/{k:03}/summary.json")));
        for key in &ideal_keys {
            if key != "kind" {
                assert!(m.get(key).is_some(), "member {k} lacks {key}");
            }
        }
        for key in [
            "open_contacts",
            "largest_gap_m",
            "precompressed_contacts",
            "settling_steps",
        ] {
            assert!(
                m["settled"].get(key).is_some(),
                "member {k} settled lacks {key}"
            );
        }
        assert_eq!(m["realization"], k);
    }
    for name in ["X8Y10", "X8Y4", "X12Y10"] {
        let v = member_values(&out, 3, name);
        let s = sensor(&e, name);
        for (idx, key) in [(0, "peak_accel"), (1, "arrival_rel")] {
            let x: Vec<f64> = v.iter().map(|p| if idx == 0 { p.0 } else { p.1 }).collect();
            let mean = x.iter().sum::<f64>() / 3.0;
            let std = (x.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / 2.0).sqrt();
            let unit = if idx == 0 { "m_s2" } else { "s" };
            let close = |got: &serde_json::Value, want: f64| {
                let g = got.as_f64().unwrap();
                assert!(
                    (g - want).abs() <= 1e-12 * want.abs().max(1e-9),
                    "{name} {key}: {g} vs {want}"
                );
            };
            close(&s[format!("{key}_mean_{unit}")], mean);
            close(&s[format!("{key}_std_{unit}")], std);
            close(
                &s[format!("{key}_min_{unit}")],
                x.iter().copied().fold(f64::INFINITY, f64::min),
            );
            close(
                &s[format!("{key}_max_{unit}")],
                x.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            );
        }
        assert!(
            v[0].0 != v[1].0 && v[1].0 != v[2].0,
            "{name}: members identical: {v:?}"
        );
    }
}

/// Zero tolerance: every member is the ideal reference in the box, so the peaks' std is 0 and
/// the mean equals the box ideal's peak exactly.
#[test]
fn zero_tolerance_members_are_the_box_ideal() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("zero");
    let o = gc(&ensemble_args(
        out.to_str().unwrap(),
        &[
            "--system",
            "steel-ptfe",
            "--mode",
            "mr-si",
            "--count",
            "2",
            "--tolerance-scale",
            "0",
        ],
    ));
    ok(&o);
    let e = read_json(&out.join("ensemble.json"));
    for s in e["sensors"].as_array().unwrap() {
        assert_eq!(
            s["peak_accel_std_m_s2"].as_f64(),
            Some(0.0),
            "{}",
            s["name"]
        );
        assert_eq!(
            s["peak_accel_mean_m_s2"], s["ideal_box_peak_accel_m_s2"],
            "{}",
            s["name"]
        );
    }
}

/// SR-MI: one realization, impacts numbered in order; the realization is the one asked for.
#[test]
fn sr_mi_members() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sr");
    let o = gc(&ensemble_args(
        out.to_str().unwrap(),
        &[
            "--system",
            "steel-ptfe",
            "--mode",
            "sr-mi",
            "--count",
            "2",
            "--realization",
            "3",
        ],
    ));
    ok(&o);
    let e = read_json(&out.join("ensemble.json"));
    assert_eq!(e["mode"], "sr-mi");
    assert_eq!(e["realization"], 3);
    for j in 0..2 {
        let m = read_json(&out.join(format!("members/{j:03}/summary.json")));
        assert_eq!(m["realization"], 3);
        assert_eq!(m["impact"], j);
    }
}

fn sensors_of(dir: &Path) -> serde_json::Value {
    let mut e = read_json(&dir.join("ensemble.json"));
    // Settling wall times differ between runs; the physics does not.
    e["settled"] = serde_json::Value::Null;
    e
}

/// One thread and two threads give identical ensemble.json (every statistic, exactly).
#[test]
fn same_results_for_one_and_two_threads() {
    let tmp = tempfile::tempdir().unwrap();
    let mut results = Vec::new();
    for t in ["1", "2"] {
        let out = tmp.path().join(format!("t{t}"));
        let o = gc_env(
            &ensemble_args(
                out.to_str().unwrap(),
                &["--system", "steel-ptfe", "--mode", "mr-si", "--count", "3"],
            ),
            Some(t),
        );
        ok(&o);
        results.push(sensors_of(&out));
    }
    assert_eq!(results[0], results[1]);
}

/// Killing a run after its first member and running the same command again resumes: finished
/// members are kept (not rewritten) and the result equals that of an uninterrupted run. Changed
/// parameters in the same folder are refused (exit 2, naming the changed field) and leave the old
/// results in place; --restart starts over.
#[test]
fn resume_after_kill_and_refuse_changed_parameters() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("resume");
    let o = out.to_str().unwrap();
    let args = ensemble_args(
        o,
        &["--system", "steel-ptfe", "--mode", "mr-si", "--count", "5"],
    );
    kill_after_first_member(&args, &out, 5);
    let first = out.join("members/000/summary.json");
    assert!(!out.join("ensemble.json").exists());
    let kept = std::fs::read(&first).unwrap();
    ok(&gc_env(&args, Some("1")));
    assert_eq!(
        std::fs::read(&first).unwrap(),
        kept,
        "finished member was recomputed"
    );
    let resumed = sensors_of(&out);

    let fresh = tmp.path().join("fresh");
    ok(&gc(&ensemble_args(
        fresh.to_str().unwrap(),
        &["--system", "steel-ptfe", "--mode", "mr-si", "--count", "5"],
    )));
    assert_eq!(resumed, sensors_of(&fresh));

    // Changed parameters: refused, old results untouched.
    let changed = ensemble_args(
        o,
        &[
            "--system",
            "steel-ptfe",
            "--mode",
            "mr-si",
            "--count",
            "5",
            "--seed",
            "9",
        ],
    );
    let r = gc(&changed);
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("--out") && err.contains("disorder.seed"),
        "{err}"
    );
    assert!(err.contains("--restart"), "{err}");
    assert_eq!(std::fs::read(&first).unwrap(), kept);
    // --restart: starts over with the new parameters.
    let mut restart = changed.clone();
    restart.push("--restart");
    ok(&gc(&restart));
    assert_eq!(read_json(&out.join("ensemble.json"))["seed"], 9);
    assert_ne!(std::fs::read(&first).unwrap(), kept);
}

fn kill_after_first_member(args: &[&str], out: &Path, count: usize) {
    let mut child = Command::new(BIN)
        .args(args)
        .env("RAYON_NUM_THREADS", "1")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let first = out.join("members/000/summary.json");
    let start = Instant::now();
    while !first.exists() {
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "no member finished"
        );
        assert!(child.try_wait().unwrap().is_none(), "run ended early");
        std::thread::sleep(Duration::from_millis(10));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done = (0..count)
        .filter(|k| out.join(format!("members/{k:03}/summary.json")).exists())
        .count();
    assert!(done < count, "all members finished before the kill");
}

/// SR-MI resumed after an interruption restarts from the stored settled state and gives the same
/// impacts as an uninterrupted chain: ensemble.json identical (every statistic, exactly), the
/// finished member kept. The stored state is what the resumed impact starts from: member 0's
/// state moved by 1 nm (a valid file, rewritten through the library) changes impact 1. A damaged
/// state file (one byte flipped) is detected: a warning names it and the impacts are replayed
/// from the fresh realization, again identical to the uninterrupted chain.
#[test]
fn sr_mi_resume_equals_uninterrupted() {
    use granular_crystal::model::disorder::{DisorderSpec, EnsembleMode};
    use granular_crystal::run::settled_state::{FILE, decode, encode};
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sr");
    let extra = ["--system", "steel-ptfe", "--mode", "sr-mi", "--count", "3"];
    let args = ensemble_args(out.to_str().unwrap(), &extra);
    kill_after_first_member(&args, &out, 3);
    let first = out.join("members/000/summary.json");
    let state = out.join("members/000").join(FILE);
    assert!(state.exists(), "no stored state beside the finished member");
    let kept = std::fs::read(&first).unwrap();
    let o = gc(&args);
    ok(&o);
    assert!(
        !String::from_utf8_lossy(&o.stderr).contains("warning"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(std::fs::read(&first).unwrap(), kept);
    let fresh = tmp.path().join("fresh");
    ok(&gc(&ensemble_args(fresh.to_str().unwrap(), &extra)));
    assert_eq!(sensors_of(&out), sensors_of(&fresh));
    let forget_after_first = || {
        for j in [1, 2] {
            std::fs::remove_file(out.join(format!("members/{j:03}/summary.json"))).unwrap();
        }
    };

    // The stored state is used: move one sphere of it by 1 nm.
    let mut scene = granular_crystal::model::scene::Scene::for_system("steel-ptfe").unwrap();
    scene.disorder = Some(DisorderSpec {
        mode: EnsembleMode::SrMi,
        count: 3,
        ..Default::default()
    });
    let resolved = scene.resolve().unwrap();
    let good = std::fs::read(&state).unwrap();
    let mut m = decode(&good, &resolved, 0, 1).unwrap();
    assert_eq!(encode(&m), good, "decode/encode is not exact");
    let wrong_impact = decode(&good, &resolved, 0, 2).unwrap_err();
    assert!(wrong_impact.contains("after 1 impacts"), "{wrong_impact}");
    assert!(decode(&good[..good.len() - 9], &resolved, 0, 1).is_err());
    m.assembled.state.kinematics_mut().1[100].x += 1e-9;
    std::fs::write(&state, encode(&m)).unwrap();
    forget_after_first();
    ok(&gc(&args));
    let peak = |dir: &Path| member_values(dir, 2, "X8Y10")[1].0;
    assert_ne!(
        peak(&out),
        peak(&fresh),
        "impact 1 ignored the stored state"
    );

    // A damaged file: detected, replayed, identical.
    let mut bad = good.clone();
    bad[100] ^= 1;
    std::fs::write(&state, &bad).unwrap();
    forget_after_first();
    let o = gc(&args);
    ok(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("warning") && err.contains(FILE) && err.contains("checksum"),
        "{err}"
    );
    assert_eq!(sensors_of(&out), sensors_of(&fresh));
}

/// Bad input: exit 2, one line naming the field, the value and what is allowed; nothing written.
#[test]
fn bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("never");
    let o = out.to_str().unwrap();
    let base = ["--system", "steel-steel"];
    let cases: Vec<(Vec<&str>, &str, &str)> = vec![
        (vec!["--mode", "mr-si", "--count", "0"], "--count", "0"),
        (vec!["--mode", "mr-si", "--count", "x"], "--count", "x"),
        (
            vec!["--mode", "mr-si", "--tolerance-scale", "-1"],
            "--tolerance-scale",
            "-1",
        ),
        (
            vec!["--mode", "mr-si", "--tolerance-scale", "NaN"],
            "--tolerance-scale",
            "NaN",
        ),
        (
            vec!["--mode", "mr-si", "--distribution", "cauchy"],
            "--distribution",
            "cauchy",
        ),
        (vec!["--mode", "mr-sr"], "--mode", "mr-sr"),
        (
            vec!["--mode", "sr-mi", "--realization", "r15"],
            "--realization",
            "r15",
        ),
        (
            vec!["--mode", "sr-mi", "--realization", "-1"],
            "--realization",
            "-1",
        ),
        (vec!["--mode", "mr-si", "--seed", "1.5"], "--seed", "1.5"),
        (vec!["--mode", "mr-si", "--seed", "-3"], "--seed", "-3"),
    ];
    for (extra, field, value) in cases {
        let mut args = base.to_vec();
        args.extend(extra);
        let r = gc(&ensemble_args(o, &args));
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.contains(field) && err.contains(value),
            "{args:?}: {err}"
        );
        assert!(err.contains("allowed"), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} left {}", out.display());
    }
}

/// `run SCENE.toml` with a `[disorder]` section runs the ensemble it describes (the example
/// scene with its count cut to 2), and a bad `[disorder]` value names the scene field.
#[test]
fn run_scene_with_disorder() {
    let tmp = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(scene_path("steel-ptfe-mr-si-uniform")).unwrap();
    assert!(text.contains("count = 15"));
    let scene = tmp.path().join("small.toml");
    std::fs::write(&scene, text.replace("count = 15", "count = 2")).unwrap();
    let out = tmp.path().join("scene-out");
    ok(&gc(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--no-figures",
    ]));
    let e = read_json(&out.join("ensemble.json"));
    assert_eq!(e["mode"], "mr-si");
    assert_eq!(e["count"], 2);
    assert!(out.join("members/001/summary.json").exists());

    let bad = tmp.path().join("bad.toml");
    std::fs::write(&bad, text.replace("count = 15", "count = 0")).unwrap();
    let r = gc(&[
        "run",
        bad.to_str().unwrap(),
        "--out",
        tmp.path().join("b").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(err.contains("disorder.count"), "{err}");
    assert!(!tmp.path().join("b").exists());
}
