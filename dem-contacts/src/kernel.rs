//! The scalar kernels of the contact laws, generic over the float type (`f64` for the
//! [`dem_core::Contact`] implementations, `f32` for the displacement-form force path of
//! [`crate::DisplacementContacts`]).
//!
//! The f64 `Contact` impls call these very functions with `T = f64`, so that one formula serves
//! both precisions; with `T = f64` each is the same sequence of IEEE operations as the hand-written
//! f64 kernel it replaced (constants are converted once, exactly), so results are bit-identical.
//! The per-contact constants (`k`, the elliptic eccentricity) stay computed in f64 at assembly and
//! are only rounded to `T` ([`FloatLaw::float_params`]).
use dem_core::Contact;
use num_traits::Float;
use std::fmt::Debug;

/// A float type the laws can run in: `f32` or `f64`.
pub trait Real: Float + Send + Sync + Debug + 'static {
    /// `v` rounded to this type (exact for `f64`).
    fn of(v: f64) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn of(v: f64) -> Self {
        v
    }
}

impl Real for f32 {
    #[inline(always)]
    fn of(v: f64) -> Self {
        v as f32
    }
}

/// Hertz force `k δ |δ|^{1/2}` (`δ·√|δ|`, never `powf`), N.
#[inline(always)]
pub fn hertz_force<T: Real>(k: T, overlap: T) -> T {
    k * overlap * overlap.abs().sqrt()
}

/// Hertz energy `(2/5) k δ² |δ|^{1/2}`, J (`F = dU/dδ`).
#[inline(always)]
pub fn hertz_energy<T: Real>(k: T, overlap: T) -> T {
    T::of(0.4) * k * overlap * overlap * overlap.abs().sqrt()
}

/// Hertz tangent stiffness `(3/2) k |δ|^{1/2}`, N/m.
#[inline(always)]
pub fn hertz_stiffness<T: Real>(k: T, overlap: T) -> T {
    T::of(1.5) * k * overlap.abs().sqrt()
}

/// Linear spring force `k δ`, N.
#[inline(always)]
pub fn linear_force<T: Real>(k: T, overlap: T) -> T {
    k * overlap
}

/// Linear spring energy `½ k δ²`, J.
#[inline(always)]
pub fn linear_energy<T: Real>(k: T, overlap: T) -> T {
    T::of(0.5) * k * overlap * overlap
}

/// The tension cut-off: `value(δ)` in compression, exactly zero for `δ ≤ 0` (and for a NaN `δ`,
/// as the f64 law always did).
#[inline(always)]
pub fn cut_off<T: Real>(overlap: T, value: impl FnOnce(T) -> T) -> T {
    if overlap > T::zero() {
        value(overlap)
    } else {
        T::zero()
    }
}

/// [`cut_off`] as a select: `value` is evaluated at `max(δ, 0)` whatever the sign of `δ`, and kept
/// only in compression. The same results as [`cut_off`] (a NaN overlap gives 0 too) for any law
/// finite at 0, but without a branch, so that a loop over contacts vectorises; [`FloatLaw`] for
/// [`crate::TensionCutoff`] uses it (the f64 [`Contact`] impl keeps the branch, which the f64
/// contact list's loop was tuned with).
#[inline(always)]
pub fn cut_off_select<T: Real>(overlap: T, value: impl FnOnce(T) -> T) -> T {
    let v = value(overlap.max(T::zero()));
    if overlap > T::zero() { v } else { T::zero() }
}

/// A [`Contact`] law whose force, energy and stiffness can also be evaluated in float type `T`.
///
/// The per-contact constants are built in f64 by [`Contact::pair_params`] (at assembly, where
/// elliptic integrals and square roots of radii want the digits) and rounded once to `T` by
/// [`FloatLaw::float_params`]. Method names differ from [`Contact`]'s so that both traits can be
/// in scope without ambiguity.
pub trait FloatLaw<T: Real>: Contact {
    /// The per-contact constants in `T`.
    type FloatParams: Copy + Send + Sync + Debug + 'static;
    /// Rounds the f64 constants of one contact to `T`.
    fn float_params(&self, params: &Self::Params) -> Self::FloatParams;
    /// Repulsive force at `overlap`, N (the same law as [`Contact::force`]).
    fn float_force(&self, params: &Self::FloatParams, overlap: T) -> T;
    /// Potential energy at `overlap`, J.
    fn float_energy(&self, params: &Self::FloatParams, overlap: T) -> T;
    /// Tangent stiffness at `overlap`, N/m.
    fn float_stiffness(&self, params: &Self::FloatParams, overlap: T) -> T;
}
