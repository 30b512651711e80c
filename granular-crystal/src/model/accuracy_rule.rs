//! A time step from a stated accuracy: `--accuracy TOL` and `[run] accuracy`, the relative error
//! allowed on leading-pulse peaks (and arrival times), and `--integrator auto`.
//!
//! **The error model.** The work–precision study (`granular-crystal accuracy --out DIR`, all five
//! scenes, steps 0.25–16 × the automatic step `dt_auto = t_c,min/100`; see docs/accuracy.md)
//! measured the worst peak error over the five scenes as `err ≈ c · r^p` with `r = dt/dt_auto`:
//!
//! | integrator | `c` | `p` | fitted on (worst scene) | stability limit, `t_c,min` (smallest) |
//! |---|---|---|---|---|
//! | Verlet | 2.25e-4 | 2 | r = 2: 9.0e-4, r = 4: 3.66e-3 (steel–PTFE) | 0.191 (steel–PTFE) |
//! | RK4 | 3.6e-6 | 3 | r = 4: 2.33e-4 (delrin–PTFE), r = 8: 1.81e-3 | 0.117 (chain) |
//! | Yoshida4 | 3.0e-6 | 3.5 | r = 1: 3.0e-6, r = 8: 2.87e-3 (steel–PTFE) | 0.222 (chain) |
//!
//! Arrival times (the interpolated threshold crossing of the sampled trace) have their own error,
//! the same for every integrator because it is the sampling's: worst `err ≈ a · r²` with
//! [`ARRIVAL_C`] `a = 5.1e-5` (r = 1: 5.1e-5 delrin–PTFE, r = 2: 2.0e-4, r = 4: 6.5e-4, r = 8:
//! 2.8e-3 steel–PTFE, RK4 and Yoshida4; Verlet's is lower, 3.2e-5 at r = 1).
//!
//! **The rule.** `r = min((m · TOL / c)^(1/p), (m · TOL / a)^(1/2))` with the margin
//! `m` = [`ACCURACY_MARGIN`], never above [`STABILITY_FRACTION`] of the smallest measured
//! stability limit (`r ≤ 0.5 · limit / (t_c,min/100)`), and `dt = r · dt_auto`. Without an
//! accuracy the step is the automatic one, unchanged (the project's standing 3e-4 on the ideal
//! crystals; its measured worst error is 2.2e-4, so `--accuracy 3e-4` is allowed a slightly larger
//! step, `r = 1.13`).
//!
//! **`--integrator auto`** picks, for the accuracy, the integrator with the fewest force
//! evaluations per simulated time by the same models, `evaluations per step / r`. By the peaks
//! alone Yoshida4 would win below about 4.4e-4 (at 1e-4 with 73 % of Verlet's evaluations), but
//! the arrival times' sampling error caps every integrator's step at `r ≤ 2.1 ×` Verlet's, and
//! Yoshida4's three evaluations per step then always cost more: `auto` picks Verlet at every
//! accuracy with these models (kept so that a better arrival estimate, or an integrator with a
//! cheaper step, changes the choice where it should).
use crate::model::error::{AppError, AppResult, num};

/// The rule aims at this fraction of the accuracy asked for (the model's constants are fits).
pub const ACCURACY_MARGIN: f64 = 0.95;
/// The step never exceeds this fraction of the smallest measured stability limit.
pub const STABILITY_FRACTION: f64 = 0.5;
/// The worst measured arrival-time error at the automatic step (relative), for every integrator;
/// it grows as `r²`.
pub const ARRIVAL_C: f64 = 5.1e-5;
/// The largest accuracy accepted (10 %: beyond it the leading pulse is not resolved).
pub const MAX_ACCURACY: f64 = 0.1;

/// One integrator's measured peak-error model `c · r^p` and its stability limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorModel {
    /// Error at the automatic step, relative.
    pub c: f64,
    /// Order of the error in the step.
    pub p: f64,
    /// Smallest measured stability limit over the five scenes, in units of `t_c,min`.
    pub stability_tc: f64,
    /// Force evaluations per step.
    pub evaluations: u32,
}

/// The integrators the rule knows, by name (those of `crate::model::scene::IntegratorKind`, in
/// the order of the charts). Names rather than the enum keep this module below the scene's.
pub const INTEGRATORS: [&str; 3] = ["verlet", "rk4", "yoshida4"];

/// The measured model of integrator `name` (see the module docs for where each number comes
/// from); an unknown name gets Verlet's, the most conservative per evaluation.
pub fn error_model(name: &str) -> ErrorModel {
    match name {
        "rk4" => ErrorModel {
            c: 3.6e-6,
            p: 3.0,
            stability_tc: 0.117,
            evaluations: 4,
        },
        "yoshida4" => ErrorModel {
            c: 3.0e-6,
            p: 3.5,
            stability_tc: 0.222,
            evaluations: 3,
        },
        _ => ErrorModel {
            c: 2.25e-4,
            p: 2.0,
            stability_tc: 0.191,
            evaluations: 1,
        },
    }
}

/// The step, as a multiple of the automatic one, that the model gives integrator `name` for
/// accuracy `tol`.
pub fn step_ratio(name: &str, tol: f64) -> f64 {
    let m = error_model(name);
    let cap = STABILITY_FRACTION * m.stability_tc * dem_core::StepRule::DEFAULT.n_contact;
    let peaks = (ACCURACY_MARGIN * tol / m.c).powf(1.0 / m.p);
    let arrivals = (ACCURACY_MARGIN * tol / ARRIVAL_C).sqrt();
    peaks.min(arrivals).min(cap)
}

/// Force evaluations per automatic step's worth of simulated time, by the model.
pub fn evaluations_per_auto_step(name: &str, tol: f64) -> f64 {
    error_model(name).evaluations as f64 / step_ratio(name, tol)
}

/// The name of the integrator with the fewest force evaluations for accuracy `tol` (ties: the
/// earlier in [`INTEGRATORS`]).
pub fn cheapest(tol: f64) -> &'static str {
    let mut best = INTEGRATORS[0];
    for k in INTEGRATORS {
        if evaluations_per_auto_step(k, tol) < evaluations_per_auto_step(best, tol) {
            best = k;
        }
    }
    best
}

/// Checks an accuracy: a number in (0, [`MAX_ACCURACY`]].
pub fn check_accuracy(field: &str, tol: f64) -> AppResult<f64> {
    if tol.is_finite() && tol > 0.0 && tol <= MAX_ACCURACY {
        Ok(tol)
    } else {
        Err(AppError::invalid(
            field,
            num(tol),
            "a number in (0, 0.1] (relative error on leading-pulse peaks)",
        ))
    }
}

/// Parses an accuracy flag's text.
pub fn parse_accuracy(field: &str, s: &str) -> AppResult<f64> {
    let v = s.trim().parse::<f64>().map_err(|_| {
        AppError::invalid(
            field,
            s,
            "a number in (0, 0.1] (relative error on leading-pulse peaks)",
        )
    })?;
    check_accuracy(field, v)
}

/// The step factor of a run of integrator `name`: 1 (the automatic step, bit for bit) without
/// an accuracy.
pub fn factor(name: &str, accuracy: Option<f64>) -> f64 {
    accuracy.map_or(1.0, |t| step_ratio(name, t))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rule_halves_verlet_steps_at_1e3_and_caps_every_step_by_arrivals_and_stability() {
        assert!(step_ratio("verlet", 1e-3) >= 2.0);
        // Arrivals bind for the fourth-order methods: r = sqrt(0.95e-3 / 5.1e-5) = 4.32.
        let arrivals = (0.95e-3f64 / ARRIVAL_C).sqrt();
        assert_eq!(step_ratio("yoshida4", 1e-3), arrivals);
        for tol in [1e-5, 1e-4, 1e-3, 1e-2] {
            assert_eq!(cheapest(tol), "verlet", "{tol}");
        }
        // Capped by the stability limit: Verlet never beyond 9.55 automatic steps.
        assert!((step_ratio("verlet", 0.1) - 9.55).abs() < 1e-12);
    }
}
