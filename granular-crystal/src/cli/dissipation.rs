//! `granular-crystal dissipation`: what contact damping does to the paper's waves.
use crate::model::error::AppResult;
use crate::study::dissipation::run_dissipation_with;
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
    /// Which pulse is the leading one (of the elastic crystal; the damped ones are paired with
    /// it by time).
    #[command(flatten)]
    pub lead: crate::cli::lead_pulse::LeadPulseArgs,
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
    let (systems, chains) = run_dissipation_with(&a.out, quiet, &scenes, a.lead.spec()?)?;
    if !quiet {
        println!(
            "system         e     far X2 peak ratio  far X2 delay (us)  peak delay (us)  dissipated"
        );
        let us = |v: Option<f64>| v.map_or("-".into(), |v| format!("{:.2}", v * 1e6));
        for s in &systems {
            let far = s.lines[1].iter().rev().find(|c| c.peak_ratio.is_some());
            println!(
                "{:<14} {:<5} {:>18} {:>18} {:>16} {:>10.3}",
                s.system,
                s.restitution,
                far.and_then(|c| c.peak_ratio)
                    .map_or("-".into(), |v| format!("{v:.3}")),
                us(far.and_then(|c| c.arrival_delay_s)),
                us(far.and_then(|c| c.peak_time_delay_s)),
                s.dissipated_fraction
            );
        }
        println!(
            "(delay: of the 0.1-of-peak crossing; peak delay: of the peak; each damped pulse is \
             the elastic one's, paired by time: see dissipation.json \"matching\")"
        );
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
