//! `granular-crystal paper` (and the default run): the paper's whole numerical study.
use super::ensemble::parse_count;
use crate::analysis::ensemble::EnsembleStats;
use crate::model::error::AppResult;
use crate::model::scene::{IntegratorKind, SYSTEMS};
use crate::report::progress::members_bar;
use crate::report::tables::{print_findings, print_table_with};
use crate::run::crystal::CrystalRun;
use crate::study::paper::{StudyOptions, run_study};
use clap::Args;
use indicatif::{MultiProgress, ProgressBar};
use std::path::PathBuf;

/// Options of `paper`.
#[derive(Debug, Args)]
pub struct PaperArgs {
    /// Output folder; each system goes to DIR/SYSTEM.
    #[arg(long, default_value = "results", value_name = "DIR")]
    pub out: PathBuf,
    /// verlet, rk4 or yoshida4.
    #[arg(long, default_value = "verlet")]
    pub integrator: String,
    /// Skip the figures.
    #[arg(long)]
    pub no_figures: bool,
    /// Members of each ensemble (the paper: 15).
    #[arg(long, default_value = "15", allow_hyphen_values = true)]
    pub count: String,
    /// Only the ideal crystals (no ensembles).
    #[arg(long)]
    pub ideal_only: bool,
    /// Discard earlier ensemble results instead of resuming.
    #[arg(long)]
    pub restart: bool,
    /// Contact damping.
    #[command(flatten)]
    pub damping: crate::cli::damping::DampingArgs,
    /// Study these crystals' scene files instead of the paper's four systems (each into
    /// DIR/NAME; a scene's own `[disorder]` tolerances are kept); repeatable.
    #[arg(long, value_name = "FILE")]
    pub scene: Vec<PathBuf>,
    /// Step from a stated accuracy.
    #[command(flatten)]
    pub step_accuracy: crate::cli::step_accuracy::StepAccuracyArgs,
    /// Settling method.
    #[command(flatten)]
    pub settling: crate::cli::settling::SettlingArgs,
    /// Warnings as errors.
    #[command(flatten)]
    pub sense: crate::cli::sense::SenseArgs,
    /// Which pulse is the leading one.
    #[command(flatten)]
    pub lead: crate::cli::lead_pulse::LeadPulseArgs,
}

/// The default run's flags: the whole study into `results/`, velocity Verlet, with figures.
impl Default for PaperArgs {
    fn default() -> Self {
        PaperArgs {
            out: "results".into(),
            integrator: "verlet".into(),
            no_figures: false,
            count: "15".into(),
            ideal_only: false,
            restart: false,
            damping: Default::default(),
            scene: Vec::new(),
            step_accuracy: Default::default(),
            settling: Default::default(),
            sense: Default::default(),
            lead: Default::default(),
        }
    }
}

/// Runs the paper study with these flags.
pub fn run(a: &PaperArgs, quiet: bool) -> AppResult<()> {
    let integrator = IntegratorKind::parse("--integrator", &a.integrator)?;
    let count = if a.ideal_only {
        0
    } else {
        parse_count("--count", &a.count)?
    };
    let o = StudyOptions {
        out: a.out.clone(),
        integrator,
        figures: !a.no_figures,
        count,
        restart: a.restart,
        damping: a.damping.spec()?,
        pulse: a.lead.spec()?,
        scenes: a
            .scene
            .iter()
            .map(|f| crate::model::scene::Scene::from_file(f))
            .collect::<AppResult<_>>()?,
        accuracy: a.step_accuracy.value()?,
        settling: a.settling.method()?,
    };
    for s in &o.scenes {
        let r = s.resolve()?;
        if r.disorder.is_some() {
            r.striker_only("a scene with [disorder] (its ensembles are struck by a striker)")?;
        }
        a.sense.review(&r.name, &r.warnings)?;
    }
    let multi = MultiProgress::new();
    let names: Vec<String> = if o.scenes.is_empty() {
        SYSTEMS.iter().map(|s| s.0.to_string()).collect()
    } else {
        o.scenes.iter().map(|s| s.name.clone()).collect()
    };
    let bars: Vec<Option<ProgressBar>> = names
        .iter()
        .map(|name| members_bar(quiet, Some(&multi)).inspect(|b| b.set_prefix(name.to_string())))
        .collect();
    let studies = run_study(&o, &bars)?;
    if !quiet {
        let runs: Vec<CrystalRun> = studies.iter().map(|s| s.ideal.clone()).collect();
        let ens: Vec<[Option<&EnsembleStats>; 2]> =
            studies.iter().map(|s| [s.mr(), s.sr()]).collect();
        print_table_with(&runs, &ens);
        if count > 0 {
            let systems: Vec<_> = studies
                .iter()
                .map(|s| (s.ideal.scene.name.as_str(), s.mr(), s.sr()))
                .collect();
            print_findings(&systems);
        }
        println!("results written to {}/", a.out.display());
    }
    Ok(())
}
