//! Ensemble statistics: per sensor and per line point, the mean, standard deviation and range of
//! the members' leading-pulse peaks and arrival times, beside the ideal crystal's values. Reads the
//! members' records ([`MemberData`]); how they are read from disk is the study's business.
use crate::analysis::bootstrap::{Interval, Intervals, RESAMPLES, bootstrap, moments};
use crate::model::disorder::{Disorder, EnsembleMode};
use serde::Serialize;
use serde_json::{Value, json};

/// Acceleration traces read back from `traces_config1.csv`.
#[derive(Debug, Clone, Default)]
pub struct Traces {
    /// Times, s.
    pub t: Vec<f64>,
    /// Per sensor: name, `ax`, `ay` (m/s²).
    pub sensors: Vec<(String, Vec<f64>, Vec<f64>)>,
}

/// One point of a line (X1 column, X2 row, X3 diagonal): lattice position, peak, arrival.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinePoint {
    /// Column X.
    pub x: usize,
    /// Row Y.
    pub y: usize,
    /// Leading-pulse peak, m/s².
    pub peak: Option<f64>,
    /// Arrival time relative to X8Y10's, s.
    pub arrival_rel: Option<f64>,
}

/// One sensor of one member.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorValue {
    /// `XnYm`.
    pub name: String,
    /// Column X.
    pub x: usize,
    /// Row Y.
    pub y: usize,
    /// Leading-pulse peak, m/s².
    pub peak: Option<f64>,
    /// Arrival relative to X8Y10's, s.
    pub arrival_rel: Option<f64>,
}

/// What the statistics need from one member's `summary.json`.
#[derive(Debug, Clone)]
pub struct MemberData {
    /// Sensors.
    pub sensors: Vec<SensorValue>,
    /// Lines: X1 column, X2 row, X3 diagonal.
    pub lines: [Vec<LinePoint>; 3],
    /// The settled state's report (null for the free ideal crystal).
    pub settled: Value,
    /// Configuration-1 traces (if the file is there).
    pub traces: Option<Traces>,
    /// The sensors and profile points whose own pulse a pairing by time with the box ideal's
    /// does not confirm (`"X16Y10 (differs)"`, `"x1_column X8Y3 (none)"`, `(ambiguous)`); the
    /// statistics keep the own pulse (flagged, see `pulse_matching` in `ensemble.json`).
    pub unconfirmed: Vec<String>,
}

/// Mean, sample standard deviation, min and max of a set of values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stats {
    /// Values counted.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (n − 1); `None` for a single value.
    pub std: Option<f64>,
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
}

impl Stats {
    /// The statistics of the values present (`None` when there is none).
    pub fn of(values: impl IntoIterator<Item = Option<f64>>) -> Option<Stats> {
        let v: Vec<f64> = values.into_iter().flatten().collect();
        if v.is_empty() {
            return None;
        }
        let n = v.len();
        let mean = v.iter().sum::<f64>() / n as f64;
        let std = (n > 1)
            .then(|| (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt());
        Some(Stats {
            n,
            mean,
            std,
            min: v.iter().copied().fold(f64::INFINITY, f64::min),
            max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        })
    }
}

/// Statistics of one position over the members, beside the ideal values.
#[derive(Debug, Clone)]
pub struct PointStats {
    /// Name `XnYm`.
    pub name: String,
    /// Column X.
    pub x: usize,
    /// Row Y.
    pub y: usize,
    /// Leading-pulse peak over the members.
    pub peak: Option<Stats>,
    /// Arrival relative to X8Y10 over the members.
    pub arrival_rel: Option<Stats>,
    /// The free ideal crystal's peak and relative arrival.
    pub ideal: (Option<f64>, Option<f64>),
    /// The ideal reference's in the box.
    pub ideal_box: (Option<f64>, Option<f64>),
}

impl PointStats {
    /// The JSON form of `ensemble.json`'s point entries.
    pub fn to_json(&self) -> Value {
        let s = |st: &Option<Stats>, f: fn(&Stats) -> Option<f64>| st.as_ref().and_then(f);
        json!({
            "name": self.name, "x": self.x, "y": self.y,
            "peak_accel_mean_m_s2": s(&self.peak, |s| Some(s.mean)),
            "peak_accel_std_m_s2": s(&self.peak, |s| s.std),
            "peak_accel_min_m_s2": s(&self.peak, |s| Some(s.min)),
            "peak_accel_max_m_s2": s(&self.peak, |s| Some(s.max)),
            "peak_accel_n": self.peak.map_or(0, |s| s.n),
            "arrival_rel_mean_s": s(&self.arrival_rel, |s| Some(s.mean)),
            "arrival_rel_std_s": s(&self.arrival_rel, |s| s.std),
            "arrival_rel_min_s": s(&self.arrival_rel, |s| Some(s.min)),
            "arrival_rel_max_s": s(&self.arrival_rel, |s| Some(s.max)),
            "ideal_peak_accel_m_s2": self.ideal.0,
            "ideal_arrival_rel_s": self.ideal.1,
            "ideal_box_peak_accel_m_s2": self.ideal_box.0,
            "ideal_box_arrival_rel_s": self.ideal_box.1,
            "mean_over_ideal": s(&self.peak, |s| Some(s.mean)).zip(self.ideal.0).map(|(m, i)| m / i),
        })
    }
}

/// The X1 line (X8 column) of an ensemble's mean profile against the ideal ones: the figures
/// the paper's findings are about. `None` where there is no pulse to compare.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct X1Summary {
    /// Average over the line of mean peak / the free ideal crystal's peak.
    pub mean_over_ideal: Option<f64>,
    /// Average over the line of mean peak / the box ideal's peak.
    pub mean_over_ideal_box: Option<f64>,
    /// Root mean square over the line of (mean − box ideal) / box ideal.
    pub rms_deviation_from_ideal_box: Option<f64>,
    /// Average over the line of std / mean (the members' spread).
    pub mean_relative_std: Option<f64>,
    /// Coefficient of variation of the mean profile along the line (0: perfectly uniform).
    pub uniformity_cv: Option<f64>,
    /// The same for the free ideal crystal.
    pub ideal_uniformity_cv: Option<f64>,
    /// Mean profile, mirror rows averaged: p(Y4) / p(Y10) (> 1: squared front).
    pub r_edge: Option<f64>,
    /// The same for the free ideal crystal.
    pub ideal_r_edge: Option<f64>,
}

/// Coefficient of variation (population) of a profile's values.
fn profile_cv(p: &[Option<f64>]) -> Option<f64> {
    let v: Vec<f64> = p.iter().flatten().copied().collect();
    if v.len() < 2 {
        return None;
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64;
    Some(var.sqrt() / m)
}

/// p(Y4) / p(Y10) of a column profile (index Y − 1) with mirror rows `Y ↔ ny + 1 − Y` averaged.
fn profile_r_edge(p: &[Option<f64>]) -> Option<f64> {
    let ny = p.len();
    if ny < 10 {
        return None;
    }
    let at = |y: usize| -> Option<f64> { Some(0.5 * (p[y - 1]? + p[ny - y]?)) };
    Some(at(4)? / at(10)?)
}

/// An ensemble's results: per sensor and per line point, plus the members themselves.
#[derive(Debug, Clone)]
pub struct EnsembleStats {
    /// System (scene name).
    pub system: String,
    /// The parameters.
    pub spec: Disorder,
    /// Per sensor.
    pub sensors: Vec<PointStats>,
    /// X1 column, X2 row, X3 diagonal.
    pub lines: [Vec<PointStats>; 3],
    /// The free ideal crystal.
    pub ideal: MemberData,
    /// The ideal reference in the box.
    pub ideal_box: MemberData,
    /// The members, in order.
    pub members: Vec<MemberData>,
    /// Bootstrap intervals of every mean and std (columns in [`EnsembleStats::columns`]' order)
    /// and of the X1 figures ([`X1_FIGURES`]).
    pub ci: Intervals,
    /// The convergence rows, computed on first use ([`EnsembleStats::convergence`]).
    pub convergence_rows: std::sync::OnceLock<Vec<ConvergenceRow>>,
    /// Set for the statistics of an unfinished ensemble (`ensemble report`): which members
    /// they are of how many; `None` for a finished ensemble's own.
    pub partial: Option<Partial>,
}

/// The members an unfinished ensemble's statistics are of.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Partial {
    /// The finished members' indices, in order (`members[i]` of the statistics is member
    /// `indices[i]` of the ensemble).
    pub indices: Vec<usize>,
    /// The members the ensemble (or its shard) is to have.
    pub of: usize,
}

impl Partial {
    /// `"partial: N of M members"`, as every title and caption of a partial report says.
    pub fn label(&self) -> String {
        format!("partial: {} of {} members", self.indices.len(), self.of)
    }
}

/// The settled-state figures whose statistics `ensemble.json` carries.
pub const SETTLED_KEYS: [&str; 6] = [
    "open_contacts",
    "largest_gap_m",
    "precompressed_contacts",
    "largest_overlap_m",
    "settling_steps",
    "settling_time_s",
];

/// The X1 figures with intervals, in the order of [`X1Summary::figures`].
pub const X1_FIGURES: [&str; 6] = [
    "mean_over_ideal",
    "mean_over_ideal_box",
    "rms_deviation_from_ideal_box",
    "mean_relative_std",
    "uniformity_cv",
    "r_edge",
];

impl X1Summary {
    /// The figures named in [`X1_FIGURES`].
    pub fn figures(&self) -> Vec<Option<f64>> {
        vec![
            self.mean_over_ideal,
            self.mean_over_ideal_box,
            self.rms_deviation_from_ideal_box,
            self.mean_relative_std,
            self.uniformity_cv,
            self.r_edge,
        ]
    }
}

/// The X1 figures from the line's per-point mean and std of the peak and the ideal peaks.
pub fn x1_from(
    mean: &[Option<f64>],
    std: &[Option<f64>],
    ideal: &[Option<f64>],
    ideal_box: &[Option<f64>],
) -> X1Summary {
    let avg = |v: Vec<f64>| -> Option<f64> {
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    let ratio = |refs: &[Option<f64>]| {
        avg(mean
            .iter()
            .zip(refs)
            .filter_map(|(m, r)| Some(m.as_ref()? / r.as_ref()?))
            .collect())
    };
    let deviation = avg(mean
        .iter()
        .zip(ideal_box)
        .filter_map(|(m, r)| Some(((m.as_ref()? - r.as_ref()?) / r.as_ref()?).powi(2)))
        .collect())
    .map(f64::sqrt);
    let relative_std = avg(mean
        .iter()
        .zip(std)
        .filter_map(|(m, s)| Some((*s)? / (*m)?))
        .collect());
    X1Summary {
        mean_over_ideal: ratio(ideal),
        mean_over_ideal_box: ratio(ideal_box),
        rms_deviation_from_ideal_box: deviation,
        mean_relative_std: relative_std,
        uniformity_cv: profile_cv(mean),
        ideal_uniformity_cv: profile_cv(ideal),
        r_edge: profile_r_edge(mean),
        ideal_r_edge: profile_r_edge(ideal),
    }
}

/// One row of `convergence.csv`: the X1 figures of the first `members` members, with intervals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConvergenceRow {
    /// Members counted (the first ones, in member order).
    pub members: usize,
    /// X1 line mean / free ideal.
    pub mean_over_ideal: (Option<f64>, Option<Interval>),
    /// X1 line mean relative std.
    pub mean_relative_std: (Option<f64>, Option<Interval>),
    /// Uniformity CV of the X1 mean profile.
    pub uniformity_cv: (Option<f64>, Option<Interval>),
}

impl ConvergenceRow {
    /// Half the interval of the mean over the ideal, relative to it.
    pub fn relative_half_width(&self) -> Option<f64> {
        let (Some(m), Some([lo, hi])) = self.mean_over_ideal else {
            return None;
        };
        Some(0.5 * (hi - lo) / m.abs())
    }
}

/// Replicates per interval of the convergence rows below the full count (whose row has
/// [`RESAMPLES`], as `ensemble.json`): enough for a table read by eye, and a fraction of the cost.
pub const CONVERGENCE_RESAMPLES: usize = 400;

/// Largest number of convergence rows written member by member; above it the rows thin out
/// (every size up to 100, then about 50 sizes spaced evenly in log, and the full count), which
/// keeps the table's bootstrap near-linear in the count.
pub const CONVERGENCE_EVERY_UP_TO: usize = 200;

/// The member counts of the convergence rows of an ensemble of `n`.
pub fn convergence_sizes(n: usize) -> Vec<usize> {
    if n <= CONVERGENCE_EVERY_UP_TO {
        return (1..=n).collect();
    }
    let mut v: Vec<usize> = (1..=100).collect();
    let steps = 50.0;
    let r = (n as f64 / 100.0).ln() / steps;
    for i in 1..=steps as usize {
        let m = (100.0 * (r * i as f64).exp()).round() as usize;
        if m > *v.last().expect("not empty") && m <= n {
            v.push(m);
        }
    }
    if *v.last().expect("not empty") != n {
        v.push(n);
    }
    v
}

/// The fewest members whose bootstrap interval the convergence statement trusts: a resample of
/// fewer has only a handful of distinct outcomes (one member: a point), which understates the
/// spread.
pub const MIN_MEMBERS_FOR_TARGET: usize = 5;

/// The relative precision the convergence statement is about: the X1 mean within 5 %.
pub const TARGET_HALF_WIDTH: f64 = 0.05;

impl EnsembleStats {
    /// The statistics of `members` about the ideal crystals of system `system`.
    pub fn new(
        system: String,
        spec: Disorder,
        ideal: MemberData,
        ideal_box: MemberData,
        members: Vec<MemberData>,
    ) -> EnsembleStats {
        let sensors = ideal
            .sensors
            .iter()
            .map(|q| {
                let find = |m: &MemberData| m.sensors.iter().find(|s| s.name == q.name).cloned();
                let b = find(&ideal_box);
                PointStats {
                    name: q.name.clone(),
                    x: q.x,
                    y: q.y,
                    peak: Stats::of(members.iter().map(|m| find(m).and_then(|s| s.peak))),
                    arrival_rel: Stats::of(
                        members.iter().map(|m| find(m).and_then(|s| s.arrival_rel)),
                    ),
                    ideal: (q.peak, q.arrival_rel),
                    ideal_box: b.map_or((None, None), |s| (s.peak, s.arrival_rel)),
                }
            })
            .collect();
        let line = |i: usize| -> Vec<PointStats> {
            ideal.lines[i]
                .iter()
                .enumerate()
                .map(|(j, q)| {
                    let at = |m: &MemberData| m.lines[i].get(j).copied();
                    let b = at(&ideal_box);
                    PointStats {
                        name: format!("X{}Y{}", q.x, q.y),
                        x: q.x,
                        y: q.y,
                        peak: Stats::of(members.iter().map(|m| at(m).and_then(|p| p.peak))),
                        arrival_rel: Stats::of(
                            members.iter().map(|m| at(m).and_then(|p| p.arrival_rel)),
                        ),
                        ideal: (q.peak, q.arrival_rel),
                        ideal_box: b.map_or((None, None), |p| (p.peak, p.arrival_rel)),
                    }
                })
                .collect()
        };
        let lines = [line(0), line(1), line(2)];
        let mut e = EnsembleStats {
            system,
            spec,
            sensors,
            lines,
            ideal,
            ideal_box,
            members,
            ci: Intervals::default(),
            convergence_rows: std::sync::OnceLock::new(),
            partial: None,
        };
        let cols = e.columns();
        let (ideal, ideal_box) = e.x1_refs();
        let n0 = 2 * (e.sensors.len());
        e.ci = bootstrap(
            &cols,
            e.members.len(),
            e.spec.seed,
            0,
            RESAMPLES,
            &|m, s| {
                let k = e.lines[0].len();
                let pm: Vec<Option<f64>> = (0..k).map(|j| m[n0 + 2 * j]).collect();
                let ps: Vec<Option<f64>> = (0..k).map(|j| s[n0 + 2 * j]).collect();
                x1_from(&pm, &ps, &ideal, &ideal_box).figures()
            },
        );
        e
    }

    /// The statistics' inputs, one column per quantity and a value per member: per sensor its
    /// peak and relative arrival, then per point of X1, X2, X3 the same, then the settled
    /// figures ([`SETTLED_KEYS`]).
    pub fn columns(&self) -> Vec<Vec<Option<f64>>> {
        let mut cols = Vec::new();
        for q in &self.sensors {
            let find = |m: &MemberData| m.sensors.iter().find(|s| s.name == q.name).cloned();
            cols.push(
                self.members
                    .iter()
                    .map(|m| find(m).and_then(|s| s.peak))
                    .collect(),
            );
            cols.push(
                self.members
                    .iter()
                    .map(|m| find(m).and_then(|s| s.arrival_rel))
                    .collect(),
            );
        }
        for (i, line) in self.lines.iter().enumerate() {
            for j in 0..line.len() {
                let at = |m: &MemberData| m.lines[i].get(j).copied();
                cols.push(
                    self.members
                        .iter()
                        .map(|m| at(m).and_then(|p| p.peak))
                        .collect(),
                );
                cols.push(
                    self.members
                        .iter()
                        .map(|m| at(m).and_then(|p| p.arrival_rel))
                        .collect(),
                );
            }
        }
        for k in SETTLED_KEYS {
            cols.push(self.members.iter().map(|m| m.settled[k].as_f64()).collect());
        }
        cols
    }

    /// The ideal and box-ideal peaks along X1.
    fn x1_refs(&self) -> (Vec<Option<f64>>, Vec<Option<f64>>) {
        (
            self.lines[0].iter().map(|p| p.ideal.0).collect(),
            self.lines[0].iter().map(|p| p.ideal_box.0).collect(),
        )
    }

    /// Column of line `i`'s point `j` peak (its arrival is the next one).
    fn line_column(&self, i: usize, j: usize) -> usize {
        2 * self.sensors.len() + 2 * self.lines[..i].iter().map(Vec::len).sum::<usize>() + 2 * j
    }

    /// The intervals of the X1 figures, by name ([`X1_FIGURES`]).
    pub fn x1_ci(&self, figure: &str) -> Option<Interval> {
        let k = X1_FIGURES.iter().position(|f| *f == figure)?;
        self.ci.derived.get(k).copied().flatten()
    }

    /// The interval of the mean peak at line `i`'s point `j`.
    pub fn line_peak_mean_ci(&self, i: usize, j: usize) -> Option<Interval> {
        self.ci.mean.get(self.line_column(i, j)).copied().flatten()
    }

    /// `convergence.csv`'s rows: the X1 figures of the first `n` members for the sizes of
    /// [`convergence_sizes`], each with its bootstrap interval ([`CONVERGENCE_RESAMPLES`] replicates from stream
    /// `n · 2³²`; the full count's row as `ensemble.json`: [`RESAMPLES`] from stream 0).
    pub fn convergence(&self) -> &[ConvergenceRow] {
        self.convergence_rows
            .get_or_init(|| self.compute_convergence())
    }

    fn compute_convergence(&self) -> Vec<ConvergenceRow> {
        let c0 = self.line_column(0, 0);
        let k = self.lines[0].len();
        let all = self.columns();
        let cols: Vec<Vec<Option<f64>>> = (0..k).map(|j| all[c0 + 2 * j].clone()).collect();
        let (ideal, ideal_box) = self.x1_refs();
        let figs = |m: &[Option<f64>], s: &[Option<f64>]| {
            let x = x1_from(m, s, &ideal, &ideal_box);
            vec![x.mean_over_ideal, x.mean_relative_std, x.uniformity_cv]
        };
        convergence_sizes(self.members.len())
            .into_iter()
            .map(|n| {
                let idx: Vec<usize> = (0..n).collect();
                let (m, s): (Vec<_>, Vec<_>) = cols.iter().map(|c| moments(c, &idx)).unzip();
                let est = figs(&m, &s);
                // The full count uses ensemble.json's streams: its last row's intervals are
                // then x1_summary's, to the bit.
                let (stream0, reps) = if n == self.members.len() {
                    (0, RESAMPLES)
                } else {
                    ((n as u64) << 32, CONVERGENCE_RESAMPLES)
                };
                let ci = bootstrap(&cols, n, self.spec.seed, stream0, reps, &figs);
                let at = |f: usize| (est[f], ci.derived.get(f).copied().flatten());
                ConvergenceRow {
                    members: n,
                    mean_over_ideal: at(0),
                    mean_relative_std: at(1),
                    uniformity_cv: at(2),
                }
            })
            .collect()
    }

    /// From the convergence rows: the fewest members (at least [`MIN_MEMBERS_FOR_TARGET`])
    /// from which on (every later row) the X1 mean's interval is within ±5 % of it; `None` if
    /// not reached within the ensemble.
    pub fn members_for_target(rows: &[ConvergenceRow]) -> Option<usize> {
        let mut first = None;
        for r in rows.iter().filter(|r| r.members >= MIN_MEMBERS_FOR_TARGET) {
            match r.relative_half_width() {
                Some(h) if h <= TARGET_HALF_WIDTH => {
                    first.get_or_insert(r.members);
                }
                _ => first = None,
            }
        }
        first
    }

    /// The members a ±5 % interval of the X1 mean needs by the normal approximation from this
    /// ensemble's spread: `(1.96 · cv / 0.05)²`, with `cv` the coefficient of variation over the
    /// members of each member's X1 line average of peak / ideal peak.
    pub fn predicted_members_for_target(&self) -> Option<usize> {
        let (ideal, _) = self.x1_refs();
        let r: Vec<Option<f64>> = self
            .members
            .iter()
            .map(|m| {
                let v: Vec<f64> = m.lines[0]
                    .iter()
                    .zip(&ideal)
                    .filter_map(|(p, i)| Some(p.peak? / (*i)?))
                    .collect();
                (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
            })
            .collect();
        let (m, s) = moments(&r, &(0..r.len()).collect::<Vec<_>>());
        let cv = s? / m?;
        Some(((1.96 * cv / TARGET_HALF_WIDTH).powi(2)).ceil().max(1.0) as usize)
    }

    /// A point's JSON entry with the intervals of its columns `c` (peak) and `c + 1` (arrival).
    fn point_json(&self, p: &PointStats, c: usize) -> Value {
        let mut v = p.to_json();
        let ci = |x: &[Option<Interval>], c: usize| json!(x.get(c).copied().flatten());
        if let Value::Object(o) = &mut v {
            o.insert("peak_accel_mean_ci95_m_s2".into(), ci(&self.ci.mean, c));
            o.insert("peak_accel_std_ci95_m_s2".into(), ci(&self.ci.std, c));
            o.insert("arrival_rel_mean_ci95_s".into(), ci(&self.ci.mean, c + 1));
            o.insert("arrival_rel_std_ci95_s".into(), ci(&self.ci.std, c + 1));
            let over = self.ci.mean.get(c).copied().flatten().zip(p.ideal.0);
            o.insert(
                "mean_over_ideal_ci95".into(),
                json!(over.map(|([lo, hi], i)| [lo / i, hi / i])),
            );
        }
        v
    }

    /// The statistics of sensor `name`.
    pub fn sensor(&self, name: &str) -> Option<&PointStats> {
        self.sensors.iter().find(|s| s.name == name)
    }

    /// Figures of the X1 line (the X8 column) that the paper's findings are about.
    pub fn x1_summary(&self) -> X1Summary {
        let pts = &self.lines[0];
        let mean: Vec<Option<f64>> = pts.iter().map(|p| p.peak.map(|s| s.mean)).collect();
        let std: Vec<Option<f64>> = pts.iter().map(|p| p.peak.and_then(|s| s.std)).collect();
        let (ideal, ideal_box) = self.x1_refs();
        x1_from(&mean, &std, &ideal, &ideal_box)
    }

    /// The ensemble's index of the statistics' member `k` (they differ in a partial report).
    pub fn member_index(&self, k: usize) -> usize {
        self.partial.as_ref().map_or(k, |p| p.indices[k])
    }

    /// `ensemble.json` (with a `partial` key for a partial report; see [`Partial`]).
    pub fn to_json(&self) -> Value {
        let mut v = self.to_json_whole();
        if let Some(p) = &self.partial {
            v["partial"] = json!({
                "label": p.label(),
                "members_finished": p.indices.len(),
                "members_of": p.of,
                "members": p.indices,
                "definitions": "statistics of the members finished when the report was made (their summary.json read), not of the ensemble asked for: `count` is the members used; the convergence rows take the first N of these in member order; an unfinished ensemble's own ensemble.json is written only when it finishes",
            });
        }
        v
    }

    fn to_json_whole(&self) -> Value {
        let line = |i: usize| -> Vec<Value> {
            self.lines[i]
                .iter()
                .enumerate()
                .map(|(j, p)| self.point_json(p, self.line_column(i, j)))
                .collect()
        };
        let settled_col0 = self.line_column(2, self.lines[2].len());
        let settled = |key: &str| -> Value {
            let st = Stats::of(self.members.iter().map(|m| m.settled[key].as_f64()));
            let mut v = serde_json::to_value(st).expect("serialisable");
            let c = settled_col0 + SETTLED_KEYS.iter().position(|k| *k == key).expect("a key");
            if let Value::Object(o) = &mut v {
                o.insert(
                    "mean_ci95".into(),
                    json!(self.ci.mean.get(c).copied().flatten()),
                );
                o.insert(
                    "std_ci95".into(),
                    json!(self.ci.std.get(c).copied().flatten()),
                );
            }
            v
        };
        let mut x1 = serde_json::to_value(self.x1_summary()).expect("serialisable");
        if let Value::Object(o) = &mut x1 {
            for f in X1_FIGURES {
                o.insert(format!("{f}_ci95"), json!(self.x1_ci(f)));
            }
        }
        json!({
            "system": self.system,
            "mode": self.spec.mode.name(),
            "count": self.spec.count,
            "seed": self.spec.seed,
            "distribution": self.spec.distribution,
            "tolerance_scale": self.spec.tolerance_scale,
            "realization": (self.spec.mode == EnsembleMode::SrMi).then_some(self.spec.realization),
            "reference_sensor": REFERENCE,
            "pulse_matching": {
                "rule": crate::analysis::pulse::MATCH_RULE,
                "reference": "each member's pulses at each position are paired by time with the box ideal's (ideal-box/) leading pulse there; the statistics keep each member's own leading pulse (disorder moves pulses by more than a rise time), and list the positions where the pairing does not confirm it",
                "unconfirmed": self.members.iter().enumerate().filter(|(_, m)| !m.unconfirmed.is_empty()).map(|(k, m)| json!({"member": self.member_index(k), "positions": m.unconfirmed})).collect::<Vec<_>>(),
            },
            "sensors": self.sensors.iter().enumerate().map(|(i, p)| self.point_json(p, 2 * i)).collect::<Vec<_>>(),
            "profiles": {"x1_column": line(0), "x2_row": line(1), "x3_diagonal": line(2)},
            "x1_summary": x1,
            "settled": {
                "open_contacts": settled("open_contacts"),
                "largest_gap_m": settled("largest_gap_m"),
                "precompressed_contacts": settled("precompressed_contacts"),
                "largest_overlap_m": settled("largest_overlap_m"),
                "settling_steps": settled("settling_steps"),
                "settling_time_s": settled("settling_time_s"),
                // Without its wall time: ensemble.json is a result, the same bits on every run
                // (resumed, sharded and merged, or not); the time stays in ideal-box/summary.json.
                "ideal_box": without_wall_time(&self.ideal_box.settled),
            },
            "definitions": {
                "ci95": format!("bootstrap 95 % interval [low, high]: the members resampled with replacement {RESAMPLES} times (jointly for all statistics; ChaCha8, seed = the ensemble's seed mixed with a constant, stream = replicate), the 2.5 % and 97.5 % percentiles of the recomputed statistic; null where the statistic is (one member has no std)"),
                "statistics": "over the members: mean, sample standard deviation (n - 1; null for one member), min, max; members without a pulse at a position are left out (peak_accel_n counts the others)",
                "arrival_rel": "arrival time minus the same run's arrival time at X8Y10 (location 1A), s",
                "ideal": "the free ideal crystal (no box, no disorder)",
                "ideal_box": "the ideal reference: zero tolerance, the same box and settling",
                "members": "members/NNN/summary.json: MR-SI member k is realization k; SR-MI member j is impact j of the one realization",
            },
        })
    }
}

fn without_wall_time(v: &Value) -> Value {
    let mut v = v.clone();
    if let Value::Object(m) = &mut v {
        m.remove("settling_wall_time_s");
    }
    v
}

/// The reference sensor of relative arrival times (the paper's location 1A).
pub const REFERENCE: &str = "X8Y10";

#[cfg(test)]
mod tests {
    use super::*;

    /// Mean, sample std (n − 1), min and max against values computed by hand; missing values are
    /// left out; one value has no std; none gives no statistics.
    #[test]
    fn stats_by_hand() {
        let s = Stats::of([Some(2.0), None, Some(4.0), Some(9.0)]).unwrap();
        assert_eq!(s.n, 3);
        assert_eq!(s.mean, 5.0);
        // Deviations -3, -1, 4: sum of squares 26, / (3 - 1) = 13.
        assert!((s.std.unwrap() - 13f64.sqrt()).abs() < 1e-15);
        assert_eq!((s.min, s.max), (2.0, 9.0));
        let one = Stats::of([Some(1.5)]).unwrap();
        assert_eq!((one.n, one.mean, one.std), (1, 1.5, None));
        assert!(Stats::of([None, None]).is_none());
    }
}
