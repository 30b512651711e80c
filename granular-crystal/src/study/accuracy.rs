//! Speed against accuracy: the work–precision study, the stability limits and the convergence
//! orders behind the automatic time step (`granular-crystal accuracy`).
//!
//! **Scenes.** The 20 × 20 crystal of each of the four systems (ideal, default striker speed) and
//! the 1D chain of [`CHAIN_N`](crate::run::observe::CHAIN_N) steel spheres struck at 0.73 m/s.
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
use crate::analysis::accuracy::HalvingCheck;
use crate::analysis::accuracy::*;
use crate::model::accuracy_rule::step_ratio;
use crate::model::error::{AppError, AppResult};
use crate::model::materials::MaterialTable;
use crate::model::precision::Precision;
use crate::model::scene::{IntegratorKind, SYSTEMS};
use crate::report::accuracy::{accuracy_csv, stability_csv, study_figures, write_orders};
use crate::report::output::OutDir;
use crate::run::observe::{observe, observe_at};
use dem_core::DemError;

/// The reference step is the automatic step divided by this.
pub const REFERENCE_DIVISOR: f64 = 8.0;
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
    let mut rule_points = Vec::new();
    for accuracy in RULE_ACCURACIES {
        for integrator in IntegratorKind::ALL {
            let f = step_ratio(integrator.name(), accuracy);
            let o = observe(system, integrator, Some(f * auto_dt), t_end)?;
            rule_points.push(RulePoint {
                accuracy,
                row: Row {
                    system: system.into(),
                    integrator: integrator.name(),
                    dt_s: o.dt,
                    dt_over_auto: f,
                    force_evals: o.force_evals,
                    wall_time_s: o.wall_time_s,
                    errors: compare(&o, &reference),
                    energy_error: o.energy_error,
                },
            });
        }
    }
    Ok(SystemStudy {
        rule_points,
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
        crate::report::accuracy::halving_csv(&checks).as_bytes(),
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
