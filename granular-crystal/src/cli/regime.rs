//! `granular-crystal regime --scene FILE`: which regime of Fig. 3 a material pair falls in, in
//! one line (the extended crystal of the scene's materials, summary only). Only the pair is
//! read (materials, sphere radius, damping): a crystal's `[disorder]`, `[settling]`, box and
//! `[run]` choices are its own, not the map's, and are left aside.
use crate::model::error::AppResult;
use clap::Args;
use std::path::{Path, PathBuf};

/// Options of `regime`.
#[derive(Debug, Args)]
pub struct RegimeArgs {
    /// The pair: a crystal's scene file.
    #[command(flatten)]
    pub scene: crate::cli::scene_arg::SceneArg,
    /// Spheres per side of the extended crystal, even, >= 4 (the map's default).
    #[arg(long, default_value_t = crate::model::extended::DEFAULT_SIZE)]
    pub size: usize,
    /// Output folder of the run's summary.json (default: results/regime/NAME).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Warnings as errors.
    #[command(flatten)]
    pub sense: crate::cli::sense::SenseArgs,
}

/// Runs `regime`: prints the answer line (even with --quiet: it is the result).
pub fn run(a: &RegimeArgs, _quiet: bool) -> AppResult<()> {
    use crate::model::error::AppError;
    use crate::model::extended::ExtendedScene;
    use crate::study::extended::{OutputChoice, run_and_write_extended};
    let scene = a.scene.load()?.ok_or_else(|| {
        AppError::invalid("--scene", "(missing)", "a crystal's scene file (TOML)")
    })?;
    scene.refuse_unrun("regime", true)?;
    let scene = ExtendedScene::from_scene(&crate::model::extended::pair_of(&scene), a.size)?;
    a.sense.review(&scene.name, &scene.review()?)?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| Path::new("results/regime").join(&scene.name));
    let choice = OutputChoice {
        summary_only: true,
        figures: false,
        field_times: Vec::new(),
    };
    let r = run_and_write_extended(&scene, &out, &choice)?;
    println!("{}", crate::report::extended::answer_line(&r));
    Ok(())
}
