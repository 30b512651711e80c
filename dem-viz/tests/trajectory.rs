//! Trajectory writers: round trip through the files (numbers bit-for-bit), atomic
//! replacement, and named errors for bad frames.

mod common;

use common::*;
use dem_viz::VizError;
use dem_viz::trajectory::*;

/// Owned data behind a [`Frame`], with awkward numbers (tiny, huge, negative, irrational).
struct Data {
    species: Vec<usize>,
    x: Vec<f64>,
    y: Vec<f64>,
    vx: Vec<f64>,
    vy: Vec<f64>,
    r: Vec<f64>,
    f: Vec<f64>,
}

fn data(n: usize, seed: f64) -> Data {
    let g =
        |k: usize, i: usize| ((i as f64 + 1.0) * (k as f64 + seed) * std::f64::consts::PI).sin();
    Data {
        species: (0..n).map(|i| i % 3).collect(),
        x: (0..n).map(|i| 0.019 * i as f64 + 1e-9 * g(1, i)).collect(),
        y: (0..n).map(|i| -0.5 + g(2, i) / 3.0).collect(),
        vx: (0..n).map(|i| 1e-17 * g(3, i)).collect(),
        vy: (0..n).map(|i| -2.5e3 * g(4, i)).collect(),
        r: (0..n)
            .map(|i| 0.0095 * (1.0 + 0.1 * g(5, i).abs()))
            .collect(),
        f: (0..n).map(|i| 1e6 * g(6, i).abs() + i as f64).collect(),
    }
}

const NAMES: [&str; 3] = ["delrin", "ptfe", "steel"];

fn frame<'a>(d: &'a Data, step: u64, time: f64, bounds: Option<[f64; 4]>) -> Frame<'a> {
    Frame {
        step,
        time,
        species: &d.species,
        species_names: &NAMES,
        x: &d.x,
        y: &d.y,
        vx: &d.vx,
        vy: &d.vy,
        radius: &d.r,
        force: &d.f,
        bounds,
        lattice: None,
        accel: None,
    }
}

fn assert_same(
    read: &TrajFrame,
    d: &Data,
    step: u64,
    time: f64,
    species: impl Fn(usize) -> String,
) {
    assert_eq!(read.step, step);
    assert_eq!(read.time, time);
    assert_eq!(read.x, d.x);
    assert_eq!(read.y, d.y);
    assert_eq!(read.vx, d.vx);
    assert_eq!(read.vy, d.vy);
    assert_eq!(read.radius, d.r);
    assert_eq!(read.force, d.f);
    assert!(read.z.iter().chain(&read.vz).all(|&v| v == 0.0));
    let want: Vec<String> = d.species.iter().map(|&s| species(s)).collect();
    assert_eq!(read.species, want);
}

/// Bounding box of the discs, computed independently of the writer.
fn disc_box(d: &Data) -> [f64; 4] {
    let lo = |v: &[f64]| {
        v.iter()
            .zip(&d.r)
            .map(|(a, r)| a - r)
            .fold(f64::INFINITY, f64::min)
    };
    let hi = |v: &[f64]| {
        v.iter()
            .zip(&d.r)
            .map(|(a, r)| a + r)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    [lo(&d.x), hi(&d.x), lo(&d.y), hi(&d.y)]
}

#[test]
fn ext_xyz_round_trip() {
    let dir = fresh_dir("xyz");
    let path = dir.join("run.extxyz");
    let (a, b) = (data(37, 0.3), data(12, 0.7));
    let mut w = ExtXyzWriter::new(&path).unwrap();
    w.write_frame(&frame(&a, 0, 0.0, None)).unwrap();
    w.write_frame(&frame(
        &b,
        1234,
        1.2345678901234567e-4,
        Some([-1.0, 2.0, -3.0, 4.5]),
    ))
    .unwrap();
    assert_eq!(w.frames(), 2);
    assert!(!path.exists(), "nothing at the target before finish");
    assert_eq!(w.finish().unwrap(), path);

    let frames = read_ext_xyz(&path).unwrap();
    assert_eq!(frames.len(), 2);
    assert_same(&frames[0], &a, 0, 0.0, |s| NAMES[s].to_string());
    assert_same(&frames[1], &b, 1234, 1.2345678901234567e-4, |s| {
        NAMES[s].to_string()
    });
    let bx = disc_box(&a);
    let rz = a.r.iter().copied().fold(0.0, f64::max);
    // Lattice is written as lengths from the origin: allow rounding of hi = origin + length.
    for (got, want) in frames[0]
        .bounds
        .iter()
        .zip([bx[0], bx[1], bx[2], bx[3], -rz, rz])
    {
        assert!((got - want).abs() <= 1e-15, "{got} vs {want}");
    }
    assert_eq!(&frames[1].bounds[..4], &[-1.0, 2.0, -3.0, 4.5]);

    // The header is what OVITO's extended-XYZ reader looks for.
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("37"));
    let comment = lines.next().unwrap();
    for key in [
        "Lattice=\"",
        "Origin=\"",
        "Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:compressive_force:R:1",
        "Time=",
        "pbc=\"F F F\"",
    ] {
        assert!(comment.contains(key), "comment lacks {key}: {comment}");
    }
    assert_eq!(listing(&dir), vec!["run.extxyz"]);
}

#[test]
fn lammps_dump_round_trip() {
    let dir = fresh_dir("dump");
    let path = dir.join("run.lammpstrj");
    let (a, b) = (data(20, 0.1), data(20, 0.9));
    let mut w = LammpsDumpWriter::new(&path).unwrap();
    w.write_frame(&frame(&a, 0, 0.0, None)).unwrap();
    w.write_frame(&frame(&b, 500, 5e-7, None)).unwrap();
    w.finish().unwrap();

    let frames = read_lammps_dump(&path).unwrap();
    assert_eq!(frames.len(), 2);
    // The type column holds the species names, as in the extended XYZ file.
    assert_same(&frames[0], &a, 0, 0.0, |s| NAMES[s].to_string());
    assert_same(&frames[1], &b, 500, 5e-7, |s| NAMES[s].to_string());
    let bx = disc_box(&b);
    assert_eq!(&frames[1].bounds[..4], &bx);

    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("ITEM: TIMESTEP\n500\n"));
    assert!(text.contains("ITEM: NUMBER OF ATOMS\n20\n"));
    assert!(text.contains("ITEM: BOX BOUNDS ff ff ff\n"));
    assert!(text.contains("ITEM: ATOMS id type x y z vx vy vz radius compressive_force\n1 "));
}

/// A dump written before the rename (column `fcomp`, numeric types) still reads, for one release.
#[test]
fn old_lammps_dump_column_name_still_reads() {
    let dir = fresh_dir("old-dump");
    let path = dir.join("old.dump");
    let d = data(4, 0.3);
    let mut w = LammpsDumpWriter::new(&path).unwrap();
    w.write_frame(&frame(&d, 3, 1e-6, None)).unwrap();
    w.finish().unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let mut old = text.replace("radius compressive_force", "radius fcomp");
    for (k, n) in NAMES.iter().enumerate() {
        // `1 delrin 1.9e-2` -> `1 1 1.9e-2`: only the type field (second) holds a name.
        old = old.replace(&format!(" {n} "), &format!(" {} ", k + 1));
    }
    assert_ne!(old, text);
    std::fs::write(&path, &old).unwrap();
    let frames = read_lammps_dump(&path).unwrap();
    assert_same(&frames[0], &d, 3, 1e-6, |s| (s + 1).to_string());
}

#[test]
fn unfinished_writer_never_replaces_a_good_file() {
    let dir = fresh_dir("atomic");
    let path = dir.join("good.extxyz");
    std::fs::write(&path, "previous good result\n").unwrap();
    let d = data(5, 0.2);
    {
        let mut w = ExtXyzWriter::new(&path).unwrap();
        w.write_frame(&frame(&d, 1, 1e-6, None)).unwrap();
        // Simulate an aborted run: the writer is dropped without finish().
    }
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        "previous good result\n"
    );
    assert_eq!(listing(&dir), vec!["good.extxyz"], "temporary file removed");

    let mut w = LammpsDumpWriter::new(&path).unwrap();
    w.write_frame(&frame(&d, 1, 1e-6, None)).unwrap();
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        "previous good result\n",
        "old file until finish"
    );
    w.finish().unwrap();
    assert_eq!(read_lammps_dump(&path).unwrap().len(), 1);
}

#[test]
fn bad_frames_are_named_errors_and_write_nothing() {
    let dir = fresh_dir("badframe");
    let path = dir.join("t.extxyz");
    let mut d = data(6, 0.4);
    d.vx[4] = f64::NAN;
    let mut w = ExtXyzWriter::new(&path).unwrap();
    match w.write_frame(&frame(&d, 0, 0.0, None)) {
        Err(VizError::NonFinite { what, index, .. }) => {
            assert_eq!((what.as_str(), index), ("frame.vx", 4))
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    d.vx[4] = 0.0;
    d.species[2] = 3;
    match w.write_frame(&frame(&d, 0, 0.0, None)) {
        Err(VizError::InvalidArgument { what, .. }) => assert_eq!(what, "frame.species[2]"),
        other => panic!("expected InvalidArgument, got {other:?}"),
    }
    d.species[2] = 0;
    d.r.pop();
    assert!(matches!(
        w.write_frame(&frame(&d, 0, 0.0, None)),
        Err(VizError::LengthMismatch { .. })
    ));
    d.r.push(0.01);
    let names = ["two words"];
    let mut f = frame(&d, 0, 0.0, None);
    let zeros = vec![0usize; d.x.len()];
    f.species = &zeros;
    f.species_names = &names;
    assert!(matches!(
        w.write_frame(&f),
        Err(VizError::InvalidArgument { .. })
    ));
    assert!(matches!(
        w.write_frame(&frame(&d, 0, 0.0, Some([1.0, 0.0, 0.0, 1.0]))),
        Err(VizError::InvalidArgument { .. })
    ));
    assert!(matches!(
        w.write_frame(&frame(&d, 0, f64::INFINITY, None)),
        Err(VizError::NonFinite { .. })
    ));
    // After all the rejected frames one good frame: the file holds exactly that one.
    w.write_frame(&frame(&d, 7, 1e-3, None)).unwrap();
    assert_eq!(w.frames(), 1);
    w.finish().unwrap();
    let frames = read_ext_xyz(&path).unwrap();
    assert_eq!(frames.len(), 1);
    assert_same(&frames[0], &d, 7, 1e-3, |s| NAMES[s].to_string());
}

#[test]
fn unwritable_path_is_an_io_error() {
    let dir = fresh_dir("traj_unwritable");
    let missing = dir.join("nope").join("t.extxyz");
    match ExtXyzWriter::new(&missing) {
        Err(VizError::Io { path, .. }) => assert_eq!(path, dir.join("nope")),
        other => panic!("expected Io, got {other:?}"),
    }
    // A directory where the file should go: the final rename fails, reported with the path.
    std::fs::create_dir(dir.join("taken.lammpstrj")).unwrap();
    let d = data(3, 0.5);
    let mut w = LammpsDumpWriter::new(dir.join("taken.lammpstrj")).unwrap();
    w.write_frame(&frame(&d, 0, 0.0, None)).unwrap();
    match w.finish() {
        Err(VizError::Io { path, .. }) => assert_eq!(path, dir.join("taken.lammpstrj")),
        other => panic!("expected Io, got {other:?}"),
    }
    assert_eq!(
        listing(&dir),
        vec!["taken.lammpstrj"],
        "no temporary file left"
    );
}

#[test]
fn readers_report_malformed_files_with_line_numbers() {
    let dir = fresh_dir("malformed");
    let p = dir.join("bad.extxyz");
    std::fs::write(&p, "2\nLattice=\"1 0 0 0 1 0 0 0 1\" Origin=\"0 0 0\" Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:compressive_force:R:1 Time=0\na 1 2 0 0 0 0 1 1\nb 1 x 0 0 0 0 1 1\n").unwrap();
    match read_ext_xyz(&p) {
        Err(VizError::Parse { line, .. }) => assert_eq!(line, 4),
        other => panic!("expected Parse, got {other:?}"),
    }
    let p = dir.join("bad.lammpstrj");
    std::fs::write(&p, "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\nITEM: ATOMS id type x y z\n1 1 0 0 0\n").unwrap();
    assert!(matches!(read_lammps_dump(&p), Err(VizError::Parse { .. })));
}

/// Lattice indices (negative ones too) and accelerations, per particle.
fn extras(n: usize) -> (Vec<[i32; 2]>, Vec<f64>, Vec<f64>) {
    let lattice = (0..n as i32).map(|i| [i % 7 - 1, 3 * i + 1]).collect();
    let ax = (0..n)
        .map(|i| 1.0e4 * (i as f64 * 0.37).sin() + 1e-300)
        .collect();
    let ay = (0..n).map(|i| -3.3e-7 * (i as f64 + 0.5)).collect();
    (lattice, ax, ay)
}

/// The optional columns go through both formats bit for bit, with the column names OVITO
/// sees (`bench/ovito-check.py` checks that OVITO reads them).
#[test]
fn lattice_indices_and_acceleration_round_trip_in_both_formats() {
    let dir = fresh_dir("extras");
    let d = data(23, 0.4);
    let (lattice, ax, ay) = extras(23);
    let f = Frame {
        lattice: Some(&lattice),
        accel: Some([&ax, &ay]),
        ..frame(&d, 7, 3e-6, None)
    };
    let (xyz, dump) = (dir.join("e.xyz"), dir.join("e.dump"));
    let mut w = ExtXyzWriter::new(&xyz).unwrap();
    w.write_frame(&f).unwrap();
    w.finish().unwrap();
    let mut w = LammpsDumpWriter::new(&dump).unwrap();
    w.write_frame(&f).unwrap();
    w.finish().unwrap();
    for frames in [
        read_ext_xyz(&xyz).unwrap(),
        read_lammps_dump(&dump).unwrap(),
    ] {
        assert_same(&frames[0], &d, 7, 3e-6, |s| NAMES[s].to_string());
        assert_eq!(frames[0].lattice, lattice);
        assert_eq!(frames[0].ax, ax);
        assert_eq!(frames[0].ay, ay);
        assert!(frames[0].az.iter().all(|&a| a == 0.0) && frames[0].az.len() == 23);
    }
    let text = std::fs::read_to_string(&xyz).unwrap();
    assert!(text.contains(&format!(
        "Properties={EXT_XYZ_PROPERTIES}:lattice_x:I:1:lattice_y:I:1:ax:R:1:ay:R:1:az:R:1 "
    )));
    let text = std::fs::read_to_string(&dump).unwrap();
    assert!(text.contains(
        "ITEM: ATOMS id type x y z vx vy vz radius compressive_force lattice_x lattice_y ax ay az\n"
    ));
    // Only one of the two: the other's columns are absent, and read back empty.
    let only = Frame { accel: None, ..f };
    let mut w = ExtXyzWriter::new(&xyz).unwrap();
    w.write_frame(&only).unwrap();
    w.finish().unwrap();
    let r = read_ext_xyz(&xyz).unwrap();
    assert_eq!(r[0].lattice, lattice);
    assert!(r[0].ax.is_empty());
    // A length mismatch is a named error, nothing written.
    let short = Frame {
        accel: Some([&ax[..3], &ay]),
        ..f
    };
    let mut w = LammpsDumpWriter::new(dir.join("bad.dump")).unwrap();
    let e = w.write_frame(&short).unwrap_err().to_string();
    assert!(e.contains("frame.accel[0]"), "{e}");
}

/// A frame without the optional columns writes exactly the bytes it wrote before they
/// existed (both formats, a hand-written expectation).
#[test]
fn files_without_the_optional_columns_are_unchanged() {
    let dir = fresh_dir("bytes");
    let (x, y, v, r, f) = (
        [0.0, 0.02],
        [0.0, -0.01],
        [0.5, 0.0],
        [0.01, 0.005],
        [1.5, 0.0],
    );
    let fr = Frame {
        step: 3,
        time: 1e-6,
        species: &[0, 1],
        species_names: &["sphere", "cylinder"],
        x: &x,
        y: &y,
        vx: &v,
        vy: &v,
        radius: &r,
        force: &f,
        bounds: None,
        lattice: None,
        accel: None,
    };
    let (xyz, dump) = (dir.join("b.xyz"), dir.join("b.dump"));
    let mut w = ExtXyzWriter::new(&xyz).unwrap();
    w.write_frame(&fr).unwrap();
    w.finish().unwrap();
    let mut w = LammpsDumpWriter::new(&dump).unwrap();
    w.write_frame(&fr).unwrap();
    w.finish().unwrap();
    assert_eq!(
        std::fs::read_to_string(&xyz).unwrap(),
        "2\nLattice=\"3.5e-2 0 0 0 2.5e-2 0 0 0 2e-2\" Origin=\"-1e-2 -1.5e-2 -1e-2\" \
         Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:compressive_force:R:1 Time=1e-6 \
         Step=3 pbc=\"F F F\"\n\
         sphere 0e0 0e0 0 5e-1 5e-1 0 1e-2 1.5e0\n\
         cylinder 2e-2 -1e-2 0 0e0 0e0 0 5e-3 0e0\n"
    );
    assert_eq!(
        std::fs::read_to_string(&dump).unwrap(),
        "ITEM: TIME\n1e-6\nITEM: TIMESTEP\n3\nITEM: NUMBER OF ATOMS\n2\n\
         ITEM: BOX BOUNDS ff ff ff\n-1e-2 2.5e-2\n-1.5e-2 1e-2\n-1e-2 1e-2\n\
         ITEM: ATOMS id type x y z vx vy vz radius compressive_force\n\
         1 sphere 0e0 0e0 0 5e-1 5e-1 0 1e-2 1.5e0\n\
         2 cylinder 2e-2 -1e-2 0 0e0 0e0 0 5e-3 0e0\n"
    );
}
