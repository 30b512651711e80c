//! What the scaling study writes and prints: `scaling.csv`, the chart, the table lines.
use crate::analysis::scaling::ScalingRow;
use crate::model::error::{AppError, AppResult};
use crate::report::output::OutDir;
use dem_viz::{Axes, Series, profile_plot};
use std::fmt::Write as _;

/// `scaling.csv`: `particles,contacts,threads,ns_per_step,ns_per_particle_step,
/// ns_per_contact_step,bytes_per_particle` (the last empty where memory cannot be measured).
pub fn scaling_csv(rows: &[ScalingRow]) -> String {
    let mut s = String::from(
        "particles,contacts,threads,ns_per_step,ns_per_particle_step,ns_per_contact_step,\
         bytes_per_particle\n",
    );
    for r in rows {
        let bytes = r
            .bytes_per_particle
            .map_or(String::new(), |b| format!("{b:.1}"));
        let _ = writeln!(
            s,
            "{},{},{},{:.1},{:.4},{:.4},{bytes}",
            r.particles,
            r.contacts,
            r.threads,
            r.ns_per_step,
            r.ns_per_particle_step(),
            r.ns_per_contact_step(),
        );
    }
    s
}

/// The thread counts of `rows`, in first-seen order.
fn thread_counts(rows: &[ScalingRow]) -> Vec<usize> {
    let mut t: Vec<usize> = Vec::new();
    for r in rows {
        if !t.contains(&r.threads) {
            t.push(r.threads);
        }
    }
    t
}

/// The chart's series (for log axes): ns per particle-step against particles, one per thread count,
/// and the "linear" reference (constant time per particle: a horizontal line) through the first
/// thread count's smallest size.
pub fn chart_series(rows: &[ScalingRow]) -> Vec<Series> {
    let mut series: Vec<Series> = thread_counts(rows)
        .into_iter()
        .map(|t| {
            let (x, y) = rows
                .iter()
                .filter(|r| r.threads == t)
                .map(|r| (r.particles as f64, r.ns_per_particle_step()))
                .unzip();
            let label = if t == 1 {
                "1 thread".to_string()
            } else {
                format!("{t} threads")
            };
            Series::new(label, x, y)
        })
        .collect();
    if let Some(first) = series.first().filter(|s| !s.x.is_empty()).cloned() {
        let (i0, _) = first
            .x
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .expect("non-empty");
        let x_lo = rows
            .iter()
            .map(|r| r.particles as f64)
            .fold(f64::INFINITY, f64::min);
        let x_hi = rows
            .iter()
            .map(|r| r.particles as f64)
            .fold(f64::NEG_INFINITY, f64::max);
        series.push(Series::new(
            format!("linear in N (from {})", first.label),
            vec![x_lo, x_hi],
            vec![first.y[i0]; 2],
        ));
    }
    series
}

/// Writes `scaling.csv` and `figures/scaling.{svg,png}` (unless `figures` is false) into `dir`.
pub fn write_scaling(rows: &[ScalingRow], dir: OutDir, figures: bool) -> AppResult<()> {
    dir.write("scaling.csv", scaling_csv(rows).as_bytes())?;
    if figures {
        let axes = Axes::new(
            "extended crystal, steel-steel, velocity Verlet, all particles moving",
            "particles",
            "wall time per particle-step (ns)",
        )
        .log_x()
        .log_y();
        profile_plot(
            &dir.staged("figures/scaling")?,
            &axes,
            &chart_series(rows),
            true,
        )
        .map_err(|e| AppError::Write(e.to_string()))?;
    }
    dir.commit()?;
    Ok(())
}

/// One table line per row (stdout of the subcommand).
pub fn table_line(r: &ScalingRow) -> String {
    format!(
        "{:>5} {:>10} {:>10} {:>3} {:>7} {:>14.0} {:>10.2} {:>10.2} {:>7.2} {:>9}",
        r.size,
        r.particles,
        r.contacts,
        r.threads,
        r.steps,
        r.ns_per_step,
        r.ns_per_particle_step(),
        r.ns_per_contact_step(),
        r.closed_fraction,
        r.bytes_per_particle
            .map_or("-".to_string(), |b| format!("{b:.0}")),
    )
}

/// The table's header, matching [`table_line`].
pub const TABLE_HEADER: &str = "    N  particles   contacts thr   steps    ns per step  ns/p-step  ns/c-step  closed  B/particle";
