use crate::kernel::{FloatLaw, Real, cut_off, cut_off_select, linear_energy, linear_force};
use dem_core::{Body, Contact, DemError, ImpactScale, Result};

/// A linear spring `F = k δ`, `U = ½ k δ²`, the same `k` for every pair. Pulls for `δ < 0`
/// (a bonded spring) unless wrapped in [`TensionCutoff`]. Its exact harmonic solutions make it the
/// reference for integrator order tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearSpring {
    k: f64,
}

impl LinearSpring {
    /// A spring of stiffness `k` (N/m), finite and > 0.
    pub fn new(k: f64) -> Result<Self> {
        if k.is_finite() && k > 0.0 {
            Ok(LinearSpring { k })
        } else {
            Err(DemError::invalid(
                "linear spring k",
                k,
                "must be finite and > 0 N/m",
            ))
        }
    }
    /// The stiffness, N/m.
    pub fn k(&self) -> f64 {
        self.k
    }
}

impl Contact for LinearSpring {
    type Params = f64;
    fn name(&self) -> &'static str {
        "linear spring"
    }
    fn pair_params(&self, _a: &Body, _b: &Body) -> Result<f64> {
        Ok(self.k)
    }
    #[inline(always)]
    fn force(&self, k: &f64, overlap: f64) -> f64 {
        linear_force(*k, overlap)
    }
    #[inline(always)]
    fn energy(&self, k: &f64, overlap: f64) -> f64 {
        linear_energy(*k, overlap)
    }
    #[inline(always)]
    fn stiffness(&self, k: &f64, _overlap: f64) -> f64 {
        *k
    }
    /// Half a period of `ω = √(k/μ)` (the collision of the compressive spring; a bonded one
    /// oscillates with that period): `t_c = π/ω`, `δ_max = v/ω`.
    fn impact_scale(&self, k: &f64, reduced_mass: f64, speed: f64) -> Option<ImpactScale> {
        let omega = (k / reduced_mass).sqrt();
        Some(ImpactScale {
            peak_overlap: speed / omega,
            omega,
            contact_time: std::f64::consts::PI / omega,
        })
    }
}

impl<T: Real> FloatLaw<T> for LinearSpring {
    type FloatParams = T;
    #[inline(always)]
    fn float_params(&self, k: &f64) -> T {
        T::of(*k)
    }
    #[inline(always)]
    fn float_force(&self, k: &T, overlap: T) -> T {
        linear_force(*k, overlap)
    }
    #[inline(always)]
    fn float_energy(&self, k: &T, overlap: T) -> T {
        linear_energy(*k, overlap)
    }
    #[inline(always)]
    fn float_stiffness(&self, k: &T, _overlap: T) -> T {
        *k
    }
}

/// Makes any law compressive only: zero force, energy and stiffness for `δ ≤ 0`
/// (granular contacts carry no tension).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TensionCutoff<C>(pub C);

impl<C: Contact> Contact for TensionCutoff<C> {
    type Params = C::Params;
    fn name(&self) -> &'static str {
        self.0.name()
    }
    fn pair_params(&self, a: &Body, b: &Body) -> Result<C::Params> {
        self.0.pair_params(a, b)
    }
    fn contact_distance(&self, a: &Body, b: &Body) -> f64 {
        self.0.contact_distance(a, b)
    }
    /// Force and energy are zero for `δ ≤ 0` by construction.
    fn compressive_only(&self) -> bool {
        true
    }
    #[inline(always)]
    fn force(&self, p: &C::Params, overlap: f64) -> f64 {
        cut_off(overlap, |d| self.0.force(p, d))
    }
    #[inline(always)]
    fn energy(&self, p: &C::Params, overlap: f64) -> f64 {
        cut_off(overlap, |d| self.0.energy(p, d))
    }
    #[inline(always)]
    fn stiffness(&self, p: &C::Params, overlap: f64) -> f64 {
        cut_off(overlap, |d| self.0.stiffness(p, d))
    }
    /// The wrapped law's: a collision is all compression.
    fn impact_scale(&self, p: &C::Params, reduced_mass: f64, speed: f64) -> Option<ImpactScale> {
        self.0.impact_scale(p, reduced_mass, speed)
    }
    const USES_VELOCITY: bool = C::USES_VELOCITY;
    #[inline(always)]
    fn force_at_rate(&self, p: &C::Params, overlap: f64, rate: f64) -> f64 {
        cut_off(overlap, |d| self.0.force_at_rate(p, d, rate))
    }
    #[inline(always)]
    fn force_and_power(&self, p: &C::Params, overlap: f64, rate: f64) -> (f64, f64) {
        if overlap > 0.0 {
            self.0.force_and_power(p, overlap, rate)
        } else {
            (0.0, 0.0)
        }
    }
    #[inline]
    fn dissipation_power(&self, p: &C::Params, overlap: f64, rate: f64) -> f64 {
        if overlap > 0.0 {
            self.0.dissipation_power(p, overlap, rate)
        } else {
            0.0
        }
    }
}

impl<T: Real, C: FloatLaw<T>> FloatLaw<T> for TensionCutoff<C> {
    type FloatParams = C::FloatParams;
    #[inline(always)]
    fn float_params(&self, p: &C::Params) -> C::FloatParams {
        self.0.float_params(p)
    }
    #[inline(always)]
    fn float_force(&self, p: &C::FloatParams, overlap: T) -> T {
        cut_off_select(overlap, |d| self.0.float_force(p, d))
    }
    #[inline(always)]
    fn float_energy(&self, p: &C::FloatParams, overlap: T) -> T {
        cut_off_select(overlap, |d| self.0.float_energy(p, d))
    }
    #[inline(always)]
    fn float_stiffness(&self, p: &C::FloatParams, overlap: T) -> T {
        cut_off_select(overlap, |d| self.0.float_stiffness(p, d))
    }
}
