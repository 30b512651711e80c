//! `crystal --precompression F` (`[boundaries] precompression_n`): the crystal pressed by its
//! box's four walls starts at rest at its static equilibrium, the striker touching it; the
//! summary's `precompression` block; bad input (exit 2).
use granular_crystal::model::pressed::{TOLERANCE, assemble_pressed};
use granular_crystal::model::scene::{Resolved, Scene};

mod common;
use common::{gc, read_json};

const F: f64 = 10.0;

fn scene(system: &str, n: usize) -> Resolved {
    let mut s = Scene::for_system(system).unwrap();
    s.output.figures = false;
    s.lattice.nx = n;
    s.lattice.ny = n;
    s.sensors.paper = false;
    s.sensors.extra = vec!["X4Y4".into()];
    s.boundaries.kind = "box".into();
    s.boundaries.precompression_n = Some(F);
    s.resolve().unwrap()
}

/// At rest: 100 velocity-Verlet steps of the precompressed crystal with the striker held still
/// move no particle faster than 1e-9 of the striker's speed; the walls carry F per row or
/// column; the striker touches both middle edge spheres with zero overlap; and the same system
/// with the striker moving does move (the test sees motion when there is some).
#[test]
fn precompressed_crystal_starts_at_rest() {
    use dem_core::Simulation;
    use dem_integrators::VelocityVerlet;
    for system in ["steel-ptfe", "delrin-steel"] {
        let s = scene(system, 8);
        let p = assemble_pressed(&s).unwrap();
        assert!(p.particle_residual <= TOLERANCE * F && p.wall_residual <= TOLERANCE * F);
        for (k, w) in p.wall_forces.iter().enumerate() {
            let rows = if k < 2 { s.nx } else { s.ny };
            assert!((w - F * rows as f64).abs() <= 1e-9 * F, "wall {k}: {w} N");
        }
        let a = &p.assembled;
        let striker = a.striker.expect("a striker");
        let pos = a.state.pos();
        for y in [s.ny / 2, s.ny / 2 + 1] {
            let d = (pos[striker] - pos[a.sphere(1, y)]).norm();
            assert!(
                (d - 2.0 * s.radius).abs() <= 1e-12 * s.radius,
                "{system}: {d}"
            );
        }
        let v0 = s.striker_velocity;
        let dt = 1e-8;
        let fastest = |striker_speed: f64| {
            let mut state = a.state.clone();
            state.kinematics_mut().2[striker].x = striker_speed;
            let mut sim =
                Simulation::new(state, a.model.clone(), VelocityVerlet::new(), dt).unwrap();
            let mut top: f64 = 0.0;
            for _ in 0..100 {
                sim.step().unwrap();
                let v = sim.state().vel();
                let m = (0..v.len()).filter(|&i| i != striker).map(|i| v[i].norm());
                top = top.max(m.fold(0.0, f64::max));
            }
            top
        };
        let still = fastest(0.0);
        assert!(still <= 1e-9 * v0, "{system}: {still} m/s against {v0}");
        let struck = fastest(v0);
        // After 1 µs of contact the struck spheres move at about 1e-4 of the striker.
        assert!(
            struck > 1e-6 * v0,
            "{system}: the striker moved nothing ({struck})"
        );
    }
}

/// The edges make the equilibrium non-uniform: each family's forces spread, and the wall
/// family's mean force is the load per row (every edge sphere of a side carries a share of
/// F·rows, corners touching two walls).
#[test]
fn precompressed_families_reported() {
    let s = scene("steel-ptfe", 8);
    let p = assemble_pressed(&s).unwrap();
    let names: Vec<_> = p.families.iter().map(|f| f.family).collect();
    assert_eq!(names, ["sphere-sphere", "sphere-cylinder", "wall"]);
    let wall = &p.families[2];
    assert_eq!(wall.count, 4 * 8);
    let total: f64 = p.wall_forces.iter().sum();
    assert!((wall.force_n[1] * wall.count as f64 - total).abs() <= 1e-9 * total);
    for f in &p.families {
        assert!(f.force_n[0] > 0.0 && f.force_n[2] > f.force_n[0], "{f:?}");
    }
}

#[test]
fn crystal_precompression_summary_and_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let base = [
        "crystal",
        "--system",
        "steel-ptfe",
        "--nx",
        "8",
        "--ny",
        "8",
        "--sensor",
        "X4Y4",
        "--t-end",
        "2e-5",
        "--no-figures",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    let run = |extra: &[&str]| {
        let mut all = base.to_vec();
        all.extend_from_slice(extra);
        gc(&all, tmp.path())
    };
    let o = run(&["--box", "--precompression", "10"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v = read_json(&out.join("summary.json"));
    let pc = &v["precompression"];
    assert_eq!(pc["force_per_row_n"], 10.0);
    assert!(pc["largest_net_force_n"].as_f64().unwrap() <= 1e-8);
    assert_eq!(pc["families"].as_array().unwrap().len(), 3);
    for bad in ["-1", "0", "NaN", "inf"] {
        let o = run(&["--box", "--precompression", bad]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{bad}: {err}");
        assert!(
            err.contains("precompression") && err.contains("> 0 N"),
            "{err}"
        );
    }
    let o = run(&["--precompression", "10"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("box"), "{err}");
}

/// In a scene file: `[boundaries] precompression_n` runs (`run FILE`, the summary's block) and
/// is refused with free boundaries (exit 2, naming the field).
#[test]
fn scene_precompression_runs_and_refuses_free_edges() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = |kind: &str| {
        format!(
            "name = \"pressed\"\n\
             [lattice]\nsphere_material = \"steel\"\ncylinder_material = \"ptfe\"\nnx = 8\nny = 8\n\
             [sensors]\npaper = false\nextra = [\"X4Y4\"]\n\
             [run]\nt_end = 2e-5\n\
             [output]\nfigures = false\n\
             [boundaries]\nkind = \"{kind}\"\nprecompression_n = 5.0\n"
        )
    };
    let good = tmp.path().join("pressed.toml");
    std::fs::write(&good, scene("box")).unwrap();
    let out = tmp.path().join("out");
    let o = gc(
        &[
            "run",
            good.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v = read_json(&out.join("summary.json"));
    assert_eq!(v["precompression"]["force_per_row_n"], 5.0);
    // The scene as run says so (it reproduces the run), and the box has its four walls.
    let b = &v["scene_as_run"]["boundaries"];
    assert_eq!(b["precompression_n"], 5.0, "{b}");
    assert_eq!(v["box"]["struck_edge_wall"], true);
    let bad = tmp.path().join("free.toml");
    std::fs::write(&bad, scene("free")).unwrap();
    let o = gc(&["run", bad.to_str().unwrap(), "--quiet"], tmp.path());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("boundaries.precompression_n") && err.contains("box"),
        "{err}"
    );
}

/// A striker of its own radius (`[excitation] striker_radius`) is placed touching the pressed
/// crystal's two middle edge spheres at `R + R_s`, not `2R`.
#[test]
fn a_striker_of_its_own_radius_touches_the_pressed_crystal() {
    let mut sc = Scene::for_system("steel-ptfe").unwrap();
    sc.output.figures = false;
    sc.lattice.nx = 8;
    sc.lattice.ny = 8;
    sc.sensors.paper = false;
    sc.sensors.extra = vec!["X4Y4".into()];
    sc.boundaries.kind = "box".into();
    sc.boundaries.precompression_n = Some(F);
    let rs = 1.5 * sc.lattice.sphere_radius;
    sc.excitation.striker_radius = Some(rs);
    sc.excitation.striker_velocity = Some(0.5);
    let s = sc.resolve().unwrap();
    let p = assemble_pressed(&s).unwrap();
    let a = &p.assembled;
    let striker = a.striker.expect("a striker");
    let pos = a.state.pos();
    for y in [s.ny / 2, s.ny / 2 + 1] {
        let d = (pos[striker] - pos[a.sphere(1, y)]).norm();
        assert!(
            (d - (s.radius + rs)).abs() <= 1e-12 * s.radius,
            "striker at {d} m from X1Y{y}, want {}",
            s.radius + rs
        );
    }
}
