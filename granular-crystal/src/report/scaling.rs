//! What the scaling study writes and prints: `scaling.csv`, the chart, the table lines.
use crate::analysis::scaling::{AmdahlFit, PREDICT_AT, ScalingRow, amdahl_speedup};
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

/// The chart's series (for log axes): ns per particle-step against particles, one per thread
/// count.
pub fn chart_series(rows: &[ScalingRow]) -> Vec<Series> {
    thread_counts(rows)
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
        .collect()
}

/// The "linear in N" reference (constant time per particle: a horizontal line on these axes)
/// through the first series' smallest size, as its height and label: a line to read the
/// measurements against, not a measurement.
pub fn linear_reference(series: &[Series]) -> Option<(f64, String)> {
    let first = series.first().filter(|s| !s.x.is_empty())?;
    let (i0, _) = (first.x.iter().enumerate())
        .min_by(|a, b| a.1.total_cmp(b.1))
        .expect("non-empty");
    Some((first.y[i0], format!("linear in N (from {})", first.label)))
}

/// `amdahl.csv`: per size, the measured speed-ups, the fitted serial fraction and the speed-up
/// it predicts at [`PREDICT_AT`] threads.
pub fn amdahl_csv(fits: &[AmdahlFit]) -> String {
    let mut s = String::from("size,particles,threads_measured,speedups_measured,serial_fraction");
    for n in PREDICT_AT {
        let _ = write!(s, ",predicted_speedup_{n}");
    }
    s.push('\n');
    for f in fits {
        let threads: Vec<String> = f.threads.iter().map(|t| t.to_string()).collect();
        let speedups: Vec<String> = f.speedups.iter().map(|x| format!("{x:.3}")).collect();
        let _ = write!(
            s,
            "{},{},{},{},{:.4}",
            f.size,
            f.particles,
            threads.join(" "),
            speedups.join(" "),
            f.serial_fraction
        );
        for n in PREDICT_AT {
            let _ = write!(s, ",{:.2}", f.predicted(n));
        }
        s.push('\n');
    }
    s
}

/// The speed-up chart's series: per size, the measured speed-ups (1 at one thread) and
/// Amdahl's curve with the fitted serial fraction, at 1, 2, 4, … 64 threads.
pub fn speedup_series(fits: &[AmdahlFit]) -> Vec<Series> {
    let model_threads: Vec<usize> = (0..=6).map(|k| 1usize << k).collect();
    let mut series = Vec::new();
    for f in fits {
        let x = std::iter::once(1.0)
            .chain(f.threads.iter().map(|&t| t as f64))
            .collect();
        let y = std::iter::once(1.0)
            .chain(f.speedups.iter().copied())
            .collect();
        series.push(Series::new(
            format!("{} particles, measured", f.particles),
            x,
            y,
        ));
        series.push(Series::new(
            format!(
                "{} particles, Amdahl s = {:.3}",
                f.particles, f.serial_fraction
            ),
            model_threads.iter().map(|&t| t as f64).collect(),
            (model_threads.iter())
                .map(|&t| amdahl_speedup(f.serial_fraction, t))
                .collect(),
        ));
    }
    series.push(Series::new(
        "ideal (s = 0)",
        model_threads.iter().map(|&t| t as f64).collect(),
        model_threads.iter().map(|&t| t as f64).collect(),
    ));
    series
}

/// Writes `scaling.csv`, `amdahl.csv` (when a size was measured on more than one thread
/// count up to `cores`, the machine's: [`AmdahlFit::fit_all`]), `figures/scaling.{svg,png}`
/// and `figures/speedup.{svg,png}` (unless `figures` is false) into `dir`.
pub fn write_scaling(
    rows: &[ScalingRow],
    cores: usize,
    dir: OutDir,
    figures: bool,
) -> AppResult<()> {
    dir.write("scaling.csv", scaling_csv(rows).as_bytes())?;
    let fits = AmdahlFit::fit_all(rows, cores);
    if !fits.is_empty() {
        dir.write("amdahl.csv", amdahl_csv(&fits).as_bytes())?;
    }
    // Smaller lattices run on one thread by design (dem_core::PARALLEL_MIN_PARTICLES): their
    // rows stay in amdahl.csv, out of the chart.
    let parallel: Vec<AmdahlFit> = (fits.iter())
        .filter(|f| f.particles >= dem_core::PARALLEL_MIN_PARTICLES)
        .cloned()
        .collect();
    if figures && !parallel.is_empty() {
        let axes = Axes::new(
            "speed-up: measured, and Amdahl's law with the measured serial fraction",
            "threads",
            "speed-up T(1) / T(n)",
        )
        .log_x()
        .log_y();
        profile_plot(
            &dir.staged("figures/speedup")?,
            &axes,
            &speedup_series(&parallel),
            true,
        )
        .map_err(|e| AppError::Write(e.to_string()))?;
    }
    if figures {
        let series = chart_series(rows);
        let mut axes = Axes::new(
            "extended crystal, steel-steel, velocity Verlet, all particles moving",
            "particles",
            "wall time per particle-step (ns)",
        )
        .log_x()
        .log_y();
        if let Some((y, label)) = linear_reference(&series) {
            axes = axes.with_y_ref(y, label);
        }
        profile_plot(&dir.staged("figures/scaling")?, &axes, &series, true)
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

/// One line per size: the fitted serial fraction and the speed-ups it predicts.
pub fn amdahl_line(f: &AmdahlFit) -> String {
    let measured: Vec<String> = (f.threads.iter().zip(&f.speedups))
        .map(|(t, x)| format!("{x:.2}x on {t}"))
        .collect();
    let predicted: Vec<String> = PREDICT_AT
        .iter()
        .map(|&n| format!("{:.1}x on {n}", f.predicted(n)))
        .collect();
    format!(
        "{:>10} particles: measured {}; serial fraction {:.3}; Amdahl predicts {}",
        f.particles,
        measured.join(", "),
        f.serial_fraction,
        predicted.join(", ")
    )
}
