//! Weakly disordered ensembles, the paper's section II.B.2: **MR-SI** (multiple realizations, a
//! single impact each) and **SR-MI** (a single realization impacted several times, brought back to
//! rest between impacts), with statistics per sensor beside the ideal values.
//!
//! The physics (realizations, settling in the box, an impact from a settled state, resettling)
//! lives in [`crate::model::disorder`] and [`crate::run::settle`]; this module orchestrates it:
//!
//! * **Layout** of an ensemble folder `DIR`: `manifest.json` (the resolved parameters),
//!   `ideal/` (the free ideal crystal), `ideal-box/` (the ideal reference: zero tolerance, same box
//!   and settling), `members/NNN/` (`summary.json` = the ideal-crystal summary's keys plus
//!   `settled`, `realization`, `impact`; `traces_config1.csv`, with [`TraceSet::All`] also
//!   `traces_config2.csv`, `traces_config3.csv`), then `ensemble.json` and `figures/`.
//! * **Resume**: every member's files are written to temporary names and renamed, the summary
//!   last, so a member is finished exactly when its `summary.json` exists. Re-running the same
//!   command skips finished members; the statistics are always computed from the files, so a
//!   resumed ensemble gives the same numbers as an uninterrupted one. A different set of
//!   parameters (the manifest differs) is refused unless `restart` is asked for, which removes the
//!   old results first.
//!   An SR-MI member `j` (but the last) also stores the state the crystal is resettled to after
//!   its impact ([`crate::run::settled_state`], exact bits, written before the summary): a resumed
//!   chain restarts impact `j + 1` from it, bit-identical to an uninterrupted chain. A missing or
//!   damaged state file is detected (magic, length, checksum, particle count, realization and
//!   impact) and reported with a warning, and the impacts from the latest readable state (or from
//!   the fresh realization) are replayed instead: slower, never different.
//! * **Parallelism**: MR-SI members are independent jobs; an SR-MI ensemble is one job (each
//!   impact starts from the state the previous one left). All jobs of all ensembles go into one
//!   rayon pool, longest first. Member `k` depends only on the scene and `k`, so the results are
//!   the same for any thread count.
use crate::analysis::ensemble::{
    EnsembleStats, LinePoint, MemberData, REFERENCE, SensorValue, Traces,
};
use crate::analysis::pulse::{Paired, Pulse, PulseRecord, Taken};
use crate::model::disorder::{Disorder, DisorderSpec, EnsembleMode};
use crate::model::error::{AppError, AppResult, with_kept};
use crate::model::regime_map::Shard;
use crate::model::scene::{Resolved, Scene};
use crate::report::figures::CONFIGS;
use crate::report::output::{crystal_summary, write_atomic};
use crate::run::crystal::{CrystalRun, run_crystal};
use crate::run::settle::{ideal_member, impact, resettle, settle_member};
use crate::run::settled_state;
use indicatif::ProgressBar;
use rayon::prelude::*;
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Members of an ensemble by default (the paper's 15 realizations, or 15 impacts).
pub const DEFAULT_COUNT: usize = 15;
/// Realizations in the MR set from which an SR-MI realization is chosen.
pub const MR_SET: usize = DEFAULT_COUNT;
/// Members whose configuration-1 traces are read back for the figures (the first ones): the
/// rest of a large ensemble contributes its summaries only, so that memory grows with the count
/// by a summary per member, not by its traces.
pub const TRACES_SHOWN: usize = DEFAULT_COUNT;
/// Largest number of rows kept in a member's `traces_<config>.csv` (every k-th recorded step).
pub const TRACE_ROWS: usize = 3000;
/// The manifest's format version (a change of it is a change of parameters).
const FORMAT: u32 = 1;

/// Which sensor configurations' traces each member writes (`--traces`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TraceSet {
    /// `traces_config1.csv` only (the figures' configuration; the default).
    #[default]
    Config1,
    /// Every configuration the crystal's figures draw: `traces_config1.csv`,
    /// `traces_config2.csv`, `traces_config3.csv` (and, for delrin–steel,
    /// `traces_config2_delrin_steel.csv`).
    All,
}

impl TraceSet {
    /// `"config1"` or `"all"` (`field` names the flag in the message).
    pub fn parse(field: &str, s: &str) -> AppResult<TraceSet> {
        match s.trim() {
            "config1" => Ok(TraceSet::Config1),
            "all" => Ok(TraceSet::All),
            _ => Err(AppError::invalid(
                field,
                s,
                "config1 (configuration 1's traces per member) or all (every sensor \
                 configuration's)",
            )),
        }
    }

    /// The set a `manifest.json` records (a manifest without the key: configuration 1).
    pub fn of_manifest(m: &Value) -> TraceSet {
        match m[TRACES_KEY].as_str() {
            Some("all") => TraceSet::All,
            _ => TraceSet::Config1,
        }
    }

    /// The name `parse` reads.
    pub fn name(self) -> &'static str {
        match self {
            TraceSet::Config1 => "config1",
            TraceSet::All => "all",
        }
    }

    /// The configurations (of [`CONFIGS`]) a member of the pair `system` writes.
    pub fn configs(self, system: &str) -> Vec<(&'static str, &'static [&'static str])> {
        match self {
            TraceSet::Config1 => vec![CONFIGS[0]],
            TraceSet::All => CONFIGS
                .into_iter()
                .filter(|(c, _)| *c != "config2_delrin_steel" || system == "delrin-steel")
                .collect(),
        }
    }
}

/// What the last run of a folder found and set out to do ([`Ensemble::announce`]).
pub const LAST_RUN: &str = "last_run.json";

/// The manifest key of a [`TraceSet::All`] ensemble (absent for the default, so folders
/// written before it resume).
const TRACES_KEY: &str = "traces";

/// One ensemble: a scene with a `[disorder]` section, and its folder.
#[derive(Debug, Clone)]
pub struct Ensemble {
    /// The scene as given (its `output` section does not count as a parameter).
    pub scene: Scene,
    /// The scene resolved.
    pub resolved: Resolved,
    /// Mode, count, seed, realization, distribution, tolerances (from `resolved`).
    pub spec: Disorder,
    /// The ensemble's folder.
    pub dir: PathBuf,
    /// The members this folder holds: all ([`Shard::ALL`]) or every N-th (MR-SI only; see
    /// [`crate::study::ensemble_merge`]).
    pub shard: Shard,
    /// Which configurations' traces each member writes.
    pub traces: TraceSet,
}

/// A unit of work.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Job {
    /// The free ideal crystal (`ideal/`).
    IdealFree,
    /// The ideal reference in the box (`ideal-box/`): zero tolerance, the same settling.
    IdealBox,
    /// MR-SI member `k` (realization `k`).
    Realization(usize),
    /// The SR-MI chain of impacts, of which impacts `from..count` are still missing.
    Impacts {
        /// First missing impact.
        from: usize,
    },
}

impl Job {
    /// A rough cost in impacts, for scheduling the longest jobs first.
    fn cost(&self, count: usize) -> usize {
        match self {
            Job::Impacts { .. } => count,
            _ => 1,
        }
    }
}

/// Checks the ensemble fields of a disorder spec. `field` maps a field name (`count`, `seed`,
/// `realization`, `tolerance_scale`) to the name the user wrote (`--count` or `disorder.count`).
pub fn validate_spec(spec: &DisorderSpec, field: &dyn Fn(&str) -> String) -> AppResult<()> {
    if spec.count == 0 {
        return Err(AppError::invalid(
            field("count"),
            0,
            "an integer >= 1 (members of the ensemble)",
        ));
    }
    if !(spec.tolerance_scale.is_finite() && spec.tolerance_scale >= 0.0) {
        return Err(AppError::invalid(
            field("tolerance_scale"),
            crate::model::error::num(spec.tolerance_scale),
            "a finite number >= 0 (1 = the paper's tolerances)",
        ));
    }
    Ok(())
}

/// The manifest's key for the members' box (derived, not a parameter).
pub const MEMBERS_BOUNDARIES: &str = "members_boundaries";

/// A manifest without `disorder.count` (and the derived members' box).
fn without_count(v: &Value) -> Value {
    let mut v = v.clone();
    if let Value::Object(m) = &mut v {
        m.remove(MEMBERS_BOUNDARIES);
    }
    if let Some(Value::Object(d)) = v.get_mut("disorder") {
        d.remove("count");
    }
    if let Some(Value::Object(d)) = v.get_mut("scene").and_then(|s| s.get_mut("disorder")) {
        d.remove("count");
    }
    v
}

fn io(path: &Path, e: std::io::Error) -> AppError {
    AppError::Write(format!("{}: {e}", path.display()))
}

/// A JSON file, parsed (`None` if missing or unreadable).
pub fn read_json(path: &Path) -> Option<Value> {
    serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()
}

/// The first place where two JSON values differ, as `path: old -> new`.
pub fn first_difference(old: &Value, new: &Value, path: &str) -> Option<String> {
    match (old, new) {
        (Value::Object(a), Value::Object(b)) => {
            let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter().find_map(|k| {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                first_difference(
                    a.get(k).unwrap_or(&Value::Null),
                    b.get(k).unwrap_or(&Value::Null),
                    &p,
                )
            })
        }
        _ if old == new => None,
        _ => Some(format!("{path}: {old} -> {new}")),
    }
}

impl Ensemble {
    /// Resolves `scene` (which must have a `[disorder]` section) and checks its ensemble fields
    /// (`field` names them in messages, see [`validate_spec`]). Nothing is written.
    pub fn new(scene: Scene, dir: PathBuf, field: &dyn Fn(&str) -> String) -> AppResult<Ensemble> {
        let Some(d) = &scene.disorder else {
            return Err(AppError::invalid(
                "disorder",
                "(missing)",
                "a [disorder] section for an ensemble",
            ));
        };
        validate_spec(d, field)?;
        let resolved = scene.resolve()?;
        resolved.striker_only("an ensemble (its settled members are struck by a striker)")?;
        let spec = resolved
            .disorder
            .clone()
            .expect("a scene with [disorder] resolves to a disorder");
        if resolved.sensors.iter().all(|s| s.name != REFERENCE) {
            return Err(AppError::invalid(
                "sensors",
                format!("no {REFERENCE}"),
                format!(
                    "a sensor set holding {REFERENCE}, the reference of relative arrival times"
                ),
            ));
        }
        Ok(Ensemble {
            scene,
            resolved,
            spec,
            dir,
            shard: Shard::ALL,
            traces: TraceSet::Config1,
        })
    }

    /// This ensemble writing the traces of `traces` per member.
    pub fn with_traces(mut self, traces: TraceSet) -> Ensemble {
        self.traces = traces;
        self
    }

    /// This ensemble restricted to shard `shard` (`field` names the flag in messages): members
    /// `k` with `k mod N = K − 1`. MR-SI only: SR-MI's impacts form one chain, each starting from
    /// the state the previous one left.
    pub fn with_shard(mut self, shard: Shard, field: &str) -> AppResult<Ensemble> {
        if shard.n > 1 && self.spec.mode == EnsembleMode::SrMi {
            return Err(AppError::invalid(
                field,
                format!("{}/{}", shard.k, shard.n),
                "K/N only with --mode mr-si (SR-MI impacts form one chain, each from the state \
                 the previous one left: run it whole)",
            ));
        }
        self.shard = shard;
        Ok(self)
    }

    /// The members of this folder's shard, in order.
    pub fn shard_members(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.spec.count).filter(|&k| self.shard.holds(k))
    }

    /// The resolved parameters, as written to `manifest.json`.
    pub fn manifest(&self) -> Value {
        let mut scene = serde_json::to_value(&self.scene).expect("serialisable");
        if let Value::Object(m) = &mut scene {
            // Figures, trajectories and force-field snapshots do not change the members.
            m.remove("output");
        }
        let mut m = json!({
            "format": FORMAT,
            "tool": concat!("granular-crystal ", env!("CARGO_PKG_VERSION")),
            "scene": scene,
            "disorder": self.spec,
        });
        if self.shard != Shard::ALL {
            m["shard"] = json!(self.shard);
        }
        // A member's files depend on it: a folder is resumed with the same set only.
        if self.traces != TraceSet::Config1 {
            m[TRACES_KEY] = json!(self.traces.name());
        }
        // The scene's `boundaries` are those of its free ideal crystal (`ideal/`); the members
        // and `ideal-box/` are settled and struck in this box. Derived from the scene, so not
        // compared on resume (a manifest written before this key resumes).
        let mut b = crate::report::provenance::boxed(
            &self.resolved,
            &crate::run::settle::member_box(&self.resolved),
        );
        b["kind"] = json!("box");
        m[MEMBERS_BOUNDARIES] = b;
        m
    }

    /// Member `k`'s folder.
    pub fn member_dir(&self, k: usize) -> PathBuf {
        self.dir.join("members").join(format!("{k:03}"))
    }

    /// A job's folder (`ideal/`, `ideal-box/`, `members/NNN/`).
    pub fn job_dir(&self, job: Job) -> PathBuf {
        match job {
            Job::IdealFree => self.dir.join("ideal"),
            Job::IdealBox => self.dir.join("ideal-box"),
            Job::Realization(k) | Job::Impacts { from: k } => self.member_dir(k),
        }
    }

    /// Whether the member in `dir` is finished (its summary is there and reads).
    pub fn finished(dir: &Path) -> bool {
        read_json(&dir.join("summary.json")).is_some()
    }

    /// Creates the folder, or checks that the one there holds the same parameters. With
    /// `restart`, earlier results are removed first. Returns how many members were finished.
    pub fn open(&self, restart: bool) -> AppResult<usize> {
        let fail = |reason: String| AppError::OutputDir {
            path: self.dir.display().to_string(),
            reason,
        };
        if self.dir.exists() && !self.dir.is_dir() {
            return Err(fail("exists and is not a folder".into()));
        }
        // Staging folders of killed runs (never a live one's) go before anything starts.
        crate::report::output::remove_stale_staging(&self.dir);
        let manifest_path = self.dir.join("manifest.json");
        let new = self.manifest();
        if restart {
            self.remove_results()?;
        } else if manifest_path.exists() {
            let old = read_json(&manifest_path).ok_or_else(|| {
                AppError::invalid(
                    "--out",
                    format!("{} (unreadable manifest.json)", self.dir.display()),
                    "a folder of this ensemble, a new folder, or --restart to start over",
                )
            })?;
            let traces_of = |m: &Value| TraceSet::of_manifest(m).name();
            if traces_of(&old) != traces_of(&new) {
                return Err(AppError::invalid(
                    "--traces",
                    self.traces.name(),
                    format!(
                        "{} (the members in {} hold the traces of --traces {}: the same to \
                         resume or grow it, --restart to start over, or another folder)",
                        traces_of(&old),
                        self.dir.display(),
                        traces_of(&old)
                    ),
                ));
            }
            // The count is not a parameter of the members: member k is the same in an ensemble
            // of any size, so a larger count grows the ensemble in place (a smaller one reports
            // on the first members).
            if let Some(diff) = first_difference(&without_count(&old), &without_count(&new), "") {
                return Err(AppError::invalid(
                    "--out",
                    format!(
                        "{} holds an ensemble with other parameters ({diff})",
                        self.dir.display()
                    ),
                    "the same parameters to resume, --restart to discard the old results, or another folder",
                ));
            }
        } else if self.dir.join("members").exists() {
            return Err(AppError::invalid(
                "--out",
                format!("{} holds members but no manifest.json", self.dir.display()),
                "a new folder, or --restart to start over",
            ));
        }
        std::fs::create_dir_all(self.dir.join("members")).map_err(|e| fail(e.to_string()))?;
        write_atomic(
            &manifest_path,
            serde_json::to_string_pretty(&new)
                .expect("serialisable")
                .as_bytes(),
        )
        .map_err(|e| fail(e.to_string()))?;
        Ok(self.finished_members())
    }

    /// Removes what an earlier run of an ensemble wrote here (and nothing else).
    fn remove_results(&self) -> AppResult<()> {
        for d in ["members", "ideal", "ideal-box", "figures", "partial"] {
            let p = self.dir.join(d);
            if p.exists() {
                std::fs::remove_dir_all(&p).map_err(|e| io(&p, e))?;
            }
        }
        for f in ["manifest.json", "ensemble.json", LAST_RUN] {
            let p = self.dir.join(f);
            if p.exists() {
                std::fs::remove_file(&p).map_err(|e| io(&p, e))?;
            }
        }
        Ok(())
    }

    /// Says what this run finds and does: `"N of M members found, K to run"` on stderr (when it
    /// found any: a resumed or grown run) and in `DIR/last_run.json` (always; kept apart from
    /// `ensemble.json`, which stays byte-identical to an uninterrupted run's). Call after
    /// [`Ensemble::open`].
    pub fn announce(&self) -> AppResult<()> {
        let (found, of) = (self.finished_members(), self.shard_count());
        let line = format!("{found} of {of} members found, {} to run", of - found);
        if found > 0 {
            eprintln!("{}: {line} ({})", self.resolved.name, self.dir.display());
        }
        let ideal_to_run = [Job::IdealFree, Job::IdealBox]
            .into_iter()
            .filter(|&j| !Self::finished(&self.job_dir(j)))
            .count();
        let v = json!({
            "members_found": found,
            "members_of": of,
            "members_to_run": of - found,
            "ideal_runs_to_run": ideal_to_run,
            "line": line,
            "definitions": "at the start of the last run of this folder: members (of this shard, if one) finished before it (their summary.json read), of the count asked for, and those it set out to run; the ideal runs (ideal/, ideal-box/) are not members",
        });
        write_atomic(
            &self.dir.join(LAST_RUN),
            serde_json::to_string_pretty(&v)
                .expect("serialisable")
                .as_bytes(),
        )
    }

    /// Members `0..count` finished (their `summary.json` is there).
    pub fn finished_members(&self) -> usize {
        self.shard_members()
            .filter(|&k| Self::finished(&self.member_dir(k)))
            .count()
    }

    /// Members of this folder's shard.
    pub fn shard_count(&self) -> usize {
        self.shard_members().count()
    }

    /// What an interruption keeps of this ensemble, for the one line printed on a stop.
    pub fn kept(&self) -> String {
        format!(
            "{} of {} members of {} kept; run the same command again to resume",
            self.finished_members(),
            self.shard_count(),
            self.dir.display()
        )
    }

    /// The work still to do (after [`Ensemble::open`]).
    pub fn pending(&self) -> Vec<Job> {
        let mut jobs: Vec<Job> = [Job::IdealFree, Job::IdealBox]
            .into_iter()
            .filter(|&j| !Self::finished(&self.job_dir(j)))
            .collect();
        let missing = self
            .shard_members()
            .filter(|&k| !Self::finished(&self.member_dir(k)));
        match self.spec.mode {
            EnsembleMode::MrSi => jobs.extend(missing.map(Job::Realization)),
            EnsembleMode::SrMi => {
                if let Some(from) = missing.min() {
                    jobs.push(Job::Impacts { from });
                }
            }
        }
        jobs
    }

    /// Units of progress (members, ideal runs included) still to do.
    pub fn pending_units(&self) -> u64 {
        self.pending()
            .iter()
            .map(|j| match j {
                Job::Impacts { from } => (self.spec.count - from) as u64,
                _ => 1,
            })
            .sum()
    }

    /// The free ideal crystal: the scene without box and without disorder.
    fn ideal_free_scene(&self) -> Resolved {
        let mut s = self.resolved.clone();
        s.walls = None;
        s.disorder = None;
        s
    }

    /// Runs one job, writing each member as it finishes; `done` is called once per member.
    pub fn run_job(&self, job: Job, done: &(dyn Fn() + Sync)) -> AppResult<()> {
        crate::model::interrupt::check()?;
        match job {
            Job::IdealFree => {
                let r = run_crystal(&self.ideal_free_scene(), None, None)?;
                self.write_member(job, &r, json!({"kind": "ideal, free boundaries"}))?;
            }
            Job::IdealBox => {
                let m = ideal_member(&self.resolved)?;
                let (r, _) = impact(&self.resolved, &m, None)?;
                let extra = json!({"kind": "ideal reference: zero tolerance, settled in the box", "settled": m.report});
                self.write_member(job, &r, extra)?;
            }
            Job::Realization(k) => {
                let m = settle_member(&self.resolved, k as u64)?;
                let (r, _) = impact(&self.resolved, &m, None)?;
                let extra =
                    json!({"kind": "mr-si", "realization": k, "impact": 0, "settled": m.report});
                self.write_member(job, &r, extra)?;
            }
            Job::Impacts { from } => {
                let k = self.spec.realization as u64;
                let (mut m, start) = self.resume_point(from)?;
                for j in start..self.spec.count {
                    let (r, after) = impact(&self.resolved, &m, None)?;
                    let next = if j + 1 < self.spec.count {
                        Some(resettle(&self.resolved, after)?)
                    } else {
                        None
                    };
                    // Impacts before `from` are already written: replayed (only when no stored
                    // state could be read) to reach the state impact `from` starts from.
                    if j >= from {
                        let dir = self.member_dir(j);
                        if let Some(n) = &next {
                            std::fs::create_dir_all(&dir).map_err(|e| io(&dir, e))?;
                            write_atomic(
                                &dir.join(settled_state::FILE),
                                &settled_state::encode(n),
                            )?;
                        }
                        let extra = json!({"kind": "sr-mi", "realization": k, "impact": j, "settled": m.report});
                        self.write_member(Job::Impacts { from: j }, &r, extra)?;
                        done();
                    }
                    if let Some(n) = next {
                        m = n;
                    }
                }
                return Ok(());
            }
        }
        done();
        Ok(())
    }

    /// The settled member that SR-MI impact `from` starts from, and the impact it is for:
    /// `(member, from)` read from member `from − 1`'s stored state, or, when that file is missing
    /// or damaged (a warning says which and why), from the latest earlier member whose file
    /// reads, or from the fresh realization `(settle_member, 0)`: the impacts in between are
    /// then replayed, never skipped.
    fn resume_point(&self, from: usize) -> AppResult<(crate::run::settle::Member, usize)> {
        let k = self.spec.realization as u64;
        for j in (0..from).rev() {
            let path = self.member_dir(j).join(settled_state::FILE);
            let read = std::fs::read(&path)
                .map_err(|e| e.to_string())
                .and_then(|b| settled_state::decode(&b, &self.resolved, k, j + 1));
            match read {
                Ok(m) => return Ok((m, j + 1)),
                // The last member of a smaller ensemble stores no state (nothing followed it):
                // growing the ensemble replays that one impact, as expected, without a warning.
                Err(_)
                    if j + 1 == from && !path.exists() && Self::finished(&self.member_dir(j)) => {}
                Err(why) => eprintln!(
                    "warning: {}: {why}; resuming from an earlier state (impacts replayed)",
                    path.display()
                ),
            }
        }
        Ok((settle_member(&self.resolved, k)?, 0))
    }

    fn write_member(&self, job: Job, r: &CrystalRun, extra: Value) -> AppResult<()> {
        let dir = self.job_dir(job);
        std::fs::create_dir_all(&dir).map_err(|e| io(&dir, e))?;
        let mut summary = crystal_summary(r);
        // Members and the box ideal were settled and struck in the member box, whatever the
        // scene's own boundaries: say so.
        if !matches!(job, Job::IdealFree) {
            let walls = crate::run::settle::member_box(&self.resolved);
            crate::report::provenance::annotate_crystal(&mut summary, &r.scene, Some(&walls));
        }
        if let (Value::Object(s), Value::Object(e)) = (&mut summary, extra) {
            s.extend(e);
        }
        for (cfg, names) in self.traces.configs(&self.resolved.name) {
            write_atomic(
                &dir.join(format!("traces_{cfg}.csv")),
                traces_csv(r, names).as_bytes(),
            )?;
        }
        // The summary last: its presence marks the member finished.
        write_atomic(
            &dir.join("summary.json"),
            serde_json::to_string_pretty(&summary)
                .expect("serialisable")
                .as_bytes(),
        )
    }

    /// Reads every member back and computes the statistics.
    pub fn collect(&self) -> AppResult<EnsembleStats> {
        self.collect_members(&(0..self.spec.count).collect::<Vec<_>>())
    }

    /// Reads members `ks` (finished ones) back and computes their statistics (`spec.count` as
    /// given: the caller sets it for a subset).
    pub fn collect_members(&self, ks: &[usize]) -> AppResult<EnsembleStats> {
        let read = |dir: &Path| -> AppResult<Value> {
            let p = dir.join("summary.json");
            read_json(&p)
                .ok_or_else(|| AppError::Write(format!("{}: missing or unreadable", p.display())))
        };
        let load =
            |dir: PathBuf, traces: bool, reference: Option<&Value>| -> AppResult<MemberData> {
                let v = read(&dir)?;
                let t = dir.join("traces_config1.csv");
                Ok(MemberData::from_summary(
                    &v,
                    traces.then_some(t.as_path()),
                    reference,
                ))
            };
        let ideal = load(self.job_dir(Job::IdealFree), true, None)?;
        let box_summary = read(&self.job_dir(Job::IdealBox))?;
        let ideal_box = load(self.job_dir(Job::IdealBox), true, None)?;
        // Each member's pulses checked against the box ideal's by time (same box, same settling).
        let members = ks
            .iter()
            .map(|&k| load(self.member_dir(k), k < TRACES_SHOWN, Some(&box_summary)))
            .collect::<AppResult<Vec<_>>>()?;
        Ok(EnsembleStats::new(
            self.resolved.name.clone(),
            self.spec.clone(),
            ideal,
            ideal_box,
            members,
        ))
    }

    /// Writes `ensemble.json` (and the figures, unless `figures` is false).
    pub fn write_report(&self, stats: &EnsembleStats, figures: bool) -> AppResult<()> {
        Self::write_report_to(&self.dir, stats, figures)
    }

    /// Writes `ensemble.json`, `convergence.csv` (and the figures, unless `figures` is false)
    /// of `stats` into `dir`.
    pub fn write_report_to(dir: &Path, stats: &EnsembleStats, figures: bool) -> AppResult<()> {
        let out = crate::report::output::OutDir::prepare(dir)?;
        let rows = stats.convergence();
        let mut report = stats.to_json();
        report["convergence"] = json!({
            "file": "convergence.csv",
            "target": "X1 line mean / ideal within +-5 % at 95 %",
            "members_for_target": EnsembleStats::members_for_target(rows),
            "predicted_members_for_target": stats.predicted_members_for_target(),
            "relative_half_width_at_count": rows.last().and_then(|r| r.relative_half_width()),
            "definitions": "members_for_target: the fewest members (at least 5: smaller bootstraps understate the spread) from which on every row of convergence.csv has the X1 mean's 95 % interval within +-5 % of it (null: not reached); predicted: (1.96 cv / 0.05)^2 with cv the members' coefficient of variation of their X1 line average of peak / ideal peak",
        });
        out.write(
            "ensemble.json",
            serde_json::to_string_pretty(&report)
                .expect("serialisable")
                .as_bytes(),
        )?;
        out.write(
            "convergence.csv",
            crate::report::ensemble_ci::convergence_csv(rows).as_bytes(),
        )?;
        if figures {
            crate::report::ensemble_figures::ensemble_figures(stats, &out, "figures/")?;
        }
        out.commit()?;
        Ok(())
    }
}

/// Sensor traces of one configuration (`names`, Fig. 7), thinned to at most [`TRACE_ROWS`]
/// rows.
fn traces_csv(r: &CrystalRun, names: &[&str]) -> String {
    let ks: Vec<usize> = names.iter().filter_map(|n| r.sensor(n)).collect();
    let mut s = String::from("t_s");
    for &k in &ks {
        let _ = write!(s, ",{0}_ax,{0}_ay", r.scene.sensors[k].name);
    }
    s.push('\n');
    let every = r.times.len().div_ceil(TRACE_ROWS).max(1);
    for i in (0..r.times.len()).step_by(every) {
        let _ = write!(s, "{:e}", r.times[i]);
        for &k in &ks {
            let _ = write!(s, ",{:e},{:e}", r.traces[k].0[i], r.traces[k].1[i]);
        }
        s.push('\n');
    }
    s
}

fn read_traces(path: &Path) -> Option<Traces> {
    let text = std::fs::read_to_string(path).ok()?;
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next()?.split(',').collect();
    let mut tr = Traces::default();
    for name in head[1..].iter().step_by(2) {
        tr.sensors
            .push((name.trim_end_matches("_ax").to_string(), vec![], vec![]));
    }
    for l in lines {
        let v: Vec<f64> = l
            .split(',')
            .map(|x| x.parse().ok())
            .collect::<Option<_>>()?;
        if v.len() != head.len() {
            return None;
        }
        tr.t.push(v[0]);
        for (k, s) in tr.sensors.iter_mut().enumerate() {
            s.1.push(v[1 + 2 * k]);
            s.2.push(v[2 + 2 * k]);
        }
    }
    Some(tr)
}

/// A pulse entry of `summary.json` (a sensor or a profile point): its taken pulse and, when the
/// summary has them, its distinct pulses.
fn record_of(e: &Value) -> Option<PulseRecord> {
    let f = |k: &str| e[k].as_f64();
    let pulse = Pulse {
        peak: f("peak_accel_m_s2")?,
        peak_time: f("peak_time_s")?,
        arrival_time: f("arrival_time_s")?,
    };
    let note = &e["pulse"];
    let distinct: Vec<Pulse> = note["distinct_pulses"]
        .as_array()?
        .iter()
        .map(|p| {
            Some(Pulse {
                peak: p["peak_accel_m_s2"].as_f64()?,
                peak_time: p["peak_time_s"].as_f64()?,
                arrival_time: p["arrival_time_s"].as_f64()?,
            })
        })
        .collect::<Option<_>>()?;
    Some(PulseRecord {
        taken: Some(Taken {
            pulse,
            index: note["index"].as_u64()? as usize,
            distinct: note["distinct"].as_bool()?,
            passed_over: None,
        }),
        distinct,
    })
}

/// Checks a member's own leading pulse at one position against `reference` (the box ideal's
/// entry there): the member's pulses are paired by time with the reference's; where that
/// pairing does not confirm the own pulse (another pulse, none or several in the window) `label`
/// and why go to `unconfirmed`. Disorder shifts a member's
/// pulses by more than their rise time at many positions (member 0 of a 5-member delrin–PTFE
/// MR-SI ensemble: X8Y10 itself), so a time window against the ideal cannot replace the rule
/// here; it flags.
fn check_own(e: &Value, reference: Option<&Value>, label: String, unconfirmed: &mut Vec<String>) {
    let (Some(r), Some(rec)) = (reference, record_of(e)) else {
        return;
    };
    let Some(reference) = record_of(r).and_then(|r| r.pulse()) else {
        return;
    };
    let paired = Paired::of(Some(reference), &rec);
    if paired.pulse.is_none() {
        unconfirmed.push(format!("{label} ({})", paired.matched));
    } else if paired.differs_from_own {
        unconfirmed.push(format!("{label} (differs)"));
    }
}

impl MemberData {
    /// A run's data from its `summary.json`; with `reference` (the box ideal's summary) the
    /// positions whose own pulse a pairing by time with the reference does not confirm are
    /// listed ([`MemberData::unconfirmed`]).
    fn from_summary(v: &Value, traces: Option<&Path>, reference: Option<&Value>) -> MemberData {
        let f = |x: &Value| x.as_f64();
        let u = |x: &Value| x.as_u64().unwrap_or(0) as usize;
        let mut unconfirmed = Vec::new();
        let entries = |x: &Value| -> Vec<Value> { x.as_array().cloned().unwrap_or_default() };
        let ref_sensors = reference.map(|r| entries(&r["sensors"]));
        let sensors: Vec<_> = entries(&v["sensors"])
            .iter()
            .map(|s| {
                let name = s["name"].as_str().unwrap_or("").to_string();
                let r = ref_sensors
                    .as_ref()
                    .and_then(|rs| rs.iter().find(|q| q["name"] == s["name"]));
                check_own(s, r, name.clone(), &mut unconfirmed);
                SensorValue {
                    name,
                    x: u(&s["x"]),
                    y: u(&s["y"]),
                    peak: f(&s["peak_accel_m_s2"]),
                    arrival_rel: f(&s["arrival_rel_x8y10_s"]),
                }
            })
            .collect();
        let t_ref = v["sensors"]
            .as_array()
            .and_then(|a| a.iter().find(|s| s["name"] == REFERENCE))
            .and_then(|s| s["arrival_time_s"].as_f64());
        let mut line = |key: &str| -> Vec<LinePoint> {
            let refs = reference.map(|r| entries(&r["profiles"][key]));
            entries(&v["profiles"][key])
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    let (x, y) = (u(&p["x"]), u(&p["y"]));
                    let r = refs.as_ref().and_then(|rs| rs.get(i));
                    check_own(p, r, format!("{key} X{x}Y{y}"), &mut unconfirmed);
                    LinePoint {
                        x,
                        y,
                        peak: f(&p["peak_accel_m_s2"]),
                        arrival_rel: f(&p["arrival_time_s"]).zip(t_ref).map(|(a, r)| a - r),
                    }
                })
                .collect()
        };
        let lines = [line("x1_column"), line("x2_row"), line("x3_diagonal")];
        MemberData {
            sensors,
            lines,
            settled: v.get("settled").cloned().unwrap_or(Value::Null),
            traces: traces.and_then(read_traces),
            unconfirmed,
        }
    }
}

/// Runs all pending jobs of `ensembles` in one rayon pool (longest first). `progress[i]`, if
/// given, advances by one per finished member of ensemble `i`.
pub fn run_all(ensembles: &[Ensemble], progress: &[Option<ProgressBar>]) -> AppResult<()> {
    let mut jobs: Vec<(usize, Job)> = ensembles
        .iter()
        .enumerate()
        .flat_map(|(i, e)| e.pending().into_iter().map(move |j| (i, j)))
        .collect();
    jobs.sort_by_key(|&(i, j)| std::cmp::Reverse(j.cost(ensembles[i].spec.count)));
    jobs.par_iter()
        .with_max_len(1)
        .map(|&(i, job)| {
            let bar = progress.get(i).and_then(Option::as_ref);
            ensembles[i].run_job(job, &|| {
                if let Some(b) = bar {
                    b.inc(1);
                }
            })
        })
        .collect::<AppResult<Vec<()>>>()?;
    Ok(())
}

/// Opens, runs, collects and reports one ensemble.
pub fn run_ensemble(
    e: &Ensemble,
    restart: bool,
    figures: bool,
    progress: Option<ProgressBar>,
) -> AppResult<EnsembleStats> {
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
    if let Some(p) = &progress {
        p.finish_and_clear();
    }
    let report = || -> AppResult<EnsembleStats> {
        let stats = e.collect()?;
        e.write_report(&stats, figures)?;
        Ok(stats)
    };
    report().map_err(|err| with_kept(err, || e.kept()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The manifest comparison names the first differing field with both values.
    #[test]
    fn first_difference_names_the_field() {
        let a = json!({"scene": {"name": "x", "lattice": {"nx": 20}}, "disorder": {"seed": 1}});
        let mut b = a.clone();
        assert_eq!(first_difference(&a, &b, ""), None);
        b["disorder"]["seed"] = json!(2);
        assert_eq!(
            first_difference(&a, &b, "").as_deref(),
            Some("disorder.seed: 1 -> 2")
        );
        b["scene"]["extra"] = json!(true);
        assert_eq!(
            first_difference(&a, &b, "").as_deref(),
            Some("disorder.seed: 1 -> 2")
        );
    }

    /// A summary entry with a taken pulse `(peak, peak time)` (arrival 10 µs before) among its
    /// distinct pulses.
    fn entry(name: &str, taken: usize, pulses: &[(f64, f64)]) -> Value {
        let p = |&(peak, t): &(f64, f64)| json!({"peak_accel_m_s2": peak, "peak_time_s": t, "arrival_time_s": t - 1e-5});
        let (peak, t) = pulses[taken];
        json!({
            "name": name, "x": 16, "y": 10,
            "peak_accel_m_s2": peak, "peak_time_s": t, "arrival_time_s": t - 1e-5,
            "pulse": {"index": taken, "distinct": true, "distinct_pulses": pulses.iter().map(p).collect::<Vec<_>>()},
        })
    }

    /// A member keeps its own rule's pulse; where pairing by time with the box ideal's pulse
    /// takes another one, or finds several in the window, the position is listed.
    #[test]
    fn members_whose_pulse_the_box_ideal_does_not_confirm_are_listed() {
        let summary = |sensors: Vec<Value>| json!({"sensors": sensors, "profiles": {}});
        let reference = summary(vec![
            entry(REFERENCE, 0, &[(1000.0, 5e-4)]),
            entry("X16Y10", 1, &[(380.0, 1.53e-3), (767.0, 1.83e-3)]),
        ]);
        // The member's own rule took its first pulse; the one at 1.835 ms is the ideal's.
        let member = summary(vec![
            entry(REFERENCE, 0, &[(990.0, 5.01e-4)]),
            entry("X16Y10", 0, &[(500.0, 1.54e-3), (480.0, 1.835e-3)]),
        ]);
        let m = MemberData::from_summary(&member, None, Some(&reference));
        let x = &m.sensors[1];
        assert_eq!(x.peak, Some(500.0));
        assert_eq!(m.unconfirmed, vec!["X16Y10 (differs)".to_string()]);
        let own = MemberData::from_summary(&member, None, None);
        assert_eq!(own.sensors, m.sensors);
        assert!(own.unconfirmed.is_empty());
        let same = summary(vec![
            entry(REFERENCE, 0, &[(990.0, 5.01e-4)]),
            entry("X16Y10", 1, &[(500.0, 1.54e-3), (480.0, 1.835e-3)]),
        ]);
        assert!(
            MemberData::from_summary(&same, None, Some(&reference))
                .unconfirmed
                .is_empty()
        );
        // Two candidates within the ideal's rise time (10 µs) of 1.83 ms: not paired, listed.
        let twin = summary(vec![
            entry(REFERENCE, 0, &[(990.0, 5.01e-4)]),
            entry("X16Y10", 0, &[(500.0, 1.826e-3), (480.0, 1.834e-3)]),
        ]);
        let t = MemberData::from_summary(&twin, None, Some(&reference));
        assert_eq!(t.sensors[1].peak, Some(500.0));
        assert_eq!(t.unconfirmed, vec!["X16Y10 (ambiguous)".to_string()]);
    }
}
