//! `granular-crystal collision`: a binary head-on collision of a sphere with a sphere, an
//! intruder cylinder or a wall, elastic or damped, at one speed or a list; or the damping fitted
//! to a restitution at a speed (`--fit-restitution E --at-speed V`).
use crate::model::collision::{Geometry, PairChoice};
use crate::model::error::{AppError, AppResult};
use crate::study::collision::run_and_write_collisions;
use clap::Args;
use std::path::PathBuf;

/// Options of `collision`.
#[derive(Debug, Args)]
pub struct CollisionArgs {
    /// Material of the sphere: a built-in (steel, delrin, ptfe) or the scene's own (default:
    /// the scene's sphere material).
    #[arg(long)]
    pub material: Option<String>,
    /// Material of the other body (default: that of the sphere; with --scene and no
    /// --material, the scene's material of that body).
    #[arg(long)]
    pub material_b: Option<String>,
    /// The contact: sphere-sphere (default), sphere-cylinder (the crystal's intruder, elliptic
    /// Hertz) or sphere-wall (a fixed flat wall).
    #[arg(long, value_name = "GEOMETRY")]
    pub geometry: Option<String>,
    /// A crystal's scene file: its materials (built-in or its own `[materials]`), sphere
    /// radius and damping (flags override them).
    #[command(flatten)]
    pub scene: crate::cli::scene_arg::SceneArg,
    /// Relative approach speed, m/s (one collision).
    #[arg(
        long,
        value_name = "M_PER_S",
        allow_hyphen_values = true,
        conflicts_with = "speeds"
    )]
    pub speed: Option<f64>,
    /// Relative approach speeds, m/s, comma-separated: one table (collision.csv) and the
    /// figure of e(v).
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub speeds: Vec<f64>,
    /// Sphere radius, m (default: the scene's, or the paper's 9.525e-3).
    #[arg(long, allow_hyphen_values = true)]
    pub radius: Option<f64>,
    /// Fit Kuwabara-Kono's damping time A (and Tsuji's alpha) so that the pair rebounds with
    /// this restitution at --at-speed; the collisions then run with the fitted A.
    #[arg(
        long,
        value_name = "E",
        allow_hyphen_values = true,
        requires = "at_speed"
    )]
    pub fit_restitution: Option<f64>,
    /// The speed of --fit-restitution, m/s (also the collision's speed when no other is given).
    #[arg(
        long,
        value_name = "M_PER_S",
        allow_hyphen_values = true,
        requires = "fit_restitution"
    )]
    pub at_speed: Option<f64>,
    /// Output folder for summary.json and collision.csv (default: none, print only).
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
    let scene = a.scene.load()?;
    let flags_damping = a.damping.spec()?.map(|_| a.damping.resolve()).transpose()?;
    let fit = a.fit_restitution.zip(a.at_speed);
    if fit.is_some() && flags_damping.is_some() {
        return Err(AppError::invalid(
            "--damping",
            "given",
            "no damping flags with --fit-restitution, which sets the damping",
        ));
    }
    if let Some(v) = a.at_speed {
        crate::model::error::positive("--at-speed", v, "m/s")?;
    }
    let speeds: Vec<f64> = match (a.speed, &a.speeds[..], a.at_speed) {
        (Some(v), _, _) => vec![v],
        (None, [], Some(v)) => vec![v],
        (None, [], None) => {
            return Err(AppError::invalid(
                "--speed",
                "(missing)",
                "a speed in m/s (--speed V, or --speeds LIST)",
            ));
        }
        (None, list, _) => list.to_vec(),
    };
    let geometry = a
        .geometry
        .as_deref()
        .map(|g| Geometry::parse("--geometry", g))
        .transpose()?;
    let spec = PairChoice {
        scene: scene.as_ref(),
        material: a.material.as_deref(),
        material_b: a.material_b.as_deref(),
        geometry,
        radius: a.radius,
        damping: flags_damping,
    }
    .spec(speeds[0])?;
    let field = if a.speed.is_some() {
        "--speed"
    } else {
        "--speeds"
    };
    crate::study::collision::check_speeds(field, &speeds)?;
    let warnings = crate::study::collision::review_collisions(&spec, &speeds, field)?;
    a.sense.review("collision", &warnings)?;
    let t = run_and_write_collisions(&spec, &speeds, fit, a.out.as_deref())?;
    if quiet {
        return Ok(());
    }
    if let Some(f) = t.fit {
        println!(
            "fit: e = {} at {} m/s: Kuwabara-Kono A = {:.6e} s (beta {:.6}), Tsuji alpha = {:.6} \
             (k {:.4e} N/m^1.5, m* {:.4e} kg; |de| < {:e} on the scaled collision)",
            f.restitution,
            f.speed,
            f.damping_time_s,
            f.beta,
            f.tsuji_alpha,
            f.k,
            f.reduced_mass,
            crate::model::collision::FIT_TOLERANCE,
        );
    }
    let s = &t.runs[0].spec;
    println!(
        "{} on {} ({}, {}):",
        s.names[0],
        s.names[1],
        s.geometry.name(),
        s.damping.map_or("elastic", |d| d.name()),
    );
    println!("  speed (m/s)  restitution  law's e      contact (s)  elastic (s)  max overlap (m)");
    for r in &t.runs {
        println!(
            "  {:<11}  {:<11.6}  {:<11.6}  {:<11.4e}  {:<11.4e}  {:.4e}",
            r.spec.speed,
            r.restitution,
            r.restitution_law,
            r.contact_time_s,
            r.elastic.1,
            r.max_overlap_m
        );
    }
    if let Some(out) = &a.out {
        println!("results written to {}/", out.display());
    }
    Ok(())
}
