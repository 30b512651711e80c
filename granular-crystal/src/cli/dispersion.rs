//! `granular-crystal dispersion`: the band structure of a precompressed periodic lattice.
use crate::cli::scene_arg::SceneArg;
use crate::model::error::{AppError, AppResult, num};
use crate::model::materials::MaterialTable;
use crate::model::precompression::{DispersionSpec, PeriodicSystem};
use crate::model::scene::{SYSTEMS, system_names};
use crate::study::dispersion::run_and_write_dispersion;
use clap::Args;
use std::path::PathBuf;

/// Options of `dispersion`.
#[derive(Debug, Args)]
pub struct DispersionArgs {
    /// One of the paper's centered-square crystals (steel-ptfe, delrin-ptfe, steel-steel,
    /// delrin-steel).
    #[arg(long, conflicts_with_all = ["scene", "chain", "hexagonal"])]
    pub system: Option<String>,
    /// A crystal's scene file: its lattice (centered square, with or without intruders), radius
    /// and materials; a disordered scene has no unit cell and is refused.
    #[command(flatten)]
    pub scene: SceneArg,
    /// A chain: one material (monatomic) or a comma-separated pattern (steel,delrin: diatomic).
    #[arg(long, conflicts_with_all = ["scene", "hexagonal"])]
    pub chain: Option<String>,
    /// The hexagonal (triangular) packing of one material.
    #[arg(long, conflicts_with = "scene")]
    pub hexagonal: Option<String>,
    /// Without the cylinders (the square packing of the spheres).
    #[arg(long)]
    pub no_intruders: bool,
    /// Static force of each sphere–sphere contact, N (> 0).
    #[arg(long, value_name = "NEWTONS", allow_hyphen_values = true)]
    pub precompression: f64,
    /// Sphere radius, m (a scene's own otherwise).
    #[arg(long, allow_hyphen_values = true)]
    pub radius: Option<f64>,
    /// Leave out the geometric stiffness −(F/d)(I − n nᵀ) of the loaded contacts.
    #[arg(long)]
    pub no_geometric: bool,
    /// Wave vectors per segment of the path.
    #[arg(long, default_value_t = 100)]
    pub points: usize,
    /// Also list the frequencies at this wave vector, "qx,qy" in units of π/a.
    #[arg(long, value_name = "QX,QY", allow_hyphen_values = true)]
    pub q: Option<String>,
    /// Output folder (default: none, print only).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

fn parse_q(s: &str) -> AppResult<(f64, f64)> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let bad = || AppError::invalid("--q", s, "two numbers \"qx,qy\" in units of π/a");
    match parts.as_slice() {
        [x, y] => Ok((x.parse().map_err(|_| bad())?, y.parse().map_err(|_| bad())?)),
        _ => Err(bad()),
    }
}

/// The lattice and materials the flags name, and the default radius.
fn system(a: &DispersionArgs) -> AppResult<(PeriodicSystem, f64)> {
    let nominal = 19.05e-3 / 2.0;
    let table = MaterialTable::default();
    let named = |field: &str, name: &str, t: &MaterialTable| -> AppResult<_> {
        Ok((t.canonical_name(name), t.get(field, name)?))
    };
    if let Some(list) = &a.chain {
        let pattern = (list.split(',').map(str::trim))
            .map(|m| named("--chain", m, &table))
            .collect::<AppResult<Vec<_>>>()?;
        return Ok((PeriodicSystem::Chain { pattern }, nominal));
    }
    if let Some(m) = &a.hexagonal {
        let sphere = named("--hexagonal", m, &table)?;
        return Ok((PeriodicSystem::Hexagonal { sphere }, nominal));
    }
    if let Some(scene) = a.scene.load()? {
        if scene.disorder.is_some() {
            return Err(AppError::invalid(
                "disorder",
                "(a [disorder] section)",
                "a lattice with a unit cell: a disordered crystal has none (remove [disorder])",
            ));
        }
        let t = MaterialTable::new(&scene.materials)?;
        let l = &scene.lattice;
        if l.kind != "centered-square" {
            return Err(AppError::invalid(
                "lattice.kind",
                &l.kind,
                "centered-square",
            ));
        }
        let sphere = named("lattice.sphere_material", &l.sphere_material, &t)?;
        let cylinder = (l.intruders && !a.no_intruders)
            .then(|| named("lattice.cylinder_material", &l.cylinder_material, &t))
            .transpose()?;
        return Ok((
            PeriodicSystem::CenteredSquare { sphere, cylinder },
            l.sphere_radius,
        ));
    }
    let name = a.system.as_deref().ok_or_else(|| {
        AppError::invalid(
            "--system",
            "(missing)",
            "one of --system, --scene, --chain or --hexagonal",
        )
    })?;
    let (_, s, c) = (SYSTEMS.iter().find(|s| s.0 == name))
        .ok_or_else(|| AppError::invalid("--system", name, system_names()))?;
    let sphere = named("--system", s, &table)?;
    let cylinder = (!a.no_intruders)
        .then(|| named("--system", c, &table))
        .transpose()?;
    Ok((PeriodicSystem::CenteredSquare { sphere, cylinder }, nominal))
}

/// Runs `dispersion` with these flags.
pub fn run(a: &DispersionArgs, quiet: bool) -> AppResult<()> {
    let (system, radius) = system(a)?;
    let spec = DispersionSpec {
        system,
        radius: a.radius.unwrap_or(radius),
        precompression: a.precompression,
        geometric: !a.no_geometric,
        per_segment: a.points,
        q: a.q.as_deref().map(parse_q).transpose()?,
    };
    let r = run_and_write_dispersion(&spec, a.out.as_deref())?;
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    if quiet {
        return Ok(());
    }
    println!(
        "{} at {} N: lattice constant {} m, {} bands along {}",
        r.system,
        num(r.precompression_n),
        num(r.lattice_constant_m),
        r.frequency_hz.first().map_or(0, Vec::len),
        r.path
    );
    for c in &r.contacts {
        println!(
            "  {} ({} per cell): force {} N, overlap {} m",
            c.family,
            c.per_cell,
            num(c.force_n),
            num(c.overlap_m)
        );
    }
    let top = r
        .frequency_hz
        .iter()
        .flatten()
        .fold(0.0f64, |m, &v| m.max(v));
    println!("  highest frequency {:.1} Hz", top);
    for g in &r.gaps {
        println!(
            "  gap above band {}: {:.1} – {:.1} Hz (width {:.1} Hz)",
            g.below_band, g.lower_hz, g.upper_hz, g.width_hz
        );
    }
    if r.gaps.is_empty() {
        println!("  no gap along the path");
    }
    let speeds: Vec<String> = (r.long_wave_speeds_m_per_s.iter())
        .map(|c| format!("{c:.1}"))
        .collect();
    println!("  long-wave speeds {} m/s", speeds.join(", "));
    if let Some((q, f)) = &r.at_q {
        let f: Vec<String> = f.iter().map(|v| format!("{v:.1}")).collect();
        println!("  at q = ({}, {}) π/a: {} Hz", q[0], q[1], f.join(", "));
    }
    Ok(())
}
