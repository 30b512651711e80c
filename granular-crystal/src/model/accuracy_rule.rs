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
//!
//! **With damping** (Tsuji or Kuwabara–Kono contacts) the errors change order: the dashpot's
//! force rises as `t^{(n−1)/2}` from each contact's onset, so every scheme's peak error is about
//! first order, and the energy balance (kinetic + potential + dissipated, the dissipated power
//! summed by the trapezoidal rule at the step's ends) is second order for Verlet and Yoshida4
//! and about first for RK4. Measured (`crystal --damping tsuji --restitution 0.8`, the four
//! crystals and the 60-sphere steel chain, steps 0.125–4 × the automatic one, against RK4 at
//! 1/16 of it; docs/dissipation.md, "The step with damping") as `c · r^p` on peaks and
//! `c_E · r^{p_E}` on the energy balance, worst scene:
//!
//! | integrator | `c` | `p` | `c_E` | `p_E` | stability, `t_c,min` |
//! |---|---|---|---|---|---|
//! | Verlet | 4.6e-4 | 1.25 | 3.05e-4 | 2 | 0.191 (elastic) |
//! | RK4 | 1.05e-4 | 1.3 | 8.4e-4 | 1.25 | 0.117 (elastic) |
//! | Yoshida4 | 2.7e-4 | 1 | 8.8e-4 | 2 | 0.02 (r = 2: 1.05e-3, 6 × r = 1; r = 4 unstable) |
//!
//! Worst scenes: steel–PTFE for the peaks (the chain's peak force for Yoshida4) and RK4's
//! balance, the chain for Verlet's and Yoshida4's balance. The errors grow with the damping:
//! measured at `e = 0.8`, the strongest damping of the `dissipation` study, and applied at
//! every `e` (steel–PTFE, Verlet at r = 1: peaks 2.6e-4 at e = 0.95, 4.4e-4 at 0.8, 7.4e-4 at
//! 0.5; so conservative above 0.8, and below it too small, which [`damped_note`] says). The damped rule also keeps the energy balance
//! within the accuracy asked (or [`ENERGY_TARGET`], the run's own check,
//! if larger). **Without an accuracy** a damped run's step is the damped rule's at the
//! standing accuracy [`STANDING_ACCURACY`] (never above the automatic step): at the automatic
//! step, Verlet's damped peaks were off by up to 4.4e-4 at `e = 0.8` (steel–PTFE), above the
//! standing 3e-4; the damped rule gives Verlet 0.682 of the automatic step.
//! Elastic runs keep the automatic step, bit for bit.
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

/// The energy error a run should stay within: a completed run above it is reported as
/// inaccurate (a warning on stderr and `accuracy_warning` in `summary.json`). The energy error is a
/// proxy: in the study, near the target, Verlet's peak error is 2–3 × its energy error, so runs
/// above 3e-4 are those whose peaks are likely off by about 1e-3 or more (see `crate::study::accuracy`).
pub const ENERGY_TARGET: f64 = 3e-4;

/// The accuracy the automatic step keeps on the ideal crystals' peaks (the project's standing
/// accuracy); the damped rule's step without `--accuracy`.
pub const STANDING_ACCURACY: f64 = 3e-4;

/// The restitution coefficient the damped models were measured at (Tsuji).
pub const DAMPED_MEASURED_AT: f64 = 0.8;

/// What the contacts of a run do to the step's error.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contacts {
    /// Elastic contacts (the paper's model): the measured elastic models.
    Elastic,
    /// Damped contacts (Tsuji or Kuwabara–Kono): the measured damped models.
    Damped,
}

impl Contacts {
    /// [`Contacts::Damped`] when `damped`.
    pub fn of(damped: bool) -> Self {
        if damped {
            Contacts::Damped
        } else {
            Contacts::Elastic
        }
    }
    /// `"elastic"` or `"damped"`.
    pub fn name(self) -> &'static str {
        match self {
            Contacts::Elastic => "elastic",
            Contacts::Damped => "damped",
        }
    }
}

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
    /// The energy balance's error `c_E · r^{p_E}` where it binds (damped contacts), else `None`.
    pub energy: Option<(f64, f64)>,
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
            energy: None,
        },
        "yoshida4" => ErrorModel {
            c: 3.0e-6,
            p: 3.5,
            stability_tc: 0.222,
            evaluations: 3,
            energy: None,
        },
        _ => ErrorModel {
            c: 2.25e-4,
            p: 2.0,
            stability_tc: 0.191,
            evaluations: 1,
            energy: None,
        },
    }
}

/// The measured model of integrator `name` with damped contacts (see the module docs); an
/// unknown name gets Verlet's.
pub fn damped_error_model(name: &str) -> ErrorModel {
    let elastic = error_model(name);
    match name {
        "rk4" => ErrorModel {
            c: 1.05e-4,
            p: 1.3,
            energy: Some((8.4e-4, 1.25)),
            ..elastic
        },
        "yoshida4" => ErrorModel {
            c: 2.7e-4,
            p: 1.0,
            stability_tc: 0.02,
            energy: Some((8.8e-4, 2.0)),
            ..elastic
        },
        _ => ErrorModel {
            c: 4.6e-4,
            p: 1.25,
            energy: Some((3.05e-4, 2.0)),
            ..error_model("verlet")
        },
    }
}

/// The model of integrator `name` for `contacts`.
pub fn model_for(name: &str, contacts: Contacts) -> ErrorModel {
    match contacts {
        Contacts::Elastic => error_model(name),
        Contacts::Damped => damped_error_model(name),
    }
}

/// The step, as a multiple of the automatic one, that the elastic model gives integrator
/// `name` for accuracy `tol`.
pub fn step_ratio(name: &str, tol: f64) -> f64 {
    step_ratio_for(name, tol, Contacts::Elastic)
}

/// The step, as a multiple of the automatic one, that the model of `contacts` gives integrator
/// `name` for accuracy `tol` (damped: with the energy balance kept within
/// `max(tol, ENERGY_TARGET)` too).
pub fn step_ratio_for(name: &str, tol: f64, contacts: Contacts) -> f64 {
    let m = model_for(name, contacts);
    let cap = STABILITY_FRACTION * m.stability_tc * dem_core::StepRule::DEFAULT.n_contact;
    let peaks = (ACCURACY_MARGIN * tol / m.c).powf(1.0 / m.p);
    let arrivals = (ACCURACY_MARGIN * tol / ARRIVAL_C).sqrt();
    let energy = m.energy.map_or(f64::INFINITY, |(c, p)| {
        let target = tol.max(ENERGY_TARGET);
        (ACCURACY_MARGIN * target / c).powf(1.0 / p)
    });
    peaks.min(arrivals).min(energy).min(cap)
}

/// Force evaluations per automatic step's worth of simulated time, by the model of `contacts`.
pub fn evaluations_per_auto_step(name: &str, tol: f64, contacts: Contacts) -> f64 {
    error_model(name).evaluations as f64 / step_ratio_for(name, tol, contacts)
}

/// The name of the integrator with the fewest force evaluations for accuracy `tol` by the
/// models of `contacts` (ties: the earlier in [`INTEGRATORS`]).
pub fn cheapest(tol: f64, contacts: Contacts) -> &'static str {
    let cost = |k| evaluations_per_auto_step(k, tol, contacts);
    let mut best = INTEGRATORS[0];
    for k in INTEGRATORS {
        if cost(k) < cost(best) {
            best = k;
        }
    }
    best
}

/// The errors the model of `contacts` predicts for integrator `name` at `r` automatic steps:
/// peaks, arrival times and (damped) the energy balance, for a summary's `time_step`.
pub fn predicted_errors(name: &str, r: f64, contacts: Contacts) -> serde_json::Value {
    let m = model_for(name, contacts);
    serde_json::json!({
        "contacts": contacts.name(),
        "peaks": m.c * r.powf(m.p),
        "arrival_times": ARRIVAL_C * r * r,
        "energy_balance": m.energy.map(|(c, p)| c * r.powf(p)),
        "model": match contacts {
            Contacts::Elastic => "measured, worst of the five scenes (docs/accuracy.md)",
            Contacts::Damped => "measured with Tsuji at e = 0.8, worst of the five scenes (docs/dissipation.md)",
        },
    })
}

/// The one-line note on a damped run whose damping is stronger than the damped models were
/// measured at (Tsuji with `e < 0.8`), or of a law they were not measured with (Kuwabara–Kono,
/// `restitution` `None`); `None` otherwise.
pub fn damped_note(restitution: Option<f64>) -> Option<String> {
    match restitution {
        Some(e) if e >= DAMPED_MEASURED_AT => None,
        Some(e) => Some(format!(
            "restitution {e} is below {DAMPED_MEASURED_AT}, where the damped step's error model \
             was measured; stronger damping errs more (Verlet's peaks 1.7 x the model at e = 0.5): \
             the step's predicted errors are too small (check with a smaller --dt)"
        )),
        None => Some(
            "the damped step's error model was measured with Tsuji's dashpot, not with \
             Kuwabara-Kono: the step's predicted errors are not measured (check with a smaller --dt)"
                .to_string(),
        ),
    }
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

/// The step factor of a run of integrator `name` with `contacts`: without an accuracy, 1 for
/// elastic contacts (the automatic step, bit for bit) and the damped rule's at
/// [`STANDING_ACCURACY`], never above 1, for damped ones.
pub fn factor(name: &str, accuracy: Option<f64>, contacts: Contacts) -> f64 {
    match (accuracy, contacts) {
        (Some(t), _) => step_ratio_for(name, t, contacts),
        (None, Contacts::Elastic) => 1.0,
        (None, Contacts::Damped) => step_ratio_for(name, STANDING_ACCURACY, contacts).min(1.0),
    }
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
            assert_eq!(cheapest(tol, Contacts::Elastic), "verlet", "{tol}");
            assert_eq!(cheapest(tol, Contacts::Damped), "verlet", "{tol}");
        }
        // Capped by the stability limit: Verlet never beyond 9.55 automatic steps.
        assert!((step_ratio("verlet", 0.1) - 9.55).abs() < 1e-12);
    }

    /// Damped contacts: without an accuracy the elastic factor is exactly 1 and the damped one
    /// Verlet's peaks at the standing accuracy, `(0.95 · 3e-4 / 4.6e-4)^{1/1.25} = 0.682`; with
    /// one, the energy balance binds RK4 (`(0.95 · 3e-4 / 8.4e-4)^{1/1.25} = 0.421` at 3e-4).
    #[test]
    fn damped_contacts_take_their_own_models() {
        assert_eq!(factor("verlet", None, Contacts::Elastic), 1.0);
        let verlet = factor("verlet", None, Contacts::Damped);
        assert!(
            (verlet - (0.95f64 * 3e-4 / 4.6e-4).powf(0.8)).abs() < 1e-12,
            "{verlet}"
        );
        let rk4 = step_ratio_for("rk4", 3e-4, Contacts::Damped);
        assert!(
            (rk4 - (0.95f64 * 3e-4 / 8.4e-4).powf(0.8)).abs() < 1e-12,
            "{rk4}"
        );
        // Tighter than elastic at every accuracy up to 1e-3, for every integrator (at 1e-2 the
        // stability caps bind).
        for tol in [1e-5, 1e-4, 1e-3] {
            for k in INTEGRATORS {
                assert!(
                    step_ratio_for(k, tol, Contacts::Damped) < step_ratio(k, tol),
                    "{k} {tol}"
                );
            }
        }
        assert!(damped_note(Some(0.9)).is_none());
        assert!(damped_note(Some(0.5)).is_some() && damped_note(None).is_some());
    }
}
