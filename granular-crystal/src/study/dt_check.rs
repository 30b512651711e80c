//! The dt-halving check of the automatic step (`granular-crystal dt-check`, and `dt_check.csv` /
//! `study.json` of `granular-crystal accuracy`): each scene and integrator is run at the automatic
//! step (automatic end time) and again at half that step to the same end time; the check is the
//! largest relative change of the measured points' leading-pulse peaks and arrival times (points
//! with a pulse in both runs). A change far below the 1e-3 target says the automatic step is
//! converged for these observables; it is a self-consistency check, the study's errors against
//! the converged reference ([`crate::study::accuracy`]) are the measurement.
use crate::model::error::AppResult;
use crate::model::scene::IntegratorKind;
use crate::study::accuracy::{Observed, observe};
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;

/// One scene and integrator: how much halving the automatic step moves the results.
#[derive(Debug, Clone, Serialize)]
pub struct HalvingCheck {
    /// Scene.
    pub system: String,
    /// Integrator.
    pub integrator: &'static str,
    /// The automatic step, s.
    pub dt_s: f64,
    /// `ω_max dt`.
    pub omega_dt: f64,
    /// Largest relative change of a peak.
    pub max_peak_change: f64,
    /// The point where it is.
    pub worst_point: String,
    /// Largest relative change of an arrival time.
    pub max_arrival_change: f64,
}

/// Compares a run at the automatic step with one at half of it.
pub fn halving_change(system: &str, coarse: &Observed, fine: &Observed) -> HalvingCheck {
    let (mut dp, mut da) = (0.0f64, 0.0f64);
    let mut worst = String::new();
    for (k, name) in coarse.names.iter().enumerate() {
        if let (Some(a), Some(b), Some(ta), Some(tb)) = (
            coarse.peaks[k],
            fine.peaks[k],
            coarse.arrivals[k],
            fine.arrivals[k],
        ) {
            let rel = ((a - b) / b).abs();
            if rel > dp {
                dp = rel;
                worst = name.clone();
            }
            da = da.max(((ta - tb) / tb).abs());
        }
    }
    HalvingCheck {
        system: system.into(),
        integrator: "",
        dt_s: coarse.dt,
        omega_dt: coarse.omega_max * coarse.dt,
        max_peak_change: dp,
        worst_point: worst,
        max_arrival_change: da,
    }
}

/// The check of one scene (a system name or `"chain"`) and integrator.
pub fn halving_check(system: &str, integrator: IntegratorKind) -> AppResult<HalvingCheck> {
    let coarse = observe(system, integrator, None, None)?;
    let fine = observe(
        system,
        integrator,
        Some(0.5 * coarse.dt),
        Some(coarse.t_end),
    )?;
    Ok(HalvingCheck {
        integrator: integrator.name(),
        ..halving_change(system, &coarse, &fine)
    })
}

/// Every integrator (outer) on every scene (inner), in parallel; rows in that order.
pub fn halving_checks(
    systems: &[&str],
    integrators: &[IntegratorKind],
) -> AppResult<Vec<HalvingCheck>> {
    let cases: Vec<(&str, IntegratorKind)> = integrators
        .iter()
        .flat_map(|&i| systems.iter().map(move |&s| (s, i)))
        .collect();
    cases
        .par_iter()
        .map(|&(s, i)| halving_check(s, i))
        .collect()
}

/// The table `granular-crystal dt-check` prints.
pub fn print_halving(rows: &[HalvingCheck]) {
    println!(
        "{:<13} {:<8} {:>10} {:>8} {:>12} {:>8} {:>12}",
        "system", "integr.", "dt (s)", "w_max dt", "max dpeak", "sensor", "max darrival"
    );
    for r in rows {
        println!(
            "{:<13} {:<8} {:>10.3e} {:>8.4} {:>12.2e} {:>8} {:>12.2e}",
            r.system,
            r.integrator,
            r.dt_s,
            r.omega_dt,
            r.max_peak_change,
            r.worst_point,
            r.max_arrival_change
        );
    }
}

/// `dt_check.csv`: `system,integrator,dt_s,omega_dt,max_peak_change,worst_point,max_arrival_change`.
pub fn halving_csv(rows: &[HalvingCheck]) -> String {
    let mut s = String::from(
        "system,integrator,dt_s,omega_dt,max_peak_change,worst_point,max_arrival_change\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{:e},{:e},{:e},{},{:e}",
            r.system,
            r.integrator,
            r.dt_s,
            r.omega_dt,
            r.max_peak_change,
            r.worst_point,
            r.max_arrival_change
        );
    }
    s
}
