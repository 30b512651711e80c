//! `granular-crystal compare`: a run against a run, or runs against measured traces, and a
//! measured ensemble against simulated ensembles' ranges (docs/experiments.md). Everything is
//! read and checked before the output folder is touched, so bad input writes nothing.
use crate::analysis::compare::{
    Acquired, EnsembleRange, IntervalCheck, Quantity, TimeZero, acquire, compare_sets,
    interval_checks,
};
use crate::analysis::signal::Acquisition;
use crate::model::error::{AppError, AppResult};
use crate::report::compare::{Row, compare_csv, compare_json, interval_figures, overlay_figures};
use crate::report::compare_csv::{Record, parse_experiment, parse_run_csv};
use crate::report::output::OutDir;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// What `compare` is asked.
#[derive(Debug, Clone)]
pub struct CompareSpec {
    /// Run folders (`sensors.csv` or `traces_config1.csv`) or ensemble folders (`ensemble.json`).
    pub runs: Vec<PathBuf>,
    /// Measured-trace files.
    pub experiments: Vec<PathBuf>,
    /// The quantity compared.
    pub quantity: Quantity,
    /// The acquisition chain applied to every trace.
    pub chain: Acquisition,
    /// The time zero.
    pub zero: TimeZero,
    /// A fixed window (s from the time zero) instead of A's leading pulse.
    pub window: Option<[f64; 2]>,
    /// Output folder.
    pub out: PathBuf,
    /// Draw the figures.
    pub figures: bool,
}

/// What `compare` found.
#[derive(Debug, Clone)]
pub struct CompareOutcome {
    /// Per pair of sets and sensor.
    pub rows: Vec<Row>,
    /// The measured ensemble against the simulated ranges.
    pub intervals: Vec<IntervalCheck>,
    /// The measured arrivals relative to X8Y10's (the ensembles' reference) against the
    /// ensembles' ranges of relative arrival.
    pub arrival_intervals: Vec<IntervalCheck>,
    /// What looks implausible, one line each.
    pub warnings: Vec<String>,
    /// Files written.
    pub files: Vec<PathBuf>,
}

/// Per sensor, its ranges (one per ensemble).
type Ranges = Vec<(String, Vec<EnsembleRange>)>;

enum Source {
    Run(Record),
    /// Label, peak ranges, ranges of arrival relative to X8Y10.
    Ensemble(String, Ranges, Ranges),
}

/// `ensemble.json`'s keys of the members' peaks and of their arrivals relative to X8Y10.
const PEAK_KEYS: [&str; 4] = [
    "peak_accel_mean_m_s2",
    "peak_accel_std_m_s2",
    "peak_accel_min_m_s2",
    "peak_accel_max_m_s2",
];
const ARRIVAL_KEYS: [&str; 4] = [
    "arrival_rel_mean_s",
    "arrival_rel_std_s",
    "arrival_rel_min_s",
    "arrival_rel_max_s",
];
/// The reference of the ensembles' relative arrivals (the paper's location 1A).
const ARRIVAL_REFERENCE: &str = "X8Y10";

fn short(p: &Path) -> String {
    p.file_name().map_or_else(
        || p.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

fn read(p: &Path, field: &str) -> AppResult<String> {
    std::fs::read_to_string(p).map_err(|e| {
        AppError::invalid(
            field,
            format!("'{}'", p.display()),
            format!("a readable file ({e})"),
        )
    })
}

fn load_source(p: &Path) -> AppResult<Source> {
    let ens = p.join("ensemble.json");
    if ens.is_file() {
        let v: Value = serde_json::from_str(&read(&ens, "RUN")?).map_err(|e| {
            AppError::invalid(
                "RUN",
                format!("'{}'", ens.display()),
                format!("an ensemble.json ({e})"),
            )
        })?;
        return Ok(Source::Ensemble(
            short(p),
            ranges_of(&short(p), &v, PEAK_KEYS),
            ranges_of(&short(p), &v, ARRIVAL_KEYS),
        ));
    }
    for f in ["sensors.csv", "traces_config1.csv"] {
        let c = p.join(f);
        if c.is_file() {
            return Ok(Source::Run(parse_run_csv(&short(p), &read(&c, "RUN")?)?));
        }
    }
    Err(AppError::invalid(
        "RUN",
        format!("'{}'", p.display()),
        "a run folder (with sensors.csv or traces_config1.csv) or an ensemble folder (with ensemble.json)",
    ))
}

fn ranges_of(label: &str, v: &Value, [mean, std, min, max]: [&str; 4]) -> Ranges {
    let f = |s: &Value, k: &str| s.get(k).and_then(Value::as_f64);
    v.get("sensors")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .filter_map(|s| {
            let name = s.get("name")?.as_str()?.to_string();
            let r = EnsembleRange {
                label: label.to_string(),
                mean: f(s, mean)?,
                std: f(s, std),
                min: f(s, min)?,
                max: f(s, max)?,
            };
            Some((name, vec![r]))
        })
        .collect()
}

/// Reads, checks, compares and writes. Bad input (an unreadable folder or file, a missing
/// column, units, lengths, times, a sensor the run lacks, the chain's numbers) is refused before
/// anything is written.
pub fn run_compare(spec: &CompareSpec) -> AppResult<CompareOutcome> {
    spec.chain.validate()?;
    let q = spec.quantity;
    let sources: Vec<Source> = spec
        .runs
        .iter()
        .map(|p| load_source(p))
        .collect::<AppResult<_>>()?;
    let mut measured: Vec<Record> = Vec::new();
    for p in &spec.experiments {
        measured.extend(parse_experiment(&short(p), &read(p, "--experiment")?)?);
    }
    let runs: Vec<&Record> = sources
        .iter()
        .filter_map(|s| {
            if let Source::Run(r) = s {
                Some(r)
            } else {
                None
            }
        })
        .collect();
    let ensembles: Vec<(String, Ranges, Ranges)> = sources
        .iter()
        .filter_map(|s| {
            if let Source::Ensemble(l, r, a) = s {
                Some((l.clone(), r.clone(), a.clone()))
            } else {
                None
            }
        })
        .collect();
    if measured.is_empty() && (runs.len() != 2 || !ensembles.is_empty()) {
        return Err(AppError::invalid(
            "RUN",
            format!(
                "{} run folder(s), {} ensemble folder(s)",
                runs.len(),
                ensembles.len()
            ),
            "two run folders (compare RUN_A RUN_B), or runs and ensembles with --experiment FILE",
        ));
    }
    if !ensembles.is_empty() && q != Quantity::Abs {
        return Err(AppError::invalid(
            "--quantity",
            q.name(),
            "abs with an ensemble folder (its ensemble.json's statistics are of |a|)",
        ));
    }
    let mut warnings = Vec::new();
    // A against B: the first run against the second, or every run against every impact.
    let acq = |r: &Record| -> AppResult<Acquired> { acquire(&r.set(q)?, &spec.chain, &spec.zero) };
    let mut pairs: Vec<(Acquired, Vec<Acquired>)> = Vec::new();
    if measured.is_empty() {
        pairs.push((acq(runs[0])?, vec![acq(runs[1])?]));
    } else {
        let bs: Vec<Acquired> = measured.iter().map(acq).collect::<AppResult<_>>()?;
        for r in &runs {
            for m in &measured {
                if let Some(s) = m.sensors().into_iter().find(|s| !r.sensors().contains(s)) {
                    return Err(AppError::invalid(
                        format!("{} columns", m.label),
                        format!("sensor '{s}'"),
                        format!("sensors of {} ({})", r.label, r.sensors().join(", ")),
                    ));
                }
            }
            pairs.push((acq(r)?, bs.clone()));
        }
    }
    let mut rows = Vec::new();
    for (a, bs) in &pairs {
        for b in bs {
            for c in compare_sets(a, b, spec.window) {
                rows.push((a.label.clone(), b.label.clone(), c));
            }
        }
    }
    for (a, b, c) in &rows {
        if c.peak_a.is_some() != c.peak_b.is_some() {
            warnings.push(format!(
                "{a} vs {b}: {} has a pulse in only one of them; its differences are empty",
                c.sensor
            ));
        }
    }
    let (intervals, arrival_intervals) = if ensembles.is_empty() || measured.is_empty() {
        (Vec::new(), Vec::new())
    } else {
        if !spec.chain.is_identity() {
            warnings.push("the ensembles' statistics are of the unfiltered records; the acquisition chain was applied to the measured traces only".into());
        }
        let bs: Vec<Acquired> = measured.iter().map(acq).collect::<AppResult<_>>()?;
        let mut peaks: Vec<(String, Vec<f64>)> = Vec::new();
        let mut arrivals: Vec<(String, Vec<f64>)> = Vec::new();
        let push = |list: &mut Vec<(String, Vec<f64>)>, s: &str, v: f64| match list
            .iter_mut()
            .find(|(n, _)| n == s)
        {
            Some((_, l)) => l.push(v),
            None => list.push((s.to_string(), vec![v])),
        };
        for b in &bs {
            // Each impact's arrivals from its own arrival at X8Y10, as the ensembles' are
            // (whatever the time zero: both times are on the impact's clock).
            let reference = b
                .traces
                .iter()
                .find(|t| t.0 == ARRIVAL_REFERENCE)
                .and_then(|t| t.3)
                .map(|p| p.arrival_time);
            for (s, _, _, p) in &b.traces {
                if let Some(p) = p {
                    push(&mut peaks, s, p.peak);
                    if let Some(r) = reference {
                        push(&mut arrivals, s, p.arrival_time - r);
                    }
                }
            }
            if reference.is_none() {
                warnings.push(format!(
                    "{}: {ARRIVAL_REFERENCE} has no leading pulse; its arrivals are left out of the arrival intervals",
                    b.label
                ));
            }
        }
        let all: Ranges = ensembles.iter().flat_map(|(_, r, _)| r.clone()).collect();
        let all_arr: Ranges = ensembles.iter().flat_map(|(_, _, a)| a.clone()).collect();
        (
            interval_checks(&peaks, &all),
            interval_checks(&arrivals, &all_arr),
        )
    };
    let out = OutDir::prepare(&spec.out)?;
    out.write("compare.csv", compare_csv(&rows, q).as_bytes())?;
    let json = compare_json(
        &rows,
        (&intervals, &arrival_intervals),
        q,
        (&spec.chain, &spec.zero),
        &warnings,
    );
    out.write(
        "compare.json",
        serde_json::to_string_pretty(&json)
            .expect("serialisable")
            .as_bytes(),
    )?;
    if spec.figures {
        for (i, (a, bs)) in pairs.iter().enumerate() {
            let prefix = if pairs.len() == 1 {
                "overlay_".to_string()
            } else {
                format!("overlay_a{}_", i + 1)
            };
            overlay_figures(a, bs, q, (&spec.chain, &spec.zero), &prefix, &out)?;
        }
        if !intervals.is_empty() {
            interval_figures(&intervals, &arrival_intervals, &spec.chain, &out)?;
        }
    }
    let files = out.commit()?;
    Ok(CompareOutcome {
        rows,
        intervals,
        arrival_intervals,
        warnings,
        files,
    })
}
