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
use crate::error::{AppError, AppResult, num};
use crate::extended::{ExtendedScene, check_ratio, check_size, run_extended};
use crate::output::write_atomic;
use crate::regime::{Classification, FrontShape, Metrics, Regime};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Ratios read back from a folder's JSON files match the map's to this relative tolerance:
/// serde_json's default number parser may land one unit in the last place off the written value.
pub const RATIO_TOLERANCE: f64 = 1e-12;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= RATIO_TOLERANCE * a.abs().max(b.abs())
}

/// Largest number of values in one ratio list.
pub const MAX_LIST: usize = 1000;

/// Parses a ratio list: comma-separated values, or `log:MIN:MAX:COUNT` (COUNT values spaced
/// evenly in log between MIN and MAX, both included; COUNT = 1 gives MIN, which must then equal
/// MAX). Every value must be finite and > 0.
pub fn parse_list(field: &str, text: &str) -> AppResult<Vec<f64>> {
    let t = text.trim();
    if t.is_empty() {
        return Err(AppError::invalid(
            field,
            "(empty)",
            "comma-separated ratios > 0, or log:MIN:MAX:COUNT",
        ));
    }
    if let Some(spec) = t.strip_prefix("log:") {
        let parts: Vec<&str> = spec.split(':').collect();
        let bad = || {
            AppError::invalid(
                field,
                text,
                "log:MIN:MAX:COUNT with 0 < MIN < MAX finite and COUNT an integer in 2..=1000",
            )
        };
        if parts.len() != 3 {
            return Err(bad());
        }
        let lo: f64 = parts[0].trim().parse().map_err(|_| bad())?;
        let hi: f64 = parts[1].trim().parse().map_err(|_| bad())?;
        let n: usize = parts[2].trim().parse().map_err(|_| bad())?;
        let valid = lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo;
        if !valid || !(2..=MAX_LIST).contains(&n) {
            return Err(bad());
        }
        let (a, b) = (lo.ln(), hi.ln());
        return Ok((0..n)
            .map(|k| match k {
                0 => lo,
                k if k == n - 1 => hi,
                k => (a + (b - a) * k as f64 / (n - 1) as f64).exp(),
            })
            .collect());
    }
    let mut out = Vec::new();
    for item in t.split(',') {
        let v: f64 = item.trim().parse().map_err(|_| {
            AppError::invalid(
                field,
                format!("'{}'", item.trim()),
                "comma-separated numbers > 0, or log:MIN:MAX:COUNT",
            )
        })?;
        out.push(check_ratio(field, v)?);
    }
    if out.len() > MAX_LIST {
        return Err(AppError::invalid(
            field,
            format!("{} values", out.len()),
            format!("at most {MAX_LIST} values"),
        ));
    }
    for w in out.windows(2) {
        if w[0] == w[1] {
            return Err(AppError::invalid(
                field,
                num(w[0]),
                "distinct values (this one is repeated)",
            ));
        }
    }
    Ok(out)
}

/// A shard `K/N`: this run does the points whose index `p` (row-major over mass × stiffness) has
/// `p mod N == K − 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 1-based shard number.
    pub k: usize,
    /// Number of shards.
    pub n: usize,
}

impl Shard {
    /// The whole map.
    pub const ALL: Shard = Shard { k: 1, n: 1 };

    /// Parses `K/N` with `1 ≤ K ≤ N`.
    pub fn parse(field: &str, text: &str) -> AppResult<Shard> {
        let bad = || AppError::invalid(field, text, "K/N with integers 1 <= K <= N");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let k: usize = k.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        if n == 0 || k == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }

    /// Whether point `p` belongs to this shard.
    pub fn holds(&self, p: usize) -> bool {
        p % self.n == self.k - 1
    }
}

/// The parameters of a map (what `map.json` holds).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapSpec {
    /// Mass ratios `m_c/m_s`.
    pub mass_ratios: Vec<f64>,
    /// Stiffness ratios `E_c/E_s`.
    pub stiffness_ratios: Vec<f64>,
    /// Spheres per side.
    pub size: usize,
    /// Sphere material.
    pub sphere_material: String,
    /// This folder's shard.
    pub shard: Shard,
    /// Run each point with the active set ([`crate::active`]; the default, exact).
    pub active_set: bool,
}

impl MapSpec {
    /// Validates the parts.
    pub fn new(
        mass_ratios: Vec<f64>,
        stiffness_ratios: Vec<f64>,
        size: usize,
        sphere_material: &str,
        shard: Shard,
    ) -> AppResult<Self> {
        check_size("--size", size)?;
        // Resolves the material name (and fails early on an unknown one).
        let probe = ExtendedScene::for_ratios(sphere_material, 1.0, 1.0, None, size)?;
        Ok(MapSpec {
            mass_ratios,
            stiffness_ratios,
            size,
            sphere_material: probe.sphere_name,
            shard,
            active_set: true,
        })
    }

    /// Number of points of the whole map.
    pub fn len(&self) -> usize {
        self.mass_ratios.len() * self.stiffness_ratios.len()
    }

    /// True for a map without points (never, once validated).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// `(i, j)` of point `p` (row-major: mass ratio outer).
    pub fn indices(&self, p: usize) -> (usize, usize) {
        (
            p / self.stiffness_ratios.len(),
            p % self.stiffness_ratios.len(),
        )
    }

    /// The scene of point `p`.
    pub fn scene(&self, p: usize) -> AppResult<ExtendedScene> {
        let (i, j) = self.indices(p);
        let mut s = ExtendedScene::for_ratios(
            &self.sphere_material,
            self.mass_ratios[i],
            self.stiffness_ratios[j],
            None,
            self.size,
        )?;
        s.active_set = self.active_set;
        Ok(s)
    }

    /// Same ratios (to [`RATIO_TOLERANCE`]), size and material.
    pub fn same_map(&self, other: &MapSpec) -> bool {
        let lists = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| close(*x, *y))
        };
        lists(&self.mass_ratios, &other.mass_ratios)
            && lists(&self.stiffness_ratios, &other.stiffness_ratios)
            && self.size == other.size
            && self.sphere_material == other.sphere_material
    }

    /// The same map and the same shard.
    pub fn same_as(&self, other: &MapSpec) -> bool {
        self.same_map(other) && self.shard == other.shard
    }
}

/// One finished point (what `points/m<i>_k<j>.json` holds).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointResult {
    /// Index into the mass ratios.
    pub i: usize,
    /// Index into the stiffness ratios.
    pub j: usize,
    /// `m_c/m_s`.
    pub mass_ratio: f64,
    /// `E_c/E_s`.
    pub stiffness_ratio: f64,
    /// Regime name.
    pub regime: String,
    /// Front shape name.
    pub front_shape: String,
    /// Metrics, in [`Metrics::NAMES`] order.
    pub metrics: Vec<f64>,
    /// Time the metrics were measured at, s.
    pub analysis_time_s: f64,
    /// Steps.
    pub steps: u64,
    /// Step, s.
    pub dt_s: f64,
    /// Why the run stopped.
    pub stop_reason: String,
    /// Wall time of the time loop, s.
    pub wall_time_s: f64,
}

impl PointResult {
    fn of(i: usize, j: usize, s: &ExtendedScene, r: &crate::extended::ExtendedRun) -> Self {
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

    /// The regime.
    pub fn regime(&self) -> Option<Regime> {
        Regime::parse(&self.regime)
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

/// Runs (or resumes) the points of `spec`'s shard into `dir`, then writes `regime_map.csv` and,
/// when the folder holds the whole map and `figures` is set, the figures.
pub fn run_map(spec: &MapSpec, dir: &Path, figures: bool) -> AppResult<MapOutcome> {
    let probe = crate::output::OutDir::prepare(dir)?;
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
    todo.par_iter()
        .map(|&p| -> AppResult<()> {
            let (i, j) = spec.indices(p);
            let scene = spec.scene(p)?;
            let r = run_extended(&scene, false)?;
            let json = serde_json::to_string_pretty(&PointResult::of(i, j, &scene, &r))
                .expect("serialisable");
            write_atomic(&dir.join("points").join(point_name(i, j)), json.as_bytes())
        })
        .collect::<AppResult<Vec<()>>>()?;
    let points = read_points(dir, spec)?;
    finish(spec, dir, &points, figures)?;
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
) -> AppResult<()> {
    write_atomic(&dir.join("regime_map.csv"), map_csv(points).as_bytes())?;
    if figures && points.len() == spec.len() {
        crate::regime_figures::map_figures(spec, points, dir)?;
    }
    Ok(())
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
    let probe = crate::output::OutDir::prepare(out)?;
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
    finish(&spec, out, &points, figures)?;
    Ok(MapOutcome {
        shard_points: points.len(),
        skipped: 0,
        ran: 0,
        points,
    })
}

/// Front shape of a stored point.
pub fn shape_of(p: &PointResult) -> Option<FrontShape> {
    [
        FrontShape::Cross,
        FrontShape::Square,
        FrontShape::Circular,
        FrontShape::Diamond,
    ]
    .into_iter()
    .find(|s| s.name() == p.front_shape)
}
