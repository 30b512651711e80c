//! `granular-crystal collision`: a binary head-on collision of two spheres, elastic or damped.
use crate::model::collision::CollisionSpec;
use crate::model::error::{AppResult, positive};
use crate::model::materials::MaterialTable;
use crate::study::collision::run_and_write_collision;
use clap::Args;
use std::path::PathBuf;

/// Options of `collision`.
#[derive(Debug, Args)]
pub struct CollisionArgs {
    /// Material of sphere a: steel, delrin or ptfe.
    #[arg(long)]
    pub material: String,
    /// Material of sphere b (default: that of a).
    #[arg(long)]
    pub material_b: Option<String>,
    /// Relative approach speed, m/s.
    #[arg(long, value_name = "M_PER_S", allow_hyphen_values = true)]
    pub speed: f64,
    /// Sphere radius, m.
    #[arg(long, default_value_t = 19.05e-3 / 2.0, allow_hyphen_values = true)]
    pub radius: f64,
    /// Output folder for summary.json (default: none, print only).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Contact damping.
    #[command(flatten)]
    pub damping: crate::cli::damping::DampingArgs,
    /// Warnings as errors.
    #[command(flatten)]
    pub sense: crate::cli::sense::SenseArgs,
}

/// Runs `collision` with these flags.
pub fn run(a: &CollisionArgs, quiet: bool) -> AppResult<()> {
    let table = MaterialTable::default();
    let ma = table.get("--material", &a.material)?;
    let b_name = a.material_b.clone().unwrap_or_else(|| a.material.clone());
    let mb = table.get("--material-b", &b_name)?;
    let spec = CollisionSpec {
        names: [
            table.canonical_name(&a.material),
            table.canonical_name(&b_name),
        ],
        materials: [ma, mb],
        radius: positive("--radius", a.radius, "m")?,
        speed: positive("--speed", a.speed, "m/s")?,
        damping: a.damping.resolve()?,
    };
    a.sense.review("collision", &spec.review()?)?;
    let r = run_and_write_collision(&spec, a.out.as_deref())?;
    if !quiet {
        println!(
            "{} on {} at {} m/s ({}): restitution {:.6}, contact time {:.4e} s (elastic {:.4e} s), \
             max overlap {:.4e} m (elastic {:.4e} m), dissipated {:.3e} J of {:.3e} J",
            spec.names[0],
            spec.names[1],
            spec.speed,
            spec.damping.map_or("elastic", |d| d.name()),
            r.restitution,
            r.contact_time_s,
            r.elastic.1,
            r.max_overlap_m,
            r.elastic.0,
            r.dissipated_energy_j,
            r.initial_energy_j,
        );
    }
    Ok(())
}
