//! The ensembles' uncertainty: every mean and std in `ensemble.json` carries a `…_ci95…`
//! interval `[low, high]` with low <= high around the estimate; `convergence.csv` has one row per
//! member count, its first row equals an independent computation from member 0's and the ideal
//! crystal's own summaries, and its last row is `x1_summary` with its intervals, to the bit.
use std::process::Command;

mod common;
use common::{BIN, read_json};

fn ci(v: &serde_json::Value, key: &str) -> [f64; 2] {
    let a = v[key]
        .as_array()
        .unwrap_or_else(|| panic!("{key} missing in {v}"));
    [a[0].as_f64().unwrap(), a[1].as_f64().unwrap()]
}

fn inside(v: &serde_json::Value, est: &str, key: &str) {
    let [lo, hi] = ci(v, key);
    let x = v[est].as_f64().unwrap();
    assert!(lo <= hi, "{key}: {lo} > {hi}");
    assert!(
        lo <= x * (1.0 + 1e-12) && x <= hi * (1.0 + 1e-12),
        "{est} {x} outside {key} [{lo}, {hi}]"
    );
}

fn x1_ratio(summary: &serde_json::Value, ideal: &serde_json::Value) -> f64 {
    let p = |s: &serde_json::Value| -> Vec<f64> {
        s["profiles"]["x1_column"]
            .as_array()
            .unwrap()
            .iter()
            .map(|q| q["peak_accel_m_s2"].as_f64().unwrap())
            .collect()
    };
    let (m, i) = (p(summary), p(ideal));
    m.iter().zip(&i).map(|(a, b)| a / b).sum::<f64>() / m.len() as f64
}

#[test]
fn intervals_and_convergence() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("e");
    let o = Command::new(BIN)
        .args([
            "ensemble",
            "--quiet",
            "--no-figures",
            "--system",
            "delrin-steel",
            "--mode",
            "mr-si",
            "--count",
            "6",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let e = read_json(&out.join("ensemble.json"));
    let points = e["sensors"]
        .as_array()
        .unwrap()
        .iter()
        .chain(e["profiles"]["x1_column"].as_array().unwrap());
    for p in points {
        inside(p, "peak_accel_mean_m_s2", "peak_accel_mean_ci95_m_s2");
        inside(p, "peak_accel_std_m_s2", "peak_accel_std_ci95_m_s2");
        ci(p, "arrival_rel_mean_ci95_s");
        ci(p, "arrival_rel_std_ci95_s");
        ci(p, "mean_over_ideal_ci95");
    }
    let x1 = &e["x1_summary"];
    for f in [
        "mean_over_ideal",
        "rms_deviation_from_ideal_box",
        "uniformity_cv",
    ] {
        inside(x1, f, &format!("{f}_ci95"));
    }
    for k in ["open_contacts", "largest_gap_m"] {
        inside(&e["settled"][k], "mean", "mean_ci95");
    }

    let csv = std::fs::read_to_string(out.join("convergence.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows[0][0], "members");
    assert_eq!(rows.len(), 1 + 6);
    let num = |s: &str| s.parse::<f64>().unwrap();
    let member0 = read_json(&out.join("members/000/summary.json"));
    let ideal = read_json(&out.join("ideal/summary.json"));
    let want = x1_ratio(&member0, &ideal);
    assert!(
        (num(rows[1][1]) / want - 1.0).abs() < 1e-12,
        "{} {want}",
        rows[1][1]
    );
    // One member: no std, so no interval of it.
    assert_eq!(rows[1][4], "");
    // To 1e-14: serde_json's default parser may land an ulp off the written value.
    let same = |a: f64, b: f64| assert!((a - b).abs() <= 1e-14 * a.abs(), "{a} {b}");
    let last = &rows[6];
    same(num(last[1]), x1["mean_over_ideal"].as_f64().unwrap());
    let [lo, hi] = ci(x1, "mean_over_ideal_ci95");
    same(num(last[2]), lo);
    same(num(last[3]), hi);
    same(num(last[4]), x1["mean_relative_std"].as_f64().unwrap());
    let [lo, hi] = ci(x1, "uniformity_cv_ci95");
    same(num(last[8]), lo);
    same(num(last[9]), hi);
    let conv = &e["convergence"];
    assert!(conv["predicted_members_for_target"].as_u64().unwrap() >= 1);
}
