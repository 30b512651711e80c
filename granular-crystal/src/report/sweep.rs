//! The tolerance sweep's outputs: `sweep.csv` (one row per scale and mode: the X1 figures with
//! their 95 % intervals), `sweep.json` (the same, and the six findings per scale) and the figure
//! (X1 mean / ideal and relative spread against the tolerance scale, one panel each, the paper's
//! reading marked).
use crate::analysis::ensemble::X1_FIGURES;
use crate::analysis::sweep::{SweepRow, Verdict};
use crate::model::error::{AppError, AppResult};
use crate::report::output::OutDir;
use dem_viz::{Axes, ErrorBand, ErrorStyle, Panel, Series};
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::PathBuf;

fn cell(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x:e}"))
}

/// `sweep.csv`: `tolerance_scale,mode,members`, then per X1 figure its value and interval.
pub fn sweep_csv(rows: &[SweepRow]) -> String {
    let mut s = String::from("tolerance_scale,mode,members");
    for f in X1_FIGURES {
        let _ = write!(s, ",{f},{f}_ci95_low,{f}_ci95_high");
    }
    s.push('\n');
    for r in rows {
        let e = &r.stats;
        let _ = write!(s, "{},{},{}", r.scale, e.spec.mode.name(), e.spec.count);
        for (f, v) in X1_FIGURES.iter().zip(e.x1_summary().figures()) {
            let ci = e.x1_ci(f);
            let _ = write!(
                s,
                ",{},{},{}",
                cell(v),
                cell(ci.map(|c| c[0])),
                cell(ci.map(|c| c[1]))
            );
        }
        s.push('\n');
    }
    s
}

/// `sweep.json`: the rows with their X1 summaries (and intervals) and the findings per scale.
pub fn sweep_json(
    system: &str,
    rows: &[SweepRow],
    verdicts: &[(f64, Vec<(&str, Verdict)>)],
) -> Value {
    let row = |r: &SweepRow| {
        let e = &r.stats;
        let mut x1 = serde_json::to_value(e.x1_summary()).expect("serialisable");
        for f in X1_FIGURES {
            x1[format!("{f}_ci95")] = json!(e.x1_ci(f));
        }
        json!({
            "tolerance_scale": r.scale,
            "mode": e.spec.mode.name(),
            "count": e.spec.count,
            "seed": e.spec.seed,
            "distribution": e.spec.distribution.name(),
            "x1_summary": x1,
        })
    };
    json!({
        "system": system,
        "reading": "tolerance scale 1 = the paper's tolerances read as sigma_d = tol/3 (normal) or +-tol (uniform)",
        "rows": rows.iter().map(row).collect::<Vec<_>>(),
        "findings": verdicts.iter().map(|(s, v)| json!({
            "tolerance_scale": s,
            "verdicts": v.iter().map(|(n, x)| (n.to_string(), json!(x.name()))).collect::<serde_json::Map<_, _>>(),
        })).collect::<Vec<_>>(),
        "definitions": {
            "findings": "see granular_crystal::analysis::sweep: holds / fails beyond the 95 % intervals, undecided when the intervals do not decide, n/a when the mode or system is not in the sweep",
        },
    })
}

/// The sweep figure: one panel per quantity (the X1 line's mean peak over the ideal one, and
/// the relative spread), each mode's value at each sampled tolerance scale as a marker with its
/// 95 % bootstrap interval as a bar (nothing between the scales: no trend is drawn that was not
/// sampled), and the paper's reading (scale 1: σ_d = tol/3) marked as a reference line. The
/// scale axis is logarithmic when the scales span more than a decade.
pub fn sweep_figure(
    out: &OutDir,
    stem: &str,
    system: &str,
    rows: &[SweepRow],
) -> AppResult<Vec<PathBuf>> {
    let mut modes: Vec<&str> = rows.iter().map(|r| r.stats.spec.mode.name()).collect();
    modes.sort();
    modes.dedup();
    let scales: Vec<f64> = rows.iter().map(|r| r.scale).collect();
    let (lo, hi) = scales
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let log_x = lo > 0.0 && hi / lo > 10.0;
    let mut panels = Vec::new();
    for (fig, what) in [
        ("mean_over_ideal", "X1 mean / ideal peak"),
        ("mean_relative_std", "X1 peak std / mean"),
    ] {
        let mut axes = Axes::new(
            "",
            "tolerance scale (× the paper's diameter tolerances)",
            what,
        )
        .with_x_ref(1.0, "paper's tolerances (σ_d = tol/3)");
        if log_x {
            axes = axes.log_x();
        }
        let mut panel = Panel {
            axes,
            ..Panel::default()
        };
        for mode in &modes {
            let mut pts: Vec<(f64, f64, [f64; 2])> = rows
                .iter()
                .filter(|r| r.stats.spec.mode.name() == *mode)
                .filter_map(|r| {
                    let k = X1_FIGURES.iter().position(|f| *f == fig)?;
                    let v = r.stats.x1_summary().figures()[k]?;
                    Some((r.scale, v, r.stats.x1_ci(fig)?))
                })
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            if pts.is_empty() {
                continue;
            }
            panel.series.push(Series::points(
                mode.to_uppercase(),
                pts.iter().map(|p| p.0).collect(),
                pts.iter().map(|p| p.1).collect(),
            ));
            panel.errors.push(Some(ErrorBand {
                lower: pts.iter().map(|p| p.2[0]).collect(),
                upper: pts.iter().map(|p| p.2[1]).collect(),
            }));
        }
        if !panel.series.is_empty() {
            panels.push(panel);
        }
    }
    if panels.is_empty() {
        return Ok(Vec::new());
    }
    let title = format!(
        "{}: X1 line (column X8) against the tolerance scale, 95 % intervals",
        crate::report::figures::pair_title(system)
    );
    let p = out.staged(stem)?;
    dem_viz::profile_panels(&p, &title, &panels, ErrorStyle::Bars, true)
        .map_err(|e| AppError::Write(e.to_string()))
}
