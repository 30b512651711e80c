//! `granular-crystal regime-map`: the regime map over mass and stiffness ratios, and `merge` of its shards.
use crate::model::error::AppResult;
use clap::{Args, Subcommand};
use std::path::PathBuf;

/// Options of `regime-map`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct RegimeMapArgs {
    /// `merge DIR...`: join shard folders.
    #[command(subcommand)]
    pub action: Option<RegimeMapAction>,
    /// Mass ratios m_c/m_s: comma-separated, or log:MIN:MAX:COUNT.
    #[arg(long, required = true, allow_hyphen_values = true)]
    pub mass_ratios: Option<String>,
    /// Stiffness ratios E_c/E_s: comma-separated, or log:MIN:MAX:COUNT.
    #[arg(long, required = true, allow_hyphen_values = true)]
    pub stiffness_ratios: Option<String>,
    /// Spheres per side, even, >= 4.
    #[arg(long, default_value_t = crate::model::extended::DEFAULT_SIZE)]
    pub size: usize,
    /// Sphere material (a built-in name; for a user's, --scene).
    #[arg(long, default_value = "steel", conflicts_with = "scene")]
    pub sphere_material: String,
    /// The spheres of a crystal's scene file (its sphere material, built-in or from its
    /// `[materials]`); the scene's pair is marked on the map too.
    #[command(flatten)]
    pub scene: crate::cli::scene_arg::SceneArg,
    /// Mark a point on the map: NAME=M,K (mass ratio, stiffness ratio); repeatable.
    #[arg(long, value_name = "NAME=M,K", allow_hyphen_values = true)]
    pub mark: Vec<String>,
    /// Mark the pair of a crystal's scene file (labelled with its name); repeatable.
    #[arg(long, value_name = "FILE")]
    pub mark_scene: Vec<PathBuf>,
    /// Run only every N-th point, starting with the K-th (K/N, 1 <= K <= N).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Skip the figures.
    #[arg(long)]
    pub no_figures: bool,
    /// Step the whole crystal every step (default: only the window the wave has reached).
    #[arg(long)]
    pub no_active_set: bool,
    /// Output folder.
    #[arg(long, default_value = "results/regime-map", value_name = "DIR")]
    pub out: PathBuf,
    /// Step from a stated accuracy.
    #[command(flatten)]
    pub step_accuracy: crate::cli::step_accuracy::StepAccuracyArgs,
    /// Warnings as errors.
    #[command(flatten)]
    pub sense: crate::cli::sense::SenseArgs,
}

/// Subcommands of `regime-map`.
#[derive(Debug, Subcommand)]
pub enum RegimeMapAction {
    /// Joins shard folders into one map (refuses overlaps, gaps and mismatched parameters).
    Merge(MergeArgs),
}

/// Options of `regime-map merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shard folders.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output folder of the merged map.
    #[arg(long, default_value = "results/regime-map", value_name = "DIR")]
    pub out: PathBuf,
    /// Skip the figures.
    #[arg(long)]
    pub no_figures: bool,
}

/// Runs `regime-map` (or its `merge`) with these flags.
pub fn run(a: &RegimeMapArgs, quiet: bool) -> AppResult<()> {
    use crate::model::regime_map::{MapSpec, Mark, Shard, parse_list};
    use crate::model::scene::Scene;
    use crate::study::regime_map::{MapOptions, merge, run_map_with};
    let start = std::time::Instant::now();
    let (out, outcome) = match &a.action {
        Some(RegimeMapAction::Merge(m)) => (m.out.clone(), merge(&m.dirs, &m.out, !m.no_figures)?),
        None => {
            let masses = parse_list("--mass-ratios", a.mass_ratios.as_deref().unwrap_or(""))?;
            let stiff = parse_list(
                "--stiffness-ratios",
                a.stiffness_ratios.as_deref().unwrap_or(""),
            )?;
            let shard = match &a.shard {
                Some(t) => Shard::parse("--shard", t)?,
                None => Shard::ALL,
            };
            let mut marks = Vec::new();
            let mut spec = match a.scene.load()? {
                Some(scene) => {
                    scene.refuse_unrun("regime-map", true)?;
                    marks.push(Mark::of_scene(&scene)?);
                    MapSpec::for_scene(masses, stiff, a.size, &scene, shard)?
                }
                None => MapSpec::new(masses, stiff, a.size, &a.sphere_material, shard)?,
            };
            spec.active_set = !a.no_active_set;
            spec.accuracy = a.step_accuracy.value()?;
            a.sense.review("regime map", &spec.review()?)?;
            for m in &a.mark {
                marks.push(Mark::parse("--mark", m)?);
            }
            for f in &a.mark_scene {
                let s = Scene::from_file(f)?;
                s.refuse_unrun("regime-map --mark-scene", true)?;
                marks.push(Mark::of_scene(&s)?);
            }
            let opts = MapOptions {
                figures: !a.no_figures,
                marks,
                bar: crate::report::progress::members_bar(quiet, None)
                    .inspect(|b| b.set_prefix("regime map")),
            };
            (a.out.clone(), run_map_with(&spec, &a.out, &opts)?)
        }
    };
    if !quiet {
        let count = |r: &str| outcome.points.iter().filter(|p| p.1.regime == r).count();
        println!(
            "regime map: {} points in this folder ({} run now, {} already done), {} directional, {} transitional, {} pulsed; {:.1} s -> {}",
            outcome.points.len(),
            outcome.ran,
            outcome.skipped,
            count("directional"),
            count("transitional"),
            count("pulsed"),
            start.elapsed().as_secs_f64(),
            out.join("regime_map.csv").display()
        );
    }
    Ok(())
}
