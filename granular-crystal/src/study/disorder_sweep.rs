//! The tolerance sweep: one system's MR-SI and/or SR-MI ensembles at several tolerance scales,
//! each an ordinary ensemble folder (resumable, growable, its own `ensemble.json`,
//! `convergence.csv` and figures), all members of all ensembles in one rayon pool; then
//! `sweep.csv`, `sweep.json` (with the paper's six findings at each scale,
//! [`crate::analysis::sweep`]) and the sweep figure.
//!
//! Layout under `DIR`: `DIR/<mode>-x<scale>/` (e.g. `mr-si-x0.25/`), `DIR/sweep.csv`,
//! `DIR/sweep.json`, `DIR/figures/sweep.{svg,png}`.
//!
//! With `--shard K/N` every MR-SI ensemble runs its shard's members (strided, as
//! `ensemble --shard`) and the SR-MI chains are dealt out whole (scale index `i` to shard
//! `i mod N + 1`); a shard writes no sweep report. Join the shard folders per ensemble with
//! `ensemble merge` into one `DIR`, then run the unsharded command on it: it finds every member
//! finished and writes the report.
use crate::analysis::sweep::{SweepRow, findings};
use crate::model::disorder::{DisorderSpec, Distribution, EnsembleMode};
use crate::model::error::{AppError, AppResult, num, with_kept};
use crate::model::regime_map::Shard;
use crate::model::scene::Scene;
use crate::report::output::OutDir;
use crate::report::sweep::{sweep_csv, sweep_figure, sweep_json};
use crate::study::ensemble::{Ensemble, run_all};
use indicatif::ProgressBar;
use std::path::PathBuf;

/// Parses a list of tolerance scales: comma-separated finite numbers >= 0, distinct, at least
/// one.
pub fn parse_scales(field: &str, text: &str) -> AppResult<Vec<f64>> {
    let allowed =
        "a comma-separated list of distinct finite numbers >= 0 (1 = the paper's tolerances)";
    let mut out: Vec<f64> = Vec::new();
    for part in text.split(',') {
        let v: f64 = part
            .trim()
            .parse()
            .map_err(|_| AppError::invalid(field, text, allowed))?;
        if !(v.is_finite() && v >= 0.0) || out.contains(&v) {
            return Err(AppError::invalid(field, text, allowed));
        }
        out.push(v);
    }
    if out.is_empty() {
        return Err(AppError::invalid(field, text, allowed));
    }
    Ok(out)
}

/// What the sweep is asked to do.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// The system.
    pub system: String,
    /// Tolerance scales.
    pub scales: Vec<f64>,
    /// Members per ensemble.
    pub count: usize,
    /// The modes (one or both).
    pub modes: Vec<EnsembleMode>,
    /// Diameter distribution.
    pub distribution: Distribution,
    /// Seed of the realizations.
    pub seed: u64,
    /// This run's shard.
    pub shard: Shard,
    /// Output folder.
    pub out: PathBuf,
    /// Write figures (the sweep's and each ensemble's).
    pub figures: bool,
    /// Which pulse is the leading one (none: the paper's rule).
    pub pulse: Option<crate::model::lead::PulseSpec>,
    /// The crystal's scene (`--scene`; none: the paper's `system`), without `[disorder]` (the
    /// sweep sets it); its `[damping]` is kept unless `damping` replaces it.
    pub scene: Option<Scene>,
    /// The contact damping of every member (none: the scene's, by default elastic).
    pub damping: Option<crate::model::damping::DampingSpec>,
}

/// The sweep's ensembles (validated; nothing written).
pub fn plan(o: &SweepOptions) -> AppResult<Vec<Ensemble>> {
    let mut base = match &o.scene {
        Some(s) if s.disorder.is_some() => {
            return Err(AppError::invalid(
                "disorder",
                "[disorder]",
                "no [disorder] section in the scene (the sweep sets the tolerances, mode and count)",
            ));
        }
        Some(s) => s.clone(),
        None => Scene::for_system(&o.system)?,
    };
    if o.damping.is_some() {
        base.damping = o.damping.clone();
    }
    base.resolve()?
        .striker_only("disorder-sweep (its members are settled and struck by a striker)")?;
    let mut list = Vec::new();
    for (i, &scale) in o.scales.iter().enumerate() {
        for &mode in &o.modes {
            let mut scene = base.clone();
            scene.output.figures = o.figures;
            scene.pulse = o.pulse.clone();
            scene.disorder = Some(DisorderSpec {
                distribution: o.distribution,
                seed: o.seed,
                tolerance_scale: scale,
                mode,
                count: o.count,
                ..DisorderSpec::default()
            });
            let dir = o.out.join(format!("{}-x{}", mode.name(), num(scale)));
            let e = Ensemble::new(scene, dir, &|f| {
                format!("disorder-sweep --{}", f.replace('_', "-"))
            })?;
            let e = match mode {
                EnsembleMode::MrSi => e.with_shard(o.shard, "--shard")?,
                // A chain goes whole to one shard.
                EnsembleMode::SrMi if i % o.shard.n + 1 != o.shard.k => continue,
                EnsembleMode::SrMi => e,
            };
            list.push(e);
        }
    }
    Ok(list)
}

/// Runs (or resumes) the sweep; returns its rows (empty for a shard, which writes no report).
pub fn run_sweep(o: &SweepOptions, progress: Option<ProgressBar>) -> AppResult<Vec<SweepRow>> {
    let list = plan(o)?;
    drop(OutDir::prepare(&o.out)?);
    for e in &list {
        e.open(false)?;
        e.announce()?;
    }
    if let Some(p) = &progress {
        p.set_length(list.iter().map(Ensemble::pending_units).sum());
    }
    let bars: Vec<Option<ProgressBar>> = list.iter().map(|_| progress.clone()).collect();
    let ran = run_all(&list, &bars);
    if let Some(p) = &progress {
        p.finish_and_clear();
    }
    ran.map_err(|err| {
        with_kept(err, || {
            let done: usize = list.iter().map(Ensemble::finished_members).sum();
            let total: usize = list.iter().map(Ensemble::shard_count).sum();
            format!(
                "{done} of {total} members kept under {}; run the same command again to resume",
                o.out.display()
            )
        })
    })?;
    if o.shard != Shard::ALL {
        return Ok(Vec::new());
    }
    let rows = list
        .iter()
        .map(|e| {
            let stats = e.collect()?;
            e.write_report(&stats, o.figures)?;
            Ok(SweepRow {
                scale: e.spec.tolerance_scale,
                stats,
            })
        })
        .collect::<AppResult<Vec<_>>>()?;
    let out = OutDir::prepare(&o.out)?;
    let verdicts: Vec<(f64, Vec<(&str, crate::analysis::sweep::Verdict)>)> = o
        .scales
        .iter()
        .map(|&s| {
            let at = |m: EnsembleMode| {
                rows.iter()
                    .find(|r| r.scale == s && r.stats.spec.mode == m)
                    .map(|r| &r.stats)
            };
            (
                s,
                findings(&o.system, at(EnsembleMode::MrSi), at(EnsembleMode::SrMi)),
            )
        })
        .collect();
    out.write("sweep.csv", sweep_csv(&rows).as_bytes())?;
    out.write(
        "sweep.json",
        serde_json::to_string_pretty(&sweep_json(&o.system, &rows, &verdicts))
            .expect("serialisable")
            .as_bytes(),
    )?;
    if o.figures {
        sweep_figure(&out, "figures/sweep", &o.system, &rows)?;
    }
    out.commit()?;
    Ok(rows)
}
