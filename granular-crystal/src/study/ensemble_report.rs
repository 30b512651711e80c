//! `ensemble report DIR`: the statistics (and figures) of the members an interrupted or
//! running ensemble has finished so far, marked partial.
//!
//! The ensemble is rebuilt from `DIR/manifest.json` (scene, disorder, shard, trace set; a
//! manifest of another version of the tool is refused) and its finished members (those whose
//! `summary.json` reads, in member order; MR-SI members finish in any order) are read back as
//! the finished ensemble's report reads them. The report goes to its own folder, by default
//! `DIR/partial/` (`ensemble.json`, `convergence.csv`, `figures/`): never over the ensemble's
//! own `DIR/ensemble.json` and figures, which only a finished run writes. Its `ensemble.json`
//! carries `partial` ([`crate::analysis::ensemble::Partial`]) and `count` = the members used;
//! every figure title says `partial: N of M members`. A run that resumes the ensemble later
//! leaves the report folder alone (`--restart` removes `DIR/partial/`).
use crate::analysis::ensemble::{EnsembleStats, Partial};
use crate::model::error::{AppError, AppResult};
use crate::model::regime_map::Shard;
use crate::model::scene::Scene;
use crate::study::ensemble::{Ensemble, Job, TraceSet, first_difference, read_json};
use std::path::{Path, PathBuf};

/// The ensemble whose folder is `dir`, from its `manifest.json`.
pub fn from_folder(dir: &Path) -> AppResult<Ensemble> {
    let bad = |why: String| {
        AppError::invalid(
            "DIR",
            format!("{} ({why})", dir.display()),
            "an ensemble's folder (written by `ensemble`, `run` with [disorder] or `paper`)",
        )
    };
    let m = read_json(&dir.join("manifest.json"))
        .ok_or_else(|| bad("no readable manifest.json".into()))?;
    let scene: Scene = serde_json::from_value(m["scene"].clone())
        .map_err(|e| bad(format!("manifest.json scene: {e}")))?;
    let mut e = Ensemble::new(scene, dir.to_path_buf(), &|f| format!("manifest.json {f}"))?
        .with_traces(TraceSet::of_manifest(&m));
    if let Ok(shard) = serde_json::from_value::<Shard>(m["shard"].clone()) {
        e = e.with_shard(shard, "manifest.json shard")?;
    }
    let derived = crate::study::ensemble::MEMBERS_BOUNDARIES;
    let strip = |v: &serde_json::Value| {
        let mut v = v.clone();
        if let serde_json::Value::Object(o) = &mut v {
            o.remove(derived);
        }
        v
    };
    if let Some(diff) = first_difference(&strip(&m), &strip(&e.manifest()), "") {
        return Err(bad(format!(
            "manifest.json written by another version of the tool: {diff}"
        )));
    }
    Ok(e)
}

/// What [`partial_report`] wrote.
#[derive(Debug)]
pub struct PartialReport {
    /// The ensemble.
    pub ensemble: Ensemble,
    /// The statistics of its finished members (`partial` set).
    pub stats: EnsembleStats,
    /// Where the report went.
    pub out: PathBuf,
}

/// Reads the finished members of the ensemble in `dir` and writes their statistics into
/// `out` (default `dir/partial/`; `dir` itself is refused: its `ensemble.json` is the finished
/// ensemble's). Refused (exit 2) before its ideal runs have finished or before any member has.
pub fn partial_report(dir: &Path, out: Option<&Path>, figures: bool) -> AppResult<PartialReport> {
    let e = from_folder(dir)?;
    let out = out.map_or_else(|| dir.join("partial"), Path::to_path_buf);
    if out.canonicalize().ok() == dir.canonicalize().ok() {
        return Err(AppError::invalid(
            "--out",
            out.display(),
            "a folder other than the ensemble's own (its ensemble.json and figures are the \
             finished ensemble's; the default is DIR/partial/)",
        ));
    }
    for job in [Job::IdealFree, Job::IdealBox] {
        if !Ensemble::finished(&e.job_dir(job)) {
            return Err(AppError::invalid(
                "DIR",
                format!(
                    "{} ({} not finished yet)",
                    dir.display(),
                    e.job_dir(job).display()
                ),
                "an ensemble whose ideal runs (ideal/, ideal-box/) have finished: the \
                 statistics are relative to them; resume it or wait",
            ));
        }
    }
    let indices: Vec<usize> = e
        .shard_members()
        .filter(|&k| Ensemble::finished(&e.member_dir(k)))
        .collect();
    if indices.is_empty() {
        return Err(AppError::invalid(
            "DIR",
            format!("{} (no member finished yet)", dir.display()),
            "an ensemble with at least one finished member (members/NNN/summary.json)",
        ));
    }
    let mut stats = e.collect_members(&indices)?;
    stats.spec.count = indices.len();
    let of = e.shard_count();
    stats.partial = Some(Partial { indices, of });
    Ensemble::write_report_to(&out, &stats, figures)?;
    Ok(PartialReport {
        ensemble: e,
        stats,
        out,
    })
}
