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
//! with the safety factors [`C_OMEGA`] and [`N_CONTACT`]. They were chosen empirically so that halving
//! `dt` changes every sensor's leading-pulse peak by less than 1e-3 (relative) for all four systems
//! with both integrators (test `dt_convergence`; `granular-crystal dt-check` prints the numbers:
//! at most 1.6e-4 with Verlet, 3.3e-6 with RK4). Verlet is stable for `ω dt < 2` and RK4 for
//! `ω dt < 2√2`: the rule sits far inside both, accuracy sets the step.
//!
//! For a Hertz contact the two limits are proportional: `ω = √(15/8) V/δ_max` and
//! `t_c = 2.9433 δ_max/V`, so `ω t_c = 4.03` for every contact, and both are extreme for the same
//! (smallest-overlap) contact. With the factors below the contact-time limit binds:
//! `ω_max dt = 0.0403`. The frequency limit is kept as a guard for other laws.
use crate::assemble::ContactScale;
use crate::error::{AppError, AppResult, num};

/// Safety factor on the highest linearised contact frequency: `dt ≤ C_OMEGA / ω_max`.
pub const C_OMEGA: f64 = 0.05;
/// Steps per shortest binary contact time: `dt ≤ t_c,min / N_CONTACT`.
pub const N_CONTACT: f64 = 100.0;

/// The time scales behind the automatic step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeScales {
    /// Highest linearised contact frequency, rad/s.
    pub omega_max: f64,
    /// Shortest binary contact time, s.
    pub t_contact_min: f64,
    /// The step the rule gives, s.
    pub dt: f64,
}

/// Peak overlap of a binary Hertz collision at approach speed `v`, m.
pub fn peak_overlap(k: f64, mu: f64, v: f64) -> f64 {
    (5.0 * mu * v * v / (4.0 * k)).powf(0.4)
}

/// Applies the rule to a set of contacts hit at speed `v` (m/s).
pub fn auto_dt(contacts: &[ContactScale], v: f64) -> TimeScales {
    let mut omega_max: f64 = 0.0;
    let mut tc_min = f64::INFINITY;
    for c in contacts {
        let d = peak_overlap(c.k, c.mu, v);
        let k_lin = 1.5 * c.k * d.sqrt();
        omega_max = omega_max.max((k_lin / c.mu).sqrt());
        tc_min = tc_min.min(2.9433 * d / v);
    }
    let dt = (C_OMEGA / omega_max).min(tc_min / N_CONTACT);
    TimeScales {
        omega_max,
        t_contact_min: tc_min,
        dt,
    }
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
