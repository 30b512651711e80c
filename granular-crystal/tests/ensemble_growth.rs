//! Ensembles of any size: growing one in place (`--count 5` over a finished 3 reuses members 0–2
//! untouched and adds 3–4, exactly as a fresh run of 5; SR-MI likewise continues the chain), and
//! `--realization K` beyond the old limit of 15, realization K being the same radii in both modes.
use std::path::Path;
use std::process::Command;

mod common;
use common::{BIN, read_json};

fn ens(out: &Path, extra: &[&str]) -> String {
    let o = Command::new(BIN)
        .args([
            "ensemble",
            "--quiet",
            "--no-figures",
            "--system",
            "steel-ptfe",
        ])
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{err}");
    err
}

fn member(out: &Path, k: usize) -> Vec<u8> {
    std::fs::read(out.join(format!("members/{k:03}/summary.json"))).unwrap()
}

fn grows(mode: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("grown");
    ens(&out, &["--mode", mode, "--count", "3"]);
    let before: Vec<Vec<u8>> = (0..3).map(|k| member(&out, k)).collect();
    let err = ens(&out, &["--mode", mode, "--count", "5"]);
    assert!(!err.contains("warning"), "{err}");
    for (k, b) in before.iter().enumerate() {
        assert_eq!(&member(&out, k), b, "member {k} was recomputed");
    }
    let fresh = tmp.path().join("fresh");
    ens(&fresh, &["--mode", mode, "--count", "5"]);
    assert_eq!(
        std::fs::read(out.join("ensemble.json")).unwrap(),
        std::fs::read(fresh.join("ensemble.json")).unwrap(),
        "{mode}: grown ensemble differs from a fresh one"
    );
    assert_eq!(read_json(&out.join("ensemble.json"))["count"], 5);
}

#[test]
fn mr_si_grows_in_place() {
    grows("mr-si");
}

#[test]
fn sr_mi_grows_in_place() {
    grows("sr-mi");
}

/// SR-MI of realization 17 (refused before: the MR set had 15) strikes the same crystal as MR-SI
/// member 17: their first impacts agree in every sensor.
#[test]
fn any_realization_is_the_mr_si_member() {
    let tmp = tempfile::tempdir().unwrap();
    let sr = tmp.path().join("sr");
    let mr = tmp.path().join("mr");
    ens(
        &sr,
        &["--mode", "sr-mi", "--count", "1", "--realization", "17"],
    );
    ens(&mr, &["--mode", "mr-si", "--count", "18"]);
    let s = read_json(&sr.join("members/000/summary.json"));
    let m = read_json(&mr.join("members/017/summary.json"));
    assert_eq!(s["realization"], 17);
    assert_eq!(s["sensors"], m["sensors"]);
    assert_eq!(s["settled"]["open_contacts"], m["settled"]["open_contacts"]);
    let other = read_json(&mr.join("members/016/summary.json"));
    assert_ne!(s["sensors"], other["sensors"]);
}
