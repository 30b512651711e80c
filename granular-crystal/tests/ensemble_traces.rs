//! Ensembles with every configuration's traces (`--traces all`): the files, resume and shards
//! with them (byte for byte as a fresh run), the "N of M members found, K to run" line, and
//! `ensemble report DIR` on an interrupted and on a finished ensemble.
use std::path::Path;
use std::process::{Command, Output};

mod common;
use common::{BIN, read_json};

fn ens(out: &Path, extra: &[&str]) -> Output {
    Command::new(BIN)
        .args([
            "ensemble",
            "--quiet",
            "--no-figures",
            "--system",
            "steel-ptfe",
        ])
        .args(["--mode", "mr-si", "--count", "3"])
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn ok(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "exit {:?}: {err}", o.status.code());
    err
}

fn bytes(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// A JSON value without its wall-clock times (`*wall_time_s` keys), which differ run to run.
fn untimed(mut v: serde_json::Value) -> serde_json::Value {
    match &mut v {
        serde_json::Value::Object(o) => {
            o.retain(|k, _| !k.ends_with("wall_time_s"));
            for x in o.values_mut() {
                *x = untimed(x.take());
            }
        }
        serde_json::Value::Array(a) => {
            for x in a.iter_mut() {
                *x = untimed(x.take());
            }
        }
        _ => {}
    }
    v
}

const CONFIGS: [(&str, [&str; 4]); 3] = [
    ("config1", ["X8Y10", "X8Y7", "X8Y14", "X8Y4"]),
    ("config2", ["X8Y10", "X12Y10", "X16Y10", "X8Y11"]),
    ("config3", ["X4Y8", "X6Y6", "X8Y4", "X8Y10"]),
];

#[test]
fn every_configuration_resumes_and_reports_partially() {
    let tmp = tempfile::tempdir().unwrap();
    let all = tmp.path().join("all");
    let one = tmp.path().join("one");
    ok(&ens(&all, &["--traces", "all"]));
    ok(&ens(&one, &[]));
    // Each configuration's file, its sensors in order; configuration 1's is the default's.
    for k in 0..3 {
        let m = all.join(format!("members/{k:03}"));
        for (cfg, names) in CONFIGS {
            let text = String::from_utf8(bytes(&m.join(format!("traces_{cfg}.csv")))).unwrap();
            let want: Vec<String> = std::iter::once("t_s".to_string())
                .chain(
                    names
                        .iter()
                        .flat_map(|n| [format!("{n}_ax"), format!("{n}_ay")]),
                )
                .collect();
            assert_eq!(
                text.lines().next().unwrap(),
                want.join(","),
                "member {k} {cfg}"
            );
            assert!(text.lines().count() > 100);
        }
        let f = format!("members/{k:03}/traces_config1.csv");
        assert!(bytes(&all.join(&f)) == bytes(&one.join(&f)), "{f} differs");
        assert!(
            !one.join(format!("members/{k:03}/traces_config2.csv"))
                .exists()
        );
    }
    // The traces change no statistic.
    assert!(bytes(&all.join("ensemble.json")) == bytes(&one.join("ensemble.json")));
    let first = read_json(&all.join("last_run.json"));
    assert_eq!(first["line"], "0 of 3 members found, 3 to run");

    // A finished ensemble's report is its own statistics, marked partial (3 of 3).
    let o = Command::new(BIN)
        .args(["ensemble", "report", "--quiet", "--no-figures"])
        .arg(&one)
        .output()
        .unwrap();
    ok(&o);
    let mut rep = read_json(&one.join("partial/ensemble.json"));
    assert_eq!(rep["partial"]["label"], "partial: 3 of 3 members");
    rep.as_object_mut().unwrap().remove("partial");
    assert_eq!(rep, read_json(&one.join("ensemble.json")));

    // Interrupted as a kill leaves it: member 1 without its summary (written last).
    let own = bytes(&all.join("ensemble.json"));
    let m1 = all.join("members/001");
    let kept: Vec<(String, Vec<u8>)> = ["summary.json", "traces_config2.csv", "traces_config3.csv"]
        .iter()
        .map(|f| (f.to_string(), bytes(&m1.join(f))))
        .collect();
    std::fs::remove_file(m1.join("summary.json")).unwrap();
    std::fs::remove_file(m1.join("traces_config3.csv")).unwrap();
    let o = Command::new(BIN)
        .args(["ensemble", "report", "--quiet"])
        .arg(&all)
        .output()
        .unwrap();
    ok(&o);
    let rep = read_json(&all.join("partial/ensemble.json"));
    assert_eq!(rep["partial"]["members"], serde_json::json!([0, 2]));
    assert_eq!(rep["partial"]["members_of"], 3);
    assert_eq!(rep["count"], 2);
    // The mean peak at X8Y10 of members 0 and 2, from their summaries.
    let peak = |k: usize| {
        let s = read_json(&all.join(format!("members/{k:03}/summary.json")));
        let x = s["sensors"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x["name"] == "X8Y10")
            .cloned();
        x.unwrap()["peak_accel_m_s2"].as_f64().unwrap()
    };
    let x8y10 = rep["sensors"]
        .as_array()
        .unwrap()
        .iter()
        .find(|x| x["name"] == "X8Y10")
        .cloned();
    let mean = x8y10.unwrap()["peak_accel_mean_m_s2"].as_f64().unwrap();
    let want = 0.5 * (peak(0) + peak(2));
    assert!((mean - want).abs() <= 1e-12 * want, "{mean} vs {want}");
    // Every figure says so; the ensemble's own results are untouched.
    let figs = all.join("partial/figures");
    let svgs: Vec<_> = std::fs::read_dir(&figs)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "svg"))
        .collect();
    assert!(svgs.len() >= 8, "{svgs:?}");
    for p in &svgs {
        let t = std::fs::read_to_string(p).unwrap();
        assert!(t.contains("partial: 2 of 3 members"), "{}", p.display());
    }
    assert!(
        bytes(&all.join("ensemble.json")) == own,
        "ensemble.json changed"
    );

    // Resumed with another trace set: refused, nothing changed.
    let o = ens(&all, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.starts_with("error: --traces") && err.trim_end().lines().count() == 1,
        "{err}"
    );
    assert!(!m1.join("summary.json").exists());
    // Resumed: says what it found, and member 1 comes back byte for byte.
    let err = ok(&ens(&all, &["--traces", "all"]));
    assert!(
        err.contains("steel-ptfe: 2 of 3 members found, 1 to run"),
        "{err}"
    );
    let last = read_json(&all.join("last_run.json"));
    assert_eq!(
        (
            last["members_found"].as_u64(),
            last["members_to_run"].as_u64()
        ),
        (Some(2), Some(1))
    );
    for (f, b) in &kept {
        if f == "summary.json" {
            // The same but for the wall-clock times.
            let parse = |b: &[u8]| untimed(serde_json::from_slice(b).unwrap());
            assert!(parse(&bytes(&m1.join(f))) == parse(b), "{f} differs");
        } else {
            assert!(&bytes(&m1.join(f)) == b, "{f} differs");
        }
    }
    assert!(
        bytes(&all.join("ensemble.json")) == own,
        "ensemble.json changed"
    );

    // Shards with every configuration merge into the same files.
    let (s1, s2, merged) = (
        tmp.path().join("s1"),
        tmp.path().join("s2"),
        tmp.path().join("m"),
    );
    ok(&ens(&s1, &["--traces", "all", "--shard", "1/2"]));
    ok(&ens(&s2, &["--traces", "all", "--shard", "2/2"]));
    let o = Command::new(BIN)
        .args(["ensemble", "merge", "--quiet", "--no-figures"])
        .args([&s1, &s2])
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    ok(&o);
    for k in 0..3 {
        let f = format!("members/{k:03}/traces_config3.csv");
        assert!(
            bytes(&merged.join(&f)) == bytes(&all.join(&f)),
            "{f} differs"
        );
    }
    assert!(
        bytes(&merged.join("ensemble.json")) == own,
        "merged ensemble.json differs"
    );
}

#[test]
fn report_refusals() {
    let tmp = tempfile::tempdir().unwrap();
    let run = |args: &[&str]| Command::new(BIN).args(args).output().unwrap();
    let empty = tmp.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    for (args, field) in [
        (vec!["ensemble", "report", empty.to_str().unwrap()], "DIR"),
        (
            vec![
                "ensemble",
                "--system",
                "steel-ptfe",
                "--mode",
                "mr-si",
                "--traces",
                "some",
            ],
            "--traces",
        ),
    ] {
        let o = run(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.starts_with(&format!("error: {field}")), "{err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    }
    assert_eq!(std::fs::read_dir(&empty).unwrap().count(), 0);
}
