//! `disorder-sweep`: the sweep's table against its ensembles (the row of scale 0 is the box
//! ideal exactly: mean / box ideal 1 with a point interval), its JSON findings, and bad input
//! (exit 2, one line naming the field, nothing written).
use std::process::Command;

mod common;
use common::{BIN, read_json};

#[test]
fn sweep_table_and_findings() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sweep");
    let o = Command::new(BIN)
        .args([
            "disorder-sweep",
            "--quiet",
            "--no-figures",
            "--system",
            "steel-ptfe",
            "--tolerance-scales",
            "0,0.5",
            "--count",
            "3",
            "--mode",
            "mr-si",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 3, "{csv}");
    let col = |name: &str| rows[0].iter().position(|c| *c == name).unwrap();
    assert_eq!(rows[0][..3], ["tolerance_scale", "mode", "members"]);
    assert_eq!(rows[1][..3], ["0", "mr-si", "3"]);
    let num = |s: &str| s.parse::<f64>().unwrap();
    // Zero tolerance: every member is the box ideal.
    assert_eq!(num(rows[1][col("mean_over_ideal_box")]), 1.0);
    assert_eq!(num(rows[1][col("mean_over_ideal_box_ci95_low")]), 1.0);
    assert_eq!(num(rows[1][col("mean_over_ideal_box_ci95_high")]), 1.0);
    // Each row is its ensemble's x1_summary (to 1e-14: serde_json's default parser may land an
    // ulp off the written value).
    let e = read_json(&out.join("mr-si-x0.5/ensemble.json"));
    let same = |a: f64, b: f64| assert!((a - b).abs() <= 1e-14 * a.abs(), "{a} {b}");
    same(
        num(rows[2][col("mean_over_ideal")]),
        e["x1_summary"]["mean_over_ideal"].as_f64().unwrap(),
    );
    same(
        num(rows[2][col("mean_relative_std_ci95_high")]),
        e["x1_summary"]["mean_relative_std_ci95"][1]
            .as_f64()
            .unwrap(),
    );
    assert!(num(rows[2][col("mean_over_ideal")]) < 1.0);
    let j = read_json(&out.join("sweep.json"));
    let f = &j["findings"][1]["verdicts"];
    // MR-SI only: the comparisons with SR-MI are not applicable, nor the other systems' ones.
    assert_eq!(f["mr_spread_exceeds_sr"], "n/a");
    assert_eq!(f["steel_steel_more_uniform"], "n/a");
    assert!(
        ["holds", "fails", "undecided"].contains(&f["mr_slightly_below_ideal"].as_str().unwrap())
    );
}

#[test]
fn bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let never = tmp.path().join("never");
    let cases: &[(&[&str], &str)] = &[
        (&["--tolerance-scales", ""], "--tolerance-scales"),
        (&["--tolerance-scales", "-0.5"], "--tolerance-scales"),
        (&["--tolerance-scales", "a,b"], "--tolerance-scales"),
        (&["--tolerance-scales", "0.5,0.5"], "--tolerance-scales"),
        (&["--tolerance-scales", "1", "--count", "0"], "--count"),
        (&["--tolerance-scales", "1", "--shard", "0/2"], "--shard"),
        (&["--tolerance-scales", "1", "--mode", "x"], "--mode"),
    ];
    for (extra, field) in cases {
        let o = Command::new(BIN)
            .args(["disorder-sweep", "--system", "steel-ptfe", "--out"])
            .arg(&never)
            .args(*extra)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(
            err.contains(field) && err.contains("allowed"),
            "{extra:?}: {err}"
        );
        assert!(!never.exists(), "{extra:?} wrote");
    }
}
