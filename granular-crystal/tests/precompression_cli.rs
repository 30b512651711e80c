//! `granular-crystal dispersion` end to end: the output contract, numbers against closed forms
//! computed here from the paper's stiffness table (docs/physics.md), and bad input (exit 2).
use std::path::Path;

mod common;
use common::{gc, read_json, scene_path};

const R: f64 = 9.525e-3;
/// k_ss of two steel spheres (docs/physics.md), N/m^1.5.
const K_SS_STEEL: f64 = 9.757581e9;

fn dispersion(args: &[&str], out: &Path, cwd: &Path) -> std::process::Output {
    let mut all = vec!["dispersion", "--quiet", "--out", out.to_str().unwrap()];
    all.extend_from_slice(args);
    gc(&all, cwd)
}

/// The paper's steel–PTFE crystal at 10 N: the files, the four bands, the lattice constant
/// 2R − (F/k_ss)^{2/3} and the cylinders' overlap δ_ss/√2 (to the table's 7 digits).
#[test]
fn dispersion_contract_centered_square() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = dispersion(
        &[
            "--system",
            "steel-ptfe",
            "--precompression",
            "10",
            "--points",
            "20",
        ],
        &out,
        tmp.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "summary.json",
        "bands.csv",
        "figures/bands.svg",
        "figures/bands.png",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let s = read_json(&out.join("summary.json"));
    let delta = (10.0 / K_SS_STEEL).powf(2.0 / 3.0);
    let a = s["lattice_constant_m"].as_f64().unwrap();
    assert!((a - (2.0 * R - delta)).abs() <= 1e-6 * delta, "{a}");
    let contacts = s["contacts"].as_array().unwrap();
    assert_eq!(contacts[0]["family"], "sphere-sphere");
    assert_eq!(contacts[0]["per_cell"], 2);
    assert!((contacts[0]["force_n"].as_f64().unwrap() - 10.0).abs() < 1e-9);
    assert_eq!(contacts[1]["family"], "sphere-cylinder");
    assert_eq!(contacts[1]["per_cell"], 4);
    let dsc = contacts[1]["overlap_m"].as_f64().unwrap();
    assert!((dsc - delta / 2f64.sqrt()).abs() <= 1e-6 * delta);
    let csv = std::fs::read_to_string(out.join("bands.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert_eq!(
        header,
        "distance_pi_over_a,qx_pi_over_a,qy_pi_over_a,band_1_hz,band_2_hz,band_3_hz,band_4_hz"
    );
    // Γ–X–M–Γ with 20 per segment and the end: 61 rows.
    assert_eq!(csv.lines().count(), 1 + 61);
    assert!(s["warnings"].as_array().unwrap().is_empty());
}

/// The monatomic steel chain at 10 N: the top of its band at q = π/a is 2√(K/m)/(2π) Hz with
/// K = (3/2) k δ^{1/2}; and its long-wave speed is a√(K/m).
#[test]
fn dispersion_chain_band_edge() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = dispersion(
        &[
            "--chain",
            "steel",
            "--precompression",
            "10",
            "--points",
            "10",
        ],
        &out,
        tmp.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = read_json(&out.join("summary.json"));
    let delta = (10.0 / K_SS_STEEL).powf(2.0 / 3.0);
    let kk = 1.5 * K_SS_STEEL * delta.sqrt();
    let m = 8000.0 * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3);
    let top = s["frequency_hz"].as_array().unwrap().last().unwrap()[0]
        .as_f64()
        .unwrap();
    let expect = 2.0 * (kk / m).sqrt() / (2.0 * std::f64::consts::PI);
    assert!((top - expect).abs() <= 1e-6 * expect, "{top} vs {expect}");
    let c = s["long_wave_speeds_m_per_s"][0].as_f64().unwrap();
    let c_expect = (2.0 * R - delta) * (kk / m).sqrt();
    assert!((c - c_expect).abs() <= 1e-6 * c_expect, "{c} vs {c_expect}");
}

/// The square packing (no intruders) under load: a warning (stderr and summary) for its
/// unstable transverse branch.
#[test]
fn dispersion_warns_on_negative_bands() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = dispersion(
        &[
            "--system",
            "steel-steel",
            "--no-intruders",
            "--precompression",
            "10",
            "--points",
            "5",
        ],
        &out,
        tmp.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        err.lines().filter(|l| l.starts_with("warning:")).count(),
        1,
        "{err}"
    );
    let s = read_json(&out.join("summary.json"));
    assert_eq!(s["warnings"].as_array().unwrap().len(), 1);
}

/// Bad input: exit 2 with one line naming the field, and nothing written.
#[test]
fn dispersion_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let scene = scene_path("delrin-ptfe-mr-si");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["--system", "steel-ptfe", "--precompression=-1"],
            "--precompression",
        ),
        (
            vec!["--system", "steel-ptfe", "--precompression", "0"],
            "--precompression",
        ),
        (
            vec!["--system", "steel-ptfe", "--precompression", "NaN"],
            "--precompression",
        ),
        (
            vec!["--chain", "steel", "--precompression", "1", "--q", "1.5,0"],
            "--q",
        ),
        (
            vec![
                "--chain",
                "steel",
                "--precompression",
                "1",
                "--q",
                "0.5,0.1",
            ],
            "--q",
        ),
        (
            vec![
                "--system",
                "steel-ptfe",
                "--precompression",
                "1",
                "--q",
                "1,1.01",
            ],
            "--q",
        ),
        (
            vec![
                "--hexagonal",
                "steel",
                "--precompression",
                "1",
                "--q",
                "1.4,0",
            ],
            "--q",
        ),
        (
            vec![
                "--system",
                "steel-ptfe",
                "--precompression",
                "1",
                "--q",
                "a,b",
            ],
            "--q",
        ),
        (
            vec!["--scene", scene.to_str().unwrap(), "--precompression", "1"],
            "disorder",
        ),
        (vec!["--precompression", "1"], "--system"),
        (
            vec!["--chain", "steel,unobtanium", "--precompression", "1"],
            "--chain",
        ),
        (
            vec![
                "--system",
                "steel-ptfe",
                "--precompression",
                "1",
                "--points",
                "0",
            ],
            "--points",
        ),
    ];
    for (args, field) in cases {
        let o = dispersion(&args, &out, tmp.path());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(field), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote output");
    }
}

/// A scene's crystal gives the same bands as the system it describes.
#[test]
fn dispersion_scene_matches_system() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let scene = scene_path("steel-ptfe");
    let args = ["--precompression", "5", "--points", "8"];
    let o1 = dispersion(
        &[&["--system", "steel-ptfe"][..], &args].concat(),
        &a,
        tmp.path(),
    );
    let o2 = dispersion(
        &[&["--scene", scene.to_str().unwrap()][..], &args].concat(),
        &b,
        tmp.path(),
    );
    assert!(o1.status.success() && o2.status.success());
    let (s1, s2) = (
        read_json(&a.join("summary.json")),
        read_json(&b.join("summary.json")),
    );
    assert_eq!(s1["frequency_hz"], s2["frequency_hz"]);
    assert_eq!(s1["lattice_constant_m"], s2["lattice_constant_m"]);
}
