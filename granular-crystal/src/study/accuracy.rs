//! Speed against accuracy: the work–precision study, the stability limits and the convergence
//! orders behind the automatic time step (`granular-crystal accuracy`).
//!
//! **Scenes.** The 20 × 20 crystal of each of the four systems (ideal, default striker speed) and
//! the 1D chain of [`CHAIN_N`] steel spheres struck at 0.73 m/s.
//!
//! **Reference.** Each scene is run once with RK4 at `dt_auto / REFERENCE_DIVISOR` (a much smaller
//! step, not Richardson extrapolation: the peaks' parabola refinement and the arrival-time
//! interpolation are not smooth functions of dt, so extrapolation is not safe). Its own error is
//! estimated from the RK4 run at twice its step: with the measured order `p ≈ 3` on Hertz contact
//! the reference's error is about that run's error / (2^p − 1); `study.json` reports both.
//!
//! **Measured** at each step, against the reference: `peak_error`, the largest relative error of
//! the sensors' leading-pulse peaks (crystal: the 11 sensors of Fig. 1; chain: the contact-force
//! peaks over the measuring stretch `n/3..=2n/3`); `arrival_error_s`, the largest absolute error of
//! their arrival times (and `arrival_error_rel`, relative to the reference arrival time);
//! `trace_l2_rel`, the L2 error of one trace (X8Y10's `|a|`; the chain's force at contact `2n/3`)
//! on the coarse run's samples, which are also reference samples because every step is the
//! reference step times a power of two; `energy_error`, the run's largest `|E − E₀|/|E₀|`. Cost:
//! `force_evals` (steps × evaluations per step) and `wall_time_s` (the time loop alone; runs are
//! made one after another so that they do not share cores).
//!
//! **Precision.** Verlet is also swept with its contact forces in f32, in displacement form
//! ([`crate::model::precision`]): the `verlet-f32` line of the work–precision charts, and in
//! `study.json` its difference from f64 Verlet at the same step (`f32_vs_f64`, the precision's own
//! effect) with the ratio of wall times.
//!
//! **dt-halving check.** Per integrator the automatic step against half of it, as
//! `granular-crystal dt-check` does ([`crate::study::dt_check`]): `dt_check.csv`, `study.json`.
//!
//! **Stability.** For each integrator the step is raised from `dt_auto` (×1, 2, 4, 8, 12, 16, 24, …)
//! until a run fails (an energy change beyond ±1 % at a check stops it with
//! [`dem_core::DemError::Unstable`], or the state turns non-finite, or it completes with a final
//! energy error above [`STABILITY_ENERGY`]); the
//! critical step is then bisected (geometrically) between the last good and the first failed one.
use crate::analysis::pulse::leading_pulse;
use crate::model::error::{AppError, AppResult};
use crate::model::materials::MaterialTable;
use crate::model::precision::Precision;
use crate::model::scene::{IntegratorKind, SYSTEMS, Scene};
use crate::report::output::OutDir;
use crate::run::chain::{ChainSpec, run_chain};
use crate::run::crystal::run_crystal;
use crate::study::dt_check::HalvingCheck;
use dem_core::DemError;
use dem_viz::{Axes, Series, VizError, profile_plot};
use serde::Serialize;
use std::fmt::Write as _;

/// The accuracy target: relative error of peaks and arrival times.
pub const TARGET: f64 = 1e-3;
/// The reference step is the automatic step divided by this.
pub const REFERENCE_DIVISOR: f64 = 8.0;
/// A completed run whose energy error exceeds this counts as failed in the stability scan.
pub const STABILITY_ENERGY: f64 = 1e-2;
/// Spheres in the study's chain.
pub const CHAIN_N: usize = 40;
/// The steps of the accuracy sweep, as multiples of the automatic step (powers of two, so that
/// every sample time is a reference sample time).
pub const SWEEP: [f64; 7] = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0];
/// The multiples of the automatic step tried by the stability scan (before bisection).
pub const STABILITY_SCAN: [f64; 14] = [
    1.0, 2.0, 4.0, 8.0, 12.0, 16.0, 24.0, 32.0, 48.0, 64.0, 96.0, 128.0, 192.0, 256.0,
];

/// The scenes of the study: the four systems, then `"chain"`.
pub fn study_systems() -> Vec<&'static str> {
    SYSTEMS.iter().map(|s| s.0).chain(["chain"]).collect()
}

/// What one run gave.
#[derive(Debug, Clone)]
pub struct Observed {
    /// Step, s.
    pub dt: f64,
    /// End time, s.
    pub t_end: f64,
    /// Steps × evaluations per step.
    pub force_evals: u64,
    /// Wall time of the time loop, s.
    pub wall_time_s: f64,
    /// Largest relative energy error.
    pub energy_error: f64,
    /// Per measured point: the leading-pulse peak (m/s² or N).
    pub peaks: Vec<Option<f64>>,
    /// Per measured point: the arrival time, s.
    pub arrivals: Vec<Option<f64>>,
    /// The watched trace, one sample per step.
    pub trace: Vec<f64>,
    /// The automatic step of the scene, s.
    pub auto_dt: f64,
    /// Shortest binary contact time, s.
    pub t_contact_min: f64,
    /// Largest contact frequency at the striker speed, rad/s.
    pub omega_max: f64,
    /// Per measured point: its name (a sensor, or `contact c` of the chain).
    pub names: Vec<String>,
}

/// Runs `system` with `integrator` at step `dt` (automatic when `None`) to `t_end` (automatic
/// when `None`; the chain always uses its own stopping rule), contact forces in f64.
pub fn observe(
    system: &str,
    integrator: IntegratorKind,
    dt: Option<f64>,
    t_end: Option<f64>,
) -> AppResult<Observed> {
    observe_at(system, integrator, Precision::F64, dt, t_end)
}

/// [`observe`] with the contact forces at `precision`.
pub fn observe_at(
    system: &str,
    integrator: IntegratorKind,
    precision: Precision,
    dt: Option<f64>,
    t_end: Option<f64>,
) -> AppResult<Observed> {
    let evals = u64::from(dem_core::Integrator::evaluations_per_step(
        &integrator.build(),
    ));
    if system == "chain" {
        let table = MaterialTable::default();
        let spec = ChainSpec {
            n: CHAIN_N,
            material_name: "steel".into(),
            material: table.get("material", "steel")?,
            radius: 19.05e-3 / 2.0,
            velocity: 0.73,
            integrator,
            dt,
            precision,
        };
        let r = run_chain(&spec, None)?;
        let (mut peaks, mut arrivals) = (Vec::new(), Vec::new());
        for c in r.contacts[0]..=r.contacts[1] {
            let f: Vec<f64> = r.forces.iter().map(|f| f[c]).collect();
            let p = leading_pulse(&r.times, &f);
            peaks.push(p.map(|p| p.peak));
            arrivals.push(p.map(|p| p.arrival_time));
        }
        return Ok(Observed {
            dt: r.dt,
            t_end: r.t_end,
            force_evals: r.steps * evals,
            wall_time_s: r.wall_time_s,
            energy_error: r.energy_error,
            peaks,
            arrivals,
            trace: r.forces.iter().map(|f| f[r.contacts[1]]).collect(),
            auto_dt: r.scales.dt,
            t_contact_min: r.scales.t_contact_min,
            omega_max: r.scales.omega_max,
            names: (r.contacts[0]..=r.contacts[1])
                .map(|c| format!("contact {c}"))
                .collect(),
        });
    }
    let mut s = Scene::for_system(system)?.resolve()?;
    s.integrator = integrator;
    s.precision = precision;
    s.dt = dt;
    s.t_end = t_end;
    s.figures = false;
    let r = run_crystal(&s, None, None)?;
    let watched = r.sensor("X8Y10").unwrap_or(0);
    let (ax, ay) = &r.traces[watched];
    Ok(Observed {
        dt: r.dt,
        t_end: r.t_end,
        force_evals: r.steps * evals,
        wall_time_s: r.wall_time_s,
        energy_error: r.energy_error,
        peaks: r.pulses.iter().map(|p| p.map(|p| p.peak)).collect(),
        arrivals: r.pulses.iter().map(|p| p.map(|p| p.arrival_time)).collect(),
        trace: ax.iter().zip(ay).map(|(x, y)| x.hypot(*y)).collect(),
        auto_dt: r.scales.dt,
        t_contact_min: r.scales.t_contact_min,
        omega_max: r.scales.omega_max,
        names: r.scene.sensors.iter().map(|p| p.name.clone()).collect(),
    })
}

/// Errors of one run against the reference.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Errors {
    /// Largest relative peak error.
    pub peak_error: f64,
    /// Largest absolute arrival-time error, s.
    pub arrival_error_s: f64,
    /// Largest arrival-time error relative to the reference arrival time.
    pub arrival_error_rel: f64,
    /// Relative L2 error of the watched trace on the coarse samples (NaN-free: 0 when not comparable).
    pub trace_l2_rel: f64,
}

/// Compares `run` with `reference`. A point with a pulse in one run and none in the other counts
/// as a relative error of 1 (the pulse was lost).
pub fn compare(run: &Observed, reference: &Observed) -> Errors {
    let mut e = Errors {
        peak_error: 0.0,
        arrival_error_s: 0.0,
        arrival_error_rel: 0.0,
        trace_l2_rel: 0.0,
    };
    for k in 0..reference.peaks.len() {
        match (run.peaks[k], reference.peaks[k]) {
            (Some(a), Some(b)) => e.peak_error = e.peak_error.max(((a - b) / b).abs()),
            (None, None) => {}
            _ => e.peak_error = e.peak_error.max(1.0),
        }
        match (run.arrivals[k], reference.arrivals[k]) {
            (Some(a), Some(b)) => {
                e.arrival_error_s = e.arrival_error_s.max((a - b).abs());
                e.arrival_error_rel = e.arrival_error_rel.max(((a - b) / b).abs());
            }
            (None, None) => {}
            _ => e.arrival_error_rel = e.arrival_error_rel.max(1.0),
        }
    }
    let ratio = run.dt / reference.dt;
    let stride = ratio.round() as usize;
    if stride >= 1 && (ratio - stride as f64).abs() < 1e-9 * ratio {
        let (mut num, mut den) = (0.0, 0.0);
        for (j, a) in run.trace.iter().enumerate() {
            if let Some(b) = reference.trace.get(j * stride) {
                num += (a - b) * (a - b);
                den += b * b;
            }
        }
        if den > 0.0 {
            e.trace_l2_rel = (num / den).sqrt();
        }
    }
    e
}

/// One row of `accuracy.csv`.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Scene.
    pub system: String,
    /// Integrator name.
    pub integrator: &'static str,
    /// Step, s.
    pub dt_s: f64,
    /// Step over the automatic step.
    pub dt_over_auto: f64,
    /// Force evaluations.
    pub force_evals: u64,
    /// Wall time, s.
    pub wall_time_s: f64,
    /// Errors against the reference.
    pub errors: Errors,
    /// Largest relative energy error.
    pub energy_error: f64,
}

/// One run of the stability scan.
#[derive(Debug, Clone, Serialize)]
pub struct StabilityRow {
    /// Scene.
    pub system: String,
    /// Integrator.
    pub integrator: &'static str,
    /// Step over the automatic step.
    pub dt_over_auto: f64,
    /// Step, s.
    pub dt_s: f64,
    /// Energy error of a completed run, or the size of the change at which an unstable run was stopped
    /// (`None` when it was not finite).
    pub energy_error: Option<f64>,
    /// `"ok"`, `"unstable"`, `"non-finite"`, `"energy"` (completed above [`STABILITY_ENERGY`]) or
    /// `"failed"` (another error, e.g. no pulse found).
    pub status: &'static str,
}

/// The critical step of one integrator on one scene.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Critical {
    /// Integrator.
    pub integrator: &'static str,
    /// Largest step that passed, over the automatic step.
    pub over_auto: f64,
    /// The same over the shortest binary contact time.
    pub over_contact_time: f64,
    /// The critical step, s.
    pub dt_s: f64,
}

/// The whole study of one scene.
#[derive(Debug, Clone, Serialize)]
pub struct SystemStudy {
    /// Scene.
    pub system: String,
    /// The automatic step, s.
    pub auto_dt_s: f64,
    /// Shortest binary contact time, s.
    pub t_contact_min_s: f64,
    /// The fixed end time of the crystal runs, s (the chain uses its stopping rule).
    pub t_end_s: f64,
    /// The reference step, s.
    pub reference_dt_s: f64,
    /// Errors of RK4 at twice the reference step, against the reference.
    pub reference_check: Errors,
    /// Work–precision rows.
    pub rows: Vec<Row>,
    /// Stability scan.
    pub stability: Vec<StabilityRow>,
    /// Critical steps.
    pub critical: Vec<Critical>,
    /// Verlet with f32 contact forces against Verlet in f64 at the same steps.
    pub f32_vs_f64: Vec<PrecisionRow>,
    /// The dt-halving check of the automatic step ([`crate::study::dt_check`]), per integrator.
    pub dt_check: Vec<HalvingCheck>,
}

/// The chart label of Verlet with f32 contact forces (displacement form).
pub const VERLET_F32: &str = "verlet-f32";

/// The lines of the work–precision charts: each integrator, then Verlet in f32.
pub fn line_names() -> Vec<&'static str> {
    IntegratorKind::ALL
        .iter()
        .map(|k| k.name())
        .chain([VERLET_F32])
        .collect()
}

/// Verlet in f32 against Verlet in f64 at one step: the precision's own effect, separated from
/// the time-stepping error both share.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct PrecisionRow {
    /// Step over the automatic step.
    pub dt_over_auto: f64,
    /// f32 against f64 (both Verlet, same step).
    pub difference: Errors,
    /// Wall time of the f32 run over that of the f64 run (whole time loop, one run each).
    pub wall_time_ratio: f64,
}

fn status_of(r: &AppResult<Observed>) -> (&'static str, Option<f64>) {
    match r {
        Ok(o) if o.energy_error > STABILITY_ENERGY => ("energy", Some(o.energy_error)),
        Ok(o) => ("ok", Some(o.energy_error)),
        Err(AppError::Run(DemError::Unstable { energy_change, .. })) => (
            "unstable",
            energy_change.is_finite().then_some(energy_change.abs()),
        ),
        Err(AppError::Run(DemError::NonFiniteState { .. })) => ("non-finite", None),
        Err(_) => ("failed", None),
    }
}

/// Runs the stability scan of one integrator; returns the runs and the critical step (over auto).
fn stability_scan(
    system: &str,
    integrator: IntegratorKind,
    auto_dt: f64,
    t_end: Option<f64>,
) -> (Vec<StabilityRow>, f64) {
    let mut rows = Vec::new();
    let mut run = |factor: f64| {
        let r = observe(system, integrator, Some(factor * auto_dt), t_end);
        let (status, energy_error) = status_of(&r);
        rows.push(StabilityRow {
            system: system.into(),
            integrator: integrator.name(),
            dt_over_auto: factor,
            dt_s: factor * auto_dt,
            energy_error,
            status,
        });
        status == "ok"
    };
    let mut good = 0.0;
    let mut bad = None;
    for f in STABILITY_SCAN {
        if run(f) {
            good = f;
        } else {
            bad = Some(f);
            break;
        }
    }
    if let Some(mut b) = bad {
        for _ in 0..4 {
            let mid = f64::sqrt(good * b);
            if run(mid) {
                good = mid;
            } else {
                b = mid;
            }
        }
    }
    (rows, good)
}

/// The study of one scene (`"chain"` or a system name).
pub fn study_system(system: &str, sweep: &[f64]) -> AppResult<SystemStudy> {
    let probe = observe(system, IntegratorKind::Verlet, None, None)?;
    let auto_dt = probe.auto_dt;
    // A fixed end time for the crystal, a whole number of the coarsest step.
    let coarsest = sweep.iter().cloned().fold(1.0, f64::max) * auto_dt;
    let t_end = (system != "chain").then(|| (probe.t_end / coarsest).ceil() * coarsest);
    let ref_dt = auto_dt / REFERENCE_DIVISOR;
    let reference = observe(system, IntegratorKind::Rk4, Some(ref_dt), t_end)?;
    let check = observe(system, IntegratorKind::Rk4, Some(2.0 * ref_dt), t_end)?;
    let reference_check = compare(&check, &reference);
    let mut rows = Vec::new();
    let mut stability = Vec::new();
    let mut critical = Vec::new();
    let mut dt_check = Vec::new();
    // Verlet's f64 runs, kept for the f32 comparison.
    let mut verlet_runs = Vec::new();
    for integrator in IntegratorKind::ALL {
        let run = |f: f64| {
            let dt = f * auto_dt;
            // RK4 at twice the reference step was just run as the check.
            if integrator == IntegratorKind::Rk4 && (dt - 2.0 * ref_dt).abs() < 1e-12 * dt {
                Ok(check.clone())
            } else {
                observe(system, integrator, Some(dt), t_end)
            }
        };
        for &f in sweep {
            // Failed runs appear in the stability scan only: no NaN rows.
            if let Ok(o) = run(f) {
                if integrator == IntegratorKind::Verlet {
                    verlet_runs.push(o.clone());
                }
                rows.push(Row {
                    system: system.into(),
                    integrator: integrator.name(),
                    dt_s: o.dt,
                    dt_over_auto: f,
                    force_evals: o.force_evals,
                    wall_time_s: o.wall_time_s,
                    errors: compare(&o, &reference),
                    energy_error: o.energy_error,
                });
            }
        }
        dt_check.push(crate::study::dt_check::halving_check(system, integrator)?);
        let (s, good) = stability_scan(system, integrator, auto_dt, t_end);
        stability.extend(s);
        critical.push(Critical {
            integrator: integrator.name(),
            over_auto: good,
            over_contact_time: good * auto_dt / probe.t_contact_min,
            dt_s: good * auto_dt,
        });
    }
    let mut f32_vs_f64 = Vec::new();
    for &f in sweep {
        let Ok(o) = observe_at(
            system,
            IntegratorKind::Verlet,
            Precision::F32,
            Some(f * auto_dt),
            t_end,
        ) else {
            continue;
        };
        if let Some(v) = verlet_runs
            .iter()
            .find(|v| (v.dt - o.dt).abs() < 1e-12 * o.dt)
        {
            f32_vs_f64.push(PrecisionRow {
                dt_over_auto: f,
                difference: compare(&o, v),
                wall_time_ratio: o.wall_time_s / v.wall_time_s,
            });
        }
        rows.push(Row {
            system: system.into(),
            integrator: VERLET_F32,
            dt_s: o.dt,
            dt_over_auto: f,
            force_evals: o.force_evals,
            wall_time_s: o.wall_time_s,
            errors: compare(&o, &reference),
            energy_error: o.energy_error,
        });
    }
    Ok(SystemStudy {
        system: system.into(),
        auto_dt_s: auto_dt,
        t_contact_min_s: probe.t_contact_min,
        t_end_s: t_end.unwrap_or(reference.t_end),
        reference_dt_s: ref_dt,
        reference_check,
        rows,
        stability,
        critical,
        f32_vs_f64,
        dt_check,
    })
}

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

/// log10 of positive values, with a floor (exact zeros happen when a run equals the reference).
fn lg(v: f64) -> f64 {
    v.max(1e-16).log10()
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

/// A work–precision chart: file stem, what is measured, the error of a row, the axis label.
type Chart = (&'static str, &'static str, fn(&Row) -> f64, &'static str);

/// The charts of one scene: error against cost (force evaluations and wall time), and energy
/// error against dt (the stability cliff). Written into `dir/figures/`.
pub fn study_figures(st: &SystemStudy, dir: &OutDir) -> AppResult<()> {
    let sys = &st.system;
    let charts: [Chart; 3] = [
        (
            "work_precision_peaks",
            "peak",
            |r| r.errors.peak_error,
            "log10 max relative peak error",
        ),
        (
            "work_precision_arrival",
            "arrival",
            |r| r.errors.arrival_error_rel,
            "log10 max relative arrival-time error",
        ),
        (
            "work_precision_trace",
            "X8Y10 trace",
            |r| r.errors.trace_l2_rel,
            "log10 relative L2 error of the trace",
        ),
    ];
    for (stem, what, err, label) in charts {
        let s = series_by_integrator(
            &st.rows,
            |r| r.integrator,
            |r| Some((lg(r.force_evals as f64), lg(err(r)))),
        );
        let axes = Axes::new(
            format!("{sys}: {what} error against cost (target 1e-3 = -3)"),
            "log10 force evaluations",
            label,
        );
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
        |r| Some((lg(r.wall_time_s), lg(r.errors.peak_error))),
    );
    let axes = Axes::new(
        format!("{sys}: peak error against wall time"),
        "log10 wall time (s)",
        "log10 max relative peak error",
    );
    profile_plot(
        &dir.staged(&format!("figures/{sys}_work_precision_wall"))?,
        &axes,
        &s,
        true,
    )
    .map_err(viz_err)?;
    let mut s = series_by_integrator(
        &st.stability,
        |r| r.integrator,
        |r| r.energy_error.map(|e| (lg(r.dt_over_auto), lg(e.min(1.0)))),
    );
    let x_max = s
        .iter()
        .flat_map(|s| s.x.iter().copied())
        .fold(0.0, f64::max);
    s.push(Series::new(
        "run stopped (1 %)",
        vec![0.0, x_max],
        vec![lg(STABILITY_ENERGY); 2],
    ));
    let axes = Axes::new(
        format!("{sys}: energy error against dt (errors above 1 drawn at 1)"),
        "log10 (dt / automatic dt)",
        "log10 relative energy error",
    );
    profile_plot(
        &dir.staged(&format!("figures/{sys}_stability"))?,
        &axes,
        &s,
        true,
    )
    .map_err(viz_err)?;
    Ok(())
}

/// One point of the order study.
#[derive(Debug, Clone, Serialize)]
pub struct OrderPoint {
    /// `"linear spring"` or `"hertz collision"`.
    pub problem: &'static str,
    /// Integrator.
    pub integrator: &'static str,
    /// Step, s.
    pub dt_s: f64,
    /// Error (see [`spring_error`], [`collision_error`]).
    pub error: f64,
    /// `log2(error(2 dt) / error(dt))`, from the second point on.
    pub order: Option<f64>,
}

fn two_spheres(
    v0: f64,
    gap: f64,
    law: impl dem_core::Contact + 'static,
) -> AppResult<(dem_core::State, dem_core::ForceModel, f64)> {
    use dem_core::{Body, SystemBuilder, Vec2};
    let steel = MaterialTable::default().get("material", "steel")?;
    let r = 19.05e-3 / 2.0;
    let s = Body::sphere(r, steel).map_err(AppError::Model)?;
    let mut b = SystemBuilder::new();
    b.add_particle(s, Vec2::zeros(), Vec2::new(v0, 0.0), 0)
        .map_err(AppError::Model)?;
    b.add_particle(s, Vec2::new(2.0 * r + gap, 0.0), Vec2::zeros(), 0)
        .map_err(AppError::Model)?;
    b.add_contacts(law, &[[0, 1]]).map_err(AppError::Model)?;
    let (state, model) = b.build();
    Ok((state, model, s.mass))
}

fn run_to(
    integrator: IntegratorKind,
    state: dem_core::State,
    model: dem_core::ForceModel,
    dt: f64,
    t_end: f64,
) -> AppResult<dem_core::State> {
    let mut sim =
        dem_core::Simulation::new(state, model, integrator.build(), dt).map_err(AppError::Model)?;
    sim.run((t_end / dt).round() as u64, &mut ())
        .map_err(AppError::Run)?;
    Ok(sim.into_parts().0)
}

/// The linear spring `k = 1e6 N/m` between two steel spheres, one striking the other at 0.5 m/s,
/// after 12 periods: the error of `(δ, δ̇/ω)` against the exact harmonic motion, relative to the
/// amplitude. `dt` must divide the end time; [`orders`] takes care of that.
pub fn spring_error(integrator: IntegratorKind, dt: f64, t_end: f64) -> AppResult<f64> {
    let (k, v0) = (1e6, 0.5);
    let law = dem_contacts::LinearSpring::new(k).map_err(AppError::Model)?;
    let (state, model, m) = two_spheres(v0, 0.0, law)?;
    let w = (k / (0.5 * m)).sqrt();
    let st = run_to(integrator, state, model, dt, t_end)?;
    let d = 2.0 * (19.05e-3 / 2.0) - (st.pos()[1] - st.pos()[0]).norm();
    let rate = st.vel()[0].x - st.vel()[1].x;
    let t = st.time();
    let amp = v0 / w;
    Ok(
        ((d - amp * (w * t).sin()).powi(2) + ((rate - v0 * (w * t).cos()) / w).powi(2)).sqrt()
            / amp,
    )
}

/// `∫₀¹ dx / √(1 − x^{5/2})`, the Hertz contact-time integral (`t_c = 2 δ_max I / v`), by
/// Simpson's rule after `x = 1 − u²`, which removes the end-point singularity.
pub fn hertz_time_integral() -> f64 {
    let f = |u: f64| {
        if u == 0.0 {
            2.0 / 2.5f64.sqrt()
        } else {
            2.0 * u / (1.0 - (1.0 - u * u).powf(2.5)).sqrt()
        }
    };
    let n = 20_000;
    let h = 1.0 / n as f64;
    let mut s = f(0.0) + f(1.0);
    for i in 1..n {
        s += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

/// A head-on Hertz collision of two steel spheres at 0.73 m/s: the error of the struck sphere's
/// position after the collision, relative to the peak overlap, against the exact motion (the
/// spheres exchange velocities after the contact time), as the largest over 8 phases of the
/// contact onset within a step (the onset's position inside a step changes the error's
/// coefficient erratically; only the envelope has a clean order).
pub fn collision_error(integrator: IntegratorKind, dt: f64) -> AppResult<f64> {
    use dem_contacts::{Hertz, TensionCutoff, k_sphere_sphere};
    let v0 = 0.73;
    let r = 19.05e-3 / 2.0;
    let steel = MaterialTable::default().get("material", "steel")?;
    let k = k_sphere_sphere(steel.effective_modulus(&steel), r, r);
    let t_end = 1.2e-4;
    let mut worst: f64 = 0.0;
    for j in 0..8 {
        let gap = v0 * dt * j as f64 / 8.0;
        let (state, model, m) = two_spheres(v0, gap, TensionCutoff(Hertz))?;
        let d_max = crate::model::timestep::peak_overlap(k, 0.5 * m, v0);
        let t_c = 2.0 * d_max / v0 * hertz_time_integral();
        let st = run_to(integrator, state, model, dt, t_end)?;
        let t_on = gap / v0;
        let x1 = 2.0 * r + gap + 0.5 * v0 * t_c + v0 * (st.time() - t_on - t_c);
        worst = worst.max((st.pos()[1].x - x1).abs() / d_max);
    }
    Ok(worst)
}

/// Orders of every integrator on both problems: the spring at `ω dt = 0.2 / 2^i` (i = 0..4), the
/// collision at `dt = 0.8 µs / 2^i` (i = 0..4; 80 to 1,300 steps per contact; below that RK4's
/// error reaches the rounding floor of the positions, ~1e-9 of the peak overlap).
pub fn orders() -> AppResult<Vec<OrderPoint>> {
    let mut out = Vec::new();
    let m = dem_core::Body::sphere(
        19.05e-3 / 2.0,
        MaterialTable::default().get("material", "steel")?,
    )
    .map_err(AppError::Model)?
    .mass;
    let w = (1e6 / (0.5 * m)).sqrt();
    let spring_dts: Vec<f64> = (0..5).map(|i| 0.2 / w / 2f64.powi(i)).collect();
    let t_end = (12.0 * std::f64::consts::TAU / w / spring_dts[0]).round() * spring_dts[0];
    let hertz_dts: Vec<f64> = (0..5).map(|i| 8e-7 / 2f64.powi(i)).collect();
    for integrator in IntegratorKind::ALL {
        for (problem, dts) in [
            ("linear spring", &spring_dts),
            ("hertz collision", &hertz_dts),
        ] {
            let mut prev: Option<f64> = None;
            for &dt in dts {
                let error = if problem == "linear spring" {
                    spring_error(integrator, dt, t_end)?
                } else {
                    collision_error(integrator, dt)?
                };
                out.push(OrderPoint {
                    problem,
                    integrator: integrator.name(),
                    dt_s: dt,
                    error,
                    order: prev.map(|p| (p / error).log2()),
                });
                prev = Some(error);
            }
        }
    }
    Ok(out)
}

/// Least-squares slope of `log error` against `log dt` for one problem and integrator.
pub fn fitted_order(points: &[OrderPoint], problem: &str, integrator: &str) -> Option<f64> {
    let (x, y): (Vec<f64>, Vec<f64>) = points
        .iter()
        .filter(|p| p.problem == problem && p.integrator == integrator && p.error > 0.0)
        .map(|p| (p.dt_s.ln(), p.error.ln()))
        .unzip();
    if x.len() < 2 {
        return None;
    }
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    Some(sxy / sxx)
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
    for (problem, stem) in [
        ("linear spring", "orders_spring"),
        ("hertz collision", "orders_hertz"),
    ] {
        let sub: Vec<&OrderPoint> = points.iter().filter(|p| p.problem == problem).collect();
        let series =
            series_by_integrator(&sub, |p| p.integrator, |p| Some((lg(p.dt_s), lg(p.error))))
                .into_iter()
                .map(|mut s| {
                    if let Some(o) = fitted_order(points, problem, &s.label) {
                        s.label = format!("{} (order {o:.2})", s.label);
                    }
                    s
                })
                .collect::<Vec<_>>();
        let axes = Axes::new(
            format!("{problem}: error against dt"),
            "log10 dt (s)",
            "log10 error",
        );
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

/// Options of the `accuracy` command.
#[derive(Debug, Clone)]
pub struct AccuracyOptions {
    /// Scenes (names from [`study_systems`]).
    pub systems: Vec<String>,
    /// The sweep, as multiples of the automatic step.
    pub sweep: Vec<f64>,
    /// Also measure the orders (linear spring, Hertz collision).
    pub orders: bool,
}

/// Runs the study and writes `accuracy.csv`, `stability.csv`, `study.json`, `orders.csv` and
/// `figures/` into `dir` (all or nothing). Returns the studies.
pub fn run_accuracy(opts: &AccuracyOptions, dir: OutDir) -> AppResult<Vec<SystemStudy>> {
    for s in &opts.systems {
        if !study_systems().contains(&s.as_str()) {
            return Err(AppError::invalid("--system", s, study_systems().join(", ")));
        }
    }
    let mut studies = Vec::new();
    for s in &opts.systems {
        let st = study_system(s, &opts.sweep)?;
        study_figures(&st, &dir)?;
        studies.push(st);
    }
    dir.write("accuracy.csv", accuracy_csv(&studies).as_bytes())?;
    dir.write("stability.csv", stability_csv(&studies).as_bytes())?;
    let checks: Vec<HalvingCheck> = studies.iter().flat_map(|s| s.dt_check.clone()).collect();
    dir.write(
        "dt_check.csv",
        crate::study::dt_check::halving_csv(&checks).as_bytes(),
    )?;
    let orders = if opts.orders {
        let o = orders()?;
        write_orders(&o, &dir)?;
        Some(o)
    } else {
        None
    };
    let json = serde_json::json!({
        "target_relative": TARGET,
        "reference": format!("RK4 at auto dt / {REFERENCE_DIVISOR}; reference_check = RK4 at twice that step against it"),
        "studies": studies.iter().map(|s| serde_json::json!({
            "system": s.system, "auto_dt_s": s.auto_dt_s, "t_contact_min_s": s.t_contact_min_s,
            "t_end_s": s.t_end_s, "reference_dt_s": s.reference_dt_s,
            "reference_check": s.reference_check, "critical": s.critical,
            "dt_check": s.dt_check, "f32_vs_f64": s.f32_vs_f64,
        })).collect::<Vec<_>>(),
        "dt_check": "per integrator: the automatic step against half of it, same end time (as `granular-crystal dt-check`): largest relative change of a peak and of an arrival time",
        "f32_vs_f64": "verlet-f32 (contact forces in f32, displacement form) against verlet (f64) at the same step: the precision's own effect; wall_time_ratio = f32 / f64 wall time of the whole time loop",
        "orders": orders.as_ref().map(|o| IntegratorKind::ALL.iter().map(|k| serde_json::json!({
            "integrator": k.name(),
            "linear_spring": fitted_order(o, "linear spring", k.name()),
            "hertz_collision": fitted_order(o, "hertz collision", k.name()),
        })).collect::<Vec<_>>()),
    });
    dir.write(
        "study.json",
        serde_json::to_string_pretty(&json)
            .expect("serialisable")
            .as_bytes(),
    )?;
    dir.commit()?;
    Ok(studies)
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
            let rows: Vec<&Row> = st
                .rows
                .iter()
                .filter(|r| r.integrator == c.integrator)
                .collect();
            let at_auto = rows.iter().find(|r| r.dt_over_auto == 1.0);
            let ok = rows
                .iter()
                .filter(|r| r.errors.peak_error <= TARGET && r.errors.arrival_error_rel <= TARGET)
                .map(|r| r.dt_over_auto)
                .fold(0.0, f64::max);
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
        let rows: Vec<&Row> = st
            .rows
            .iter()
            .filter(|r| r.integrator == VERLET_F32)
            .collect();
        let at_auto = rows.iter().find(|r| r.dt_over_auto == 1.0);
        let ok = rows
            .iter()
            .filter(|r| r.errors.peak_error <= TARGET && r.errors.arrival_error_rel <= TARGET)
            .map(|r| r.dt_over_auto)
            .fold(0.0, f64::max);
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
