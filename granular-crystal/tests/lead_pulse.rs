//! The leading pulse as stated and flagged (issue 27, item 5), at the command line: the elastic
//! delrin–PTFE crystal's X16Y10, whose first distinct pulse (382 m/s² at 1.53 ms) the paper's
//! rule passes over for a later 767 m/s² one; `--lead-pulse first`; and the dissipation study
//! pairing the damped pulse with the elastic one by time.
mod common;
use common::{gc, read_json};
use serde_json::Value;
use std::path::Path;

fn sensor<'a>(summary: &'a Value, name: &str) -> &'a Value {
    summary["sensors"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == name)
        .unwrap_or_else(|| panic!("no sensor {name}"))
}

fn crystal(dir: &Path, out: &str, extra: &[&str]) -> (String, Value) {
    let mut args = vec![
        "crystal",
        "--system",
        "delrin-ptfe",
        "--no-figures",
        "--out",
        out,
    ];
    args.extend_from_slice(extra);
    let o = gc(&args, dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8(o.stdout).unwrap();
    (table, read_json(&dir.join(out).join("summary.json")))
}

/// The paper's rule (default) keeps its pick, 767 m/s² at 1.83 ms, and says what it passed
/// over: the 382 m/s² pulse at 1.53 ms (values read off the record in issue 27); the table
/// marks X16Y10 alone and says what the mark means. `first` takes the 382 m/s² pulse.
#[test]
fn delrin_ptfe_x16y10_passed_over_pulse_is_flagged_and_first_takes_it() {
    let dir = tempfile::tempdir().unwrap();
    let (table, s) = crystal(dir.path(), "paper", &[]);
    let x = sensor(&s, "X16Y10");
    assert!(
        (x["peak_accel_m_s2"].as_f64().unwrap() - 767.3).abs() < 0.5,
        "{x}"
    );
    let passed = &x["pulse"]["passed_over"];
    assert!(
        (passed["peak_accel_m_s2"].as_f64().unwrap() - 382.0).abs() < 1.0,
        "{passed}"
    );
    assert!(
        (passed["peak_time_s"].as_f64().unwrap() - 1.53e-3).abs() < 5e-6,
        "{passed}"
    );
    assert_eq!(x["pulse"]["index"], 2, "{x}");
    assert_eq!(s["sensors_passed_over"], serde_json::json!(["X16Y10"]));
    assert_eq!(s["lead_pulse"]["rule"], "paper");
    for other in s["sensors"].as_array().unwrap() {
        if other["name"] != "X16Y10" {
            assert!(other["pulse"]["passed_over"].is_null(), "{other}");
        }
    }
    let marked: Vec<&str> = table.lines().filter(|l| l.contains("X16Y10")).collect();
    assert!(
        marked.len() == 1 && marked[0].contains("X16Y10†"),
        "{table}"
    );
    assert_eq!(
        table.matches('†').count(),
        2,
        "one mark and its footnote:\n{table}"
    );
    assert!(
        table
            .lines()
            .any(|l| l.starts_with("† the paper rule passed over")),
        "{table}"
    );
    // The peak time and its delay beside the arrival's.
    assert!(
        table.contains("peak t (µs)") && table.contains("Δt_pk 1A (µs)"),
        "{table}"
    );

    let (table, f) = crystal(dir.path(), "first", &["--lead-pulse", "first"]);
    let y = sensor(&f, "X16Y10");
    assert_eq!(y["peak_accel_m_s2"], passed["peak_accel_m_s2"]);
    assert_eq!(y["peak_time_s"], passed["peak_time_s"]);
    assert_eq!(y["arrival_time_s"], passed["arrival_time_s"]);
    assert_eq!(
        (y["pulse"]["index"].as_u64(), &y["pulse"]["passed_over"]),
        (Some(0), &Value::Null)
    );
    assert_eq!(f["lead_pulse"]["rule"], "first");
    assert!(!table.contains('†'), "{table}");
    // Every other sensor: the same pulse under both rules (nothing was passed over there).
    for other in s["sensors"].as_array().unwrap() {
        let n = other["name"].as_str().unwrap();
        if n != "X16Y10" {
            assert_eq!(
                sensor(&f, n)["peak_accel_m_s2"],
                other["peak_accel_m_s2"],
                "{n}"
            );
        }
    }
    // A threshold above 382/767 = 0.498: `first` is the paper's pulse, nothing is flagged.
    let (_, t) = crystal(
        dir.path(),
        "strict",
        &["--lead-pulse", "first", "--lead-threshold", "0.52"],
    );
    assert_eq!(
        sensor(&t, "X16Y10")["peak_accel_m_s2"],
        x["peak_accel_m_s2"]
    );
    assert_eq!(t["sensors_passed_over"], serde_json::json!([]));
}

/// Bad choices are refused with the flag's (or the scene field's) name, exit 2.
#[test]
fn bad_lead_pulse_choices_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    for (args, field) in [
        (vec!["--lead-pulse", "last"], "--lead-pulse"),
        (vec!["--lead-threshold", "0"], "--lead-threshold"),
        (
            vec!["--lead-pulse", "first", "--lead-threshold", "1.5"],
            "--lead-threshold",
        ),
    ] {
        let mut a = vec!["crystal", "--system", "delrin-ptfe", "--out", "x"];
        a.extend(args);
        let o = gc(&a, dir.path());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(field), "{err}");
    }
    let scene = dir.path().join("s.toml");
    std::fs::write(
        &scene,
        "name = \"s\"\n[lattice]\nsphere_material = \"delrin\"\ncylinder_material = \"ptfe\"\n[pulse]\nlead = \"last\"\n",
    )
    .unwrap();
    let o = gc(&["run", scene.to_str().unwrap(), "--out", "y"], dir.path());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("pulse.lead"), "{err}");
    assert!(!dir.path().join("x").exists() && !dir.path().join("y").exists());
}

/// Damped against elastic, the same physical pulse: X16Y10's damped pulse is paired by time
/// with the elastic crystal's, so its delays are those of a slightly later, smaller pulse (a
/// few tens of µs), not the −342 µs of comparing the damped crystal's first pulse with the
/// elastic crystal's second.
#[test]
fn dissipation_pairs_the_damped_pulse_with_the_elastic_one_by_time() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("delrin-ptfe.toml");
    std::fs::write(
        &scene,
        "name = \"delrin-ptfe\"\n[lattice]\nsphere_material = \"delrin\"\ncylinder_material = \"ptfe\"\n",
    )
    .unwrap();
    let o = gc(
        &[
            "dissipation",
            "--scene",
            scene.to_str().unwrap(),
            "--out",
            "d",
            "-q",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let d = read_json(&dir.path().join("d/dissipation.json"));
    assert!(
        d["definitions"]["matching"]
            .as_str()
            .unwrap()
            .contains("rise time")
    );
    for s in d["systems"].as_array().unwrap() {
        let e = s["restitution"].as_f64().unwrap();
        let c = &s["sensors"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x["name"] == "X16Y10")
            .unwrap()["compared"];
        assert_eq!(c["matched"], "one", "e = {e}: {c}");
        let arrival = c["arrival_delay_s"].as_f64().unwrap();
        let peak = c["peak_time_delay_s"].as_f64().unwrap();
        if e == 1.0 {
            assert_eq!(
                (arrival, peak, c["own_rule_differs"].as_bool()),
                (0.0, 0.0, Some(false))
            );
            continue;
        }
        // The damped run's own rule takes its first pulse: pairing by time does not.
        assert_eq!(c["own_rule_differs"], true, "e = {e}: {c}");
        // Damping delays the far pulse's peak, within its rise time (77 µs, the match window).
        assert!(peak > 0.0 && peak < 80e-6, "e = {e}: {c}");
        assert!(arrival.abs() < 80e-6, "e = {e}: {c}");
        if e >= 0.9 {
            assert!(arrival > 0.0, "e = {e}: {c}");
        }
    }
    // Every comparison says how it was paired.
    for s in d["systems"].as_array().unwrap() {
        for line in ["x1_column", "x2_row", "x3_diagonal"] {
            for p in s[line].as_array().unwrap() {
                let m = p["matched"].as_str().unwrap();
                assert!(
                    ["one", "none", "ambiguous", "no reference"].contains(&m),
                    "{p}"
                );
                assert_eq!(p["peak_ratio"].is_null(), m != "one", "{p}");
            }
        }
    }
}
