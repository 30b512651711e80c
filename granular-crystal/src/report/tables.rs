//! The tables the command line prints: per-sensor peaks and arrivals, front shapes, ensemble
//! statistics, and the findings block of the paper study.
use crate::analysis::ensemble::{EnsembleStats, Stats};
use crate::run::crystal::CrystalRun;

fn f3(v: Option<f64>) -> String {
    fmt_opt(v, 1.0, 3)
}

/// Prints, per system, the X1-line figures behind the paper's findings (see
/// [`crate::analysis::ensemble::X1Summary`]): MR-SI and SR-MI mean over the ideal peak, their RMS deviation
/// from the box ideal, their mean relative spread, the profile's uniformity (CV) and `r_edge`.
///
/// `systems` holds, per system, its name and its MR-SI and SR-MI statistics (either may be missing).
pub fn print_findings(systems: &[(&str, Option<&EnsembleStats>, Option<&EnsembleStats>)]) {
    println!();
    println!("X1 line (column X8), mean profiles against the ideal ones:");
    println!(
        "{:<13} {:>7} {:>7} {:>7} {:>8} {:>8} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7}",
        "system",
        "MR/id",
        "MR/box",
        "SR/box",
        "MR rms",
        "SR rms",
        "MR sd",
        "SR sd",
        "CV id",
        "CV MR",
        "r_e id",
        "r_e MR",
        "r_e SR"
    );
    for &(name, mr, sr) in systems {
        let mr = mr.map(EnsembleStats::x1_summary);
        let sr = sr.map(EnsembleStats::x1_summary);
        println!(
            "{:<13} {:>7} {:>7} {:>7} {:>8} {:>8} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7}",
            name,
            f3(mr.and_then(|m| m.mean_over_ideal)),
            f3(mr.and_then(|m| m.mean_over_ideal_box)),
            f3(sr.and_then(|m| m.mean_over_ideal_box)),
            f3(mr.and_then(|m| m.rms_deviation_from_ideal_box)),
            f3(sr.and_then(|m| m.rms_deviation_from_ideal_box)),
            f3(mr.and_then(|m| m.mean_relative_std)),
            f3(sr.and_then(|m| m.mean_relative_std)),
            f3(mr.and_then(|m| m.ideal_uniformity_cv)),
            f3(mr.and_then(|m| m.uniformity_cv)),
            f3(mr.and_then(|m| m.ideal_r_edge)),
            f3(mr.and_then(|m| m.r_edge)),
            f3(sr.and_then(|m| m.r_edge)),
        );
    }
    println!(
        "(MR/id, MR/box, SR/box: line average of mean peak / ideal peak; rms: RMS of (mean - box \
         ideal)/box ideal; sd: line average of std/mean; CV: coefficient of variation of the \
         profile; r_e: p(Y4)/p(Y10), mirror rows averaged)"
    );
    print_differences(systems);
}

/// `v [low, high]` with three decimals.
fn with_ci(v: Option<f64>, ci: Option<[f64; 2]>) -> String {
    match ci {
        Some([lo, hi]) => format!("{} [{lo:.3}, {hi:.3}]", f3(v)),
        None => f3(v),
    }
}

/// Whether two intervals overlap (`None` without both).
fn overlap(a: Option<[f64; 2]>, b: Option<[f64; 2]>) -> Option<bool> {
    let (a, b) = (a?, b?);
    Some(a[0] <= b[1] && b[0] <= a[1])
}

/// The differences the paper draws between MR-SI and SR-MI (the deviation of the mean profile
/// from the ideal, and the members' spread) against their 95 % bootstrap intervals.
pub fn print_differences(systems: &[(&str, Option<&EnsembleStats>, Option<&EnsembleStats>)]) {
    println!("MR-SI against SR-MI on the X1 line (column X8), with 95 % bootstrap intervals:");
    for &(name, mr, sr) in systems {
        let (Some(mr), Some(sr)) = (mr, sr) else {
            continue;
        };
        let (xm, xs) = (mr.x1_summary(), sr.x1_summary());
        for (what, key, a, b) in [
            (
                "rms deviation from the box ideal",
                "rms_deviation_from_ideal_box",
                xm.rms_deviation_from_ideal_box,
                xs.rms_deviation_from_ideal_box,
            ),
            (
                "spread (mean std/mean)",
                "mean_relative_std",
                xm.mean_relative_std,
                xs.mean_relative_std,
            ),
        ] {
            let (ca, cb) = (mr.x1_ci(key), sr.x1_ci(key));
            let verdict = match overlap(ca, cb) {
                Some(true) => format!(
                    "inside the intervals: {} and {} members do not resolve this difference",
                    mr.spec.count, sr.spec.count
                ),
                Some(false) => "resolved: the intervals do not overlap".to_string(),
                None => "no intervals".to_string(),
            };
            println!(
                "  {name:<13} {what}: MR-SI {} vs SR-MI {}: {verdict}",
                with_ci(a, ca),
                with_ci(b, cb)
            );
        }
    }
}

/// Prints one ensemble's statistics per sensor beside the ideal values.
pub fn print_ensemble_table(e: &EnsembleStats) {
    println!(
        "{} {}, {} members, seed {}, {} distribution, tolerance x{}{}",
        e.system,
        e.spec.mode.name(),
        e.spec.count,
        e.spec.seed,
        e.spec.distribution.name(),
        e.spec.tolerance_scale,
        e.partial
            .as_ref()
            .map_or(String::new(), |p| format!(" ({})", p.label()))
    );
    println!(
        "{:<7} {:>10} {:>10} {:>10} {:>9} {:>10} {:>10} {:>11} {:>9}",
        "sensor", "ideal", "ideal box", "mean", "std", "min", "max", "Δt mean µs", "Δt std"
    );
    for s in &e.sensors {
        let p = s.peak;
        let t = s.arrival_rel;
        println!(
            "{:<7} {:>10} {:>10} {:>10} {:>9} {:>10} {:>10} {:>11} {:>9}",
            s.name,
            fmt_opt(s.ideal.0, 1.0, 1),
            fmt_opt(s.ideal_box.0, 1.0, 1),
            fmt_opt(p.map(|p| p.mean), 1.0, 1),
            fmt_opt(p.and_then(|p| p.std), 1.0, 1),
            fmt_opt(p.map(|p| p.min), 1.0, 1),
            fmt_opt(p.map(|p| p.max), 1.0, 1),
            fmt_opt(t.map(|t| t.mean), 1e6, 1),
            fmt_opt(t.and_then(|t| t.std), 1e6, 1),
        );
    }
    let x = e.x1_summary();
    println!(
        "X1 line: mean/ideal {}, mean/box ideal {}, rms deviation from box ideal {}, \
         mean std/mean {}, CV ideal {} -> {}, r_edge ideal {} -> {}",
        f3(x.mean_over_ideal),
        f3(x.mean_over_ideal_box),
        f3(x.rms_deviation_from_ideal_box),
        f3(x.mean_relative_std),
        f3(x.ideal_uniformity_cv),
        f3(x.uniformity_cv),
        f3(x.ideal_r_edge),
        f3(x.r_edge),
    );
}

/// The mark of a sensor whose rule passed over an earlier distinct pulse.
pub const PASSED_MARK: &str = "†";

/// The one line saying what [`PASSED_MARK`] means, when any sensor of the table carries it
/// (`marked`: system and rule of each marked sensor; the first one's rule is quoted).
pub fn passed_over_footnote(marked: &[(&str, crate::model::lead::LeadChoice)]) -> Option<String> {
    let (_, lead) = marked.first()?;
    Some(format!(
        "{PASSED_MARK} the {} rule passed over an earlier distinct pulse reaching {} of the taken \
         one (its peak and time: summary.json, sensors[].pulse.passed_over); {}",
        lead.rule.name(),
        lead.threshold,
        match lead.rule {
            crate::model::lead::LeadRule::Paper => "--lead-pulse first would take it",
            crate::model::lead::LeadRule::First => "a lower --lead-threshold would take it",
        }
    ))
}

fn fmt_opt(v: Option<f64>, scale: f64, prec: usize) -> String {
    v.map_or("-".into(), |v| format!("{:.*}", prec, v * scale))
}

/// Prints the per-sensor table and the front shapes.
pub fn print_table(runs: &[CrystalRun]) {
    print_table_with(runs, &[]);
}

fn mean_std(s: Option<Stats>, scale: f64) -> String {
    match s {
        Some(s) => format!(
            "{:.1} ± {:.1}",
            s.mean * scale,
            s.std.unwrap_or(0.0) * scale
        ),
        None => "-".into(),
    }
}

/// [`print_table`] with ensemble columns: for run `i`, `ensembles[i]` holds its MR-SI and SR-MI
/// statistics (either may be missing): the box ideal's peak and each ensemble's mean ± std of the
/// peak and of the arrival relative to X8Y10.
pub fn print_table_with(runs: &[CrystalRun], ensembles: &[[Option<&EnsembleStats>; 2]]) {
    let extra = !ensembles.is_empty();
    print!(
        "{:<13} {:<8} {:>12} {:>9} {:>12} {:>13} {:>11} {:>13}",
        "system",
        "sensor",
        "peak (m/s²)",
        "peak/1A",
        "arrival (µs)",
        "Δt vs 1A (µs)",
        "peak t (µs)",
        "Δt_pk 1A (µs)"
    );
    if extra {
        print!(
            " {:>10} {:>17} {:>17} {:>16} {:>16}",
            "box ideal", "MR-SI peak", "SR-MI peak", "MR-SI Δt", "SR-MI Δt"
        );
    }
    println!();
    let mut marked = Vec::new();
    for (i, r) in runs.iter().enumerate() {
        let reference = r.sensor("X8Y10").and_then(|k| r.pulses[k]);
        for ((s, p), rec) in r
            .scene
            .sensors
            .iter()
            .zip(&r.pulses)
            .zip(&r.records.sensors)
        {
            let passed = rec.taken.is_some_and(|t| t.passed_over.is_some());
            if passed {
                marked.push((r.scene.name.as_str(), r.scene.lead));
            }
            print!(
                "{:<13} {:<8} {:>12} {:>9} {:>12} {:>13} {:>11} {:>13}",
                r.scene.name,
                format!("{}{}", s.name, if passed { PASSED_MARK } else { "" }),
                fmt_opt(p.map(|p| p.peak), 1.0, 1),
                fmt_opt(p.zip(reference).map(|(p, q)| p.peak / q.peak), 1.0, 3),
                fmt_opt(p.map(|p| p.arrival_time), 1e6, 1),
                fmt_opt(
                    p.zip(reference)
                        .map(|(p, q)| p.arrival_time - q.arrival_time),
                    1e6,
                    1
                ),
                fmt_opt(p.map(|p| p.peak_time), 1e6, 1),
                fmt_opt(
                    p.zip(reference).map(|(p, q)| p.peak_time - q.peak_time),
                    1e6,
                    1
                ),
            );
            if let Some([mr, sr]) = ensembles.get(i) {
                let (m, q) = (
                    mr.and_then(|e| e.sensor(&s.name)),
                    sr.and_then(|e| e.sensor(&s.name)),
                );
                print!(
                    " {:>10} {:>17} {:>17} {:>16} {:>16}",
                    fmt_opt(m.or(q).and_then(|x| x.ideal_box.0), 1.0, 1),
                    mean_std(m.and_then(|x| x.peak), 1.0),
                    mean_std(q.and_then(|x| x.peak), 1.0),
                    mean_std(m.and_then(|x| x.arrival_rel), 1e6),
                    mean_std(q.and_then(|x| x.arrival_rel), 1e6),
                );
            }
            println!();
        }
    }
    if let Some(line) = passed_over_footnote(&marked) {
        println!("{line}");
    }
    println!();
    println!(
        "{:<13} {:>8} {:>8} {:<12} {:>7} {:>7} {:>7} {:>9} {:>10} {:>7} {:>10} {:>9}",
        "system",
        "m_c/m_s",
        "E_c/E_s",
        "front",
        "r_mid",
        "r_edge",
        "r_max",
        "dt (s)",
        "t_end (s)",
        "steps",
        "E error",
        "wall (s)"
    );
    for r in runs {
        let q =
            crate::model::ratios::Ratios::of(&r.scene.sphere, &r.scene.cylinder, r.scene.radius);
        println!(
            "{:<13} {:>8.4} {:>8.4} {:<12} {:>7} {:>7} {:>7} {:>9.3e} {:>10.3e} {:>7} {:>10.2e} {:>9.3}",
            r.scene.name,
            q.mass_ratio,
            q.stiffness_ratio,
            r.front.shape.name(),
            finite(r.front.r_mid),
            finite(r.front.r_edge),
            finite(r.front.r_max),
            r.dt,
            r.t_end,
            r.steps,
            r.energy_error,
            r.wall_time_s
        );
    }
    // The summary's `warnings`, so that a table is never read without them.
    for r in runs {
        for w in r.warnings() {
            println!("warning: {}: {w}", r.scene.name);
        }
    }
}

/// A front ratio to three decimals, or `-` when undetermined (no pulse on the X1 line): never
/// `NaN` in a table.
fn finite(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.3}")
    } else {
        "-".into()
    }
}
