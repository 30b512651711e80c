//! Damped contact laws: an elastic law plus a normal dashpot `η(δ) δ̇` (see [`Damped`]).
//!
//! * [`Tsuji`]: `η = α √(m* k) δ^{1/4}` on a Hertz law, given by its restitution coefficient
//!   `e`, with `α(e)` found by solving the scaled binary collision ([`tsuji_alpha`]);
//! * [`KuwabaraKono`]: the viscoelastic Hertz contact `η = (3/2) A k δ^{1/2}` of a material
//!   damping time `A`, whose restitution falls with the impact speed ([`kuwabara_kono_restitution`]).
//!
//! **The scaled collision.** A Hertz pair `F = k δ^{3/2}` of reduced mass `m*` meeting at speed
//! `v`, in units of `δ₀ = v T` and `T = (m*/k)^{2/5} v^{-1/5}`, obeys
//! `ξ'' = −ξ^{3/2} − c ξ^q ξ'` from `ξ = 0`, `ξ' = 1`, with `q = 1/4`, `c = α` (Tsuji: the speed
//! and the pair drop out, so `e` depends on `α` alone) or `q = 1/2`,
//! `c = β = (3/2) A (k/m*)^{2/5} v^{1/5}` (Kuwabara–Kono). [`scaled_collision`] integrates it
//! (the series `ξ' = 1 − c τ^{1+q}/(1+q)` for the first `10⁻⁸`, then RK4 on a step growing as
//! `τ/100` up to `h`), stopping where the pair separates or the clamped force vanishes, both
//! located by bisection of the last step.
use crate::hertz::HertzParams;
use dem_core::{Body, Contact, DemError, ImpactScale, Result};

/// A per-pair Hertz constant `k` for a dashpot that scales with the contact's stiffness.
pub trait HertzStiffness: Copy + Send + Sync + std::fmt::Debug + 'static {
    /// `k` in `F = k δ^{3/2}`, N/m^{3/2}.
    fn hertz_k(&self) -> f64;
}

impl HertzStiffness for HertzParams {
    #[inline(always)]
    fn hertz_k(&self) -> f64 {
        self.k
    }
}

/// A normal dashpot `η(δ) = c · g(δ)`, with a per-pair constant `c` built once at assembly.
pub trait Dashpot: Clone + Copy + Send + Sync + std::fmt::Debug + PartialEq + 'static {
    /// A short name (`"tsuji"`, `"kuwabara-kono"`).
    fn name(&self) -> &'static str;
    /// The pair's constant `c` from its Hertz `k` (N/m^{3/2}) and reduced mass (kg).
    fn coefficient(&self, k: f64, reduced_mass: f64) -> f64;
    /// `η(δ) = c · g(δ)` at `overlap > 0`, N·s/m.
    fn eta(&self, c: f64, overlap: f64) -> f64;
}

/// Tsuji's dashpot `η = α √(m* k) δ^{1/4}` (Tsuji, Tanaka, Ishida 1992), whose restitution does
/// not depend on the impact speed, made from the restitution coefficient itself: `α` is solved
/// from the scaled collision ([`tsuji_alpha`]), not taken from a fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tsuji {
    restitution: f64,
    alpha: f64,
}

impl Tsuji {
    /// The dashpot that makes a Hertz binary collision rebound with `restitution` in (0, 1]
    /// (1: `α = 0`, the elastic law's forces to the bit).
    pub fn from_restitution(restitution: f64) -> Result<Self> {
        check_restitution(restitution)?;
        Ok(Tsuji {
            restitution,
            alpha: tsuji_alpha(restitution),
        })
    }
    /// The restitution coefficient it was made for.
    pub fn restitution(&self) -> f64 {
        self.restitution
    }
    /// `α`.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }
}

impl Dashpot for Tsuji {
    fn name(&self) -> &'static str {
        "tsuji"
    }
    fn coefficient(&self, k: f64, reduced_mass: f64) -> f64 {
        self.alpha * (reduced_mass * k).sqrt()
    }
    #[inline(always)]
    fn eta(&self, c: f64, overlap: f64) -> f64 {
        c * overlap.sqrt().sqrt()
    }
}

/// The viscoelastic Hertz dashpot of Kuwabara & Kono (1987) and Brilliantov et al. (1996):
/// `F = k δ^{3/2} + (3/2) A k δ^{1/2} δ̇`, `A` (s) a material damping time. Its restitution
/// depends on the impact speed through `β = (3/2) A (k/m*)^{2/5} v^{1/5}` alone
/// ([`kuwabara_kono_restitution`]); for small `β`, `e = 1 − 1.1534 β + O(β²)` (the constant of
/// Schwager & Pöschel 1998, reproduced by [`scaled_collision`] in the tests).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KuwabaraKono {
    damping_time: f64,
}

impl KuwabaraKono {
    /// The dashpot of damping time `A` (s), finite and ≥ 0 (0: the elastic law's forces).
    pub fn new(damping_time: f64) -> Result<Self> {
        if damping_time.is_finite() && damping_time >= 0.0 {
            Ok(KuwabaraKono { damping_time })
        } else {
            Err(DemError::invalid(
                "kuwabara-kono damping time A",
                damping_time,
                "must be finite and >= 0 s",
            ))
        }
    }
    /// `A`, s.
    pub fn damping_time(&self) -> f64 {
        self.damping_time
    }
}

impl Dashpot for KuwabaraKono {
    fn name(&self) -> &'static str {
        "kuwabara-kono"
    }
    fn coefficient(&self, k: f64, _reduced_mass: f64) -> f64 {
        1.5 * self.damping_time * k
    }
    #[inline(always)]
    fn eta(&self, c: f64, overlap: f64) -> f64 {
        c * overlap.sqrt()
    }
}

/// Per-pair constants of a [`Damped`] law: the elastic law's and the dashpot's `c`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampedParams<P> {
    /// The elastic law's constants.
    pub elastic: P,
    /// The dashpot's constant `c` ([`Dashpot::coefficient`]).
    pub c: f64,
}

/// An elastic law `F_e(δ)` with a normal dashpot: `F = max(0, F_e(δ) + η(δ) δ̇)` while the
/// bodies overlap (`δ > 0`), `F_e(δ)` otherwise, `δ̇` the rate of the overlap (positive while
/// approaching).
///
/// **The clamp.** On the way out a dashpot pulls (`η δ̇ < 0`), and near the end of a collision
/// it would outweigh the elastic force and hold the bodies together; the total is clamped at
/// zero instead (LAMMPS's `limit_damping`), so a contact never pulls. **Energy:** the elastic
/// part stays the potential (`energy`, `force`), so the power taken out of the motion is
/// `(F − F_e) δ̇` ([`Contact::dissipation_power`]): `η δ̇²` unclamped, and `F_e |δ̇|` (less)
/// while clamped, when the stored elastic energy is released into nothing instead of into
/// the rebound. Both are `≥ 0`, and integrating that power is exactly what closes the
/// balance kinetic + potential + dissipated.
///
/// Composes with [`crate::TensionCutoff`] either way round (`TensionCutoff(Damped(Hertz))` and
/// `Damped(TensionCutoff(Hertz))` give the same forces): the dashpot acts only in contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Damped<C, D> {
    /// The elastic law.
    pub law: C,
    /// The dashpot.
    pub dashpot: D,
}

impl<C, D> Damped<C, D> {
    /// `law` with `dashpot`.
    pub fn new(law: C, dashpot: D) -> Self {
        Damped { law, dashpot }
    }
}

impl<C, D> Contact for Damped<C, D>
where
    C: Contact,
    C::Params: HertzStiffness,
    D: Dashpot,
{
    type Params = DampedParams<C::Params>;
    const USES_VELOCITY: bool = true;

    fn name(&self) -> &'static str {
        self.dashpot.name()
    }
    fn pair_params(&self, a: &Body, b: &Body) -> Result<Self::Params> {
        let elastic = self.law.pair_params(a, b)?;
        let mu = dem_core::reduced_mass(a.mass, b.mass);
        let c = self.dashpot.coefficient(elastic.hertz_k(), mu);
        if !(c.is_finite() && c >= 0.0) {
            return Err(DemError::invalid(
                format!("{} damping constant of a pair", self.dashpot.name()),
                c,
                "must be finite and >= 0",
            ));
        }
        Ok(DampedParams { elastic, c })
    }
    fn contact_distance(&self, a: &Body, b: &Body) -> f64 {
        self.law.contact_distance(a, b)
    }
    #[inline(always)]
    fn force(&self, p: &Self::Params, overlap: f64) -> f64 {
        self.law.force(&p.elastic, overlap)
    }
    #[inline(always)]
    fn energy(&self, p: &Self::Params, overlap: f64) -> f64 {
        self.law.energy(&p.elastic, overlap)
    }
    #[inline(always)]
    fn stiffness(&self, p: &Self::Params, overlap: f64) -> f64 {
        self.law.stiffness(&p.elastic, overlap)
    }
    fn compressive_only(&self) -> bool {
        self.law.compressive_only()
    }
    /// The elastic collision's scales (the dashpot only shortens the contact a little).
    fn impact_scale(&self, p: &Self::Params, reduced_mass: f64, speed: f64) -> Option<ImpactScale> {
        self.law.impact_scale(&p.elastic, reduced_mass, speed)
    }
    /// `max(0, F_e + η δ̇)` in contact (a NaN goes through, not to 0).
    #[inline(always)]
    fn force_at_rate(&self, p: &Self::Params, overlap: f64, rate: f64) -> f64 {
        let f = self.law.force(&p.elastic, overlap);
        if overlap > 0.0 {
            clamped(f + self.dashpot.eta(p.c, overlap) * rate)
        } else {
            f
        }
    }
    /// Both with the elastic force computed once.
    #[inline(always)]
    fn force_and_power(&self, p: &Self::Params, overlap: f64, rate: f64) -> (f64, f64) {
        let f = self.law.force(&p.elastic, overlap);
        if overlap > 0.0 {
            let total = clamped(f + self.dashpot.eta(p.c, overlap) * rate);
            (total, (total - f) * rate)
        } else {
            (f, 0.0)
        }
    }
    /// `(F − F_e) δ̇` with the elastic force computed once.
    #[inline]
    fn dissipation_power(&self, p: &Self::Params, overlap: f64, rate: f64) -> f64 {
        if overlap > 0.0 {
            let f = self.law.force(&p.elastic, overlap);
            (clamped(f + self.dashpot.eta(p.c, overlap) * rate) - f) * rate
        } else {
            0.0
        }
    }
}

/// The clamp of [`Damped`]: a negative total becomes 0; a NaN goes through.
#[inline(always)]
fn clamped(total: f64) -> f64 {
    if total < 0.0 { 0.0 } else { total }
}

/// The restitution check of the constructors: in (0, 1].
fn check_restitution(e: f64) -> Result<()> {
    if e > 0.0 && e <= 1.0 {
        Ok(())
    } else {
        Err(DemError::invalid("restitution", e, "must be in (0, 1]"))
    }
}

/// The end of a scaled collision ([`scaled_collision`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScaledCollision {
    /// The restitution coefficient `−ξ'` at separation.
    pub restitution: f64,
    /// The largest `ξ` (the peak overlap in units of `δ₀ = v T`).
    pub peak: f64,
    /// The duration of the contact force, in units of `T`.
    pub duration: f64,
}

/// Integrates the scaled damped Hertz collision `ξ'' = −f`, `f = max(0, ξ^{3/2} + c ξ^q ξ')`,
/// `ξ(0) = 0`, `ξ'(0) = 1`, `q` = 1/4 or 1/2, with RK4 of largest step `h` (see the module's
/// documentation), until `ξ` returns to 0 or `f` to 0 (after which the pair flies apart freely).
///
/// # Panics
/// When `q` is neither 0.25 nor 0.5, or `c < 0`.
pub fn scaled_collision(c: f64, q: f64, h: f64) -> ScaledCollision {
    assert!(q == 0.25 || q == 0.5, "q = {q}");
    assert!(c >= 0.0, "c = {c}");
    let pow_q = |x: f64| if q == 0.25 { x.sqrt().sqrt() } else { x.sqrt() };
    // Force (the clamped total) and the end test on a state (ξ, ξ').
    let force = move |x: f64, v: f64| {
        if x <= 0.0 {
            return 0.0;
        }
        let f = x * x.sqrt() + c * pow_q(x) * v;
        if f < 0.0 { 0.0 } else { f }
    };
    let ended = move |x: f64, v: f64| v < 0.0 && (x <= 0.0 || force(x, v) <= 0.0);
    let rk4 = move |(x, v): (f64, f64), dt: f64| {
        let (k1x, k1v) = (v, -force(x, v));
        let (k2x, k2v) = (
            v + 0.5 * dt * k1v,
            -force(x + 0.5 * dt * k1x, v + 0.5 * dt * k1v),
        );
        let (k3x, k3v) = (
            v + 0.5 * dt * k2v,
            -force(x + 0.5 * dt * k2x, v + 0.5 * dt * k2v),
        );
        let (k4x, k4v) = (v + dt * k3v, -force(x + dt * k3x, v + dt * k3v));
        (
            x + dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x),
            v + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v),
        )
    };
    // The start: ξ'' ≈ −c τ^q while ξ ≈ τ (the Hertz term is O(τ^{3/2}), below rounding here).
    let t0: f64 = 1e-8;
    let mut t = t0;
    let mut s = (
        t0 - c * t0.powf(2.0 + q) / ((1.0 + q) * (2.0 + q)),
        1.0 - c * t0.powf(1.0 + q) / (1.0 + q),
    );
    let mut peak = s.0;
    loop {
        let dt = (0.01 * t).min(h);
        let next = rk4(s, dt);
        if ended(next.0, next.1) {
            // Bisect the step for the end.
            let (mut lo, mut hi) = (0.0, dt);
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                let m = rk4(s, mid);
                if ended(m.0, m.1) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            let end = rk4(s, hi);
            return ScaledCollision {
                restitution: -end.1,
                peak,
                duration: t + hi,
            };
        }
        s = next;
        t += dt;
        peak = peak.max(s.0);
    }
}

/// The largest RK4 step of [`tsuji_alpha`] and [`kuwabara_kono_restitution`]; halving it changes
/// their restitutions by less than 1e-12 (tested).
pub const SCALED_STEP: f64 = 2e-4;

/// The restitution coefficient of a Tsuji contact of constant `α` ([`scaled_collision`]).
pub fn tsuji_restitution(alpha: f64) -> f64 {
    scaled_collision(alpha, 0.25, SCALED_STEP).restitution
}

/// The Tsuji constant `α` whose Hertz binary collision rebounds with `e` (in (0, 1]): the root
/// of `tsuji_restitution(α) = e` by bisection on a bracket found by doubling, to `|Δe| < 1e-13`
/// or the bracket's rounding. 0 for `e = 1`.
///
/// # Panics
/// When `e` is outside (0, 1].
pub fn tsuji_alpha(e: f64) -> f64 {
    assert!(e > 0.0 && e <= 1.0, "restitution {e}");
    if e == 1.0 {
        return 0.0;
    }
    let mut hi = 0.1;
    while tsuji_restitution(hi) > e {
        hi *= 2.0;
    }
    let mut lo = 0.0;
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        let got = tsuji_restitution(mid);
        if (got - e).abs() < 1e-13 {
            return mid;
        }
        if got > e {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= f64::EPSILON * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// The restitution coefficient of a Kuwabara–Kono contact of damping time `A` (s) and Hertz
/// constant `k` (N/m^{3/2}) for a pair of reduced mass `m*` (kg) meeting at `speed` (m/s):
/// the scaled collision at `β = (3/2) A (k/m*)^{2/5} v^{1/5}`. Falls from 1 as `v^{1/5}` grows.
pub fn kuwabara_kono_restitution(damping_time: f64, k: f64, reduced_mass: f64, speed: f64) -> f64 {
    let beta = kuwabara_kono_beta(damping_time, k, reduced_mass, speed);
    scaled_collision(beta, 0.5, SCALED_STEP).restitution
}

/// `β = (3/2) A (k/m*)^{2/5} v^{1/5}`, the one number a Kuwabara–Kono collision depends on.
pub fn kuwabara_kono_beta(damping_time: f64, k: f64, reduced_mass: f64, speed: f64) -> f64 {
    1.5 * damping_time * (k / reduced_mass).powf(0.4) * speed.powf(0.2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The elastic collision (`c = 0`): `e = 1`, the peak `ξ_max = (5/4)^{2/5}` (the kinetic
    /// energy `1/2` all stored as `(2/5) ξ^{5/2}`) and the duration `2.943 26 ξ_max` (the Hertz
    /// contact time `(4/5) B(2/5, 1/2) δ_max / v`).
    #[test]
    fn elastic_scaled_collision() {
        let s = scaled_collision(0.0, 0.25, SCALED_STEP);
        assert!((s.restitution - 1.0).abs() < 1e-12, "{s:?}");
        let peak = 1.25f64.powf(0.4);
        // The peak is sampled at the steps: to (h/2)² ξ''/2 ≈ 1e-8.
        assert!((s.peak - peak).abs() < 3e-8, "{s:?}");
        assert!((s.duration - 2.943_26 * peak).abs() < 2e-5 * peak, "{s:?}");
    }

    /// Halving the largest step changes the restitution by less than 1e-12.
    #[test]
    fn scaled_collision_is_converged() {
        for (c, q) in [(0.2, 0.25), (1.0, 0.25), (0.05, 0.5), (0.5, 0.5)] {
            let a = scaled_collision(c, q, SCALED_STEP).restitution;
            let b = scaled_collision(c, q, 0.5 * SCALED_STEP).restitution;
            assert!((a - b).abs() < 1e-12, "c {c}, q {q}: {a} vs {b}");
        }
    }

    /// α(e) inverts e(α) to 1e-12, and grows as e falls.
    #[test]
    fn tsuji_alpha_inverts_restitution() {
        let mut last = 0.0;
        for e in [0.95, 0.8, 0.5, 0.2] {
            let a = tsuji_alpha(e);
            assert!(a > last, "α({e}) = {a}");
            assert!((tsuji_restitution(a) - e).abs() < 1e-12);
            last = a;
        }
    }

    /// The small-damping slope of Kuwabara–Kono, `e ≈ 1 − C₁ β`, against the published
    /// `C₁ = 1.15344` (Schwager & Pöschel 1998): an independent check of the solver.
    #[test]
    fn kuwabara_kono_small_damping_slope() {
        let b = 1e-4;
        let c1 = (1.0 - scaled_collision(b, 0.5, SCALED_STEP).restitution) / b;
        // With the next term, e = 1 − C₁β + C₂β², C₂ = 0.798: C₁ − C₂β = 1.15336 at β = 1e-4
        // (measured 1.153369).
        assert!((c1 - (1.15344 - 0.798 * b)).abs() < 5e-5, "C1 = {c1}");
    }
}
