//! `granular-crystal extended`: the extended crystal of Figs. 2–3 and its force field.
use crate::model::error::{AppError, AppResult, positive};
use clap::Args;
use std::path::{Path, PathBuf};

/// Options of `extended`.
#[derive(Debug, Args)]
pub struct ExtendedArgs {
    /// One of the four systems (instead of --mass-ratio/--stiffness-ratio or --scene).
    #[arg(long, conflicts_with_all = ["mass_ratio", "stiffness_ratio", "scene"])]
    pub system: Option<String>,
    /// The materials of a crystal's scene file (see `--scene` below).
    #[command(flatten)]
    pub scene: crate::cli::scene_arg::SceneArg,
    /// Intruder-to-sphere mass ratio m_c/m_s.
    #[arg(
        long,
        allow_hyphen_values = true,
        requires = "stiffness_ratio",
        conflicts_with = "scene"
    )]
    pub mass_ratio: Option<f64>,
    /// Intruder-to-sphere Young's modulus ratio E_c/E_s.
    #[arg(long, allow_hyphen_values = true, requires = "mass_ratio")]
    pub stiffness_ratio: Option<f64>,
    /// Sphere material (with the ratios).
    #[arg(long, default_value = "steel", conflicts_with = "scene")]
    pub sphere_material: String,
    /// Intruders' Poisson ratio (with the ratios; default: the sphere's).
    #[arg(long, allow_hyphen_values = true, conflicts_with = "scene")]
    pub intruder_poisson: Option<f64>,
    /// Spheres per side, even, >= 4.
    #[arg(long, default_value_t = crate::model::extended::DEFAULT_SIZE)]
    pub size: usize,
    /// Speed of the four excited spheres, m/s.
    #[arg(long, default_value_t = crate::model::extended::DEFAULT_SPEED, allow_hyphen_values = true)]
    pub speed: f64,
    /// Their direction: outward, inward, x, y.
    #[arg(long, default_value = "outward")]
    pub direction: String,
    /// Run exactly this many steps (default: until the front reaches the boundary region).
    #[arg(long)]
    pub steps: Option<u64>,
    /// Time step, s (default: automatic).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// Times (s, comma-separated) at which to write the force field to force_field.csv
    /// (default: every recorded snapshot up to the analysis time, at most 8).
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "SECONDS",
        allow_hyphen_values = true
    )]
    pub field_times: Vec<f64>,
    /// Write only DIR/summary.json.
    #[arg(long)]
    pub no_output: bool,
    /// Step the whole crystal every step (default: only the window the wave has reached).
    #[arg(long)]
    pub no_active_set: bool,
    /// Skip the figures.
    #[arg(long)]
    pub no_figures: bool,
    /// Output folder (default: results/extended/SCENE).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Contact damping (a damped run steps the whole crystal: the active set is elastic only).
    #[command(flatten)]
    pub damping: crate::cli::damping::DampingArgs,
    /// Step from a stated accuracy.
    #[command(flatten)]
    pub step_accuracy: crate::cli::step_accuracy::StepAccuracyArgs,
    /// Warnings as errors.
    #[command(flatten)]
    pub sense: crate::cli::sense::SenseArgs,
}

/// The scene the flags describe (validated with the flags' names).
pub fn scene_of(a: &ExtendedArgs) -> AppResult<crate::model::extended::ExtendedScene> {
    use crate::model::extended::{Direction, ExtendedScene};
    let file = a.scene.load()?;
    let scene = match (&a.system, a.mass_ratio, a.stiffness_ratio) {
        _ if file.is_some() => {
            let f = file.as_ref().expect("given");
            f.refuse_unrun("extended", true)?;
            ExtendedScene::from_scene(f, a.size)?
        }
        (Some(s), _, _) => ExtendedScene::for_system(s, a.size)?,
        (None, Some(m), Some(k)) => {
            ExtendedScene::for_ratios(&a.sphere_material, m, k, a.intruder_poisson, a.size)?
        }
        _ => {
            return Err(AppError::invalid(
                "--system",
                "(missing)",
                "--system S, --scene FILE, or --mass-ratio M with --stiffness-ratio K",
            ));
        }
    };
    let mut scene =
        scene.with_excitation(a.speed, Direction::parse("--direction", &a.direction)?)?;
    // A flag given overrides the scene file's value; one not given keeps it.
    if let Some(d) = a.dt {
        scene.dt = Some(positive("--dt", d, "s")?);
    }
    if let Some(acc) = a.step_accuracy.value()? {
        scene.accuracy = Some(acc);
    }
    if a.steps == Some(0) {
        return Err(AppError::invalid("--steps", 0, "an integer >= 1"));
    }
    scene.steps = a.steps;
    scene.active_set = !a.no_active_set;
    if a.damping.spec()?.is_some() {
        scene.damping = crate::model::damping::DampingTable::uniform(a.damping.resolve()?);
    }
    for &t in &a.field_times {
        if !(t.is_finite() && t >= 0.0) {
            return Err(AppError::invalid(
                "--field-times",
                crate::model::error::num(t),
                "finite times >= 0 s",
            ));
        }
    }
    Ok(scene)
}

/// Runs `extended` with these flags.
pub fn run(a: &ExtendedArgs, quiet: bool) -> AppResult<()> {
    use crate::study::extended::{OutputChoice, run_and_write_extended};
    let scene = scene_of(a)?;
    a.sense.review(&scene.name, &scene.review()?)?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| Path::new("results/extended").join(&scene.name));
    let choice = OutputChoice {
        summary_only: a.no_output,
        figures: !a.no_figures,
        field_times: a.field_times.clone(),
    };
    let r = run_and_write_extended(&scene, &out, &choice)?;
    if !quiet {
        println!(
            "{}; {} particles, {} contacts, {} steps of {:.3e} s ({}), wall {:.3} s -> {}",
            crate::report::extended::answer_line(&r),
            r.particles,
            r.contacts,
            r.steps,
            r.dt,
            r.stop_reason,
            r.wall_time_s,
            out.display()
        );
    }
    Ok(())
}
