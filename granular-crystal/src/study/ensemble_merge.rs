//! Ensembles over many machines: a shard runs a strided subset of an MR-SI ensemble's members
//! into its own folder ([`run_shard`]), and [`merge`] joins the shard folders into one ensemble
//! folder whose `ensemble.json`, `convergence.csv` and figures are exactly those of the unsharded
//! run (member `k` depends only on the scene and `k`, and the statistics are computed from the
//! member files in member order).
//!
//! **Strided, not contiguous**: shard `K/N` holds members `K − 1, K − 1 + N, …` (as the regime
//! map's shards), because then a shard's members do not depend on the count: growing a sharded
//! ensemble (`--count 2000` over 1000, same `--shard`) keeps every finished member in its folder,
//! where contiguous blocks would move their boundaries. It also spreads any drift of cost with
//! the index evenly over the shards. SR-MI is not sharded: its impacts form one chain.
//!
//! A shard folder is an ensemble folder without `ensemble.json` and figures; its `manifest.json`
//! carries `"shard": {"k": K, "n": N}` beside the parameters, which [`merge`] compares.
use crate::analysis::ensemble::EnsembleStats;
use crate::model::error::{AppError, AppResult, with_kept};
use crate::model::regime_map::Shard;
use crate::model::scene::Scene;
use crate::report::output::write_atomic;
use crate::study::ensemble::{Ensemble, Job, first_difference, read_json, run_all};
use indicatif::ProgressBar;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Opens and runs (or resumes) a shard's members; returns how many it holds.
pub fn run_shard(e: &Ensemble, restart: bool, progress: Option<ProgressBar>) -> AppResult<usize> {
    e.open(restart)?;
    e.announce()?;
    if let Some(p) = &progress {
        p.set_length(e.pending_units());
    }
    let ran = run_all(std::slice::from_ref(e), std::slice::from_ref(&progress));
    if let Some(p) = &progress {
        p.finish_and_clear();
    }
    ran.map_err(|err| with_kept(err, || e.kept()))?;
    Ok(e.shard_count())
}

fn bad(value: impl std::fmt::Display, allowed: &str) -> AppError {
    AppError::invalid("merge", value, allowed)
}

const SHARDS: &str =
    "folders written by `ensemble --shard K/N`, all N shards of one ensemble, each once";

/// A shard folder's manifest and shard.
fn read_shard(d: &Path) -> AppResult<(Value, Shard)> {
    let m = read_json(&d.join("manifest.json")).ok_or_else(|| {
        bad(
            format!("{} (no readable manifest.json)", d.display()),
            SHARDS,
        )
    })?;
    let shard: Shard = serde_json::from_value(m["shard"].clone()).map_err(|_| {
        bad(
            format!("{} (not a shard: no shard in manifest.json)", d.display()),
            SHARDS,
        )
    })?;
    Ok((m, shard))
}

/// The parameters: without the shard, and without the derived members' box (shards written
/// before that key merge with those written after).
fn without_shard(m: &Value) -> Value {
    let mut m = m.clone();
    if let Value::Object(o) = &mut m {
        o.remove("shard");
        o.remove(crate::study::ensemble::MEMBERS_BOUNDARIES);
    }
    m
}

/// Checks `dirs` (every refusal names the folder and why) and returns the shard holding each
/// member, and the parameters.
fn check_shards(dirs: &[PathBuf]) -> AppResult<(Value, Vec<PathBuf>)> {
    let first = dirs.first().ok_or_else(|| bad("(no folder)", SHARDS))?;
    let (m0, s0) = read_shard(first)?;
    let params = without_shard(&m0);
    let mut seen: BTreeMap<usize, &PathBuf> = BTreeMap::new();
    for d in dirs {
        let (m, s) = read_shard(d)?;
        if let Some(diff) = first_difference(&params, &without_shard(&m), "") {
            return Err(bad(
                format!(
                    "{} (other parameters than {}: {diff})",
                    d.display(),
                    first.display()
                ),
                "shards of one ensemble (the same parameters and count)",
            ));
        }
        if s.n != s0.n {
            return Err(bad(
                format!(
                    "{} (shard {}/{}, but {} is {}/{})",
                    d.display(),
                    s.k,
                    s.n,
                    first.display(),
                    s0.k,
                    s0.n
                ),
                "shards of one split (the same N)",
            ));
        }
        if let Some(other) = seen.insert(s.k, d) {
            return Err(bad(
                format!(
                    "{} (shard {}/{} repeated: also {})",
                    d.display(),
                    s.k,
                    s.n,
                    other.display()
                ),
                SHARDS,
            ));
        }
    }
    if let Some(k) = (1..=s0.n).find(|k| !seen.contains_key(k)) {
        return Err(bad(format!("shard {k}/{} missing", s0.n), SHARDS));
    }
    let count = params["disorder"]["count"].as_u64().unwrap_or(0) as usize;
    let owner: Vec<PathBuf> = (0..count).map(|k| seen[&(k % s0.n + 1)].clone()).collect();
    for (k, d) in owner.iter().enumerate() {
        if !Ensemble::finished(&d.join("members").join(format!("{k:03}"))) {
            let missing: Vec<String> = (0..count)
                .filter(|&j| owner[j] == *d)
                .filter(|&j| !Ensemble::finished(&d.join("members").join(format!("{j:03}"))))
                .map(|j| j.to_string())
                .collect();
            return Err(bad(
                format!(
                    "{} (shard {}/{} unfinished: members {} missing)",
                    d.display(),
                    k % s0.n + 1,
                    s0.n,
                    missing.join(", ")
                ),
                "finished shards (resume an unfinished one with its own command)",
            ));
        }
    }
    Ok((params, owner))
}

/// Puts the files of folder `from` into `to` (hard links, or copies across file systems), the
/// summary last so that the member is finished only when complete.
fn link_member(from: &Path, to: &Path) -> AppResult<()> {
    let io = |p: &Path, e: std::io::Error| AppError::Write(format!("{}: {e}", p.display()));
    std::fs::create_dir_all(to).map_err(|e| io(to, e))?;
    let mut files: Vec<PathBuf> = std::fs::read_dir(from)
        .map_err(|e| io(from, e))?
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.is_file()
                && !p
                    .file_name()
                    .is_some_and(|n| n.to_string_lossy().starts_with('.'))
        })
        .collect();
    files.sort_by_key(|p| p.file_name().is_some_and(|n| n == "summary.json"));
    for f in files {
        let target = to.join(f.file_name().expect("a file"));
        let tmp = to.join(format!(
            ".{}.merge-{}",
            f.file_name().expect("a file").to_string_lossy(),
            std::process::id()
        ));
        let _ = std::fs::remove_file(&tmp);
        if std::fs::hard_link(&f, &tmp).is_ok() {
            std::fs::rename(&tmp, &target).map_err(|e| io(&target, e))?;
        } else {
            write_atomic(&target, &std::fs::read(&f).map_err(|e| io(&f, e))?)?;
        }
    }
    Ok(())
}

/// Joins the shard folders `dirs` into the ensemble folder `out` and writes its report (with the
/// figures if `figures`). Refuses, before writing anything, folders that are not shards,
/// shards of other parameters, a repeated or missing shard, and unfinished shards, naming the
/// folder. `out` may be new or hold the same ensemble (a merge resumes).
pub fn merge(dirs: &[PathBuf], out: &Path, figures: bool) -> AppResult<(Ensemble, EnsembleStats)> {
    let (params, owner) = check_shards(dirs)?;
    let scene: Scene = serde_json::from_value(params["scene"].clone()).map_err(|e| {
        bad(
            format!("{} (manifest.json scene: {e})", dirs[0].display()),
            SHARDS,
        )
    })?;
    let e = Ensemble::new(scene, out.to_path_buf(), &|f| format!("manifest.json {f}"))?
        .with_traces(crate::study::ensemble::TraceSet::of_manifest(&params));
    if let Some(diff) = first_difference(&params, &without_shard(&e.manifest()), "") {
        return Err(bad(
            format!(
                "{} (written by another version of the tool: {diff})",
                dirs[0].display()
            ),
            SHARDS,
        ));
    }
    e.open(false)?;
    for job in [Job::IdealFree, Job::IdealBox] {
        let rel = e.job_dir(job);
        let rel = rel.strip_prefix(out).expect("inside out");
        link_member(&dirs[0].join(rel), &e.job_dir(job))?;
    }
    for (k, d) in owner.iter().enumerate() {
        let to = e.member_dir(k);
        if !Ensemble::finished(&to) {
            link_member(&d.join("members").join(format!("{k:03}")), &to)?;
        }
    }
    let stats = e.collect()?;
    e.write_report(&stats, figures)?;
    Ok((e, stats))
}
