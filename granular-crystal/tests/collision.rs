//! `collision` for every contact of a crystal: the geometries against Hertz's elastic collision
//! computed here from the materials (k, m*), the speed table and its files, a scene's own
//! materials, the fit of Kuwabara–Kono's A (and Tsuji's α) to a restitution at a speed then
//! simulated forward, and bad input (exit 2, one line naming the field, nothing written).
use std::path::Path;

mod common;
use common::{gc, read_json};

fn run_ok(args: &[&str], cwd: &Path) -> String {
    let o = gc(args, cwd);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

const R: f64 = 19.05e-3 / 2.0;

/// `E*` of two materials `(E, ν)`.
fn e_star(a: (f64, f64), b: (f64, f64)) -> f64 {
    1.0 / ((1.0 - a.1 * a.1) / a.0 + (1.0 - b.1 * b.1) / b.0)
}

/// Hertz's elastic collision here, independent of the binary: `k` and `m*` of each geometry from
/// the Table I materials (steel sphere, delrin other body), then `δ_max = (5 m* v²/(4k))^{2/5}`.
fn expected(geometry: &str, v: f64) -> (f64, f64, f64) {
    let (steel, delrin) = ((193e9, 0.30), (3.1e9, 0.35));
    let es = e_star(steel, delrin);
    let m_sphere = |rho: f64| rho * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3);
    let ms = m_sphere(8000.0);
    let (k, mb) = match geometry {
        "sphere-sphere" => (4.0 / 3.0 * es * (R / 2.0).sqrt(), m_sphere(1400.0)),
        "sphere-cylinder" => {
            let rc = (2f64.sqrt() - 1.0) * R;
            let k = dem_contacts::k_sphere_cylinder(es, R, rc).unwrap();
            (k, 1400.0 * std::f64::consts::PI * rc * rc * 2.0 * R)
        }
        "sphere-wall" => (4.0 / 3.0 * es * R.sqrt(), f64::INFINITY),
        g => panic!("{g}"),
    };
    let mu = if mb.is_infinite() {
        ms
    } else {
        ms * mb / (ms + mb)
    };
    let d = (5.0 * mu * v * v / (4.0 * k)).powf(0.4);
    (k, mu, d)
}

/// Every geometry, elastic, at two speeds: the pair's `k` and `m*` as computed here, the peak
/// overlap `δ_max` to 1e-6 and the contact time `2.9433 δ_max / v` to 1e-3 (a step), `e = 1`.
#[test]
fn geometries_are_the_crystals_hertz_contacts() {
    let tmp = tempfile::tempdir().unwrap();
    for g in ["sphere-sphere", "sphere-cylinder", "sphere-wall"] {
        let out = tmp.path().join(g);
        let o = out.to_str().unwrap();
        let args = [
            "collision",
            "--material",
            "steel",
            "--material-b",
            "delrin",
            "--geometry",
            g,
            "--speeds",
            "0.2,1.5",
            "--out",
            o,
            "--quiet",
        ];
        run_ok(&args, tmp.path());
        let s = read_json(&out.join("summary.json"));
        assert_eq!(s["geometry"], g);
        let rows = s["rows"].as_array().unwrap();
        assert_eq!(rows.len(), 2);
        for (row, v) in rows.iter().zip([0.2, 1.5]) {
            let (k, mu, d) = expected(g, v);
            let f = |key: &str| row[key].as_f64().unwrap();
            let rel = |a: f64, b: f64| (a / b - 1.0).abs();
            assert!(
                rel(s["k_n_per_m1_5"].as_f64().unwrap(), k) < 1e-12,
                "{g}: k"
            );
            assert!(
                rel(s["reduced_mass_kg"].as_f64().unwrap(), mu) < 1e-12,
                "{g}: m*"
            );
            assert!(
                rel(f("max_overlap_m"), d) < 1e-6,
                "{g} {v}: {} vs {d}",
                f("max_overlap_m")
            );
            assert!(
                rel(f("contact_time_s"), 2.9433 * d / v) < 1e-3,
                "{g} {v}: contact time"
            );
            assert_eq!(f("restitution"), 1.0, "{g} {v}");
        }
        let csv = std::fs::read_to_string(out.join("collision.csv")).unwrap();
        assert_eq!(csv.lines().count(), 3, "{csv}");
        assert!(csv.starts_with("speed_m_s,restitution,"), "{csv}");
        for f in ["restitution.svg", "restitution.png"] {
            assert!(out.join("figures").join(f).is_file(), "{g}: {f}");
        }
    }
}

/// The fit: for each geometry, delrin on ptfe rebounding with 0.65 at 1 m/s. Tsuji's α is the
/// closed solver's (`tsuji_alpha`) to 1e-8; the simulated collision with the fitted A (velocity
/// Verlet at t_c/2000, not the scaled collision the fit solved) rebounds with 0.65 to 2e-4 at
/// 1 m/s, and at the other listed speeds with the Kuwabara–Kono e(v) of the fitted A computed
/// here from the pair's k and m*; e falls with the speed.
#[test]
fn fit_then_forward_gives_the_restitution_at_the_speed() {
    let tmp = tempfile::tempdir().unwrap();
    for g in ["sphere-sphere", "sphere-cylinder", "sphere-wall"] {
        let out = tmp.path().join(g);
        let args = [
            "collision",
            "--material",
            "delrin",
            "--material-b",
            "ptfe",
            "--geometry",
            g,
            "--fit-restitution",
            "0.65",
            "--at-speed",
            "1",
            "--speeds",
            "0.1,1,3",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ];
        run_ok(&args, tmp.path());
        let s = read_json(&out.join("summary.json"));
        let fit = &s["fit"];
        let alpha = fit["tsuji_alpha"].as_f64().unwrap();
        let closed = dem_contacts::tsuji_alpha(0.65);
        assert!(
            (alpha / closed - 1.0).abs() < 1e-8,
            "{g}: {alpha} vs {closed}"
        );
        let a = fit["kuwabara_kono_damping_time_s"].as_f64().unwrap();
        assert_eq!(s["damping"]["damping_time_s"].as_f64(), Some(a), "{g}");
        let (k, mu) = (
            fit["k_n_per_m1_5"].as_f64().unwrap(),
            fit["reduced_mass_kg"].as_f64().unwrap(),
        );
        let e: Vec<f64> = s["rows"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["restitution"].as_f64().unwrap())
            .collect();
        assert!((e[1] - 0.65).abs() < 2e-4, "{g}: e(1 m/s) = {}", e[1]);
        for (ei, v) in e.iter().zip([0.1, 1.0, 3.0]) {
            let law = dem_contacts::kuwabara_kono_restitution(a, k, mu, v);
            assert!((ei - law).abs() < 2e-4, "{g} at {v}: {ei} vs {law}");
        }
        assert!(e[0] > e[1] && e[1] > e[2], "{g}: {e:?}");
    }
}

/// A scene's own materials: `--scene` with brass and aluminium runs brass on aluminium by
/// default (sphere-cylinder takes the scene's cylinder material) with the file's numbers;
/// `--material brass` without the scene is refused naming the allowed names.
#[test]
fn scene_materials_are_accepted() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("brass.toml");
    std::fs::write(
        &scene,
        "name = \"brass-al\"\n[materials.brass]\ndensity = 8500.0\nyoungs_modulus = 100e9\n\
         poisson_ratio = 0.34\n[materials.aluminium]\ndensity = 2700.0\nyoungs_modulus = 70e9\n\
         poisson_ratio = 0.33\n[lattice]\nsphere_material = \"brass\"\n\
         cylinder_material = \"aluminium\"\n[excitation]\nstriker_velocity = 0.73\n",
    )
    .unwrap();
    let sc = scene.to_str().unwrap();
    let out = tmp.path().join("c");
    run_ok(
        &[
            "collision",
            "--scene",
            sc,
            "--geometry",
            "sphere-cylinder",
            "--speed",
            "0.5",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
        tmp.path(),
    );
    let s = read_json(&out.join("summary.json"));
    assert_eq!(
        (s["material_a"].as_str(), s["material_b"].as_str()),
        (Some("brass"), Some("aluminium"))
    );
    assert_eq!(s["materials"]["a"]["density_kg_m3"].as_f64(), Some(8500.0));
    assert_eq!(
        s["materials"]["b"]["youngs_modulus_pa"].as_f64(),
        Some(70e9)
    );
    // The single speed's row at the top level too.
    assert_eq!(s["restitution"].as_f64(), Some(1.0));
    let o = gc(
        &[
            "collision",
            "--scene",
            sc,
            "--material",
            "brass",
            "--material-b",
            "steel",
            "--speed",
            "1",
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = gc(
        &["collision", "--material", "brass", "--speed", "1"],
        tmp.path(),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--material") && err.contains("steel, delrin, ptfe"),
        "{err}"
    );
}

/// Bad input: exit 2, one line naming the field, no panic, nothing written.
#[test]
fn bad_collision_input_names_the_field() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("never");
    let o = out.to_str().unwrap();
    let base = ["collision", "--material", "steel", "--out", o];
    let cases: [(&[&str], &str); 12] = [
        (&["--geometry", "sphere-cone", "--speed", "1"], "--geometry"),
        (&["--speeds", "0.5,0,1"], "--speeds"),
        (&["--speeds", "0.5,NaN"], "--speeds"),
        (&["--speeds", "-1"], "--speeds"),
        // Beyond the small-strain bound (5 % overlap of the intruder's radius).
        (
            &["--geometry", "sphere-cylinder", "--speeds", "1,400"],
            "--speeds",
        ),
        (&["--speed", "inf"], "--speed"),
        (
            &["--fit-restitution", "0", "--at-speed", "1"],
            "--fit-restitution",
        ),
        (
            &["--fit-restitution", "1.2", "--at-speed", "1"],
            "--fit-restitution",
        ),
        (
            &["--fit-restitution", "NaN", "--at-speed", "1"],
            "--fit-restitution",
        ),
        (
            &["--fit-restitution", "0.8", "--at-speed", "0"],
            "--at-speed",
        ),
        (
            &["--fit-restitution", "1e-9", "--at-speed", "1"],
            "--fit-restitution",
        ),
        (
            &[
                "--fit-restitution",
                "0.8",
                "--at-speed",
                "1",
                "--damping",
                "tsuji",
                "--restitution",
                "0.9",
            ],
            "--damping",
        ),
    ];
    for (extra, field) in cases {
        let mut args = base.to_vec();
        args.extend_from_slice(extra);
        let o = gc(&args, tmp.path());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(field), "{args:?}: {err} does not name {field}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out.exists(), "{args:?}: wrote {}", out.display());
    }
}

/// A scene's per-pair damping table reaches `collision`: each geometry takes the entry its
/// contact kind and materials match by the table's precedence (steel–PTFE sphere–cylinder
/// 0.7, the default 0.9 for sphere–sphere), Tsuji giving its restitution at any speed.
#[test]
fn scene_per_pair_damping_is_taken_per_geometry() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("pairs.toml");
    std::fs::write(
        &scene,
        "name = \"pairs\"\n[lattice]\nsphere_material = \"steel\"\ncylinder_material = \"ptfe\"\n\
         [excitation]\nstriker_velocity = 0.73\n[damping]\nmodel = \"tsuji\"\nrestitution = 0.9\n\
         [[damping.pair]]\nmaterials = [\"ptfe\", \"steel\"]\nrestitution = 0.7\n",
    )
    .unwrap();
    let sc = scene.to_str().unwrap();
    for (geometry, e) in [("sphere-cylinder", 0.7), ("sphere-sphere", 0.9)] {
        let out = tmp.path().join(geometry);
        run_ok(
            &[
                "collision",
                "--scene",
                sc,
                "--geometry",
                geometry,
                "--speed",
                "0.5",
                "--out",
                out.to_str().unwrap(),
                "--quiet",
            ],
            tmp.path(),
        );
        let s = read_json(&out.join("summary.json"));
        let got = s["restitution"].as_f64().unwrap();
        assert!((got - e).abs() < 2e-3, "{geometry}: e = {got}, want {e}");
    }
}
