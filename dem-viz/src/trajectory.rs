//! Trajectory files that OVITO (and other viewers) read: extended XYZ and LAMMPS text dumps.
//!
//! Both writers have the same shape: `new(path)` opens a temporary file next to `path`,
//! [`write_frame`](ExtXyzWriter::write_frame) appends one [`Frame`], and `finish()` flushes,
//! syncs and renames the temporary file over `path`. A writer dropped without `finish()`
//! (e.g. after an error) deletes its temporary file and leaves any existing `path` intact.
//!
//! Numbers are written with Rust's shortest round-trip exponent format (`{:e}`), so the
//! readers here ([`read_ext_xyz`], [`read_lammps_dump`]) recover them bit for bit.
//! The simulation is 2-D: z and vz are written as 0.

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

use crate::atomic::AtomicFile;
use crate::{VizError, check_finite, check_len};

/// One snapshot of a 2-D particle system, as parallel slices (particle `i` is index `i` of
/// every slice).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame<'a> {
    /// Integration step number (LAMMPS `TIMESTEP`; `Step=` in extended XYZ).
    pub step: u64,
    /// Simulation time (s).
    pub time: f64,
    /// Species index of each particle into `species_names`.
    pub species: &'a [usize],
    /// Species names (no whitespace), e.g. `["delrin", "ptfe"]`, written as the particle type
    /// in both formats.
    pub species_names: &'a [&'a str],
    /// Positions (m).
    pub x: &'a [f64],
    /// Positions (m).
    pub y: &'a [f64],
    /// Velocities (m/s).
    pub vx: &'a [f64],
    /// Velocities (m/s).
    pub vy: &'a [f64],
    /// Radii (m).
    pub radius: &'a [f64],
    /// Per-particle compressive force (N), e.g. the sum of contact-force magnitudes.
    pub force: &'a [f64],
    /// Simulation box `[xlo, xhi, ylo, yhi]` (m); `None` uses the bounding box of the discs.
    pub bounds: Option<[f64; 4]>,
    /// Per-particle integer indices `[X, Y]` (e.g. a crystal's lattice labels), written as the
    /// columns `lattice_x`, `lattice_y` when given; `None` leaves the file as without them.
    pub lattice: Option<&'a [[i32; 2]]>,
    /// Per-particle acceleration `[ax, ay]` (m/s²), written as the columns `ax`, `ay`, `az`
    /// (= 0) after the lattice indices when given; `None` leaves the file as without them.
    pub accel: Option<[&'a [f64]; 2]>,
}

impl Frame<'_> {
    fn validate(&self) -> Result<(), VizError> {
        let n = self.x.len();
        check_len("frame.y", self.y.len(), n, "frame.x")?;
        check_len("frame.vx", self.vx.len(), n, "frame.x")?;
        check_len("frame.vy", self.vy.len(), n, "frame.x")?;
        check_len("frame.radius", self.radius.len(), n, "frame.x")?;
        check_len("frame.force", self.force.len(), n, "frame.x")?;
        check_len("frame.species", self.species.len(), n, "frame.x")?;
        if let Some(l) = self.lattice {
            check_len("frame.lattice", l.len(), n, "frame.x")?;
        }
        if let Some([ax, ay]) = self.accel {
            check_len("frame.accel[0]", ax.len(), n, "frame.x")?;
            check_len("frame.accel[1]", ay.len(), n, "frame.x")?;
            check_finite("frame.accel[0]", ax)?;
            check_finite("frame.accel[1]", ay)?;
        }
        check_finite("frame.time", &[self.time])?;
        for (name, v) in [
            ("frame.x", self.x),
            ("frame.y", self.y),
            ("frame.vx", self.vx),
            ("frame.vy", self.vy),
            ("frame.radius", self.radius),
            ("frame.force", self.force),
        ] {
            check_finite(name, v)?;
        }
        if let Some(b) = self.bounds {
            check_finite("frame.bounds", &b)?;
            if !(b[0] < b[1] && b[2] < b[3]) {
                return Err(VizError::InvalidArgument {
                    what: "frame.bounds".into(),
                    value: format!("{b:?}"),
                    allowed: "[xlo, xhi, ylo, yhi] with xlo < xhi and ylo < yhi".into(),
                });
            }
        }
        for (k, name) in self.species_names.iter().enumerate() {
            if name.is_empty() || name.chars().any(|c| c.is_whitespace() || c == '"') {
                return Err(VizError::InvalidArgument {
                    what: format!("frame.species_names[{k}]"),
                    value: format!("{name:?}"),
                    allowed: "a non-empty name without whitespace or quotes".into(),
                });
            }
        }
        if let Some(i) = self
            .species
            .iter()
            .position(|&s| s >= self.species_names.len())
        {
            return Err(VizError::InvalidArgument {
                what: format!("frame.species[{i}]"),
                value: self.species[i].to_string(),
                allowed: format!(
                    "an index below species_names.len() = {}",
                    self.species_names.len()
                ),
            });
        }
        Ok(())
    }

    /// `[xlo, xhi, ylo, yhi, zlo, zhi]`; z spans ±max radius so the box is not degenerate.
    fn box6(&self) -> [f64; 6] {
        let rmax = self.radius.iter().copied().fold(0.0, f64::max);
        let rz = if rmax > 0.0 { rmax } else { 1.0 };
        let [xlo, xhi, ylo, yhi] = self.bounds.unwrap_or_else(|| {
            let mut b = [
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ];
            for i in 0..self.x.len() {
                let r = self.radius[i];
                b = [
                    b[0].min(self.x[i] - r),
                    b[1].max(self.x[i] + r),
                    b[2].min(self.y[i] - r),
                    b[3].max(self.y[i] + r),
                ];
            }
            if self.x.is_empty() {
                [-rz, rz, -rz, rz]
            } else {
                b
            }
        });
        [xlo, xhi, ylo, yhi, -rz, rz]
    }

    /// The optional columns of particle `i` (lattice indices, then acceleration), each with a
    /// leading space; empty when the frame has neither.
    fn extra_columns(&self, i: usize, s: &mut String) {
        use std::fmt::Write as _;
        if let Some(l) = self.lattice {
            let _ = write!(s, " {} {}", l[i][0], l[i][1]);
        }
        if let Some([ax, ay]) = self.accel {
            let _ = write!(s, " {:e} {:e} 0", ax[i], ay[i]);
        }
    }

    /// The `Properties=` value of this frame: [`EXT_XYZ_PROPERTIES`], then
    /// [`EXT_XYZ_LATTICE`] and [`EXT_XYZ_ACCEL`] where the frame has them.
    fn ext_xyz_properties(&self) -> String {
        let mut p = EXT_XYZ_PROPERTIES.to_string();
        if self.lattice.is_some() {
            p = format!("{p}:{EXT_XYZ_LATTICE}");
        }
        if self.accel.is_some() {
            p = format!("{p}:{EXT_XYZ_ACCEL}");
        }
        p
    }

    /// The `ITEM: ATOMS` column names of this frame (the optional ones where it has them).
    fn dump_columns(&self) -> String {
        let mut c = String::from("id type x y z vx vy vz radius compressive_force");
        if self.lattice.is_some() {
            c.push_str(" lattice_x lattice_y");
        }
        if self.accel.is_some() {
            c.push_str(" ax ay az");
        }
        c
    }
}

/// Extended XYZ (OVITO reads it): per frame, N, a comment line with
/// Lattice/Origin/Properties/Time/Step/pbc, then per particle: species name, x y z(=0),
/// vx vy vz(=0), radius, compressive_force.
#[derive(Debug)]
pub struct ExtXyzWriter {
    file: AtomicFile,
    frames: usize,
}

/// The `Properties=` value the writer emits for a frame without the optional columns, and
/// the columns every file has.
pub const EXT_XYZ_PROPERTIES: &str =
    "species:S:1:pos:R:3:velo:R:3:radius:R:1:compressive_force:R:1";
/// The optional lattice-index columns (two integers, [`Frame::lattice`]), after
/// [`EXT_XYZ_PROPERTIES`].
pub const EXT_XYZ_LATTICE: &str = "lattice_x:I:1:lattice_y:I:1";
/// The optional acceleration columns (three reals, z = 0, [`Frame::accel`]), last.
pub const EXT_XYZ_ACCEL: &str = "ax:R:1:ay:R:1:az:R:1";

impl ExtXyzWriter {
    /// Starts a trajectory that will become `path` on [`finish`](Self::finish).
    pub fn new(path: impl AsRef<Path>) -> Result<Self, VizError> {
        Ok(Self {
            file: AtomicFile::create(path.as_ref())?,
            frames: 0,
        })
    }

    /// Appends one frame (validated first: nothing is written for an invalid frame).
    pub fn write_frame(&mut self, frame: &Frame) -> Result<(), VizError> {
        frame.validate()?;
        let b = frame.box6();
        let mut s = String::with_capacity(64 + frame.x.len() * 160);
        use std::fmt::Write as _;
        let _ = writeln!(s, "{}", frame.x.len());
        let _ = writeln!(
            s,
            "Lattice=\"{:e} 0 0 0 {:e} 0 0 0 {:e}\" Origin=\"{:e} {:e} {:e}\" Properties={} Time={:e} Step={} pbc=\"F F F\"",
            b[1] - b[0],
            b[3] - b[2],
            b[5] - b[4],
            b[0],
            b[2],
            b[4],
            frame.ext_xyz_properties(),
            frame.time,
            frame.step
        );
        for i in 0..frame.x.len() {
            let _ = write!(
                s,
                "{} {:e} {:e} 0 {:e} {:e} 0 {:e} {:e}",
                frame.species_names[frame.species[i]],
                frame.x[i],
                frame.y[i],
                frame.vx[i],
                frame.vy[i],
                frame.radius[i],
                frame.force[i]
            );
            frame.extra_columns(i, &mut s);
            s.push('\n');
        }
        self.file.write_str(&s)?;
        self.frames += 1;
        Ok(())
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Flushes and atomically moves the file into place; returns its path.
    pub fn finish(self) -> Result<PathBuf, VizError> {
        self.file.finish()
    }
}

/// LAMMPS dump text (ITEM: TIME / TIMESTEP / NUMBER OF ATOMS / BOX BOUNDS / ATOMS id type x y z
/// vx vy vz radius compressive_force) — OVITO reads it too. Atom ids are 1-based; the `type`
/// column holds the species *names* (as LAMMPS writes type labels with `dump_modify types
/// labels`), the same names and the same `compressive_force` column as the extended XYZ file.
#[derive(Debug)]
pub struct LammpsDumpWriter {
    file: AtomicFile,
    frames: usize,
}

impl LammpsDumpWriter {
    /// Starts a dump that will become `path` on [`finish`](Self::finish).
    pub fn new(path: impl AsRef<Path>) -> Result<Self, VizError> {
        Ok(Self {
            file: AtomicFile::create(path.as_ref())?,
            frames: 0,
        })
    }

    /// Appends one frame (validated first: nothing is written for an invalid frame).
    pub fn write_frame(&mut self, frame: &Frame) -> Result<(), VizError> {
        frame.validate()?;
        let b = frame.box6();
        let mut s = String::with_capacity(256 + frame.x.len() * 160);
        use std::fmt::Write as _;
        let _ = writeln!(s, "ITEM: TIME\n{:e}", frame.time);
        let _ = writeln!(s, "ITEM: TIMESTEP\n{}", frame.step);
        let _ = writeln!(s, "ITEM: NUMBER OF ATOMS\n{}", frame.x.len());
        let _ = writeln!(s, "ITEM: BOX BOUNDS ff ff ff");
        for k in 0..3 {
            let _ = writeln!(s, "{:e} {:e}", b[2 * k], b[2 * k + 1]);
        }
        let _ = writeln!(s, "ITEM: ATOMS {}", frame.dump_columns());
        for i in 0..frame.x.len() {
            let _ = write!(
                s,
                "{} {} {:e} {:e} 0 {:e} {:e} 0 {:e} {:e}",
                i + 1,
                frame.species_names[frame.species[i]],
                frame.x[i],
                frame.y[i],
                frame.vx[i],
                frame.vy[i],
                frame.radius[i],
                frame.force[i]
            );
            frame.extra_columns(i, &mut s);
            s.push('\n');
        }
        self.file.write_str(&s)?;
        self.frames += 1;
        Ok(())
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Flushes and atomically moves the file into place; returns its path.
    pub fn finish(self) -> Result<PathBuf, VizError> {
        self.file.finish()
    }
}

/// A frame read back from a trajectory file (owned data, z components included).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TrajFrame {
    /// Step number.
    pub step: u64,
    /// Time (s).
    pub time: f64,
    /// Per-particle species, as written: the name (both formats), or the LAMMPS type number of
    /// a dump written before the type column held names.
    pub species: Vec<String>,
    /// Positions.
    pub x: Vec<f64>,
    /// Positions.
    pub y: Vec<f64>,
    /// Positions.
    pub z: Vec<f64>,
    /// Velocities.
    pub vx: Vec<f64>,
    /// Velocities.
    pub vy: Vec<f64>,
    /// Velocities.
    pub vz: Vec<f64>,
    /// Radii.
    pub radius: Vec<f64>,
    /// Compressive force.
    pub force: Vec<f64>,
    /// Lattice indices `[X, Y]` (empty when the file has no `lattice_x`, `lattice_y` columns).
    pub lattice: Vec<[i32; 2]>,
    /// Accelerations (empty when the file has no `ax`, `ay`, `az` columns).
    pub ax: Vec<f64>,
    /// Accelerations.
    pub ay: Vec<f64>,
    /// Accelerations.
    pub az: Vec<f64>,
    /// `[xlo, xhi, ylo, yhi, zlo, zhi]`.
    pub bounds: [f64; 6],
}

struct Lines {
    path: PathBuf,
    inner: std::io::Lines<BufReader<File>>,
    line: usize,
}

impl Lines {
    fn open(path: &Path) -> Result<Self, VizError> {
        let f = File::open(path).map_err(|source| VizError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Ok(Self {
            path: path.to_path_buf(),
            inner: BufReader::new(f).lines(),
            line: 0,
        })
    }
    fn next(&mut self) -> Result<Option<String>, VizError> {
        self.line += 1;
        match self.inner.next() {
            None => Ok(None),
            Some(Ok(l)) => Ok(Some(l)),
            Some(Err(source)) => Err(VizError::Io {
                path: self.path.clone(),
                source,
            }),
        }
    }
    fn need(&mut self, what: &str) -> Result<String, VizError> {
        self.next()?
            .ok_or_else(|| self.err(format!("unexpected end of file, expected {what}")))
    }
    /// The next line, parsed as one number.
    fn need_num<T: std::str::FromStr>(&mut self, what: &str) -> Result<T, VizError> {
        let l = self.need(what)?;
        self.num(Some(l.trim()), what)
    }
    fn err(&self, message: String) -> VizError {
        VizError::Parse {
            path: self.path.clone(),
            line: self.line,
            message,
        }
    }
    fn num<T: std::str::FromStr>(&self, tok: Option<&str>, what: &str) -> Result<T, VizError> {
        let tok = tok.ok_or_else(|| self.err(format!("missing {what}")))?;
        tok.parse()
            .map_err(|_| self.err(format!("{what}: cannot parse {tok:?}")))
    }
}

/// Splits an extended-XYZ comment line into `key=value` pairs (values may be double-quoted).
fn ext_xyz_pairs(line: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut chars = line.chars().peekable();
    loop {
        while chars.peek().is_some_and(|c| c.is_whitespace()) {
            chars.next();
        }
        if chars.peek().is_none() {
            break;
        }
        let key: String =
            std::iter::from_fn(|| chars.next_if(|&c| c != '=' && !c.is_whitespace())).collect();
        let mut value = String::new();
        if chars.next_if_eq(&'=').is_some() {
            if chars.next_if_eq(&'"').is_some() {
                value = std::iter::from_fn(|| chars.next_if(|&c| c != '"')).collect();
                chars.next();
            } else {
                value = std::iter::from_fn(|| chars.next_if(|&c| !c.is_whitespace())).collect();
            }
        }
        out.push((key, value));
    }
    out
}

/// Which optional columns (lattice indices, acceleration) a `Properties=` value holds, `None`
/// if it is not one the writer emits.
fn ext_xyz_optional(v: &str) -> Option<(bool, bool)> {
    let rest = v.strip_prefix(EXT_XYZ_PROPERTIES)?;
    let (lattice, rest) = match rest
        .strip_prefix(':')
        .and_then(|r| r.strip_prefix(EXT_XYZ_LATTICE))
    {
        Some(r) => (true, r),
        None => (false, rest),
    };
    match rest {
        "" => Some((lattice, false)),
        _ if rest.strip_prefix(':') == Some(EXT_XYZ_ACCEL) => Some((lattice, true)),
        _ => None,
    }
}

/// Reads an extended XYZ file written by [`ExtXyzWriter`] (columns as in
/// [`EXT_XYZ_PROPERTIES`]).
pub fn read_ext_xyz(path: impl AsRef<Path>) -> Result<Vec<TrajFrame>, VizError> {
    let mut lines = Lines::open(path.as_ref())?;
    let mut frames = Vec::new();
    while let Some(first) = lines.next()? {
        if first.trim().is_empty() {
            continue;
        }
        let n: usize = lines.num(Some(first.trim()), "particle count")?;
        let comment = lines.need("comment line")?;
        let mut fr = TrajFrame::default();
        let (mut lattice, mut origin) = (None, None);
        let mut columns = (false, false);
        for (k, v) in ext_xyz_pairs(&comment) {
            match k.as_str() {
                "Properties" => {
                    columns = ext_xyz_optional(&v).ok_or_else(|| {
                        lines.err(format!(
                            "Properties={v} is not the supported {EXT_XYZ_PROPERTIES}, \
                             optionally followed by :{EXT_XYZ_LATTICE} and :{EXT_XYZ_ACCEL}"
                        ))
                    })?;
                }
                "Time" => fr.time = lines.num(Some(&v), "Time")?,
                "Step" => fr.step = lines.num(Some(&v), "Step")?,
                "Lattice" => {
                    let t: Result<Vec<f64>, _> = v
                        .split_whitespace()
                        .map(|t| lines.num(Some(t), "Lattice"))
                        .collect();
                    lattice = Some(t?);
                }
                "Origin" => {
                    let t: Result<Vec<f64>, _> = v
                        .split_whitespace()
                        .map(|t| lines.num(Some(t), "Origin"))
                        .collect();
                    origin = Some(t?);
                }
                _ => {}
            }
        }
        match (lattice, origin) {
            (Some(l), Some(o)) if l.len() == 9 && o.len() == 3 => {
                fr.bounds = [o[0], o[0] + l[0], o[1], o[1] + l[4], o[2], o[2] + l[8]];
            }
            _ => {
                return Err(
                    lines.err("comment line needs a 9-number Lattice and a 3-number Origin".into())
                );
            }
        }
        for _ in 0..n {
            let l = lines.need("a particle line")?;
            let mut t = l.split_whitespace();
            fr.species.push(
                t.next()
                    .ok_or_else(|| lines.err("missing species".into()))?
                    .to_string(),
            );
            for v in [
                &mut fr.x,
                &mut fr.y,
                &mut fr.z,
                &mut fr.vx,
                &mut fr.vy,
                &mut fr.vz,
                &mut fr.radius,
                &mut fr.force,
            ] {
                v.push(lines.num(t.next(), "particle column")?);
            }
            if columns.0 {
                let x = lines.num(t.next(), "lattice_x")?;
                fr.lattice.push([x, lines.num(t.next(), "lattice_y")?]);
            }
            if columns.1 {
                for v in [&mut fr.ax, &mut fr.ay, &mut fr.az] {
                    v.push(lines.num(t.next(), "acceleration column")?);
                }
            }
            if t.next().is_some() {
                return Err(lines.err("too many columns".into()));
            }
        }
        frames.push(fr);
    }
    Ok(frames)
}

/// One atom line of a dump: id, type, the eight required reals, the optional lattice indices
/// and acceleration.
type Row = (usize, String, [f64; 8], Option<[i32; 2]>, Option<[f64; 3]>);

/// Reads a LAMMPS text dump with at least the columns `id type x y z vx vy vz radius
/// compressive_force` (in any order; `fcomp`, the name before 0.2, is read as well) and, where
/// the header names them, `lattice_x lattice_y` and `ax ay az`; atoms are returned sorted by
/// `id`, types as written (names, or numbers in older files).
pub fn read_lammps_dump(path: impl AsRef<Path>) -> Result<Vec<TrajFrame>, VizError> {
    let mut lines = Lines::open(path.as_ref())?;
    let mut frames = Vec::new();
    let mut fr = TrajFrame::default();
    while let Some(l) = lines.next()? {
        let l = l.trim();
        if l.is_empty() {
            continue;
        }
        match l {
            "ITEM: TIME" => fr.time = lines.need_num("TIME")?,
            "ITEM: TIMESTEP" => fr.step = lines.need_num("TIMESTEP")?,
            "ITEM: NUMBER OF ATOMS" => {
                let n: usize = lines.need_num("NUMBER OF ATOMS")?;
                fr.x = Vec::with_capacity(n);
                fr.species = vec![String::new(); n];
            }
            _ if l.starts_with("ITEM: BOX BOUNDS") => {
                for k in 0..3 {
                    let b = lines.need("box bounds")?;
                    let mut t = b.split_whitespace();
                    fr.bounds[2 * k] = lines.num(t.next(), "box lo")?;
                    fr.bounds[2 * k + 1] = lines.num(t.next(), "box hi")?;
                }
            }
            _ if l.starts_with("ITEM: ATOMS") => {
                let cols: Vec<&str> = l["ITEM: ATOMS".len()..].split_whitespace().collect();
                let col = |name: &str| {
                    cols.iter()
                        .position(|c| *c == name)
                        .ok_or_else(|| lines.err(format!("ATOMS has no column {name}")))
                };
                let idx = [
                    col("x")?,
                    col("y")?,
                    col("z")?,
                    col("vx")?,
                    col("vy")?,
                    col("vz")?,
                    col("radius")?,
                    // `fcomp`: the column's name in dumps written before it matched extxyz.
                    col("compressive_force").or_else(|_| col("fcomp"))?,
                ];
                let (id_col, type_col) = (col("id")?, col("type")?);
                let has = |name: &str| cols.iter().position(|c| *c == name);
                let lattice_cols = has("lattice_x").zip(has("lattice_y"));
                let accel_cols = [has("ax"), has("ay"), has("az")];
                let accel_cols: Option<Vec<usize>> = accel_cols.iter().copied().collect();
                let n = fr.species.len();
                let mut rows: Vec<Row> = Vec::with_capacity(n);
                for _ in 0..n {
                    let row = lines.need("an atom line")?;
                    let t: Vec<&str> = row.split_whitespace().collect();
                    if t.len() != cols.len() {
                        return Err(lines.err(format!(
                            "{} columns, header names {}",
                            t.len(),
                            cols.len()
                        )));
                    }
                    let id: usize = lines.num(Some(t[id_col]), "id")?;
                    let mut vals = [0.0; 8];
                    for (v, &c) in vals.iter_mut().zip(&idx) {
                        *v = lines.num(Some(t[c]), cols[c])?;
                    }
                    let lattice = match lattice_cols {
                        Some((a, b)) => Some([
                            lines.num(Some(t[a]), "lattice_x")?,
                            lines.num(Some(t[b]), "lattice_y")?,
                        ]),
                        None => None,
                    };
                    let accel = match &accel_cols {
                        Some(c) => Some([
                            lines.num(Some(t[c[0]]), "ax")?,
                            lines.num(Some(t[c[1]]), "ay")?,
                            lines.num(Some(t[c[2]]), "az")?,
                        ]),
                        None => None,
                    };
                    rows.push((id, t[type_col].to_string(), vals, lattice, accel));
                }
                rows.sort_by_key(|r| r.0);
                let mut done = std::mem::take(&mut fr);
                done.species.clear();
                for (_, ty, v, lattice, accel) in rows {
                    done.species.push(ty);
                    done.lattice.extend(lattice);
                    if let Some([ax, ay, az]) = accel {
                        done.ax.push(ax);
                        done.ay.push(ay);
                        done.az.push(az);
                    }
                    for (dst, val) in [
                        &mut done.x,
                        &mut done.y,
                        &mut done.z,
                        &mut done.vx,
                        &mut done.vy,
                        &mut done.vz,
                        &mut done.radius,
                        &mut done.force,
                    ]
                    .into_iter()
                    .zip(v)
                    {
                        dst.push(val);
                    }
                }
                frames.push(done);
            }
            other => return Err(lines.err(format!("unexpected line {other:?}"))),
        }
    }
    Ok(frames)
}
