//! The extended crystal (Figs. 2–3), its regime classification and the regime map: the paper's
//! clear-cut points, mirror symmetry, the LAMMPS peer's scene, shards + merge, resume, bad input.
use granular_crystal::analysis::regime::{FrontShape, Regime, classify_field};
use granular_crystal::model::extended::{Direction, ExtendedScene};
use granular_crystal::model::regime_map::{MapSpec, Shard, parse_list};
use granular_crystal::run::extended::{assemble_extended, run_extended};
use granular_crystal::study::regime_map::{merge, run_map};
use std::path::Path;
use std::process::Command;

mod common;
use common::BIN;

/// Size of the lattices in these tests: the smallest at which all seven points below are
/// classified as at the default size 70 (at 20–24 the pulsed fronts have not yet separated from
/// their wake before reaching the boundary region, and steel–steel reads as pulsed at 20).
const SIZE: usize = 32;

fn ratios(m: f64, k: f64) -> ExtendedScene {
    ExtendedScene::for_ratios("steel", m, k, None, SIZE).unwrap()
}

/// Directional (paper: low stiffness ratio, high mass ratio; steel–PTFE is directional).
#[test]
fn directional_points() {
    for s in [
        ExtendedScene::for_system("steel-ptfe", SIZE).unwrap(),
        ratios(5.0, 0.005),
    ] {
        let r = run_extended(&s, false).unwrap();
        assert_eq!(r.stop_reason, "boundary", "{}", s.name);
        let c = r.classification;
        assert_eq!(c.regime, Regime::Directional, "{}: {:?}", s.name, c.metrics);
        assert_eq!(c.shape, FrontShape::Cross, "{}", s.name);
    }
}

/// Pulsed (paper: mass ratio < 0.1 and stiffness ratio > 0.5).
#[test]
fn pulsed_points() {
    for s in [ratios(0.02, 10.0), ratios(0.05, 1.0)] {
        let r = run_extended(&s, false).unwrap();
        assert_eq!(r.stop_reason, "boundary", "{}", s.name);
        let c = r.classification;
        assert_eq!(c.regime, Regime::Pulsed, "{}: {:?}", s.name, c.metrics);
    }
}

/// Transitional (paper: delrin–PTFE, steel–steel and delrin–steel all lie in the transition
/// regime), with the front shapes the paper describes for the first two (diamond-like
/// "triangular" and circular).
#[test]
fn transitional_systems() {
    for (name, shape) in [
        ("delrin-ptfe", Some(FrontShape::Diamond)),
        ("steel-steel", Some(FrontShape::Circular)),
        ("delrin-steel", None),
    ] {
        let r = run_extended(&ExtendedScene::for_system(name, SIZE).unwrap(), false).unwrap();
        let c = r.classification;
        assert_eq!(c.regime, Regime::Transitional, "{name}: {:?}", c.metrics);
        if let Some(s) = shape {
            assert_eq!(c.shape, s, "{name}: {:?}", c.metrics);
        }
    }
}

/// Index of the particle at `p` (positions are integer multiples of R, so they match exactly).
fn index_at(pos: &[dem_core::Vec2], p: dem_core::Vec2) -> usize {
    pos.iter()
        .position(|q| (q - p).norm() < 1e-9)
        .expect("mirror site exists")
}

/// The simulated field is mirror-symmetric (x ↔ −x, y ↔ −y, x ↔ y) to rounding; the metrics of a
/// mirrored field are identical; and a push along y gives the metrics of a push along x (its
/// diagonal mirror image) to 1e-9.
#[test]
fn metrics_respect_mirror_symmetries() {
    let s = ExtendedScene::for_system("steel-steel", 16).unwrap();
    let r = run_extended(&s, false).unwrap();
    let f = &r.analysis.force;
    let fmax = r.classification.metrics.max_force_n;
    assert!(fmax > 0.0);
    let maps: [fn(dem_core::Vec2) -> dem_core::Vec2; 3] = [
        |p| dem_core::Vec2::new(-p.x, p.y),
        |p| dem_core::Vec2::new(p.x, -p.y),
        |p| dem_core::Vec2::new(p.y, p.x),
    ];
    for m in maps {
        let perm: Vec<usize> = r
            .positions
            .iter()
            .map(|&p| index_at(&r.positions, m(p)))
            .collect();
        for (i, &j) in perm.iter().enumerate() {
            assert!(
                (f[i] - f[j]).abs() <= 1e-9 * fmax,
                "particle {i}: {} vs {}",
                f[i],
                f[j]
            );
        }
        // The metrics of the exactly mirrored field equal the original's to the bit.
        let mirrored: Vec<f64> = perm.iter().map(|&j| f[j]).collect();
        let a = classify_field(2.0 * s.radius, &r.positions, f);
        let b = classify_field(2.0 * s.radius, &r.positions, &mirrored);
        assert_eq!(a, b);
    }
    let along = |d| {
        let sc = ExtendedScene::for_ratios("steel", 0.3, 0.5, None, 16)
            .unwrap()
            .with_excitation(0.5, d)
            .unwrap();
        run_extended(&sc, false).unwrap()
    };
    let (x, y) = (along(Direction::AxisX), along(Direction::AxisY));
    assert_eq!(x.steps, y.steps);
    let (mx, my) = (
        x.classification.metrics.values(),
        y.classification.metrics.values(),
    );
    for (k, (a, b)) in mx.iter().zip(&my).enumerate() {
        assert!(
            (a - b).abs() <= 1e-9 * a.abs().max(1e-30),
            "metric {k}: {a} vs {b}"
        );
    }
    assert_eq!(x.classification.regime, y.classification.regime);
}

/// The scene of the LAMMPS peer's `in.perf` (gen_data.py perf 100), checked against that script's
/// own formulas: particle and contact counts, masses, the excited spheres' ids and velocities
/// (atom id `(X−1)·n + Y` → index id − 1), and the initial kinetic energy.
#[test]
fn steel_steel_100_is_the_lammps_perf_scene() {
    let n = 100usize;
    let s = ExtendedScene::for_system("steel-steel", n).unwrap();
    let sys = assemble_extended(&s).unwrap();
    let st = &sys.state;
    assert_eq!(st.len(), n * n + (n - 1) * (n - 1));
    assert_eq!(sys.contacts, 2 * n * (n - 1) + 4 * (n - 1) * (n - 1));
    assert_eq!(sys.contacts, 59004); // the peer's README
    let r = 19.05e-3 / 2.0;
    let rc = (2f64.sqrt() - 1.0) * r;
    let m_s = 8000.0 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let m_c = 8000.0 * std::f64::consts::PI * rc * rc * 2.0 * r;
    let c = n / 2;
    let mut excited = Vec::new();
    for (x, sx) in [(c, -1.0), (c + 1, 1.0)] {
        for (y, sy) in [(c, -1.0), (c + 1, 1.0)] {
            let id = (x - 1) * n + y;
            excited.push((id - 1, sx, sy));
        }
    }
    let v = 0.5 / 2f64.sqrt();
    for i in 0..st.len() {
        let m = 1.0 / st.inv_mass()[i];
        let want = if i < n * n { m_s } else { m_c };
        assert!((m - want).abs() <= 1e-12 * want, "mass of {i}");
        let vel = st.vel()[i];
        match excited.iter().find(|e| e.0 == i) {
            Some(&(_, sx, sy)) => {
                assert!((vel.x - sx * v).abs() < 1e-15 && (vel.y - sy * v).abs() < 1e-15)
            }
            None => assert_eq!(vel.norm(), 0.0),
        }
    }
    // Sites: the peer's (x, y) = ((X−1)2R, (Y−1)2R) shifted by −(n−1)R.
    let p = st.pos()[(7 - 1) * n + (13 - 1)];
    assert!((p.x - (6.0 * 2.0 * r - 99.0 * r)).abs() < 1e-12);
    assert!((p.y - (12.0 * 2.0 * r - 99.0 * r)).abs() < 1e-12);
    let ke = st.kinetic_energy();
    let want = 4.0 * 0.5 * m_s * 0.25;
    assert!((ke - want).abs() <= 1e-12 * want);
}

/// The benchmark form runs exactly the steps asked and writes only summary.json with the
/// contracted keys; energy is conserved to 1e-4 over the run.
#[test]
fn benchmark_form() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("b");
    let o = Command::new(BIN)
        .args([
            "extended",
            "--system",
            "steel-steel",
            "--size",
            "20",
            "--steps",
            "300",
        ])
        .args(["--dt", "1e-6", "--no-output", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let names: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["summary.json"]);
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for k in [
        "regime",
        "metrics",
        "front_shape",
        "particles",
        "contacts",
        "steps",
        "dt_s",
        "wall_time_s",
        "kinetic_energy_j",
        "potential_energy_j",
    ] {
        assert!(j.get(k).is_some(), "summary lacks {k}");
    }
    assert_eq!(j["steps"], 300);
    assert_eq!(j["dt_s"], 1e-6);
    assert_eq!(j["particles"], 400 + 361);
    let e = j["kinetic_energy_j"].as_f64().unwrap() + j["potential_energy_j"].as_f64().unwrap();
    let e0 = j["initial_energy_j"].as_f64().unwrap();
    assert!(((e - e0) / e0).abs() < 1e-4, "{e} vs {e0}");
}

fn small_spec(shard: Shard) -> MapSpec {
    MapSpec::new(
        parse_list("m", "0.05,1").unwrap(),
        parse_list("k", "log:0.01:10:3").unwrap(),
        8,
        "steel",
        shard,
    )
    .unwrap()
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap()
}

/// Two shards merged give the same CSV as the unsharded map; merge refuses a repeated shard, a
/// missing one and shards of another map.
#[test]
fn shards_merge_to_the_unsharded_map() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let whole = run_map(&small_spec(Shard::ALL), &t.join("all"), false).unwrap();
    assert_eq!(whole.ran, 6);
    let a = run_map(&small_spec(Shard { k: 1, n: 2 }), &t.join("s1"), false).unwrap();
    let b = run_map(&small_spec(Shard { k: 2, n: 2 }), &t.join("s2"), false).unwrap();
    assert_eq!((a.ran, b.ran), (3, 3));
    let m = merge(&[t.join("s2"), t.join("s1")], &t.join("merged"), false).unwrap();
    assert_eq!(m.points.len(), 6);
    assert_eq!(
        read(&t.join("all/regime_map.csv")),
        read(&t.join("merged/regime_map.csv"))
    );
    assert_eq!(
        read(&t.join("all/map.json")),
        read(&t.join("merged/map.json"))
    );
    let err = |dirs: &[&str]| {
        let d: Vec<_> = dirs.iter().map(|d| t.join(d)).collect();
        merge(&d, &t.join("bad"), false).unwrap_err().one_line()
    };
    assert!(
        err(&["s1", "s1"]).contains("each shard once"),
        "{}",
        err(&["s1", "s1"])
    );
    assert!(err(&["s1"]).contains("missing"), "{}", err(&["s1"]));
    let mut other = small_spec(Shard { k: 2, n: 2 });
    other.size = 10;
    run_map(&other, &t.join("o2"), false).unwrap();
    assert!(err(&["s1", "o2"]).contains("shards of one map"));
    assert!(!t.join("bad").exists());
}

/// A re-run skips every finished point (their files stay untouched); a deleted point is run again
/// and gives the same CSV.
#[test]
fn resume_skips_finished_points() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("m");
    let spec = small_spec(Shard::ALL);
    run_map(&spec, &dir, false).unwrap();
    let csv = read(&dir.join("regime_map.csv"));
    let point = dir.join("points/m0_k1.json");
    let before = read(&point);
    // A marker that a re-run would overwrite if it ran the point again.
    let marked = format!("{before}\n ");
    std::fs::write(&point, &marked).unwrap();
    let again = run_map(&spec, &dir, false).unwrap();
    assert_eq!((again.ran, again.skipped), (0, 6));
    assert_eq!(read(&point), marked);
    std::fs::remove_file(dir.join("points/m1_k2.json")).unwrap();
    let third = run_map(&spec, &dir, false).unwrap();
    assert_eq!((third.ran, third.skipped), (1, 5));
    assert_eq!(read(&dir.join("regime_map.csv")), csv);
    // Other parameters in the same folder are refused.
    let mut other = spec.clone();
    other.size = 10;
    assert!(run_map(&other, &dir, false).is_err());
}

/// Bad input: exit 2, one line naming the field, nothing written.
#[test]
fn bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("never");
    fn map<'a>(m: &'a str, k: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
        let mut a = vec!["regime-map", "--mass-ratios", m, "--stiffness-ratios", k];
        a.extend_from_slice(extra);
        a
    }
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (map("", "1", &[]), "--mass-ratios"),
        (map("0.1,abc", "1", &[]), "--mass-ratios"),
        (map("0.1", "0", &[]), "--stiffness-ratios"),
        (map("0.1", "-2", &[]), "--stiffness-ratios"),
        (map("NaN", "1", &[]), "--mass-ratios"),
        (map("log:1:0.1:4", "1", &[]), "--mass-ratios"),
        (map("log:0.1:1", "1", &[]), "--mass-ratios"),
        (map("log:0.1:1:x", "1", &[]), "--mass-ratios"),
        (map("0.1", "log:0:1:3", &[]), "--stiffness-ratios"),
        (map("0.1", "1", &["--size", "7"]), "--size"),
        (map("0.1", "1", &["--size", "2"]), "--size"),
        (map("0.1", "1", &["--shard", "0/2"]), "--shard"),
        (map("0.1", "1", &["--shard", "3/2"]), "--shard"),
        (map("0.1", "1", &["--shard", "x"]), "--shard"),
        (
            vec!["extended", "--mass-ratio", "0", "--stiffness-ratio", "1"],
            "--mass-ratio",
        ),
        (
            vec!["extended", "--system", "steel-steel", "--size", "9"],
            "--size",
        ),
        (
            vec!["extended", "--system", "steel-steel", "--direction", "up"],
            "--direction",
        ),
    ];
    for (args, field) in cases {
        let o = Command::new(BIN)
            .args(&args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(field), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
}

/// Resume works for ratios that do not survive a JSON round trip to the bit (a 12-value log list:
/// serde_json's default parser may be one ulp off), and merge accepts them too.
#[test]
fn resume_with_log_lists() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = MapSpec::new(
        parse_list("m", "log:0.01:10:12").unwrap(),
        parse_list("k", "log:0.001:100:12").unwrap(),
        4,
        "steel",
        Shard::ALL,
    )
    .unwrap();
    let dir = tmp.path().join("m");
    assert_eq!(run_map(&spec, &dir, false).unwrap().ran, 144);
    let again = run_map(&spec, &dir, false).unwrap();
    assert_eq!((again.ran, again.skipped), (0, 144));
    let merged = merge(
        std::slice::from_ref(&dir),
        &tmp.path().join("merged"),
        false,
    )
    .unwrap();
    assert_eq!(merged.points.len(), 144);
}
