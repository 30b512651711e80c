//! Figures of the disordered ensembles, in the style of the paper's Figs. 4–9 (SVG + PNG via
//! `dem-viz`):
//!
//! * `peaks_x1`, `peaks_x2`, `peaks_x3` (Figs. 4, 8, 9): leading-pulse peak along the line, the
//!   free ideal crystal's and the box ideal's, each ensemble's mean with a ± 1 std band;
//! * `arrival_x1` (Fig. 6): arrival time relative to X8Y10 along X1, same layout;
//! * `sr_mi_x1` (Fig. 5, when several SR-MI ensembles are given): one band per realization;
//! * `traces_config1_<set>_{ax,ay,abs}` (Fig. 7 a, c, d): the traces of configuration 1 in
//!   a_x, a_y and |a| (the quantity the statistics use), offset per sensor: the ideal crystal's,
//!   and each ensemble's members thin with their mean over them, each sensor labelled.
use crate::analysis::ensemble::{EnsembleStats, PointStats, Stats, Traces};
use crate::model::disorder::EnsembleMode;
use crate::model::error::{AppError, AppResult};
use crate::report::figures::{COMPONENTS, log_if_decades};
use crate::report::output::OutDir;
use dem_viz::{Axes, ErrorBand, ErrorStyle, Series, VizError};
use std::path::PathBuf;

fn viz(e: VizError) -> AppError {
    AppError::Write(e.to_string())
}

/// A "nice" offset (1, 2 or 5 × 10ⁿ) close to `x`.
fn nice(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(x.log10().floor());
    let m = x / p;
    let f = [(1.5, 1.0), (3.5, 2.0), (7.5, 5.0)]
        .iter()
        .find(|(lim, _)| m < *lim)
        .map_or(10.0, |(_, f)| *f);
    f * p
}

/// Which quantity a profile figure shows.
#[derive(Clone, Copy)]
enum Quantity {
    Peak,
    Arrival,
}

impl Quantity {
    fn ideal(self, p: &PointStats, boxed: bool) -> Option<f64> {
        let (a, b) = if boxed { p.ideal_box } else { p.ideal };
        match self {
            Quantity::Peak => a,
            Quantity::Arrival => b.map(|t| t * 1e6),
        }
    }
    fn stats(self, p: &PointStats) -> Option<(f64, f64)> {
        let scale = match self {
            Quantity::Peak => 1.0,
            Quantity::Arrival => 1e6,
        };
        let s: &Option<Stats> = match self {
            Quantity::Peak => &p.peak,
            Quantity::Arrival => &p.arrival_rel,
        };
        s.map(|s| (s.mean * scale, s.std.unwrap_or(0.0) * scale))
    }
    fn label(self) -> &'static str {
        match self {
            Quantity::Peak => "peak |a| (m/s²)",
            Quantity::Arrival => "arrival − arrival at X8Y10 (µs)",
        }
    }
}

/// Position of a line point along its line: the row for X1, the column for X2 and X3.
fn along(line: usize, p: &PointStats) -> f64 {
    if line == 0 { p.y as f64 } else { p.x as f64 }
}

const LINE_NAMES: [&str; 3] = ["X1", "X2", "X3"];

fn line_axis(line: usize) -> &'static str {
    match line {
        0 => "row Y on the X1 line (column X8)",
        1 => "column X along X2 (mid row)",
        _ => "column X along X3 (45° line)",
    }
}

/// One profile figure: the ideal lines and one mean ± std band per labelled ensemble.
fn profile_figure(
    out: &OutDir,
    stem: &str,
    title: String,
    line: usize,
    q: Quantity,
    ideal: &EnsembleStats,
    bands: &[(String, &EnsembleStats)],
) -> AppResult<Vec<PathBuf>> {
    let pts = &ideal.lines[line];
    let mut series = Vec::new();
    let mut errors = Vec::new();
    for (label, boxed) in [
        ("ideal crystal", false),
        ("ideal, settled in the box", true),
    ] {
        let (x, y): (Vec<f64>, Vec<f64>) = pts
            .iter()
            .filter_map(|p| q.ideal(p, boxed).map(|v| (along(line, p), v)))
            .unzip();
        if !x.is_empty() {
            series.push(Series::new(label, x, y));
            errors.push(None);
        }
    }
    for (label, e) in bands {
        let mut s = Series::new(format!("{label}: mean ± std"), vec![], vec![]);
        let mut band = ErrorBand::default();
        for p in &e.lines[line] {
            if let Some((m, sd)) = q.stats(p) {
                s.x.push(along(line, p));
                s.y.push(m);
                band.lower.push(m - sd);
                band.upper.push(m + sd);
            }
        }
        if !s.x.is_empty() {
            series.push(s);
            errors.push(Some(band));
        }
    }
    if series.is_empty() {
        return Ok(Vec::new());
    }
    let mut axes = Axes::new(title, line_axis(line), q.label());
    if matches!(q, Quantity::Peak) {
        // Every value and band edge, so that a log axis is only chosen where all are > 0.
        let all = series.iter().flat_map(|s| s.y.iter().copied()).chain(
            errors
                .iter()
                .flatten()
                .flat_map(|b| b.lower.iter().chain(&b.upper).copied()),
        );
        let all: Vec<f64> = all.collect();
        if all.iter().all(|&v| v > 0.0) {
            axes = log_if_decades(axes, all);
        }
    }
    let p = out.staged(stem)?;
    dem_viz::profile_plot_with_errors(&p, &axes, &series, &errors, ErrorStyle::Band, true)
        .map_err(viz)
}

/// `v` (sampled at times `t`) at time `at`, linearly interpolated; `None` outside `t`.
fn sample_at(t: &[f64], v: &[f64], at: f64) -> Option<f64> {
    let j = t.partition_point(|&x| x < at);
    if j == 0 {
        return (t.first() == Some(&at)).then(|| v[0]);
    }
    if j >= t.len() {
        return None;
    }
    let (t0, t1) = (t[j - 1], t[j]);
    let f = if t1 > t0 { (at - t0) / (t1 - t0) } else { 0.0 };
    Some(v[j - 1] + f * (v[j] - v[j - 1]))
}

/// Configuration-1 traces of several runs in one component (`value` of `(a_x, a_y)`), as the
/// paper's Fig. 7 draws an ensemble: per sensor, offset by a nice step, every run thin and
/// their mean over them (on the first run's times, up to the end of the shortest record),
/// labelled with the sensor's name. One run alone is its own mean.
fn traces_figure(
    out: &OutDir,
    stem: &str,
    title: &str,
    runs: &[&Traces],
    (label, value): (&str, crate::report::figures::Component),
) -> AppResult<Vec<PathBuf>> {
    let Some(first) = runs.first() else {
        return Ok(Vec::new());
    };
    let t_max = runs
        .iter()
        .filter_map(|r| r.t.last().copied())
        .fold(f64::INFINITY, f64::min);
    let n = first.t.iter().take_while(|&&t| t <= t_max).count().max(1);
    let grid = &first.t[..n];
    let us: Vec<f64> = grid.iter().map(|t| t * 1e6).collect();
    let mut means = Vec::new();
    let mut members = Vec::new();
    for sensor in &first.sensors {
        let mut sum = vec![0.0; n];
        let mut count = vec![0usize; n];
        let mut thin = Vec::new();
        for r in runs {
            let Some(s) = r.sensors.iter().find(|s| s.0 == sensor.0) else {
                continue;
            };
            let v: Vec<f64> = s.1.iter().zip(&s.2).map(|(&x, &y)| value(x, y)).collect();
            for (i, &t) in grid.iter().enumerate() {
                if let Some(x) = sample_at(&r.t, &v, t) {
                    sum[i] += x;
                    count[i] += 1;
                }
            }
            let m = r.t.iter().take_while(|&&t| t <= t_max).count().max(1);
            thin.push(Series::new(
                "",
                r.t[..m].iter().map(|t| t * 1e6).collect(),
                v[..m].to_vec(),
            ));
        }
        let mean: Vec<f64> = sum
            .iter()
            .zip(&count)
            .map(|(&s, &c)| if c > 0 { s / c as f64 } else { 0.0 })
            .collect();
        means.push(Series::new(sensor.0.clone(), us.clone(), mean));
        members.push(if runs.len() > 1 { thin } else { Vec::new() });
    }
    if means.is_empty() {
        return Ok(Vec::new());
    }
    let amp = members
        .iter()
        .flatten()
        .chain(&means)
        .flat_map(|s| s.y.iter())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let offset = nice(0.8 * amp);
    let what = if runs.len() > 1 {
        format!("{} members (thin) and their mean", runs.len())
    } else {
        "the ideal crystal".to_string()
    };
    let axes = Axes::new(
        format!("{title}: {label}, {what}, offset {offset} m/s² per sensor"),
        "time since impact (µs)",
        format!("{label} + offset (m/s²)"),
    );
    let p = out.staged(stem)?;
    dem_viz::offset_ensemble_traces(&p, &axes, &means, &members, offset).map_err(viz)
}

fn band_label(e: &EnsembleStats) -> String {
    match e.spec.mode {
        EnsembleMode::MrSi => format!("MR-SI ({} realizations)", e.spec.count),
        EnsembleMode::SrMi => format!(
            "SR-MI (realization {}, {} impacts)",
            e.spec.realization, e.spec.count
        ),
    }
}

/// The figures of a set of ensembles of one system into `out`'s `<prefix>…`: profiles along X1,
/// X2, X3 and arrival along X1 with one band per ensemble (the ideal values from the first),
/// traces of configuration 1 (ideal, then each ensemble's members), and, when more than one
/// SR-MI ensemble is given, the SR-MI comparison along X1 (Fig. 5).
pub fn study_figures(
    ensembles: &[&EnsembleStats],
    out: &OutDir,
    prefix: &str,
) -> AppResult<Vec<PathBuf>> {
    let Some(first) = ensembles.first() else {
        return Ok(Vec::new());
    };
    let sys = crate::report::ensemble_ci::system_title(first);
    let mut files = Vec::new();
    // One band per mode in the profiles: the first ensemble of each mode.
    let mut bands: Vec<(String, &EnsembleStats)> = Vec::new();
    for e in ensembles {
        if !bands.iter().any(|(_, b)| b.spec.mode == e.spec.mode) {
            bands.push((band_label(e), e));
        }
    }
    for (line, name) in LINE_NAMES.iter().enumerate() {
        files.extend(profile_figure(
            out,
            &format!("{prefix}peaks_x{}", line + 1),
            format!("{sys}: leading-pulse peak along {name}, ideal and disordered"),
            line,
            Quantity::Peak,
            first,
            &bands,
        )?);
    }
    files.extend(profile_figure(
        out,
        &format!("{prefix}arrival_x1"),
        format!("{sys}: arrival time on the X1 line (column X8) relative to X8Y10"),
        0,
        Quantity::Arrival,
        first,
        &bands,
    )?);
    files.extend(crate::report::ensemble_ci::peaks_x1_ci95(
        out,
        &format!("{prefix}peaks_x1_ci95"),
        &bands,
    )?);
    files.extend(crate::report::ensemble_ci::convergence_figure(
        out,
        &format!("{prefix}convergence"),
        &bands,
    )?);
    let srs: Vec<(String, &EnsembleStats)> = ensembles
        .iter()
        .filter(|e| e.spec.mode == EnsembleMode::SrMi)
        .map(|e| (band_label(e), *e))
        .collect();
    if srs.len() > 1 {
        files.extend(profile_figure(
            out,
            &format!("{prefix}sr_mi_x1"),
            format!(
                "{sys}: peak on the X1 line (column X8), {} single realizations",
                srs.len()
            ),
            0,
            Quantity::Peak,
            first,
            &srs,
        )?);
    }
    for (c, label, value) in COMPONENTS {
        if let Some(t) = &first.ideal.traces {
            files.extend(traces_figure(
                out,
                &format!("{prefix}traces_config1_ideal_{c}"),
                &sys,
                &[t],
                (label, value),
            )?);
        }
        for (_, e) in &bands {
            let runs: Vec<&Traces> = e.members.iter().filter_map(|m| m.traces.as_ref()).collect();
            files.extend(traces_figure(
                out,
                &format!("{prefix}traces_config1_{}_{c}", e.spec.mode.name()),
                &format!("{sys}, {}", e.spec.mode.name().to_uppercase()),
                &runs,
                (label, value),
            )?);
        }
    }
    Ok(files)
}

/// The figures of one ensemble (see [`study_figures`]).
pub fn ensemble_figures(
    stats: &EnsembleStats,
    out: &OutDir,
    prefix: &str,
) -> AppResult<Vec<PathBuf>> {
    study_figures(&[stats], out, prefix)
}
