//! `granular-crystal crystal`: one crystal of the paper's four systems, with the flags' overrides.
use crate::model::error::{AppError, AppResult, positive};
use crate::model::materials::MaterialTable;
use crate::model::scene::{IntegratorKind, Resolved, Scene, TrajectorySpec, parse_sensor};
use crate::report::progress::progress_bar;
use crate::report::tables::print_table;
use crate::study::crystal::run_and_write;
use clap::Args;
use std::path::{Path, PathBuf};

/// Options of `crystal`.
#[derive(Debug, Args)]
pub struct CrystalArgs {
    /// steel-ptfe, delrin-ptfe, steel-steel or delrin-steel (sphere–cylinder materials).
    #[arg(long)]
    pub system: String,
    /// verlet, rk4, yoshida4, or auto (with --accuracy: the fewest force evaluations).
    #[arg(long, default_value = "verlet")]
    pub integrator: String,
    /// Contact forces in f64, or f32 in displacement form (see docs/conventions.md, "Precision").
    #[arg(long, default_value = "f64")]
    pub precision: String,
    /// Time step, s (default: automatic; see below).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// End time, s (default: automatic; see below).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub t_end: Option<f64>,
    /// Output folder (default: results/SYSTEM, the system name).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Striker speed, m/s (default 0.73 for steel spheres, 0.92 for delrin).
    #[arg(long, value_name = "M_PER_S", allow_hyphen_values = true)]
    pub striker_velocity: Option<f64>,
    /// Striker material, a built-in name (default: the spheres'; needs --striker-velocity).
    #[arg(long, value_name = "NAME")]
    pub striker_material: Option<String>,
    /// Striker radius, m (default: the spheres'; needs --striker-velocity).
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub striker_radius: Option<f64>,
    /// Striker mass, kg (default: density x volume; needs --striker-velocity).
    #[arg(long, value_name = "KG", allow_hyphen_values = true)]
    pub striker_mass: Option<f64>,
    /// Columns of spheres (default 20).
    #[arg(long)]
    pub nx: Option<usize>,
    /// Rows of spheres, even (default 20).
    #[arg(long)]
    pub ny: Option<usize>,
    /// Confine the crystal in a box of flat walls (sides and far end).
    #[arg(long = "box")]
    pub boxed: bool,
    /// Wall material of the box (default: the sphere material).
    #[arg(long)]
    pub wall_material: Option<String>,
    /// With --box: the four walls push with this force per row or column of spheres, N, and
    /// the struck crystal starts at its static equilibrium (docs/precompression.md).
    #[arg(long, value_name = "F_N", allow_hyphen_values = true)]
    pub precompression: Option<f64>,
    /// Extra sensor(s), e.g. --sensor X10Y10 (repeatable).
    #[arg(long = "sensor", value_name = "XnYm")]
    pub sensors: Vec<String>,
    /// Record sensors every this many steps.
    #[arg(long, default_value_t = 1)]
    pub sensor_interval: u64,
    /// Times (s, comma-separated) at which to record the compressive force field.
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "SECONDS",
        allow_hyphen_values = true
    )]
    pub field_times: Vec<f64>,
    /// Write an OVITO-readable trajectory: extxyz or lammps.
    #[arg(long, value_name = "FORMAT")]
    pub trajectory: Option<String>,
    /// Trajectory frame every this many steps.
    #[arg(long, default_value_t = 20)]
    pub trajectory_every: u64,
    /// Skip the figures.
    #[arg(long)]
    pub no_figures: bool,
    /// Record each sensor's force beside its acceleration (sensors.csv `<name>_force`,
    /// summary.json `sensor_force`; docs/experiments.md).
    #[arg(long)]
    pub sensor_force: bool,
    /// Contact damping.
    #[command(flatten)]
    pub damping: crate::cli::damping::DampingArgs,
    /// Step from a stated accuracy.
    #[command(flatten)]
    pub step_accuracy: crate::cli::step_accuracy::StepAccuracyArgs,
    /// Warnings as errors.
    #[command(flatten)]
    pub sense: crate::cli::sense::SenseArgs,
    /// Which pulse is the leading one.
    #[command(flatten)]
    pub lead: crate::cli::lead_pulse::LeadPulseArgs,
    /// The acquisition chain over the run's records.
    #[command(flatten)]
    pub acquisition: crate::cli::acquisition::AcquisitionArgs,
}

/// The striker as built from `--striker-material/-radius/-mass` (each checked with its flag's name).
fn striker_flags(a: &CrystalArgs, s: &mut Scene) -> AppResult<()> {
    let e = &mut s.excitation;
    if let Some(n) = &a.striker_material {
        MaterialTable::default().get("--striker-material", n)?;
        e.striker_material = Some(n.clone());
    }
    if let Some(r) = a.striker_radius {
        e.striker_radius = Some(positive("--striker-radius", r, "m")?);
    }
    if let Some(m) = a.striker_mass {
        e.striker_mass = Some(positive("--striker-mass", m, "kg")?);
    }
    let own =
        e.striker_material.is_some() || e.striker_radius.is_some() || e.striker_mass.is_some();
    if own && e.striker_velocity.is_none() {
        return Err(AppError::invalid(
            "--striker-velocity",
            "(missing)",
            "a finite number > 0 m/s; required with --striker-material/-radius/-mass (the \
             paper's speeds are those of its striker, a copy of a crystal sphere)",
        ));
    }
    Ok(())
}

/// The scene the `crystal` flags describe (validated with the flags' names).
pub fn crystal_scene(a: &CrystalArgs) -> AppResult<Scene> {
    let mut s = Scene::for_system(&a.system)?;
    if a.integrator != "auto" {
        IntegratorKind::parse("--integrator", &a.integrator)?;
    }
    s.run.integrator = a.integrator.clone();
    a.step_accuracy.apply(&mut s)?;
    crate::model::precision::Precision::parse("--precision", &a.precision)?;
    s.run.precision = a.precision.clone();
    if let Some(dt) = a.dt {
        s.run.dt = Some(positive("--dt", dt, "s")?);
    }
    if let Some(t) = a.t_end {
        s.run.t_end = Some(positive("--t-end", t, "s")?);
    }
    if let Some(v) = a.striker_velocity {
        s.excitation.striker_velocity = Some(positive("--striker-velocity", v, "m/s")?);
    }
    striker_flags(a, &mut s)?;
    if let Some(nx) = a.nx {
        if !(2..=2000).contains(&nx) {
            return Err(AppError::invalid("--nx", nx, "an integer in 2..=2000"));
        }
        s.lattice.nx = nx;
    }
    if let Some(ny) = a.ny {
        if !(2..=2000).contains(&ny) || !ny.is_multiple_of(2) {
            return Err(AppError::invalid("--ny", ny, "an even integer in 2..=2000"));
        }
        s.lattice.ny = ny;
    }
    if a.nx.is_some() || a.ny.is_some() {
        // The paper's positions only exist on a large enough crystal; keep those that fit.
        let fits = crate::model::scene::PAPER_SENSORS
            .iter()
            .all(|n| parse_sensor("", n, s.lattice.nx, s.lattice.ny).is_ok());
        if !fits {
            s.sensors.paper = false;
            s.sensors.extra = crate::model::scene::PAPER_SENSORS
                .iter()
                .filter(|n| parse_sensor("", n, s.lattice.nx, s.lattice.ny).is_ok())
                .map(|n| n.to_string())
                .collect();
        }
    }
    for n in &a.sensors {
        parse_sensor("--sensor", n, s.lattice.nx, s.lattice.ny)?;
        s.sensors.extra.push(n.clone());
    }
    if s.sensors.extra.is_empty() && !s.sensors.paper {
        return Err(AppError::invalid(
            "--nx/--ny",
            "too small",
            "a lattice holding at least one sensor; add one with --sensor",
        ));
    }
    if a.boxed {
        s.boundaries.kind = "box".into();
        if let Some(m) = &a.wall_material {
            MaterialTable::default().get("--wall-material", m)?;
            s.boundaries.wall_material = Some(m.clone());
        }
    } else if a.wall_material.is_some() {
        return Err(AppError::invalid(
            "--wall-material",
            "given without --box",
            "use together with --box",
        ));
    }
    s.boundaries.precompression_n = a.precompression;
    if a.sensor_interval == 0 {
        return Err(AppError::invalid(
            "--sensor-interval",
            0,
            "an integer >= 1 (steps)",
        ));
    }
    s.run.sensor_interval = a.sensor_interval;
    if !a.field_times.is_empty() {
        for &t in &a.field_times {
            if !(t.is_finite() && t >= 0.0) {
                return Err(AppError::invalid(
                    "--field-times",
                    crate::model::error::num(t),
                    "finite times >= 0 s",
                ));
            }
        }
        s.output.force_field_times = Some(a.field_times.clone());
    }
    if let Some(f) = &a.trajectory {
        if !matches!(f.as_str(), "extxyz" | "lammps") {
            return Err(AppError::invalid("--trajectory", f, "extxyz, lammps"));
        }
        if a.trajectory_every == 0 {
            return Err(AppError::invalid(
                "--trajectory-every",
                0,
                "an integer >= 1 (steps)",
            ));
        }
        s.output.trajectory = Some(TrajectorySpec {
            format: f.clone(),
            every: a.trajectory_every,
        });
    }
    s.output.figures = !a.no_figures;
    s.output.sensor_force = a.sensor_force;
    s.damping = a.damping.spec()?;
    a.lead.apply(&mut s)?;
    a.acquisition.apply(&mut s)?;
    Ok(s)
}

/// One crystal scene into `out` (default `results/<scene name>`), with its table.
pub fn run_one(resolved: &Resolved, out: Option<PathBuf>, quiet: bool) -> AppResult<()> {
    let out = out.unwrap_or_else(|| Path::new("results").join(&resolved.name));
    let r = run_and_write(resolved, &out, progress_bar(quiet, None))?;
    if !quiet {
        print_table(std::slice::from_ref(&r));
    }
    Ok(())
}

/// Runs `crystal` with these flags.
pub fn run(a: &CrystalArgs, quiet: bool) -> AppResult<()> {
    let mut r = crystal_scene(a)?.resolve()?;
    if let Some(c) = r.acquisition.as_mut() {
        // The chain came from the flags: name them in what is checked after the run.
        c.prefix = "--".into();
    }
    a.sense.review(&r.name, &r.warnings)?;
    run_one(&r, a.out.clone(), quiet)
}
