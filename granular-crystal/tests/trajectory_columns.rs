//! The crystal's trajectories carry each particle's lattice indices and acceleration, in both
//! formats: the column headers exactly as docs/files.md states them (checked here without
//! OVITO; `bench/ovito-check.py` checks OVITO's reading), the indices against the paper's
//! geometry (positions from the indices, independently of the assembly), and the accelerations
//! against the same run's `sensors.csv`.
mod common;
use common::{gc, read_json};
use dem_viz::trajectory::{TrajFrame, read_ext_xyz, read_lammps_dump};
use std::path::Path;

const R: f64 = 9.525e-3; // steel–steel's sphere radius (Table I)
const NY: i32 = 20;

/// Runs a short steel–steel crystal writing `format` every 50 steps.
fn run(out: &Path, format: &str, cwd: &Path) {
    let o = gc(
        &[
            "crystal",
            "--system",
            "steel-steel",
            "--t-end",
            "2e-4",
            "--trajectory",
            format,
            "--trajectory-every",
            "50",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--no-figures",
        ],
        cwd,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Sphere (X, Y) at x = 2(X−1)R, y = (2Y − ny − 1)R; the cylinder of cell (i, j) at the cell's
/// centre ((2i − 1)R, (2j − ny)R); the striker [0, 0] at (−√3 R, 0) (docs/conventions.md).
fn check_indices(f: &TrajFrame) {
    assert_eq!(f.lattice.len(), f.x.len());
    let mut seen = std::collections::HashSet::new();
    for i in 0..f.x.len() {
        let [x, y] = f.lattice[i];
        let (px, py) = match f.species[i].as_str() {
            "sphere" => (2.0 * (x - 1) as f64 * R, (2 * y - NY - 1) as f64 * R),
            "cylinder" => ((2 * x - 1) as f64 * R, (2 * y - NY) as f64 * R),
            "striker" => {
                assert_eq!([x, y], [0, 0]);
                (-(3f64.sqrt()) * R, 0.0)
            }
            other => panic!("type {other}"),
        };
        assert!(
            (f.x[i] - px).abs() < 1e-12 && (f.y[i] - py).abs() < 1e-12,
            "particle {i} ({}) X{x}Y{y} at ({}, {}), expected ({px}, {py})",
            f.species[i],
            f.x[i],
            f.y[i]
        );
        assert!(seen.insert((f.species[i].clone(), x, y)), "X{x}Y{y} twice");
    }
    assert_eq!(seen.len(), 400 + 361 + 1);
}

#[test]
fn both_formats_carry_lattice_indices_and_acceleration() {
    let tmp = tempfile::tempdir().unwrap();
    for (format, file) in [("extxyz", "trajectory.xyz"), ("lammps", "trajectory.dump")] {
        let out = tmp.path().join(format);
        run(&out, format, tmp.path());
        let path = out.join(file);
        let text = std::fs::read_to_string(&path).unwrap();
        // The headers, exactly.
        if format == "extxyz" {
            let comment = text.lines().nth(1).unwrap();
            assert!(
                comment.contains(
                    " Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:compressive_force:R:1:\
                     lattice_x:I:1:lattice_y:I:1:ax:R:1:ay:R:1:az:R:1 "
                ),
                "{comment}"
            );
        } else {
            assert!(text.contains(
                "\nITEM: ATOMS id type x y z vx vy vz radius compressive_force lattice_x \
                 lattice_y ax ay az\n"
            ));
        }
        // Every particle line has the header's 15 (dump) or 14 (extxyz) fields.
        let fields = if format == "extxyz" { 14 } else { 15 };
        let particle_lines = text.lines().filter(|l| {
            l.starts_with("sphere ")
                || l.contains(" sphere ")
                || l.contains(" cylinder ")
                || l.starts_with("cylinder ")
        });
        for l in particle_lines.take(2000) {
            assert_eq!(l.split_whitespace().count(), fields, "{l}");
        }
        let frames = if format == "extxyz" {
            read_ext_xyz(&path).unwrap()
        } else {
            read_lammps_dump(&path).unwrap()
        };
        check_indices(&frames[0]);
        // The accelerations are the sensors' (force / mass), bit for bit at the same step.
        let csv = std::fs::read_to_string(out.join("sensors.csv")).unwrap();
        let mut rows = csv.lines();
        let head: Vec<&str> = rows.next().unwrap().split(',').collect();
        let col = head.iter().position(|h| *h == "X8Y10_ax").unwrap();
        let rows: Vec<Vec<f64>> = rows
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        let s = read_json(&out.join("summary.json"));
        assert_eq!(s["sensor_interval_steps"], 1);
        let particle = |f: &TrajFrame| {
            (0..f.x.len())
                .find(|&i| f.species[i] == "sphere" && f.lattice[i] == [8, 10])
                .unwrap()
        };
        let mut loaded = 0;
        for f in &frames[1..] {
            let p = particle(f);
            let row = &rows[f.step as usize]; // sensors.csv starts at step 0
            assert_eq!(row[0], f.time, "{format}: step {} time", f.step);
            assert_eq!(
                (f.ax[p], f.ay[p]),
                (row[col], row[col + 1]),
                "{format}: step {}",
                f.step
            );
            assert!(f.az.iter().all(|&a| a == 0.0));
            loaded += usize::from(f.ax[p] != 0.0);
        }
        assert!(
            loaded > 0,
            "{format}: the pulse never reached X8Y10 in the frames"
        );
    }
}
