//! The dt-halving check of the automatic step (`granular-crystal dt-check`, and `dt_check.csv` /
//! `study.json` of `granular-crystal accuracy`): each scene and integrator is run at the automatic
//! step (automatic end time) and again at half that step to the same end time; the check is the
//! largest relative change of the measured points' leading-pulse peaks and arrival times (points
//! with a pulse in both runs). A change far below the 1e-3 target says the automatic step is
//! converged for these observables; it is a self-consistency check, the study's errors against
//! the converged reference ([`crate::study::accuracy`]) are the measurement.
use crate::analysis::accuracy::{HalvingCheck, halving_change};
use crate::model::error::AppResult;
use crate::model::lead::LeadChoice;
use crate::model::precision::Precision;
use crate::model::scene::IntegratorKind;
use crate::run::observe::observe_with;
use rayon::prelude::*;

/// The check of one scene (a system name or `"chain"`) and integrator.
pub fn halving_check(system: &str, integrator: IntegratorKind) -> AppResult<HalvingCheck> {
    halving_check_with(system, integrator, LeadChoice::default())
}

/// [`halving_check`] with the leading pulse (of the dt/2 run, the reference) chosen by `lead`;
/// the coarse run's pulse is paired with it by time.
pub fn halving_check_with(
    system: &str,
    integrator: IntegratorKind,
    lead: LeadChoice,
) -> AppResult<HalvingCheck> {
    let f64 = Precision::F64;
    let coarse = observe_with(system, integrator, f64, None, None, lead)?;
    let fine = observe_with(
        system,
        integrator,
        f64,
        Some(0.5 * coarse.dt),
        Some(coarse.t_end),
        lead,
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
    halving_checks_with(systems, integrators, LeadChoice::default())
}

/// [`halving_checks`] with the leading pulse chosen by `lead`.
pub fn halving_checks_with(
    systems: &[&str],
    integrators: &[IntegratorKind],
    lead: LeadChoice,
) -> AppResult<Vec<HalvingCheck>> {
    let cases: Vec<(&str, IntegratorKind)> = integrators
        .iter()
        .flat_map(|&i| systems.iter().map(move |&s| (s, i)))
        .collect();
    cases
        .par_iter()
        .map(|&(s, i)| halving_check_with(s, i, lead))
        .collect()
}
