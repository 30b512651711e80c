//! The automatic time step.
//!
//! For every contact (pair constant `k`, reduced mass `μ`) the binary Hertz collision at the
//! striker speed `V` gives the largest overlap the contact can reasonably see,
//! `δ_max = (5 μ V² / (4 k))^{2/5}`, its linearised stiffness `k_lin = 1.5 k δ_max^{1/2}`, the
//! frequency `ω = √(k_lin/μ)` and the contact time `t_c = 2.9433 δ_max / V`. Inside the crystal
//! relative speeds are below `V`, so these bound the real frequencies from above (and contact times
//! from below). The step is
//!
//! `dt = min(C_OMEGA / ω_max, t_c,min / N_CONTACT)`
//!
//! with the factors [`C_OMEGA`] and [`N_CONTACT`], set from the work–precision study
//! (`granular-crystal accuracy`, module [`crate::study::accuracy`]):
//!
//! * **Target:** 1e-3 relative on every sensor's leading-pulse peak and arrival time, for every
//!   scene (the four 20 × 20 crystals and the chain) and every integrator, against RK4 at 1/8 of
//!   the step (whose own error is below 4e-8 on peaks and 3e-6 on arrivals); and, the project's
//!   standing accuracy, the ideal crystals' peaks within 3e-4 of a converged run.
//! * **Evidence:** Velocity Verlet sets the step (RK4 and Yoshida4 are 20–600 × more accurate at the
//!   same step). Its peak error is second order, `≈ c (dt / (t_c,min/100))²` with `c` from
//!   0.99e-4 (steel–steel) to 2.2e-4 (steel–PTFE); at `t_c,min / 50` steel–PTFE reaches 9.0e-4,
//!   just inside the 1e-3 target, too close. `t_c,min / 70` would be the cheapest round setting
//!   for 1e-3 (≈ 4.6e-4 at most, a factor 2, 30 % fewer steps), but it breaks the 3e-4 standing
//!   accuracy; `N_CONTACT = 100` keeps every peak within ≈ 2.2e-4 (test
//!   `automatic_step_meets_the_target_against_a_converged_run`). Arrival times are limited by
//!   sampling (the interpolated threshold crossing), ≤ 6e-5 here for every method.
//! * **Stability margin:** the measured critical steps (energy growth past 1 %, or a completed run
//!   losing more than 1 %) are 0.12–0.34 `t_c,min` over all scenes and methods (RK4 on the chain
//!   lowest, delrin–PTFE Verlet highest), i.e. 12–34 × this step.
//!
//! For a Hertz contact the two limits are proportional: `ω = √(15/8) V/δ_max` and
//! `t_c = 2.9433 δ_max/V`, so `ω t_c = 4.03` for every contact, and both are extreme for the same
//! (smallest-overlap) contact. With the factors below the contact-time limit binds:
//! `ω_max dt = 4.03 / 100 = 0.040`. The frequency limit is kept as a guard for other laws.
use crate::model::assemble::ContactScale;
use crate::model::error::{AppError, AppResult, num};
use dem_contacts::hertz_impact;
use dem_core::StepRule;

/// Safety factor on the highest linearised contact frequency: `dt ≤ C_OMEGA / ω_max`
/// (the library's [`StepRule::DEFAULT`]).
pub const C_OMEGA: f64 = StepRule::DEFAULT.c_omega;
/// Steps per shortest binary contact time: `dt ≤ t_c,min / N_CONTACT`.
pub const N_CONTACT: f64 = StepRule::DEFAULT.n_contact;

/// The time scales behind the automatic step (the library's).
pub use dem_core::TimeScales;

/// Peak overlap of a binary Hertz collision at approach speed `v`, m.
pub fn peak_overlap(k: f64, mu: f64, v: f64) -> f64 {
    hertz_impact(k, mu, v).peak_overlap
}

/// Applies the rule ([`StepRule::DEFAULT`]) to a set of Hertz contacts hit at speed `v` (m/s).
/// With no contact (or a speed that gives no finite step) the step is infinite, for
/// [`check_step_budget`] to refuse with the scene's own field names.
pub fn auto_dt(contacts: &[ContactScale], v: f64) -> TimeScales {
    StepRule::DEFAULT
        .apply(contacts.iter().map(|c| hertz_impact(c.k, c.mu, v)))
        .unwrap_or(TimeScales {
            omega_max: 0.0,
            t_contact_min: f64::INFINITY,
            dt: f64::INFINITY,
        })
}

/// The energy error a run should stay within (defined beside the step's error models).
pub use crate::model::accuracy_rule::ENERGY_TARGET;

/// The warning for a completed run whose relative energy error exceeds [`ENERGY_TARGET`].
pub fn energy_warning(
    integrator: &str,
    dt: f64,
    auto_dt: f64,
    energy_error: f64,
) -> Option<String> {
    (energy_error > ENERGY_TARGET).then(|| {
        format!(
            "energy error {energy_error:.2e} exceeds the accuracy target {ENERGY_TARGET:e} \
             ({integrator}, dt = {dt:e} s = {:.3} x the automatic step {auto_dt:.4e} s); \
             peaks and arrival times are likely off by more than 1e-3: use a smaller dt",
            dt / auto_dt
        )
    })
}

/// Most steps one run may take: about 20 minutes of the 20 × 20 crystal at ~12 µs a step. A guard
/// against a mistyped `--dt` or striker speed that would otherwise run for days (or, when the
/// automatic step underflows, never start).
pub const MAX_STEPS: f64 = 1e8;

/// Checks that `dt` is a usable step and that reaching `horizon` (the end time, or the cap of the
/// automatic stopping rule) takes at most [`MAX_STEPS`] steps.
pub fn check_step_budget(dt: f64, horizon: f64) -> AppResult<()> {
    if !(dt.is_normal() && dt > 0.0) {
        return Err(AppError::invalid(
            "dt",
            num(dt),
            "a finite step > 0 s; an automatic step this small means the striker velocity is far \
             outside the elastic regime",
        ));
    }
    let steps = horizon / dt;
    if steps > MAX_STEPS {
        return Err(AppError::invalid(
            "dt",
            format!("{dt:e} s"),
            format!(
                "at most {MAX_STEPS:e} steps to {horizon:e} s, this needs {steps:.2e}; \
                 raise dt, lower the end time or the striker velocity"
            ),
        ));
    }
    Ok(())
}
