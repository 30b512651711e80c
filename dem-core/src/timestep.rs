//! The automatic time step: from every contact's binary collision at an impact speed, the
//! highest contact frequency `ω_max`, the shortest contact time `t_c,min` and the step
//! `dt = min(c_ω / ω_max, t_c,min / n_c)` ([`StepRule`]).
//!
//! **Where the pieces live.** This module is the generic part: the rule, the fold over the
//! contacts, the reduced mass and the hooks. What a contact's collision looks like is the law's
//! business: [`Contact::impact_scale`](crate::Contact::impact_scale) gives one contact's
//! [`ImpactScale`] from its pair constants, the reduced mass and the speed (the Hertz laws of
//! `dem-contacts` implement it in closed form, `dem_contacts::hertz_impact`; a law that does not
//! make the step fail with [`DemError::NoTimeScale`] rather than be left out). Every contact term
//! ([`ContactList`](crate::ContactList), [`WallList`](crate::WallList),
//! [`GridContacts`](crate::GridContacts)) hands its contacts' scales out through
//! [`ForceTerm::impact_scales`](crate::ForceTerm::impact_scales), so that an assembled model
//! gives its step with [`ForceModel::time_scales`] (or [`crate::SystemBuilder::time_scales`]
//! before `build`).
//!
//! **The rule** is the one the study (`granular-crystal`) set from its work–precision runs:
//! inside a crystal hit at speed `V` the relative speeds stay below `V`, so the binary collision
//! at `V` bounds every contact's frequency from above and its contact time from below.
//! [`StepRule::DEFAULT`] (`c_ω = 0.05`, `n_c = 100`) keeps velocity Verlet's leading-pulse peaks
//! within about 2e-4 of a converged run on the crystals of that study and 12–34 × below the
//! measured stability limits; for Hertz contacts `ω t_c = 4.03` for every contact, so the
//! contact-time limit binds (`ω_max dt = 0.040`) and the frequency limit is a guard for other laws.
//!
//! Not to be confused with [`crate::suggested_dt`], the smaller step an
//! [`DemError::Unstable`] error proposes after a run failed.
//!
//! A law of your own gives its collision through [`Contact::impact_scale`](crate::Contact::impact_scale)
//! (here a compressive linear spring, whose collision is half a period of `ω = √(k/μ)`):
//!
//! ```
//! use dem_core::{Body, Contact, ImpactScale, Material, Result, SystemBuilder, Vec2};
//!
//! #[derive(Debug, Clone)]
//! struct Spring(f64);
//!
//! impl Contact for Spring {
//!     type Params = f64;
//!     fn name(&self) -> &'static str { "spring" }
//!     fn pair_params(&self, _: &Body, _: &Body) -> Result<f64> { Ok(self.0) }
//!     fn force(&self, k: &f64, d: f64) -> f64 { k * d.max(0.0) }
//!     fn energy(&self, k: &f64, d: f64) -> f64 { 0.5 * k * d.max(0.0).powi(2) }
//!     fn stiffness(&self, k: &f64, d: f64) -> f64 { if d > 0.0 { *k } else { 0.0 } }
//!     fn impact_scale(&self, k: &f64, mu: f64, v: f64) -> Option<ImpactScale> {
//!         let omega = (k / mu).sqrt();
//!         let contact_time = std::f64::consts::PI / omega;
//!         Some(ImpactScale { peak_overlap: v / omega, omega, contact_time })
//!     }
//! }
//!
//! let steel = Material::new(8000.0, 193e9, 0.30)?;
//! let mut b = SystemBuilder::new();
//! let p = b.add_particle(Body::sphere(0.01, steel)?, Vec2::zeros(), Vec2::zeros(), 0)?;
//! let q = b.add_particle(Body::sphere(0.01, steel)?, Vec2::new(0.02, 0.0), Vec2::zeros(), 0)?;
//! b.add_contacts(Spring(1e6), &[[p, q]])?;
//! let scales = b.time_scales(1.0)?;
//! let omega = (1e6 / (b.masses()[p] / 2.0)).sqrt();
//! assert!((scales.omega_max - omega).abs() < 1e-9 * omega);
//! // π/100 < 0.05: the contact-time limit binds.
//! assert_eq!(scales.dt, scales.t_contact_min / 100.0);
//! # Ok::<(), dem_core::DemError>(())
//! ```
use crate::{DemError, ForceModel, Result};

/// The binary collision of one contact at a given approach speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactScale {
    /// Largest overlap of the collision, m.
    pub peak_overlap: f64,
    /// Linearised angular frequency at the peak overlap, `√(k_t(δ_max)/μ)` with the tangent
    /// stiffness `k_t`, rad/s.
    pub omega: f64,
    /// Duration of the collision (first touch to separation), s.
    pub contact_time: f64,
}

/// The time scales behind the automatic step (the fields of `granular-crystal`'s
/// `timestep::TimeScales`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeScales {
    /// Highest linearised contact frequency, rad/s.
    pub omega_max: f64,
    /// Shortest binary contact time, s.
    pub t_contact_min: f64,
    /// The step the rule gives, s.
    pub dt: f64,
}

/// The rule `dt = min(c_omega / ω_max, t_c,min / n_contact)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepRule {
    /// Safety factor on the highest linearised contact frequency: `dt ≤ c_omega / ω_max`.
    pub c_omega: f64,
    /// Steps per shortest binary contact time: `dt ≤ t_c,min / n_contact`.
    pub n_contact: f64,
}

impl Default for StepRule {
    /// [`StepRule::DEFAULT`].
    fn default() -> Self {
        StepRule::DEFAULT
    }
}

/// Reduced mass `m₁m₂/(m₁ + m₂)` of a contact, kg; a body of infinite mass (a wall) leaves the
/// other's mass.
pub fn reduced_mass(m1: f64, m2: f64) -> f64 {
    if m2.is_infinite() {
        m1
    } else if m1.is_infinite() {
        m2
    } else {
        m1 * m2 / (m1 + m2)
    }
}

impl StepRule {
    /// `c_omega = 0.05`, `n_contact = 100`: the factors `granular-crystal` set from its
    /// work–precision study (its `timestep::C_OMEGA` and `N_CONTACT`).
    pub const DEFAULT: StepRule = StepRule {
        c_omega: 0.05,
        n_contact: 100.0,
    };

    /// Applies the rule to a set of collisions: the largest `omega`, the smallest
    /// `contact_time` and the step. Fails when there is none (no contact sets a step). The
    /// result does not depend on the order of the collisions.
    pub fn apply(&self, impacts: impl IntoIterator<Item = ImpactScale>) -> Result<TimeScales> {
        let mut omega_max: f64 = 0.0;
        let mut tc_min = f64::INFINITY;
        let mut any = false;
        for s in impacts {
            omega_max = omega_max.max(s.omega);
            tc_min = tc_min.min(s.contact_time);
            any = true;
        }
        if !any {
            return Err(DemError::invalid(
                "contacts",
                0.0,
                "the automatic time step needs at least one contact",
            ));
        }
        let dt = (self.c_omega / omega_max).min(tc_min / self.n_contact);
        if !(dt.is_finite() && dt > 0.0) {
            return Err(DemError::invalid(
                "automatic dt",
                dt,
                "must be finite and > 0 s (check the impact speed and the contacts' stiffness)",
            ));
        }
        Ok(TimeScales {
            omega_max,
            t_contact_min: tc_min,
            dt,
        })
    }

    /// The rule over every contact of `model` hit at `speed` (m/s, finite and > 0);
    /// `masses[i]` is particle `i`'s mass in kg, as [`crate::SystemBuilder::masses`] gives them
    /// (the reduced masses are computed from them, [`reduced_mass`]).
    ///
    /// Fails with [`DemError::NoTimeScale`] when a term has contacts whose law gives no
    /// [`ImpactScale`], rather than leave them out of the step.
    pub fn time_scales(
        &self,
        model: &ForceModel,
        masses: &[f64],
        speed: f64,
    ) -> Result<TimeScales> {
        if !(speed.is_finite() && speed > 0.0) {
            return Err(DemError::invalid(
                "impact speed",
                speed,
                "must be finite and > 0 m/s",
            ));
        }
        let mut impacts = Vec::new();
        for term in model.terms() {
            term.impact_scales(masses, speed, &mut |s| impacts.push(s))?;
        }
        self.apply(impacts)
    }
}

impl ForceModel {
    /// The automatic time step of this model hit at `speed` (m/s) by [`StepRule::DEFAULT`]; see
    /// [`StepRule::time_scales`].
    pub fn time_scales(&self, masses: &[f64], speed: f64) -> Result<TimeScales> {
        StepRule::DEFAULT.time_scales(self, masses, speed)
    }
}

/// The masses of particles `a` and `b` from `masses`, or the error a term reports when `masses`
/// is too short.
pub(crate) fn pair_masses(masses: &[f64], a: usize, b: usize) -> Result<(f64, f64)> {
    let get = |i: usize| {
        masses.get(i).copied().ok_or(DemError::IndexOutOfRange {
            field: "time-step masses",
            index: i,
            count: masses.len(),
        })
    };
    Ok((get(a)?, get(b)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(omega: f64, contact_time: f64) -> ImpactScale {
        ImpactScale {
            peak_overlap: 1e-6,
            omega,
            contact_time,
        }
    }

    #[test]
    fn the_binding_limit_sets_the_step() {
        // Contact-time limit binds: 1e-4 / 100 = 1e-6 < 0.05 / 1e3.
        let t = StepRule::DEFAULT
            .apply([s(1e3, 2e-4), s(5e2, 1e-4)])
            .unwrap();
        assert_eq!(t.omega_max, 1e3);
        assert_eq!(t.t_contact_min, 1e-4);
        assert_eq!(t.dt, 1e-4 / 100.0);
        // Frequency limit binds: 0.05 / 1e6 = 5e-8 < 1e-4 / 100.
        let t = StepRule::DEFAULT.apply([s(1e6, 1e-4)]).unwrap();
        assert_eq!(t.dt, 0.05 / 1e6);
        assert!(StepRule::DEFAULT.apply([]).is_err());
    }

    #[test]
    fn reduced_masses() {
        assert_eq!(reduced_mass(2.0, 2.0), 1.0);
        assert_eq!(reduced_mass(3.0, f64::INFINITY), 3.0);
        assert_eq!(reduced_mass(f64::INFINITY, 3.0), 3.0);
    }
}
