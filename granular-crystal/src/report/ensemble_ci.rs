//! The ensembles' uncertainty in tables and figures: `convergence.csv` (the X1 figures of the
//! first 1…N members with their bootstrap intervals), its figure, and the X1 peak profile with
//! the 95 % interval of each mean as error bars (`peaks_x1_ci95`).
use crate::analysis::bootstrap::Interval;
use crate::analysis::ensemble::{ConvergenceRow, EnsembleStats};
use crate::model::error::{AppError, AppResult};
use crate::report::figures::pair_title;
use crate::report::output::OutDir;
use dem_viz::{Axes, ErrorBand, ErrorStyle, Panel, Series};
use std::fmt::Write as _;
use std::path::PathBuf;

fn cell(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x:e}"))
}

fn triple(s: &mut String, (v, ci): (Option<f64>, Option<Interval>)) {
    let _ = write!(
        s,
        ",{},{},{}",
        cell(v),
        cell(ci.map(|c| c[0])),
        cell(ci.map(|c| c[1]))
    );
}

/// The pair's name as the titles print it, with `(partial: N of M members)` for a partial
/// report's statistics.
pub fn system_title(e: &EnsembleStats) -> String {
    match &e.partial {
        Some(p) => format!("{} ({})", pair_title(&e.system), p.label()),
        None => pair_title(&e.system),
    }
}

/// `convergence.csv`: `members`, then for the X1 line mean / ideal, the mean relative std and the
/// uniformity CV the value and its 95 % interval (empty where there is none, e.g. the std of one
/// member).
pub fn convergence_csv(rows: &[ConvergenceRow]) -> String {
    let mut s = String::from("members");
    for f in ["mean_over_ideal", "mean_relative_std", "uniformity_cv"] {
        let _ = write!(s, ",{f},{f}_ci95_low,{f}_ci95_high");
    }
    s.push('\n');
    for r in rows {
        let _ = write!(s, "{}", r.members);
        triple(&mut s, r.mean_over_ideal);
        triple(&mut s, r.mean_relative_std);
        triple(&mut s, r.uniformity_cv);
        s.push('\n');
    }
    s
}

/// A figure of a convergence row with its interval.
type Pick = fn(&ConvergenceRow) -> (Option<f64>, Option<Interval>);

fn with_band(label: String, rows: &[ConvergenceRow], pick: Pick) -> Option<(Series, ErrorBand)> {
    let mut s = Series::points(label, vec![], vec![]);
    let mut b = ErrorBand::default();
    for r in rows {
        if let (Some(v), Some([lo, hi])) = pick(r) {
            s.x.push(r.members as f64);
            s.y.push(v);
            b.lower.push(lo);
            b.upper.push(hi);
        }
    }
    (!s.x.is_empty()).then_some((s, b))
}

/// The convergence figure of labelled ensembles: one panel per quantity (the X1 line's mean
/// peak over the ideal one, and the mean relative std), each ensemble's value for the first N
/// members as a marker with its 95 % interval as a bar, at the N computed only.
pub fn convergence_figure(
    out: &OutDir,
    stem: &str,
    ensembles: &[(String, &EnsembleStats)],
) -> AppResult<Vec<PathBuf>> {
    let Some((_, first)) = ensembles.first() else {
        return Ok(Vec::new());
    };
    let picks: [(&str, Pick); 2] = [
        ("X1 mean / ideal peak", |r| r.mean_over_ideal),
        ("X1 peak std / mean", |r| r.mean_relative_std),
    ];
    let mut panels = Vec::new();
    for (what, pick) in picks {
        let mut panel = Panel {
            axes: Axes::new("", "members N (the first N, in member order)", what),
            ..Panel::default()
        };
        for (label, e) in ensembles {
            if let Some((s, b)) = with_band(label.clone(), e.convergence(), pick) {
                panel.series.push(s);
                panel.errors.push(Some(b));
            }
        }
        if !panel.series.is_empty() {
            panels.push(panel);
        }
    }
    if panels.is_empty() {
        return Ok(Vec::new());
    }
    let title = format!(
        "{}: X1 line over the first N members (95 % bootstrap intervals)",
        system_title(first)
    );
    let p = out.staged(stem)?;
    dem_viz::profile_panels(&p, &title, &panels, ErrorStyle::Bars, true)
        .map_err(|e| AppError::Write(e.to_string()))
}

/// The X1 peak profile: the ideal crystals' and each ensemble's mean with its 95 % bootstrap
/// interval as error bars.
pub fn peaks_x1_ci95(
    out: &OutDir,
    stem: &str,
    ensembles: &[(String, &EnsembleStats)],
) -> AppResult<Vec<PathBuf>> {
    let Some((_, first)) = ensembles.first() else {
        return Ok(Vec::new());
    };
    let pts = &first.lines[0];
    let mut series = Vec::new();
    let mut errors = Vec::new();
    for (label, boxed) in [
        ("ideal crystal", false),
        ("ideal, settled in the box", true),
    ] {
        let (x, y): (Vec<f64>, Vec<f64>) = pts
            .iter()
            .filter_map(|p| {
                let v = if boxed { p.ideal_box.0 } else { p.ideal.0 };
                v.map(|v| (p.y as f64, v))
            })
            .unzip();
        if !x.is_empty() {
            series.push(Series::new(label, x, y));
            errors.push(None);
        }
    }
    for (label, e) in ensembles {
        let mut s = Series::new(format!("{label}: mean, 95 % interval"), vec![], vec![]);
        let mut b = ErrorBand::default();
        for (j, p) in e.lines[0].iter().enumerate() {
            if let (Some(st), Some([lo, hi])) = (p.peak, e.line_peak_mean_ci(0, j)) {
                s.x.push(p.y as f64);
                s.y.push(st.mean);
                b.lower.push(lo);
                b.upper.push(hi);
            }
        }
        if !s.x.is_empty() {
            series.push(s);
            errors.push(Some(b));
        }
    }
    let axes = Axes::new(
        format!(
            "{}: peak on the X1 line (column X8), means with 95 % intervals",
            system_title(first)
        ),
        "row Y on the X1 line (column X8)",
        "peak |a| (m/s²)",
    );
    let p = out.staged(stem)?;
    dem_viz::profile_plot_with_errors(&p, &axes, &series, &errors, ErrorStyle::Bars, true)
        .map_err(|e| AppError::Write(e.to_string()))
}
