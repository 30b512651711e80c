//! `granular-crystal dissipation`: what contact damping does to the paper's waves.
use crate::model::error::AppResult;
use crate::study::dissipation::run_dissipation_of;
use clap::Args;
use std::path::PathBuf;

/// Options of `dissipation`.
#[derive(Debug, Args)]
pub struct DissipationArgs {
    /// Output folder.
    #[arg(long, default_value = "results/dissipation", value_name = "DIR")]
    pub out: PathBuf,
    /// Study these crystals' scene files instead of the paper's four systems (a user's pair;
    /// no `[damping]` or `[disorder]`: the study sets them); repeatable.
    #[arg(long, value_name = "FILE")]
    pub scene: Vec<PathBuf>,
    /// Warnings as errors.
    #[command(flatten)]
    pub sense: crate::cli::sense::SenseArgs,
}

/// Runs the study and prints one line per system and restitution.
pub fn run(a: &DissipationArgs, quiet: bool) -> AppResult<()> {
    let scenes = a
        .scene
        .iter()
        .map(|f| crate::model::scene::Scene::from_file(f))
        .collect::<AppResult<Vec<_>>>()?;
    for s in &scenes {
        s.refuse_unrun("dissipation", false)?;
        if s.settling.is_some() {
            return Err(crate::model::error::AppError::invalid(
                "settling",
                "[settling]",
                "nothing here with `dissipation`, which runs unsettled ideal crystals; remove it",
            ));
        }
        let r = s.resolve()?;
        a.sense.review(&r.name, &r.warnings)?;
    }
    let (systems, chains) = run_dissipation_of(&a.out, quiet, &scenes)?;
    if !quiet {
        println!("system         e     far X2 peak ratio  far X2 delay (us)  dissipated");
        for s in &systems {
            let far = s.lines[1].iter().rev().find(|c| c.peak_ratio.is_some());
            println!(
                "{:<14} {:<5} {:>18} {:>18} {:>10.3}",
                s.system,
                s.restitution,
                far.and_then(|c| c.peak_ratio)
                    .map_or("-".into(), |v| format!("{v:.3}")),
                far.and_then(|c| c.arrival_delay_s)
                    .map_or("-".into(), |v| format!("{:.2}", v * 1e6)),
                s.dissipated_fraction
            );
        }
        for c in &chains {
            println!(
                "chain e = {}: decay {:.4} per contact",
                c.restitution, c.decay_per_contact
            );
        }
        println!("results written to {}/", a.out.display());
    }
    Ok(())
}
