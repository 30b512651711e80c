//! `granular-crystal run`: a scene file (a crystal, or an ensemble when it has `[disorder]`).
use super::crystal::run_one;
use super::ensemble::ensemble_and_report;
use crate::model::error::AppResult;
use crate::model::scene::Scene;
use crate::study::ensemble::Ensemble;
use clap::Args;
use std::path::{Path, PathBuf};

/// Options of `run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The scene file.
    pub scene: PathBuf,
    /// Output folder (default: results/NAME, the scene name).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Skip the figures (overrides the scene's `output.figures`).
    #[arg(long)]
    pub no_figures: bool,
    /// A scene with a disorder section: discard earlier results in DIR instead of resuming.
    #[arg(long)]
    pub restart: bool,
    /// Warnings as errors.
    #[command(flatten)]
    pub sense: crate::cli::sense::SenseArgs,
    /// Which pulse is the leading one (overrides the scene's `[pulse]`).
    #[command(flatten)]
    pub lead: crate::cli::lead_pulse::LeadPulseArgs,
}

/// Runs `run` with these flags.
pub fn run(a: &RunArgs, quiet: bool) -> AppResult<()> {
    let mut scene = Scene::from_file(&a.scene)?;
    if a.no_figures {
        scene.output.figures = false;
    }
    a.lead.apply(&mut scene)?;
    let resolved = scene.resolve()?;
    a.sense.review(&resolved.name, &resolved.warnings)?;
    if scene.disorder.is_some() {
        scene.refuse_unrun("run with [disorder] (an ensemble)", false)?;
        let out = a
            .out
            .clone()
            .unwrap_or_else(|| Path::new("results").join(&scene.name));
        let figures = scene.output.figures;
        let e = Ensemble::new(scene, out, &|f| format!("disorder.{f}"))?;
        return ensemble_and_report(&e, a.restart, figures, quiet);
    }
    if scene.settling.is_some() {
        // Only an ensemble settles (its members, in the box): a single crystal would run unsettled.
        return Err(crate::model::error::AppError::invalid(
            "settling",
            "[settling]",
            "nothing here with `run` of a scene without [disorder], which does not settle; \
             add a [disorder] section (an ensemble settles its members in the box) or remove it",
        ));
    }
    run_one(&resolved, a.out.clone(), quiet)
}
