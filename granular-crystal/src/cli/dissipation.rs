//! `granular-crystal dissipation`: what contact damping does to the paper's waves.
use crate::model::error::AppError;
use crate::model::error::AppResult;
use crate::study::dissipation::{DissipationPlan, PlanModel, run_dissipation_plan};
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
    /// The damped crystals' model: tsuji (default) or kuwabara-kono (with --damping-times, or
    /// fitted to --restitutions at --at-speed).
    #[arg(long, value_name = "MODEL")]
    pub damping: Option<String>,
    /// Restitutions of the damped crystals, comma-separated, in (0, 1] (default 0.95,0.9,0.8;
    /// the elastic crystal always runs, as the reference). With kuwabara-kono: each fitted to
    /// the striker's sphere-sphere contact at --at-speed.
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub restitutions: Vec<f64>,
    /// Kuwabara-Kono damping times A of the damped crystals, s, comma-separated.
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub damping_times: Vec<f64>,
    /// The speed of kuwabara-kono's fit to --restitutions, m/s (default: each scene's striker
    /// speed; the chain's 0.73 m/s).
    #[arg(long, value_name = "M_PER_S", allow_hyphen_values = true)]
    pub at_speed: Option<f64>,
    /// Warnings as errors.
    #[command(flatten)]
    pub sense: crate::cli::sense::SenseArgs,
    /// Which pulse is the leading one (of the elastic crystal; the damped ones are paired with
    /// it by time).
    #[command(flatten)]
    pub lead: crate::cli::lead_pulse::LeadPulseArgs,
}

/// The study's damping from the flags.
fn plan(a: &DissipationArgs) -> AppResult<DissipationPlan> {
    let only = |given: bool, flag: &str, with: &str| {
        if given {
            Err(AppError::invalid(
                flag,
                "given",
                format!("only with {with}"),
            ))
        } else {
            Ok(())
        }
    };
    let model = match a.damping.as_deref().unwrap_or("tsuji") {
        "tsuji" => {
            only(
                !a.damping_times.is_empty(),
                "--damping-times",
                "--damping kuwabara-kono",
            )?;
            only(
                a.at_speed.is_some(),
                "--at-speed",
                "--damping kuwabara-kono and --restitutions",
            )?;
            PlanModel::Tsuji
        }
        "kuwabara-kono" if !a.damping_times.is_empty() => {
            only(
                !a.restitutions.is_empty(),
                "--restitutions",
                "tsuji, or kuwabara-kono without --damping-times (give one list)",
            )?;
            only(
                a.at_speed.is_some(),
                "--at-speed",
                "--restitutions (a fit), not --damping-times",
            )?;
            PlanModel::KuwabaraKono
        }
        "kuwabara-kono" => PlanModel::KuwabaraKonoFitted,
        other => {
            return Err(AppError::invalid(
                "--damping",
                other,
                "tsuji, kuwabara-kono",
            ));
        }
    };
    let (values, field) = match model {
        PlanModel::KuwabaraKono => (a.damping_times.clone(), "--damping-times"),
        _ if a.restitutions.is_empty() => (DissipationPlan::default().values, "--restitutions"),
        _ => (a.restitutions.clone(), "--restitutions"),
    };
    DissipationPlan {
        model,
        values,
        at_speed: a.at_speed,
    }
    .validated(field)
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
    let plan = plan(a)?;
    let (systems, chains) = run_dissipation_plan(&a.out, quiet, &scenes, a.lead.spec()?, &plan)?;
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
                match s.damping_time_s {
                    // Kuwabara-Kono's e comes from the law: to 1e-11, not the list's digits.
                    Some(_) => format!("{:.4}", s.restitution),
                    None => s.restitution.to_string(),
                },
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
                c.damping_time_s
                    .map_or(c.restitution.to_string(), |a| format!(
                        "{:.4} (A = {a:.3e} s)",
                        c.restitution
                    )),
                c.decay_per_contact
            );
        }
        println!("results written to {}/", a.out.display());
    }
    Ok(())
}
