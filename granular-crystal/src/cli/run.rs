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
    if scene.disorder.is_some() {
        let out = a
            .out
            .clone()
            .unwrap_or_else(|| Path::new("results").join(&scene.name));
        let figures = scene.output.figures;
        let e = Ensemble::new(scene, out, &|f| format!("disorder.{f}"))?;
        return ensemble_and_report(&e, a.restart, figures, quiet);
    }
    run_one(&scene.resolve()?, a.out.clone(), quiet)
}
