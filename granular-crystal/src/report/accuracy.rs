//! What the accuracy study and the dt-check write and print: `accuracy.csv`, `stability.csv`,
//! `orders.csv`, `dt_check.csv`, the work–precision, stability and order charts, the tables.
use crate::analysis::accuracy::*;
use crate::model::error::{AppError, AppResult};
use crate::report::figures::pair_title;
use crate::report::output::OutDir;
use dem_viz::{Axes, Series, VizError, profile_plot};
use std::fmt::Write as _;

/// The columns of `accuracy.csv` (the first seven are the contract).
pub const CSV_HEADER: &str = "integrator,dt_s,force_evals,wall_time_s,peak_error,arrival_error_s,energy_error,system,dt_over_auto,arrival_error_rel,trace_l2_rel";

/// `accuracy.csv` of some studies.
pub fn accuracy_csv(studies: &[SystemStudy]) -> String {
    let mut s = format!("{CSV_HEADER}\n");
    for r in studies.iter().flat_map(|st| &st.rows) {
        let e = &r.errors;
        let _ = writeln!(
            s,
            "{},{:e},{},{:e},{:e},{:e},{:e},{},{},{:e},{:e}",
            r.integrator,
            r.dt_s,
            r.force_evals,
            r.wall_time_s,
            e.peak_error,
            e.arrival_error_s,
            r.energy_error,
            r.system,
            r.dt_over_auto,
            e.arrival_error_rel,
            e.trace_l2_rel
        );
    }
    s
}

/// `stability.csv`: `system,integrator,dt_over_auto,dt_s,energy_error,status` (energy error empty
/// when it was not finite).
pub fn stability_csv(studies: &[SystemStudy]) -> String {
    let mut s = String::from("system,integrator,dt_over_auto,dt_s,energy_error,status\n");
    for r in studies.iter().flat_map(|st| &st.stability) {
        let e = r.energy_error.map_or(String::new(), |e| format!("{e:e}"));
        let _ = writeln!(
            s,
            "{},{},{},{:e},{e},{}",
            r.system, r.integrator, r.dt_over_auto, r.dt_s, r.status
        );
    }
    s
}

fn viz_err(e: VizError) -> AppError {
    AppError::Write(format!("figure: {e}"))
}

/// Errors with a floor for the log axes: exact zeros happen when a run equals the reference.
const ERROR_FLOOR: f64 = 1e-16;

fn floored(v: f64) -> f64 {
    v.max(ERROR_FLOOR)
}

fn series_by_integrator<T>(
    items: &[T],
    name: impl Fn(&T) -> &'static str,
    point: impl Fn(&T) -> Option<(f64, f64)>,
) -> Vec<Series> {
    line_names()
        .into_iter()
        .filter_map(|k| {
            let mut pts: Vec<(f64, f64)> = items
                .iter()
                .filter(|i| name(i) == k)
                .filter_map(&point)
                .collect();
            // Bisection points come after the scan: draw every line in x order.
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let (x, y): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
            (!x.is_empty()).then(|| Series::new(k, x, y))
        })
        .collect()
}

/// The charts of one scene: error against cost (force evaluations and wall time), and energy
/// error against dt (the stability cliff). Written into `dir/figures/`.
pub fn study_figures(st: &SystemStudy, dir: &OutDir) -> AppResult<()> {
    let sys = &st.system;
    let name = pair_title(sys);
    let charts: [Chart; 3] = [
        (
            "work_precision_peaks",
            "peak",
            |r| r.errors.peak_error,
            "max relative peak error",
        ),
        (
            "work_precision_arrival",
            "arrival",
            |r| r.errors.arrival_error_rel,
            "max relative arrival-time error",
        ),
        (
            "work_precision_trace",
            "X8Y10 trace",
            |r| r.errors.trace_l2_rel,
            "relative L2 error of the trace",
        ),
    ];
    for (stem, what, err, label) in charts {
        let mut s = series_by_integrator(
            &st.rows,
            |r| r.integrator,
            |r| Some((r.force_evals as f64, floored(err(r)))),
        );
        // The steps `--accuracy` gives, one series per integrator with its points for each
        // accuracy of RULE_ACCURACIES (10⁻³, 10⁻⁴; they lie on the integrator's line).
        for k in line_names() {
            let pts: Vec<&RulePoint> = st
                .rule_points
                .iter()
                .filter(|p| p.row.integrator == k)
                .collect();
            if pts.is_empty() {
                continue;
            }
            // Markers only: the two steps are samples on the integrator's line, not a line.
            s.push(Series::points(
                format!("{k}, --accuracy steps"),
                pts.iter().map(|p| p.row.force_evals as f64).collect(),
                pts.iter().map(|p| floored(err(&p.row))).collect(),
            ));
        }
        let axes = Axes::new(
            format!("{name}: {what} error against cost (target 10⁻³; zeros drawn at 10⁻¹⁶)"),
            "force evaluations",
            label,
        )
        .log_x()
        .log_y();
        profile_plot(
            &dir.staged(&format!("figures/{sys}_{stem}"))?,
            &axes,
            &s,
            true,
        )
        .map_err(viz_err)?;
    }
    let s = series_by_integrator(
        &st.rows,
        |r| r.integrator,
        |r| Some((r.wall_time_s, floored(r.errors.peak_error))),
    );
    let axes = Axes::new(
        format!("{name}: peak error against wall time"),
        "wall time (s)",
        "max relative peak error",
    )
    .log_x()
    .log_y();
    profile_plot(
        &dir.staged(&format!("figures/{sys}_work_precision_wall"))?,
        &axes,
        &s,
        true,
    )
    .map_err(viz_err)?;
    let s = series_by_integrator(
        &st.stability,
        |r| r.integrator,
        |r| {
            r.energy_error
                .map(|e| (r.dt_over_auto, floored(e.min(1.0))))
        },
    );
    // The threshold at which a run is stopped is a line to read against, not data.
    let axes = Axes::new(
        format!("{name}: energy error against dt (errors above 1 drawn at 1)"),
        "dt / automatic dt",
        "relative energy error",
    )
    .log_x()
    .log_y()
    .with_y_ref(STABILITY_ENERGY, "run stopped (1 %)");
    profile_plot(
        &dir.staged(&format!("figures/{sys}_stability"))?,
        &axes,
        &s,
        true,
    )
    .map_err(viz_err)?;
    Ok(())
}

/// `orders.csv` and the two order charts.
pub fn write_orders(points: &[OrderPoint], dir: &OutDir) -> AppResult<()> {
    let mut s = String::from("problem,integrator,dt_s,error,order\n");
    for p in points {
        let o = p.order.map_or(String::new(), |o| format!("{o:.4}"));
        let _ = writeln!(
            s,
            "{},{},{:e},{:e},{o}",
            p.problem, p.integrator, p.dt_s, p.error
        );
    }
    dir.write("orders.csv", s.as_bytes())?;
    // Each problem's error as `spring_error` and `collision_error` define it.
    for (problem, stem, title, error) in [
        (
            "linear spring",
            "orders_spring",
            "Linear spring, 12 periods",
            "phase-space error / amplitude",
        ),
        (
            "hertz collision",
            "orders_hertz",
            "Hertz collision of two steel spheres",
            "position error / peak overlap",
        ),
    ] {
        let sub: Vec<&OrderPoint> = points.iter().filter(|p| p.problem == problem).collect();
        let series =
            series_by_integrator(&sub, |p| p.integrator, |p| Some((p.dt_s, floored(p.error))))
                .into_iter()
                .map(|mut s| {
                    if let Some(o) = fitted_order(points, problem, &s.label) {
                        s.label = format!("{} (order {o:.2})", s.label);
                    }
                    s
                })
                .collect::<Vec<_>>();
        let axes = Axes::new(format!("{title}: error against dt"), "dt (s)", error)
            .log_x()
            .log_y();
        profile_plot(
            &dir.staged(&format!("figures/{stem}"))?,
            &axes,
            &series,
            true,
        )
        .map_err(viz_err)?;
    }
    Ok(())
}

/// One line of the sweep for the table: the row at the automatic step, and the largest step
/// (as a multiple of it) that meets the target for both peaks and arrivals.
fn sweep_summary<'a>(st: &'a SystemStudy, line: &str) -> (Option<&'a Row>, f64) {
    let rows = || st.rows.iter().filter(move |r| r.integrator == line);
    let at_auto = rows().find(|r| r.dt_over_auto == 1.0);
    let ok = rows()
        .filter(|r| r.errors.peak_error <= TARGET && r.errors.arrival_error_rel <= TARGET)
        .map(|r| r.dt_over_auto)
        .fold(0.0, f64::max);
    (at_auto, ok)
}

/// The table printed by the command: per scene and integrator, the largest step meeting the
/// target (from the sweep) and the critical step.
pub fn print_study(studies: &[SystemStudy]) {
    println!(
        "{:<13} {:<9} {:>10} {:>12} {:>12} {:>12} {:>12} {:>11}",
        "system",
        "integr.",
        "auto dt",
        "err@auto pk",
        "err@auto arr",
        "max ok dt/a",
        "crit dt/auto",
        "crit dt/t_c"
    );
    for st in studies {
        for c in &st.critical {
            let (at_auto, ok) = sweep_summary(st, c.integrator);
            println!(
                "{:<13} {:<9} {:>10.3e} {:>12.2e} {:>12.2e} {:>12} {:>12.1} {:>11.3}",
                st.system,
                c.integrator,
                st.auto_dt_s,
                at_auto.map_or(f64::NAN, |r| r.errors.peak_error),
                at_auto.map_or(f64::NAN, |r| r.errors.arrival_error_rel),
                ok,
                c.over_auto,
                c.over_contact_time
            );
        }
        let (at_auto, ok) = sweep_summary(st, VERLET_F32);
        let vs = st.f32_vs_f64.iter().find(|p| p.dt_over_auto == 1.0);
        println!(
            "{:<13} {:<9} {:>10.3e} {:>12.2e} {:>12.2e} {:>12} {:>12} {:>11}   f32-f64 peak {:.1e}, wall f32/f64 {:.2}",
            st.system,
            VERLET_F32,
            st.auto_dt_s,
            at_auto.map_or(f64::NAN, |r| r.errors.peak_error),
            at_auto.map_or(f64::NAN, |r| r.errors.arrival_error_rel),
            ok,
            "-",
            "-",
            vs.map_or(f64::NAN, |p| p.difference.peak_error),
            vs.map_or(f64::NAN, |p| p.wall_time_ratio),
        );
    }
}

/// The table `granular-crystal dt-check` prints.
pub fn print_halving(rows: &[HalvingCheck]) {
    println!(
        "{:<13} {:<8} {:>10} {:>8} {:>12} {:>8} {:>12} {:>12}",
        "system",
        "integr.",
        "dt (s)",
        "w_max dt",
        "max dpeak",
        "sensor",
        "max darrival",
        "max dpeak t"
    );
    for r in rows {
        println!(
            "{:<13} {:<8} {:>10.3e} {:>8.4} {:>12.2e} {:>8} {:>12.2e} {:>12.2e}",
            r.system,
            r.integrator,
            r.dt_s,
            r.omega_dt,
            r.max_peak_change,
            r.worst_point,
            r.max_arrival_change,
            r.max_peak_time_change
        );
        if !r.unpaired.is_empty() {
            println!(
                "  not paired with dt/2's pulse (left out): {}",
                r.unpaired.join(", ")
            );
        }
    }
    println!(
        "(each point's pulse at dt paired by time with its pulse at dt/2: {})",
        crate::analysis::pulse::MATCH_RULE
    );
}

/// `dt_check.csv`: `system,integrator,dt_s,omega_dt,max_peak_change,worst_point,
/// max_arrival_change,max_peak_time_change,unpaired` (`unpaired`: points separated by `;`).
pub fn halving_csv(rows: &[HalvingCheck]) -> String {
    let mut s = String::from(
        "system,integrator,dt_s,omega_dt,max_peak_change,worst_point,max_arrival_change,max_peak_time_change,unpaired\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{:e},{:e},{:e},{},{:e},{:e},{}",
            r.system,
            r.integrator,
            r.dt_s,
            r.omega_dt,
            r.max_peak_change,
            r.worst_point,
            r.max_arrival_change,
            r.max_peak_time_change,
            r.unpaired.join(";")
        );
    }
    s
}

/// A work–precision chart: file stem, what is measured, the error of a row, the axis label.
type Chart = (&'static str, &'static str, fn(&Row) -> f64, &'static str);
