//! `granular-crystal ensemble`: one MR-SI or SR-MI ensemble of weakly disordered crystals.
use crate::model::disorder::{DisorderSpec, Distribution, EnsembleMode};
use crate::model::error::{AppError, AppResult};
use crate::model::regime_map::Shard;
use crate::model::scene::Scene;
use crate::report::progress::members_bar;
use crate::report::tables::print_ensemble_table;
use crate::study::ensemble::{Ensemble, TraceSet, run_ensemble};
use crate::study::ensemble_merge::{merge, run_shard};
use crate::study::ensemble_report::partial_report;
use clap::{Args, Subcommand};
use std::path::{Path, PathBuf};

/// The long help of `ensemble`.
pub const ENSEMBLE_HELP: &str = "\
Outputs: DIR/ensemble.json (per sensor and along X1, X2, X3: mean, sample std, min, max of the \
leading-pulse peak and of the arrival time relative to X8Y10, beside the free ideal crystal's and \
the ideal reference's settled in the same box), DIR/members/NNN/summary.json (the crystal summary \
plus the settled state), DIR/ideal/, DIR/ideal-box/, DIR/manifest.json, DIR/figures/.

Every mean and std carries a bootstrap 95 % interval (..._ci95...: [low, high], 1000 resamples, \
seeded); DIR/convergence.csv holds the X1 figures of the first 1..N members with intervals.

Resume: each member is written as it finishes; running the same command again skips finished \
members, and a larger --count grows the ensemble in place (member k is the same for any count). \
Other parameters in an existing DIR are refused unless --restart is given. SIGINT/SIGTERM stop \
cleanly (exit 130/143), keeping the finished members.

Shards (mr-si): --shard K/N runs members K-1, K-1+N, ... into its own DIR; `ensemble merge DIR... \
--out DIR` joins them into the unsharded run's results.

Partial statistics: `ensemble report DIR` reports the members finished so far of an interrupted \
or running ensemble into DIR/partial/ (ensemble.json with `partial`, convergence.csv, figures \
titled \"partial: N of M members\"); DIR's own ensemble.json is written only when it finishes. \
--traces all writes every sensor configuration's traces per member.

Exit codes: 0 success, 2 bad input (one-line message naming the field), 1 failure during a run.";

/// Options of `ensemble`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct EnsembleArgs {
    /// `merge DIR... --out DIR`: join shard folders.
    #[command(subcommand)]
    pub action: Option<EnsembleAction>,
    /// steel-ptfe, delrin-ptfe, steel-steel or delrin-steel (or --scene).
    #[arg(long, required_unless_present = "scene", conflicts_with = "scene")]
    pub system: Option<String>,
    /// A crystal's scene file instead of --system: its materials (built-in or its own
    /// `[materials]`), lattice, boundaries, settling, damping, and the tolerances of its
    /// `[disorder]` if any (required for spheres other than steel and delrin); the flags set
    /// the mode, count, seed, distribution and tolerance scale.
    #[command(flatten)]
    pub scene: crate::cli::scene_arg::SceneArg,
    /// Warnings as errors.
    #[command(flatten)]
    pub sense: crate::cli::sense::SenseArgs,
    /// mr-si (multiple realizations, single impacts) or sr-mi (single realization, multiple impacts).
    #[arg(long, required = true)]
    pub mode: Option<String>,
    /// Members: realizations (mr-si) or impacts (sr-mi).
    #[arg(long, default_value = "15", allow_hyphen_values = true)]
    pub count: String,
    /// Seed of the realizations (an unsigned integer).
    #[arg(long, default_value = "0", allow_hyphen_values = true)]
    pub seed: String,
    /// sr-mi: the realization struck (any index: realization K has the same radii as MR-SI member K).
    #[arg(long, allow_hyphen_values = true)]
    pub realization: Option<String>,
    /// normal (sigma = tol/3) or uniform (over +-tol).
    #[arg(long, default_value = "normal")]
    pub distribution: String,
    /// Multiplies the paper's diameter tolerances (0: the ideal crystal).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub tolerance_scale: f64,
    /// Output folder (default: results/SYSTEM-mr-si or results/SYSTEM-sr-mi-rK).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Discard earlier results in DIR instead of resuming.
    #[arg(long)]
    pub restart: bool,
    /// Skip the figures.
    #[arg(long)]
    pub no_figures: bool,
    /// Traces per member: config1 (traces_config1.csv) or all (also traces_config2.csv,
    /// traces_config3.csv; for delrin-steel traces_config2_delrin_steel.csv).
    #[arg(long, default_value = "config1")]
    pub traces: String,
    /// Contact damping.
    #[command(flatten)]
    pub damping: crate::cli::damping::DampingArgs,
    /// Settling method.
    #[command(flatten)]
    pub settling: crate::cli::settling::SettlingArgs,
    /// Step from a stated accuracy.
    #[command(flatten)]
    pub step_accuracy: crate::cli::step_accuracy::StepAccuracyArgs,
    /// mr-si: run only members K-1, K-1+N, ... into DIR (K/N, 1 <= K <= N); join with `merge`.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Which pulse is the leading one.
    #[command(flatten)]
    pub lead: crate::cli::lead_pulse::LeadPulseArgs,
}

/// Subcommands of `ensemble`.
#[derive(Debug, Subcommand)]
pub enum EnsembleAction {
    /// Joins the shard folders of one MR-SI ensemble into one ensemble folder (its ensemble.json,
    /// convergence.csv and figures equal the unsharded run's); refuses repeated, missing,
    /// unfinished and foreign shards.
    Merge(EnsembleMergeArgs),
    /// The statistics and figures of the members finished so far of an interrupted or running
    /// ensemble, marked "partial: N of M members", into DIR/partial/ (never over DIR's own).
    Report(EnsembleReportArgs),
}

/// Options of `ensemble report`.
#[derive(Debug, Args)]
pub struct EnsembleReportArgs {
    /// The ensemble's folder.
    pub dir: PathBuf,
    /// Output folder of the report (default DIR/partial).
    #[arg(long, value_name = "OUT")]
    pub out: Option<PathBuf>,
    /// Skip the figures.
    #[arg(long)]
    pub no_figures: bool,
}

/// Options of `ensemble merge`.
#[derive(Debug, Args)]
pub struct EnsembleMergeArgs {
    /// The shard folders (all N shards, each once).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output folder of the merged ensemble.
    #[arg(long, value_name = "DIR", required = true)]
    pub out: PathBuf,
    /// Skip the figures.
    #[arg(long)]
    pub no_figures: bool,
}

/// A count of members: an integer >= 1.
pub fn parse_count(field: &str, s: &str) -> AppResult<usize> {
    match s.trim().parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(AppError::invalid(
            field,
            s,
            "an integer >= 1 (members of the ensemble)",
        )),
    }
}

/// The ensemble the `ensemble` flags describe (validated with the flags' names; nothing written).
pub fn ensemble_of(a: &EnsembleArgs) -> AppResult<Ensemble> {
    let mut scene = match a.scene.load()? {
        Some(s) => s,
        None => Scene::for_system(a.system.as_deref().unwrap_or(""))?,
    };
    if let Some(d) = a.damping.spec()? {
        scene.damping = Some(d);
    }
    scene.refuse_unrun("ensemble", false)?;
    a.settling.apply(&mut scene)?;
    a.step_accuracy.apply(&mut scene)?;
    a.lead.apply(&mut scene)?;
    let mode = EnsembleMode::parse("--mode", a.mode.as_deref().unwrap_or(""))?;
    let distribution = Distribution::parse("--distribution", &a.distribution)?;
    let count = parse_count("--count", &a.count)?;
    let seed = a.seed.trim().parse::<u64>().map_err(|_| {
        AppError::invalid("--seed", &a.seed, format!("an integer in 0..={}", u64::MAX))
    })?;
    let realization = match (&a.realization, mode) {
        (None, _) => 0,
        (Some(r), EnsembleMode::SrMi) => r.trim().parse::<usize>().map_err(|_| {
            AppError::invalid(
                "--realization",
                r,
                format!(
                    "an integer in 0..={} (realization K: stream K of the seed)",
                    u64::MAX
                ),
            )
        })?,
        (Some(r), EnsembleMode::MrSi) => {
            return Err(AppError::invalid(
                "--realization",
                r,
                "only with --mode sr-mi (MR-SI uses realizations 0..count)",
            ));
        }
    };
    // A scene's own tolerances (a user's sphere material needs them) are kept.
    let base = scene.disorder.clone().unwrap_or_default();
    scene.disorder = Some(DisorderSpec {
        distribution,
        seed,
        tolerance_scale: a.tolerance_scale,
        mode,
        count,
        realization,
        ..base
    });
    let shard = match &a.shard {
        Some(t) => Shard::parse("--shard", t)?,
        None => Shard::ALL,
    };
    let out = a.out.clone().unwrap_or_else(|| {
        let tail = match mode {
            EnsembleMode::MrSi if shard != Shard::ALL => format!("-shard{}of{}", shard.k, shard.n),
            EnsembleMode::MrSi => String::new(),
            EnsembleMode::SrMi => format!("-r{realization}"),
        };
        Path::new("results").join(format!("{}-{}{tail}", scene.name, mode.name()))
    });
    let traces = TraceSet::parse("--traces", &a.traces)?;
    Ensemble::new(scene, out, &|f| format!("--{}", f.replace('_', "-")))?
        .with_shard(shard, "--shard")
        .map(|e| e.with_traces(traces))
}

/// Runs (or resumes) the ensemble `e` and reports it.
pub fn ensemble_and_report(
    e: &Ensemble,
    restart: bool,
    figures: bool,
    quiet: bool,
) -> AppResult<()> {
    let pb = members_bar(quiet, None).inspect(|b| b.set_prefix(e.resolved.name.clone()));
    let stats = run_ensemble(e, restart, figures, pb)?;
    if !quiet {
        print_ensemble_table(&stats);
        println!("results written to {}/", e.dir.display());
    }
    Ok(())
}

/// Runs `ensemble` (a shard of it, or `merge`) with these flags.
pub fn run(a: &EnsembleArgs, quiet: bool) -> AppResult<()> {
    if let Some(EnsembleAction::Merge(m)) = &a.action {
        let start = std::time::Instant::now();
        let (e, stats) = merge(&m.dirs, &m.out, !m.no_figures)?;
        if !quiet {
            print_ensemble_table(&stats);
            println!(
                "merged {} shards ({} members) in {:.2} s -> {}/",
                m.dirs.len(),
                e.spec.count,
                start.elapsed().as_secs_f64(),
                e.dir.display()
            );
        }
        return Ok(());
    }
    if let Some(EnsembleAction::Report(r)) = &a.action {
        let p = partial_report(&r.dir, r.out.as_deref(), !r.no_figures)?;
        if !quiet {
            print_ensemble_table(&p.stats);
            let label = p
                .stats
                .partial
                .as_ref()
                .map(|x| x.label())
                .unwrap_or_default();
            println!("{label} of {} -> {}/", r.dir.display(), p.out.display());
        }
        return Ok(());
    }
    let e = ensemble_of(a)?;
    a.sense.review(&e.resolved.name, &e.resolved.warnings)?;
    if e.shard != Shard::ALL {
        let pb = members_bar(quiet, None).inspect(|b| b.set_prefix(e.resolved.name.clone()));
        let n = run_shard(&e, a.restart, pb)?;
        if !quiet {
            println!(
                "shard {}/{}: {n} of {} members in {}/; join the shards with `granular-crystal \
                 ensemble merge DIR... --out DIR`",
                e.shard.k,
                e.shard.n,
                e.spec.count,
                e.dir.display()
            );
        }
        return Ok(());
    }
    ensemble_and_report(&e, a.restart, !a.no_figures, quiet)
}
