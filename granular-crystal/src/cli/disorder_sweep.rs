//! `granular-crystal disorder-sweep`: one system's ensembles over a list of tolerance scales,
//! with the X1 figures' intervals and the paper's six findings at each scale.
use super::ensemble::parse_count;
use crate::model::disorder::{Distribution, EnsembleMode};
use crate::model::error::{AppError, AppResult};
use crate::model::regime_map::Shard;
use crate::report::progress::members_bar;
use crate::study::disorder_sweep::{SweepOptions, parse_scales, run_sweep};
use clap::Args;
use std::path::PathBuf;

/// Options of `disorder-sweep`.
#[derive(Debug, Args)]
pub struct DisorderSweepArgs {
    /// steel-ptfe, delrin-ptfe, steel-steel or delrin-steel (or --scene).
    #[arg(long)]
    pub system: Option<String>,
    /// A crystal's scene file instead of --system (its materials, lattice, damping; no
    /// `[disorder]`: the sweep sets it).
    #[command(flatten)]
    pub scene: crate::cli::scene_arg::SceneArg,
    /// Contact damping of every member (replaces the scene's).
    #[command(flatten)]
    pub damping: crate::cli::damping::DampingArgs,
    /// Tolerance scales, comma-separated (1 = the paper's tolerances), e.g. 0.25,0.5,1.
    #[arg(long, allow_hyphen_values = true)]
    pub tolerance_scales: String,
    /// Members per ensemble.
    #[arg(long, default_value = "15", allow_hyphen_values = true)]
    pub count: String,
    /// mr-si, sr-mi, or both (the default: the findings compare them).
    #[arg(long, default_value = "both")]
    pub mode: String,
    /// normal (sigma = tol/3) or uniform (over +-tol).
    #[arg(long, default_value = "normal")]
    pub distribution: String,
    /// Seed of the realizations (an unsigned integer).
    #[arg(long, default_value = "0", allow_hyphen_values = true)]
    pub seed: String,
    /// Run only a shard (K/N): MR-SI members K-1, K-1+N, ..., SR-MI chains dealt out whole.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Output folder (default: results/disorder-sweep-SYSTEM).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Skip the figures.
    #[arg(long)]
    pub no_figures: bool,
    /// Which pulse is the leading one.
    #[command(flatten)]
    pub lead: crate::cli::lead_pulse::LeadPulseArgs,
}

/// Runs `disorder-sweep` with these flags.
pub fn run(a: &DisorderSweepArgs, quiet: bool) -> AppResult<()> {
    let modes = match a.mode.trim() {
        "both" => vec![EnsembleMode::MrSi, EnsembleMode::SrMi],
        m => vec![
            EnsembleMode::parse("--mode", m)
                .map_err(|_| AppError::invalid("--mode", &a.mode, "mr-si, sr-mi or both"))?,
        ],
    };
    let scene = a.scene.load()?;
    let system = match (&a.system, &scene) {
        (Some(_), Some(_)) => {
            return Err(AppError::invalid(
                "--system",
                "given",
                "--system or --scene, not both",
            ));
        }
        (Some(s), None) => s.clone(),
        (None, Some(s)) => s.name.clone(),
        (None, None) => {
            return Err(AppError::invalid(
                "--system",
                "(missing)",
                format!("{} (or --scene FILE)", crate::model::scene::system_names()),
            ));
        }
    };
    let o = SweepOptions {
        system: system.clone(),
        scales: parse_scales("--tolerance-scales", &a.tolerance_scales)?,
        count: parse_count("--count", &a.count)?,
        modes,
        distribution: Distribution::parse("--distribution", &a.distribution)?,
        seed: a.seed.trim().parse::<u64>().map_err(|_| {
            AppError::invalid("--seed", &a.seed, format!("an integer in 0..={}", u64::MAX))
        })?,
        shard: match &a.shard {
            Some(t) => Shard::parse("--shard", t)?,
            None => Shard::ALL,
        },
        out: a
            .out
            .clone()
            .unwrap_or_else(|| format!("results/disorder-sweep-{system}").into()),
        figures: !a.no_figures,
        pulse: a.lead.spec()?,
        scene,
        damping: a.damping.spec()?,
    };
    let start = std::time::Instant::now();
    let pb = members_bar(quiet, None).inspect(|b| b.set_prefix(system.clone()));
    let rows = run_sweep(&o, pb)?;
    if !quiet {
        if rows.is_empty() {
            println!(
                "shard {}/{} of the sweep in {}/ ({:.1} s); merge each ensemble's shards with \
                 `ensemble merge`, then rerun without --shard to report",
                o.shard.k,
                o.shard.n,
                o.out.display(),
                start.elapsed().as_secs_f64()
            );
        }
        for r in &rows {
            let x = r.stats.x1_summary();
            let ci = |f: &str| {
                r.stats
                    .x1_ci(f)
                    .map_or("-".into(), |[l, h]| format!("[{l:.3}, {h:.3}]"))
            };
            println!(
                "{} x{} {} ({} members): X1 mean/ideal {:.3} {}, std/mean {:.3} {}",
                o.system,
                r.scale,
                r.stats.spec.mode.name(),
                r.stats.spec.count,
                x.mean_over_ideal.unwrap_or(f64::NAN),
                ci("mean_over_ideal"),
                x.mean_relative_std.unwrap_or(f64::NAN),
                ci("mean_relative_std"),
            );
        }
        if !rows.is_empty() {
            print_findings(&o, &rows);
            println!(
                "results written to {}/ ({:.1} s)",
                o.out.display(),
                start.elapsed().as_secs_f64()
            );
        }
    }
    Ok(())
}

/// The six findings, one line each, a verdict per scale.
fn print_findings(o: &SweepOptions, rows: &[crate::analysis::sweep::SweepRow]) {
    use crate::analysis::sweep::{FINDINGS, findings};
    let at = |s: f64, m: EnsembleMode| {
        rows.iter()
            .find(|r| r.scale == s && r.stats.spec.mode == m)
            .map(|r| &r.stats)
    };
    let verdicts: Vec<_> = o
        .scales
        .iter()
        .map(|&s| {
            findings(
                &o.system,
                at(s, EnsembleMode::MrSi),
                at(s, EnsembleMode::SrMi),
            )
        })
        .collect();
    println!(
        "findings at tolerance scales {}:",
        o.scales
            .iter()
            .map(|s| format!("x{s}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    for (i, f) in FINDINGS.iter().enumerate() {
        let v: Vec<&str> = verdicts.iter().map(|v| v[i].1.name()).collect();
        println!("  {f:<26} {}", v.join(" / "));
    }
}
