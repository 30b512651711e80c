//! Damped contact laws: an elastic power law plus a normal dashpot `η(δ) δ̇` (see [`Damped`]).
//!
//! * [`Tsuji`]: `η = α √(m* k) δ^{(n−1)/2}` on a law `F = k δ^n`, given by its restitution
//!   coefficient `e`, with `α(e, n)` found by solving that law's own scaled binary collision
//!   ([`tsuji_alpha_for`]; Hertz, `n = 3/2`: `η = α √(m* k) δ^{1/4}`, [`tsuji_alpha`]);
//! * [`KuwabaraKono`]: the viscoelastic contact `η = A dF_e/dδ = n A k δ^{n−1}` of a material
//!   damping time `A` (Hertz: `(3/2) A k δ^{1/2}`), whose restitution falls with the impact
//!   speed ([`kuwabara_kono_restitution`]).
//!
//! **Only laws with the scaling.** A dashpot is calibrated for the exponent of the law it
//! wraps: [`Damped::new`] asks the law for `n` ([`PowerLawScaling`], a trait bound, so that a law
//! without a power-law scaling cannot be wrapped at all) and re-solves `α` for it. Nothing solved
//! for one exponent is applied to another.
//!
//! **The scaled collision.** A pair `F = k δ^n` of reduced mass `m*` meeting at speed `v`, in
//! units of `δ₀ = v T` and `T = (m*/k)^{1/(n+1)} v^{(1−n)/(n+1)}` (Hertz: `(m*/k)^{2/5}
//! v^{-1/5}`), obeys `ξ'' = −ξ^n − c ξ^q ξ'` from `ξ = 0`, `ξ' = 1`. The dashpot's constant
//! comes out as `c = α √(m*k) δ₀^q T / m* = α (k/m*)^{1/2} v^q T^{1+q}`, free of `v` and of
//! the pair exactly when `1 + q = (n+1)/2`, i.e. `q = (n−1)/2` (Tsuji: `e` depends on `α` alone;
//! `q = 1/4` for Hertz, `0` for a linear spring, whose dashpot is the constant `η = α √(m*k)`);
//! with `q = n − 1`, `c = β = n A (k/m*) δ₀^{n−1} T` grows with `v` (Kuwabara–Kono; Hertz:
//! `β = (3/2) A (k/m*)^{2/5} v^{1/5}`). [`scaled_power_collision`] integrates it (the series
//! `ξ' = 1 − c τ^{1+q}/(1+q)` for the first `10⁻⁸`, then RK4 on a step growing as `τ/100` up
//! to `h`), stopping where the pair separates or the clamped force vanishes, both located by
//! bisection of the last step.
use crate::hertz::{Hertz, HertzParams, HertzSphereCylinder, HertzSphereSphere, HertzSphereWall};
use crate::linear::{LinearSpring, TensionCutoff};
use dem_core::{Body, Contact, DemError, ImpactScale, Result};

/// The Hertz exponent, `n = 3/2`.
pub const HERTZ_EXPONENT: f64 = 1.5;

/// A contact law with the scaling of a power law `F = k δ^n` in compression: one exponent `n`
/// for the whole law and a constant `k` per pair. What a dashpot needs to be calibrated for a
/// law ([`Damped`] requires it): the exponent fixes the dashpot's shape and the scaled collision
/// its constant is solved from, `k` (with the reduced mass) its per-pair constant.
///
/// Implemented by every Hertz law (`n = 3/2`), [`LinearSpring`] (`n = 1`), [`crate::PowerLaw`]
/// and [`TensionCutoff`] of any of them. A law whose force is not `k δ^n` must not implement it:
/// the dashpot would be calibrated for a collision the law does not have.
pub trait PowerLawScaling: Contact {
    /// `n` of `F = k δ^n` (finite, ≥ 1).
    fn exponent(&self) -> f64;
    /// `k` of a pair, N/m^n.
    fn power_law_k(&self, params: &Self::Params) -> f64;
    /// `δ^{(n−1)/2}` at `overlap > 0`: the shape of Tsuji's dashpot. Laws override it with
    /// cheaper arithmetic for their exponent (Hertz: two square roots).
    #[inline(always)]
    fn tsuji_shape(&self, overlap: f64) -> f64 {
        overlap.powf(0.5 * (self.exponent() - 1.0))
    }
    /// `δ^{n−1}` at `overlap > 0`: the shape of the viscoelastic dashpot (`dF_e/dδ / (n k)`).
    #[inline(always)]
    fn viscoelastic_shape(&self, overlap: f64) -> f64 {
        overlap.powf(self.exponent() - 1.0)
    }
}

macro_rules! hertz_scaling {
    ($($law:ty),*) => {$(
        impl PowerLawScaling for $law {
            #[inline(always)]
            fn exponent(&self) -> f64 {
                HERTZ_EXPONENT
            }
            #[inline(always)]
            fn power_law_k(&self, p: &HertzParams) -> f64 {
                p.k
            }
            #[inline(always)]
            fn tsuji_shape(&self, overlap: f64) -> f64 {
                overlap.sqrt().sqrt()
            }
            #[inline(always)]
            fn viscoelastic_shape(&self, overlap: f64) -> f64 {
                overlap.sqrt()
            }
        }
    )*};
}

hertz_scaling!(
    Hertz,
    HertzSphereSphere,
    HertzSphereCylinder,
    HertzSphereWall
);

impl PowerLawScaling for LinearSpring {
    #[inline(always)]
    fn exponent(&self) -> f64 {
        1.0
    }
    #[inline(always)]
    fn power_law_k(&self, k: &f64) -> f64 {
        *k
    }
    #[inline(always)]
    fn tsuji_shape(&self, _overlap: f64) -> f64 {
        1.0
    }
    #[inline(always)]
    fn viscoelastic_shape(&self, _overlap: f64) -> f64 {
        1.0
    }
}

/// The cut-off changes nothing in compression, where the dashpot acts.
impl<C: PowerLawScaling> PowerLawScaling for TensionCutoff<C> {
    #[inline(always)]
    fn exponent(&self) -> f64 {
        self.0.exponent()
    }
    #[inline(always)]
    fn power_law_k(&self, p: &C::Params) -> f64 {
        self.0.power_law_k(p)
    }
    #[inline(always)]
    fn tsuji_shape(&self, overlap: f64) -> f64 {
        self.0.tsuji_shape(overlap)
    }
    #[inline(always)]
    fn viscoelastic_shape(&self, overlap: f64) -> f64 {
        self.0.viscoelastic_shape(overlap)
    }
}

/// A normal dashpot `η(δ) = c · g(δ)` for a power law `F = k δ^n`, with a per-pair constant `c`
/// built once at assembly and a shape `g` given by the law ([`PowerLawScaling`]).
pub trait Dashpot: Clone + Copy + Send + Sync + std::fmt::Debug + PartialEq + 'static {
    /// A short name (`"tsuji"`, `"kuwabara-kono"`).
    fn name(&self) -> &'static str;
    /// The same dashpot calibrated for a law of exponent `n` (finite, ≥ 1: [`Damped`] checks it
    /// first). Called by [`Damped::new`] with the wrapped law's exponent.
    fn for_exponent(&self, n: f64) -> Self;
    /// The exponent `n` the dashpot is calibrated for.
    fn exponent(&self) -> f64;
    /// The pair's constant `c` from its `k` (N/m^n) and reduced mass (kg).
    fn coefficient(&self, k: f64, reduced_mass: f64) -> f64;
    /// `η(δ) = c · g(δ)` at `overlap > 0` for `law`, N·s/m.
    fn eta<L: PowerLawScaling>(&self, law: &L, c: f64, overlap: f64) -> f64;
}

/// Tsuji's dashpot `η = α √(m* k) δ^{(n−1)/2}` (Tsuji, Tanaka, Ishida 1992, for Hertz:
/// `δ^{1/4}`), whose restitution does not depend on the impact speed, made from the restitution
/// coefficient itself: `α(e, n)` is solved from the scaled collision of the law it wraps
/// ([`tsuji_alpha_for`]), not taken from a fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tsuji {
    restitution: f64,
    alpha: f64,
    exponent: f64,
}

impl Tsuji {
    /// The dashpot that makes a binary collision rebound with `restitution` in (0, 1]
    /// (1: `α = 0`, the elastic law's forces to the bit), solved for Hertz (`n = 3/2`);
    /// [`Damped::new`] re-solves it for the exponent of the law it wraps.
    pub fn from_restitution(restitution: f64) -> Result<Self> {
        check_restitution(restitution)?;
        Ok(Tsuji {
            restitution,
            alpha: tsuji_alpha(restitution),
            exponent: HERTZ_EXPONENT,
        })
    }
    /// The dashpot for a law `F = k δ^n` (`n` finite, ≥ 1) rebounding with `restitution`.
    pub fn for_power_law(restitution: f64, n: f64) -> Result<Self> {
        check_restitution(restitution)?;
        check_exponent(n)?;
        Ok(Tsuji {
            restitution,
            alpha: tsuji_alpha_for(restitution, n),
            exponent: n,
        })
    }
    /// The restitution coefficient it was made for.
    pub fn restitution(&self) -> f64 {
        self.restitution
    }
    /// `α`, for the exponent [`Dashpot::exponent`].
    pub fn alpha(&self) -> f64 {
        self.alpha
    }
}

impl Dashpot for Tsuji {
    fn name(&self) -> &'static str {
        "tsuji"
    }
    /// Re-solves `α` unless it was solved for `n` already (Hertz's `α` stays bit for bit).
    fn for_exponent(&self, n: f64) -> Self {
        if n == self.exponent {
            *self
        } else {
            Tsuji {
                restitution: self.restitution,
                alpha: tsuji_alpha_for(self.restitution, n),
                exponent: n,
            }
        }
    }
    fn exponent(&self) -> f64 {
        self.exponent
    }
    fn coefficient(&self, k: f64, reduced_mass: f64) -> f64 {
        self.alpha * (reduced_mass * k).sqrt()
    }
    #[inline(always)]
    fn eta<L: PowerLawScaling>(&self, law: &L, c: f64, overlap: f64) -> f64 {
        c * law.tsuji_shape(overlap)
    }
}

/// The viscoelastic dashpot of Kuwabara & Kono (1987) and Brilliantov et al. (1996),
/// `F = F_e + A dF_e/dt`, `A` (s) a material damping time: for `F_e = k δ^n`,
/// `η = n A k δ^{n−1}` (Hertz: `F = k δ^{3/2} + (3/2) A k δ^{1/2} δ̇`). Its restitution
/// depends on the impact speed through `β = n A (k/m*) δ₀^{n−1} T` alone (Hertz:
/// `β = (3/2) A (k/m*)^{2/5} v^{1/5}`, [`kuwabara_kono_restitution`]); for Hertz and small `β`,
/// `e = 1 − 1.1534 β + O(β²)` (the constant of Schwager & Pöschel 1998, reproduced by
/// [`scaled_collision`] in the tests).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KuwabaraKono {
    damping_time: f64,
    exponent: f64,
}

impl KuwabaraKono {
    /// The dashpot of damping time `A` (s), finite and ≥ 0 (0: the elastic law's forces).
    pub fn new(damping_time: f64) -> Result<Self> {
        if damping_time.is_finite() && damping_time >= 0.0 {
            Ok(KuwabaraKono {
                damping_time,
                exponent: HERTZ_EXPONENT,
            })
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
    /// `A` is the material's; only the factor `n` of `dF_e/dδ` follows the law.
    fn for_exponent(&self, n: f64) -> Self {
        KuwabaraKono {
            damping_time: self.damping_time,
            exponent: n,
        }
    }
    fn exponent(&self) -> f64 {
        self.exponent
    }
    fn coefficient(&self, k: f64, _reduced_mass: f64) -> f64 {
        self.exponent * self.damping_time * k
    }
    #[inline(always)]
    fn eta<L: PowerLawScaling>(&self, law: &L, c: f64, overlap: f64) -> f64 {
        c * law.viscoelastic_shape(overlap)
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

/// An elastic law `F_e(δ) = k δ^n` with a normal dashpot: `F = max(0, F_e(δ) + η(δ) δ̇)` while
/// the bodies overlap (`δ > 0`), `F_e(δ)` otherwise, `δ̇` the rate of the overlap (positive while
/// approaching). Made only by [`Damped::new`], which calibrates the dashpot for the law's
/// exponent ([`PowerLawScaling`]).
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
///
/// ```
/// use dem_contacts::{Damped, Dashpot, PowerLaw, TensionCutoff, Tsuji};
///
/// // Tsuji's α for e = 0.9 is solved for Hertz, then again for the law's own n = 1.8.
/// let law = Damped::new(TensionCutoff(PowerLaw::new(1e9, 1.8)?), Tsuji::from_restitution(0.9)?);
/// assert_eq!(law.dashpot().exponent(), 1.8);
/// assert!(law.dashpot().alpha() != Tsuji::from_restitution(0.9)?.alpha());
/// # Ok::<(), dem_core::DemError>(())
/// ```
///
/// A law without the power-law scaling cannot be wrapped: it does not compile.
///
/// ```compile_fail
/// use dem_contacts::{Damped, Tsuji};
/// use dem_core::{Body, Contact, Result};
///
/// /// `F = k δ^{1.8}`, the user's own law of issue 27, without `PowerLawScaling`.
/// #[derive(Debug, Clone, Copy)]
/// struct Mine;
/// impl Contact for Mine {
///     type Params = f64;
///     fn name(&self) -> &'static str { "mine" }
///     fn pair_params(&self, _: &Body, _: &Body) -> Result<f64> { Ok(1e9) }
///     fn force(&self, k: &f64, d: f64) -> f64 { k * d.max(0.0).powf(1.8) }
///     fn energy(&self, k: &f64, d: f64) -> f64 { k * d.max(0.0).powf(2.8) / 2.8 }
///     fn stiffness(&self, k: &f64, d: f64) -> f64 { 1.8 * k * d.max(0.0).powf(0.8) }
/// }
/// let law = Damped::new(Mine, Tsuji::from_restitution(0.9).unwrap());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Damped<C, D> {
    law: C,
    dashpot: D,
}

impl<C: PowerLawScaling, D: Dashpot> Damped<C, D> {
    /// `law` with `dashpot` calibrated for the law's exponent ([`Dashpot::for_exponent`]; for
    /// Tsuji on a law other than Hertz this solves `α(e, n)`, a few milliseconds). An exponent
    /// that is not finite and ≥ 1 leaves the dashpot uncalibrated, and assembling a pair then
    /// fails ([`Contact::pair_params`]).
    pub fn new(law: C, dashpot: D) -> Self {
        let n = law.exponent();
        let dashpot = if check_exponent(n).is_ok() {
            dashpot.for_exponent(n)
        } else {
            dashpot
        };
        Damped { law, dashpot }
    }
    /// The elastic law.
    pub fn law(&self) -> &C {
        &self.law
    }
    /// The dashpot, as calibrated for the law.
    pub fn dashpot(&self) -> &D {
        &self.dashpot
    }
}

impl<C, D> Contact for Damped<C, D>
where
    C: PowerLawScaling,
    D: Dashpot,
{
    type Params = DampedParams<C::Params>;
    const USES_VELOCITY: bool = true;

    fn name(&self) -> &'static str {
        self.dashpot.name()
    }
    /// Fails when the dashpot is not calibrated for the law's exponent (which [`Damped::new`]
    /// ensures unless the exponent is invalid), or the pair's constant is not finite.
    fn pair_params(&self, a: &Body, b: &Body) -> Result<Self::Params> {
        let n = self.law.exponent();
        check_exponent(n)?;
        if self.dashpot.exponent() != n {
            return Err(DemError::invalid(
                format!(
                    "{} dashpot's exponent (the wrapped law's n = {n})",
                    self.dashpot.name()
                ),
                self.dashpot.exponent(),
                "must be the wrapped law's (make it with Damped::new)",
            ));
        }
        let elastic = self.law.pair_params(a, b)?;
        let mu = dem_core::reduced_mass(a.mass, b.mass);
        let c = self.dashpot.coefficient(self.law.power_law_k(&elastic), mu);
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
            clamped(f + self.dashpot.eta(&self.law, p.c, overlap) * rate)
        } else {
            f
        }
    }
    /// Both with the elastic force computed once.
    #[inline(always)]
    fn force_and_power(&self, p: &Self::Params, overlap: f64, rate: f64) -> (f64, f64) {
        let f = self.law.force(&p.elastic, overlap);
        if overlap > 0.0 {
            let total = clamped(f + self.dashpot.eta(&self.law, p.c, overlap) * rate);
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
            (clamped(f + self.dashpot.eta(&self.law, p.c, overlap) * rate) - f) * rate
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

/// The exponent check of a law a dashpot is calibrated for: finite, ≥ 1.
pub(crate) fn check_exponent(n: f64) -> Result<()> {
    if n.is_finite() && n >= 1.0 {
        Ok(())
    } else {
        Err(DemError::invalid(
            "power-law exponent n",
            n,
            "must be finite and >= 1",
        ))
    }
}

/// The end of a scaled collision ([`scaled_power_collision`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScaledCollision {
    /// The restitution coefficient `−ξ'` at separation.
    pub restitution: f64,
    /// The largest `ξ` (the peak overlap in units of `δ₀ = v T`).
    pub peak: f64,
    /// The duration of the contact force, in units of `T`.
    pub duration: f64,
}

/// `x^p` at `x > 0`, with the exact square roots where Hertz's arithmetic used them (so that
/// Hertz's scaled collision keeps its bits).
#[inline(always)]
fn pow(x: f64, p: f64) -> f64 {
    if p == 1.5 {
        x * x.sqrt()
    } else if p == 0.5 {
        x.sqrt()
    } else if p == 0.25 {
        x.sqrt().sqrt()
    } else if p == 0.0 {
        1.0
    } else if p == 1.0 {
        x
    } else {
        x.powf(p)
    }
}

/// The scaled damped Hertz collision: [`scaled_power_collision`] with `n = 3/2`.
///
/// # Panics
/// When `q < 0` or `c < 0`.
pub fn scaled_collision(c: f64, q: f64, h: f64) -> ScaledCollision {
    scaled_power_collision(HERTZ_EXPONENT, c, q, h)
}

/// Integrates the scaled damped collision of a power law,
/// `ξ'' = −f`, `f = max(0, ξ^n + c ξ^q ξ')`, `ξ(0) = 0`, `ξ'(0) = 1` (`q = (n−1)/2`: Tsuji,
/// `q = n − 1`: Kuwabara–Kono), with RK4 of largest step `h` (see the module's documentation),
/// until `ξ` returns to 0 or `f` to 0 (after which the pair flies apart freely).
///
/// # Panics
/// When `n < 1`, `q < 0` or `c < 0` (or any is NaN).
pub fn scaled_power_collision(n: f64, c: f64, q: f64, h: f64) -> ScaledCollision {
    assert!(n >= 1.0 && n.is_finite(), "n = {n}");
    assert!(q >= 0.0 && q.is_finite(), "q = {q}");
    assert!(c >= 0.0, "c = {c}");
    // Force (the clamped total) and the end test on a state (ξ, ξ').
    let force = move |x: f64, v: f64| {
        if x <= 0.0 {
            return 0.0;
        }
        let f = pow(x, n) + c * pow(x, q) * v;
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
    // The start: ξ'' ≈ −c τ^q while ξ ≈ τ (the elastic term, O(τ^{n+1}) in ξ', is below
    // rounding here for every n ≥ 1).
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
/// their restitutions by less than 1e-12 (tested, for `n` from 1 to 2.5).
pub const SCALED_STEP: f64 = 2e-4;

/// Tsuji's dashpot exponent for a law of exponent `n`: `q = (n−1)/2`, the only one that makes
/// the restitution independent of the impact speed (see the module's documentation).
pub fn tsuji_shape_exponent(n: f64) -> f64 {
    0.5 * (n - 1.0)
}

/// The restitution coefficient of a Tsuji contact of constant `α` on Hertz
/// ([`scaled_collision`]).
pub fn tsuji_restitution(alpha: f64) -> f64 {
    tsuji_restitution_for(alpha, HERTZ_EXPONENT)
}

/// The restitution coefficient of a Tsuji contact of constant `α` on `F = k δ^n`.
///
/// # Panics
/// When `n < 1` or `α < 0`.
pub fn tsuji_restitution_for(alpha: f64, n: f64) -> f64 {
    scaled_power_collision(n, alpha, tsuji_shape_exponent(n), SCALED_STEP).restitution
}

/// The Tsuji constant `α` whose Hertz binary collision rebounds with `e` (in (0, 1]):
/// [`tsuji_alpha_for`] with `n = 3/2`.
///
/// # Panics
/// When `e` is outside (0, 1].
pub fn tsuji_alpha(e: f64) -> f64 {
    tsuji_alpha_for(e, HERTZ_EXPONENT)
}

/// The Tsuji constant `α` whose binary collision under `F = k δ^n` rebounds with `e` (in
/// (0, 1]): the root of `tsuji_restitution_for(α, n) = e` by bisection on a bracket found by
/// doubling, to `|Δe| < 1e-13` or the bracket's rounding. 0 for `e = 1`.
///
/// # Panics
/// When `e` is outside (0, 1] or `n` is not finite and ≥ 1.
pub fn tsuji_alpha_for(e: f64, n: f64) -> f64 {
    assert!(e > 0.0 && e <= 1.0, "restitution {e}");
    if e == 1.0 {
        return 0.0;
    }
    let mut hi = 0.1;
    while tsuji_restitution_for(hi, n) > e {
        hi *= 2.0;
    }
    let mut lo = 0.0;
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        let got = tsuji_restitution_for(mid, n);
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

/// `β = (3/2) A (k/m*)^{2/5} v^{1/5}`, the one number a Kuwabara–Kono Hertz collision depends on.
pub fn kuwabara_kono_beta(damping_time: f64, k: f64, reduced_mass: f64, speed: f64) -> f64 {
    1.5 * damping_time * (k / reduced_mass).powf(0.4) * speed.powf(0.2)
}

/// [`kuwabara_kono_restitution`] for `F = k δ^n` (`k` in N/m^n): the scaled collision with
/// `q = n − 1` at `β = n A (k/m*) δ₀^{n−1} T`, `T = (m*/k)^{1/(n+1)} v^{(1−n)/(n+1)}`,
/// `δ₀ = v T`.
///
/// # Panics
/// When `n < 1` or the constants give `β < 0`.
pub fn kuwabara_kono_restitution_for(
    n: f64,
    damping_time: f64,
    k: f64,
    reduced_mass: f64,
    speed: f64,
) -> f64 {
    let t = (reduced_mass / k).powf(1.0 / (n + 1.0)) * speed.powf((1.0 - n) / (n + 1.0));
    let beta = n * damping_time * (k / reduced_mass) * (speed * t).powf(n - 1.0) * t;
    scaled_power_collision(n, beta, n - 1.0, SCALED_STEP).restitution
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

    /// Halving the largest step changes the restitution by less than 1e-12, for Hertz and for
    /// the power laws of the tests (Tsuji's and Kuwabara–Kono's shapes).
    #[test]
    fn scaled_collision_is_converged() {
        for (c, q) in [(0.2, 0.25), (1.0, 0.25), (0.05, 0.5), (0.5, 0.5)] {
            let a = scaled_collision(c, q, SCALED_STEP).restitution;
            let b = scaled_collision(c, q, 0.5 * SCALED_STEP).restitution;
            assert!((a - b).abs() < 1e-12, "c {c}, q {q}: {a} vs {b}");
        }
        for n in [1.0, 1.8, 2.5] {
            for (c, q) in [(0.3, tsuji_shape_exponent(n)), (0.1, n - 1.0)] {
                let a = scaled_power_collision(n, c, q, SCALED_STEP).restitution;
                let b = scaled_power_collision(n, c, q, 0.5 * SCALED_STEP).restitution;
                assert!((a - b).abs() < 1e-12, "n {n}, c {c}, q {q}: {a} vs {b}");
            }
        }
    }

    /// An independent check of the general scaled collision: for `n = 1`, `q = 0` it is the
    /// damped oscillator `ξ'' = −ξ − 2ζ ξ'`, `ζ = α/2`, whose clamped force `ξ + 2ζ ξ'` first
    /// vanishes at `θ = ω_d τ` with `tan θ = −2ζ ω_d / (1 − 2ζ²)` (θ in (π/2, π) for
    /// `ζ < 1/√2`), `ω_d = √(1 − ζ²)`, leaving `e = −ξ'(τ) = −e^{−ζτ}(cos θ − ζ/ω_d sin θ)`.
    /// Tolerance 1e-11 (the RK4 solution's, see `scaled_collision_is_converged`).
    #[test]
    fn linear_dashpot_matches_the_closed_form() {
        for alpha in [0.05, 0.3, 0.8, 1.2] {
            let zeta: f64 = 0.5 * alpha;
            let wd = (1.0 - zeta * zeta).sqrt();
            let theta = std::f64::consts::PI - (2.0 * zeta * wd / (1.0 - 2.0 * zeta * zeta)).atan();
            let tau = theta / wd;
            let e = -(-zeta * tau).exp() * (theta.cos() - zeta / wd * theta.sin());
            let got = scaled_power_collision(1.0, alpha, 0.0, SCALED_STEP);
            assert!(
                (got.restitution - e).abs() < 1e-11,
                "α {alpha}: {got:?} vs e {e}"
            );
            assert!(
                (got.duration - tau).abs() < 1e-9,
                "α {alpha}: {got:?} vs τ {tau}"
            );
        }
    }

    /// Hertz's α, solved by the general code, is the table of docs/dissipation.md to its 12
    /// digits (the values of the Hertz-only solver this replaced, which it keeps bit for bit).
    #[test]
    fn hertz_alpha_is_unchanged() {
        for (e, alpha) in [
            (0.5, 0.570813678782),
            (0.8, 0.166263051584),
            (0.9, 0.076619325689),
            (0.95, 0.036891165846),
        ] {
            assert!(
                (tsuji_alpha(e) - alpha).abs() < 6e-13,
                "e {e}: {}",
                tsuji_alpha(e)
            );
            assert_eq!(tsuji_alpha(e), tsuji_alpha_for(e, HERTZ_EXPONENT));
        }
    }

    /// α(e, n) inverts e(α, n) to 1e-12 for n in {1, 1.8, 2.5}, and is not Hertz's α: each
    /// exponent has its own calibration.
    #[test]
    fn tsuji_alpha_for_inverts_each_laws_restitution() {
        for n in [1.0, 1.8, 2.5] {
            for e in [0.95, 0.8, 0.5] {
                let a = tsuji_alpha_for(e, n);
                assert!(
                    (tsuji_restitution_for(a, n) - e).abs() < 1e-12,
                    "n {n}, e {e}"
                );
                assert!((a - tsuji_alpha(e)).abs() > 1e-3 * a, "n {n}, e {e}: {a}");
            }
        }
    }

    /// `Damped::new` calibrates the dashpot for the law: Hertz keeps `Tsuji::from_restitution`'s
    /// α to the bit, the linear spring gets `α(e, 1)`; Kuwabara–Kono takes the law's `n`.
    #[test]
    fn damped_new_calibrates_for_the_wrapped_law() {
        let t = Tsuji::from_restitution(0.8).unwrap();
        let on_hertz = Damped::new(TensionCutoff(Hertz), t);
        assert_eq!(on_hertz.dashpot().alpha().to_bits(), t.alpha().to_bits());
        let spring = LinearSpring::new(1e6).unwrap();
        let on_spring = Damped::new(TensionCutoff(spring), t);
        assert_eq!(on_spring.dashpot().exponent(), 1.0);
        assert_eq!(on_spring.dashpot().alpha(), tsuji_alpha_for(0.8, 1.0));
        let kk = Damped::new(spring, KuwabaraKono::new(1e-6).unwrap());
        assert_eq!(kk.dashpot().exponent(), 1.0);
        assert_eq!(kk.dashpot().coefficient(2.0, 1.0), 2e-6);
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
