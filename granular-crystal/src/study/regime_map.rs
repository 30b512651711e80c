//! The regime map over mass and stiffness ratios (Fig. 3, centre): one extended-crystal run per
//! point, in parallel, each point's result written atomically so that a re-run resumes; shards
//! (`--shard K/N`: every N-th point) and their merge.
//!
//! **Folder layout.** `DIR/map.json` holds the parameters (both ratio lists, size, sphere material,
//! shard); `DIR/points/m<i>_k<j>.json` one finished point (`i`, `j` index the lists), written to a
//! temporary file and renamed; `DIR/regime_map.csv` (`mass_ratio,stiffness_ratio,regime,
//! front_shape,` then the metrics) the points the folder holds, in list order; `DIR/figures/` the map
//! and the insets once the folder holds every point. A re-run with the same parameters skips the
//! points already in `points/`; with other parameters it refuses to touch the folder.
use crate::analysis::regime::PointResult;
use crate::analysis::regime::{Classification, Metrics};
use crate::model::error::{AppError, AppResult};
use crate::model::extended::ExtendedScene;
use crate::model::regime_map::{MapSpec, Mark, Shard, close};
use crate::model::scene::SYSTEMS;
use crate::report::output::write_atomic;
use crate::report::regime_figures::{inset_points, map_figures};
use crate::run::extended::ExtendedRun;
use crate::run::extended::run_extended;
use indicatif::ProgressBar;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

impl PointResult {
    fn of(i: usize, j: usize, s: &ExtendedScene, r: &crate::run::extended::ExtendedRun) -> Self {
        let c: &Classification = &r.classification;
        PointResult {
            i,
            j,
            mass_ratio: s.mass_ratio,
            stiffness_ratio: s.stiffness_ratio,
            regime: c.regime.name().into(),
            front_shape: c.shape.name().into(),
            metrics: c.metrics.values().to_vec(),
            analysis_time_s: r.analysis.t,
            steps: r.steps,
            dt_s: r.dt,
            stop_reason: r.stop_reason.into(),
            wall_time_s: r.wall_time_s,
        }
    }
}

fn point_name(i: usize, j: usize) -> String {
    format!("m{i}_k{j}.json")
}

fn write_err(p: &Path, e: impl std::fmt::Display) -> AppError {
    AppError::Write(format!("{}: {e}", p.display()))
}

fn read_spec(dir: &Path) -> AppResult<Option<MapSpec>> {
    let p = dir.join("map.json");
    if !p.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&p).map_err(|e| {
        AppError::invalid("--out", p.display(), format!("a readable map.json ({e})"))
    })?;
    serde_json::from_str(&text).map(Some).map_err(|e| {
        AppError::invalid(
            "--out",
            p.display(),
            format!("a folder written by regime-map (map.json: {e})"),
        )
    })
}

/// The finished points in `dir/points/`, keyed by point index, checked against `spec`.
fn read_points(dir: &Path, spec: &MapSpec) -> AppResult<Vec<(usize, PointResult)>> {
    let pdir = dir.join("points");
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(&pdir) else {
        return Ok(out);
    };
    for e in entries {
        let path = e.map_err(|e| write_err(&pdir, e))?.path();
        if path.extension().is_none_or(|x| x != "json") {
            continue; // temporary files of an interrupted write
        }
        let text = std::fs::read_to_string(&path).map_err(|e| write_err(&path, e))?;
        let r: PointResult = serde_json::from_str(&text).map_err(|e| {
            AppError::invalid(
                "points",
                path.display(),
                format!("a point written by regime-map ({e})"),
            )
        })?;
        let fits = r.i < spec.mass_ratios.len()
            && r.j < spec.stiffness_ratios.len()
            && close(spec.mass_ratios[r.i], r.mass_ratio)
            && close(spec.stiffness_ratios[r.j], r.stiffness_ratio)
            && path
                .file_name()
                .is_some_and(|n| n == point_name(r.i, r.j).as_str());
        if !fits {
            return Err(AppError::invalid(
                "points",
                path.display(),
                "a point of this folder's map.json",
            ));
        }
        out.push((r.i * spec.stiffness_ratios.len() + r.j, r));
    }
    out.sort_by_key(|p| p.0);
    Ok(out)
}

/// `regime_map.csv` of the given points.
pub fn map_csv(points: &[(usize, PointResult)]) -> String {
    let mut s = String::from("mass_ratio,stiffness_ratio,regime,front_shape");
    for n in Metrics::NAMES {
        s.push(',');
        s.push_str(n);
    }
    s.push_str(",analysis_time_s,steps,dt_s,stop_reason\n");
    for (_, p) in points {
        s.push_str(&format!(
            "{},{},{},{}",
            p.mass_ratio, p.stiffness_ratio, p.regime, p.front_shape
        ));
        for v in &p.metrics {
            s.push_str(&format!(",{v}"));
        }
        s.push_str(&format!(
            ",{},{},{},{}\n",
            p.analysis_time_s, p.steps, p.dt_s, p.stop_reason
        ));
    }
    s
}

/// What a map run did.
#[derive(Debug, Clone)]
pub struct MapOutcome {
    /// Points of this shard.
    pub shard_points: usize,
    /// Points skipped because they were already finished.
    pub skipped: usize,
    /// Points run now.
    pub ran: usize,
    /// Every finished point of the folder.
    pub points: Vec<(usize, PointResult)>,
}

/// What a map run draws and shows besides its points.
#[derive(Debug, Clone, Default)]
pub struct MapOptions {
    /// Draw the figures (once the folder holds the whole map).
    pub figures: bool,
    /// The user's points, drawn and labelled on the map figure.
    pub marks: Vec<Mark>,
    /// A bar counting the points of this run (its length is set here).
    pub bar: Option<ProgressBar>,
}

/// Runs (or resumes) the points of `spec`'s shard into `dir`, then writes `regime_map.csv` and,
/// when the folder holds the whole map and `figures` is set, the figures.
pub fn run_map(spec: &MapSpec, dir: &Path, figures: bool) -> AppResult<MapOutcome> {
    run_map_with(
        spec,
        dir,
        &MapOptions {
            figures,
            ..MapOptions::default()
        },
    )
}

/// [`run_map`] with marks and a progress bar.
pub fn run_map_with(spec: &MapSpec, dir: &Path, opts: &MapOptions) -> AppResult<MapOutcome> {
    let figures = opts.figures;
    let probe = crate::report::output::OutDir::prepare(dir)?;
    if let Some(old) = read_spec(dir)?
        && !old.same_as(spec)
    {
        return Err(AppError::invalid(
            "--out",
            dir.display(),
            "a new folder, or one holding the same map (map.json differs: other ratios, size, \
             material or shard)",
        ));
    }
    std::fs::create_dir_all(dir.join("points")).map_err(|e| write_err(dir, e))?;
    write_atomic(
        &dir.join("map.json"),
        serde_json::to_string_pretty(spec)
            .expect("serialisable")
            .as_bytes(),
    )?;
    drop(probe);
    let done: std::collections::BTreeSet<usize> =
        read_points(dir, spec)?.into_iter().map(|p| p.0).collect();
    let mine: Vec<usize> = (0..spec.len()).filter(|&p| spec.shard.holds(p)).collect();
    let todo: Vec<usize> = mine.iter().copied().filter(|p| !done.contains(p)).collect();
    if let Some(b) = &opts.bar {
        b.set_length(todo.len() as u64);
        b.set_prefix("regime map");
    }
    todo.par_iter()
        .map(|&p| -> AppResult<()> {
            let (i, j) = spec.indices(p);
            let scene = spec.scene(p)?;
            let r = run_extended(&scene, false)?;
            let json = serde_json::to_string_pretty(&PointResult::of(i, j, &scene, &r))
                .expect("serialisable");
            write_atomic(&dir.join("points").join(point_name(i, j)), json.as_bytes())?;
            if let Some(b) = &opts.bar {
                b.inc(1);
            }
            Ok(())
        })
        .collect::<AppResult<Vec<()>>>()
        .map_err(|err| {
            crate::model::error::with_kept(err, || {
                let kept = read_points(dir, spec).map_or(0, |p| p.len());
                format!(
                    "{kept} of {} points of this shard kept in {}; run the same command again to \
                     resume",
                    mine.len(),
                    dir.display()
                )
            })
        })?;
    if let Some(b) = &opts.bar {
        b.finish_and_clear();
    }
    let points = read_points(dir, spec)?;
    finish(spec, dir, &points, figures, &opts.marks).map_err(|err| {
        crate::model::error::with_kept(err, || {
            format!(
                "all {} points of this shard kept in {}; run the same command again to draw \
                 the figures",
                points.len(),
                dir.display()
            )
        })
    })?;
    Ok(MapOutcome {
        shard_points: mine.len(),
        skipped: mine.len() - todo.len(),
        ran: todo.len(),
        points,
    })
}

/// Writes the CSV and (for a complete map) the figures.
fn finish(
    spec: &MapSpec,
    dir: &Path,
    points: &[(usize, PointResult)],
    figures: bool,
    marks: &[Mark],
) -> AppResult<()> {
    write_atomic(&dir.join("regime_map.csv"), map_csv(points).as_bytes())?;
    if figures && points.len() == spec.len() {
        let (point_runs, system_runs) = inset_runs(spec, points)?;
        map_figures(spec, points, &point_runs, &system_runs, marks, dir)?;
    }
    Ok(())
}

/// The runs the map's insets show: the points [`inset_points`] chooses, and the four systems.
fn inset_runs(
    spec: &MapSpec,
    points: &[(usize, PointResult)],
) -> AppResult<(Vec<ExtendedRun>, Vec<ExtendedRun>)> {
    let point_runs = inset_points(points)
        .par_iter()
        .map(|p| run_extended(&spec.scene_at(p.mass_ratio, p.stiffness_ratio)?, false))
        .collect::<AppResult<Vec<_>>>()?;
    let system_runs = SYSTEMS
        .par_iter()
        .map(|s| run_extended(&ExtendedScene::for_system(s.0, spec.size)?, false))
        .collect::<AppResult<Vec<_>>>()?;
    Ok((point_runs, system_runs))
}

/// Joins shard folders into `out`: all must hold the same map with the same shard count, each
/// shard once, together every point exactly once.
pub fn merge(dirs: &[PathBuf], out: &Path, figures: bool) -> AppResult<MapOutcome> {
    let mut first: Option<MapSpec> = None;
    let mut shards_seen = std::collections::BTreeMap::new();
    let mut points: Vec<(usize, PointResult)> = Vec::new();
    for d in dirs {
        let spec = read_spec(d)?.ok_or_else(|| {
            AppError::invalid(
                "merge",
                d.display(),
                "a folder written by regime-map (no map.json)",
            )
        })?;
        if let Some(f) = &first {
            if !f.same_map(&spec) || f.shard.n != spec.shard.n {
                return Err(AppError::invalid(
                    "merge",
                    d.display(),
                    format!(
                        "shards of one map: same ratios, size, material and shard count as {}",
                        dirs[0].display()
                    ),
                ));
            }
        } else {
            first = Some(spec.clone());
        }
        if let Some(other) = shards_seen.insert(spec.shard.k, d.clone()) {
            return Err(AppError::invalid(
                "merge",
                d.display(),
                format!(
                    "each shard once (shard {}/{} is also in {})",
                    spec.shard.k,
                    spec.shard.n,
                    other.display()
                ),
            ));
        }
        for (p, r) in read_points(d, &spec)? {
            if !spec.shard.holds(p) || points.iter().any(|q| q.0 == p) {
                return Err(AppError::invalid(
                    "merge",
                    d.display(),
                    format!("non-overlapping shards (point m{}_k{} overlaps)", r.i, r.j),
                ));
            }
            points.push((p, r));
        }
    }
    let mut spec = first.ok_or_else(|| AppError::invalid("merge", "(none)", "shard folders"))?;
    if let Some(p) = (0..spec.len()).find(|p| !points.iter().any(|q| q.0 == *p)) {
        let (i, j) = spec.indices(p);
        return Err(AppError::invalid(
            "merge",
            format!(
                "point m{i}_k{j} (mass ratio {}, stiffness ratio {}) missing",
                spec.mass_ratios[i], spec.stiffness_ratios[j]
            ),
            "shards that together hold every point (run the missing shard or resume it)",
        ));
    }
    points.sort_by_key(|p| p.0);
    spec.shard = Shard::ALL;
    if read_spec(out)?.is_some_and(|old| !old.same_as(&spec)) {
        return Err(AppError::invalid(
            "--out",
            out.display(),
            "a new folder, or one holding the same map",
        ));
    }
    let probe = crate::report::output::OutDir::prepare(out)?;
    std::fs::create_dir_all(out.join("points")).map_err(|e| write_err(out, e))?;
    write_atomic(
        &out.join("map.json"),
        serde_json::to_string_pretty(&spec)
            .expect("serialisable")
            .as_bytes(),
    )?;
    drop(probe);
    for (_, r) in &points {
        write_atomic(
            &out.join("points").join(point_name(r.i, r.j)),
            serde_json::to_string_pretty(r)
                .expect("serialisable")
                .as_bytes(),
        )?;
    }
    finish(&spec, out, &points, figures, &[])?;
    Ok(MapOutcome {
        shard_points: points.len(),
        skipped: 0,
        ran: 0,
        points,
    })
}
