//! A power-law contact `F = k δ^n` (see [`PowerLaw`]).
use crate::damped::{PowerLawScaling, SCALED_STEP, check_exponent, scaled_power_collision};
use dem_core::{Body, Contact, DemError, ImpactScale, Result, Shape};

/// Per-pair constant of [`PowerLaw`]: `k` of `F = k δ^n`, N/m^n.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerLawParams {
    /// Stiffness constant, N/m^n.
    pub k: f64,
}

/// How a [`PowerLaw`] gives each pair its `k`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum PairStiffness {
    /// The same `k` for every pair.
    Uniform(f64),
    /// `k = c · E* · R_eff^{2−n}`.
    Modulus(f64),
}

/// A power-law contact `F = k δ^n` (`n ≥ 1`), `U = k |δ|^{n+1}/(n+1)`, extended to `δ < 0` as the
/// odd function `F = k δ |δ|^{n−1}` as the Hertz laws are (a bonded law; wrap it in
/// [`crate::TensionCutoff`] for a contact that only pushes).
///
/// `k` per pair is either one constant ([`PowerLaw::new`]) or `c · E* · R_eff^{2−n}` from the
/// two bodies ([`PowerLaw::from_modulus`]: dimensionally right for any `n`, and the sphere–sphere
/// Hertz constant for `c = 4/3`, `n = 3/2`).
///
/// **The binary collision** ([`Contact::impact_scale`], for the automatic step): all the kinetic
/// energy `½ μ v²` stored at the peak, `δ_max = ((n+1) μ v² / (2k))^{1/(n+1)}`; the linearised
/// frequency `ω = √(n k δ_max^{n−1} / μ)`; the contact time `t_c = C(n) δ_max / v`, with `C(n)`
/// the duration of the law's own elastic scaled collision over its peak
/// ([`PowerLaw::contact_time_factor`]: `(2/(n+1)) B(1/(n+1), 1/2)`, `π` for `n = 1`, 2.94326
/// for Hertz), computed once by the constructors.
///
/// It has the scaling a dashpot needs ([`PowerLawScaling`]), so that
/// `Damped<TensionCutoff<PowerLaw>, Tsuji>` rebounds with the `e` asked for at every speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerLaw {
    exponent: f64,
    stiffness: PairStiffness,
    /// `n − 1` and `(n − 1)/2`, the powers of the stiffness and of Tsuji's dashpot.
    n_minus_1: f64,
    half_n_minus_1: f64,
    contact_time_factor: f64,
}

impl PowerLaw {
    /// `F = k δ^n` with the same `k` (N/m^n, finite, > 0) for every pair; `n` finite, ≥ 1.
    pub fn new(k: f64, n: f64) -> Result<Self> {
        if !(k.is_finite() && k > 0.0) {
            return Err(DemError::invalid(
                "power law k",
                k,
                "must be finite and > 0 N/m^n",
            ));
        }
        Self::with(PairStiffness::Uniform(k), n)
    }

    /// `F = k δ^n` with `k = c · E* · R_eff^{2−n}` per pair: `E*` the combined modulus of the
    /// two materials, `R_eff = R₁R₂/(R₁+R₂)` (a sphere or the side of a cylinder on a wall: its
    /// own radius). `c` dimensionless, finite, > 0; `n` finite, ≥ 1.
    pub fn from_modulus(c: f64, n: f64) -> Result<Self> {
        if !(c.is_finite() && c > 0.0) {
            return Err(DemError::invalid(
                "power law coefficient c",
                c,
                "must be finite and > 0",
            ));
        }
        Self::with(PairStiffness::Modulus(c), n)
    }

    fn with(stiffness: PairStiffness, n: f64) -> Result<Self> {
        check_exponent(n)?;
        let peak = ((n + 1.0) / 2.0).powf(1.0 / (n + 1.0));
        let duration = scaled_power_collision(n, 0.0, 0.0, SCALED_STEP).duration;
        Ok(PowerLaw {
            exponent: n,
            stiffness,
            n_minus_1: n - 1.0,
            half_n_minus_1: 0.5 * (n - 1.0),
            contact_time_factor: duration / peak,
        })
    }

    /// The exponent `n`.
    pub fn exponent(&self) -> f64 {
        self.exponent
    }

    /// `C(n)` of `t_c = C(n) δ_max / v`.
    pub fn contact_time_factor(&self) -> f64 {
        self.contact_time_factor
    }

    /// The binary collision of a pair of constant `k` and reduced mass `reduced_mass` at
    /// `speed` (see the type's documentation).
    pub fn impact(&self, k: f64, reduced_mass: f64, speed: f64) -> ImpactScale {
        let n = self.exponent;
        let d = ((n + 1.0) * reduced_mass * speed * speed / (2.0 * k)).powf(1.0 / (n + 1.0));
        ImpactScale {
            peak_overlap: d,
            omega: (n * k * d.powf(self.n_minus_1) / reduced_mass).sqrt(),
            contact_time: self.contact_time_factor * d / speed,
        }
    }
}

impl Contact for PowerLaw {
    type Params = PowerLawParams;

    fn name(&self) -> &'static str {
        "power law"
    }

    fn pair_params(&self, a: &Body, b: &Body) -> Result<PowerLawParams> {
        let k = match self.stiffness {
            PairStiffness::Uniform(k) => k,
            PairStiffness::Modulus(c) => {
                let r_eff = match (a.shape, b.shape) {
                    (Shape::Wall, Shape::Wall) => {
                        return Err(DemError::IncompatibleShapes {
                            law: "power law",
                            a: a.shape,
                            b: b.shape,
                        });
                    }
                    (Shape::Wall, _) => b.radius,
                    (_, Shape::Wall) => a.radius,
                    _ => a.radius * b.radius / (a.radius + b.radius),
                };
                c * a.material.effective_modulus(&b.material) * r_eff.powf(2.0 - self.exponent)
            }
        };
        if k.is_finite() && k > 0.0 {
            Ok(PowerLawParams { k })
        } else {
            Err(DemError::invalid(
                "power law stiffness k of a pair",
                k,
                "must be finite and > 0",
            ))
        }
    }

    #[inline(always)]
    fn force(&self, p: &PowerLawParams, overlap: f64) -> f64 {
        p.k * overlap * overlap.abs().powf(self.n_minus_1)
    }

    #[inline(always)]
    fn energy(&self, p: &PowerLawParams, overlap: f64) -> f64 {
        p.k * overlap * overlap * overlap.abs().powf(self.n_minus_1) / (self.exponent + 1.0)
    }

    #[inline(always)]
    fn stiffness(&self, p: &PowerLawParams, overlap: f64) -> f64 {
        self.exponent * p.k * overlap.abs().powf(self.n_minus_1)
    }

    fn impact_scale(
        &self,
        p: &PowerLawParams,
        reduced_mass: f64,
        speed: f64,
    ) -> Option<ImpactScale> {
        Some(self.impact(p.k, reduced_mass, speed))
    }
}

impl PowerLawScaling for PowerLaw {
    #[inline(always)]
    fn exponent(&self) -> f64 {
        self.exponent
    }
    #[inline(always)]
    fn power_law_k(&self, p: &PowerLawParams) -> f64 {
        p.k
    }
    #[inline(always)]
    fn tsuji_shape(&self, overlap: f64) -> f64 {
        overlap.powf(self.half_n_minus_1)
    }
    #[inline(always)]
    fn viscoelastic_shape(&self, overlap: f64) -> f64 {
        overlap.powf(self.n_minus_1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{HertzSphereSphere, TensionCutoff, hertz_impact};
    use dem_core::Material;

    /// `∫₀¹ dx / √(1 − x^{n+1})` by Simpson after `x = 1 − s²` (smooth on `[0, 1]`, tending to
    /// `2/√(n+1)` at `s = 0`): half the contact time in units of `δ_max / v`, computed without
    /// the scaled collision.
    fn half_contact_time_integral(n: f64) -> f64 {
        let m = n + 1.0;
        let f = |s: f64| {
            if s == 0.0 {
                2.0 / m.sqrt()
            } else {
                2.0 * s / (1.0 - (1.0 - s * s).powf(m)).sqrt()
            }
        };
        let steps = 20_000;
        let h = 1.0 / steps as f64;
        let mut sum = f(0.0) + f(1.0);
        for i in 1..steps {
            sum += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        sum * h / 3.0
    }

    /// The contact-time factor from the scaled collision against the quadrature, to 1e-9, for
    /// n = 1 (exactly π), 1.5 (Hertz, 2.94326), 1.8 and 2.5.
    #[test]
    fn contact_time_factor_matches_the_quadrature() {
        for n in [1.0, 1.5, 1.8, 2.5] {
            let law = PowerLaw::new(1.0, n).unwrap();
            let expected = 2.0 * half_contact_time_integral(n);
            let got = law.contact_time_factor();
            assert!((got - expected).abs() < 1e-9, "n {n}: {got} vs {expected}");
        }
        let linear = PowerLaw::new(1.0, 1.0).unwrap().contact_time_factor();
        assert!((linear - std::f64::consts::PI).abs() < 1e-9, "{linear}");
    }

    /// At n = 3/2 and c = 4/3 the law is the sphere–sphere Hertz law: the same `k`, forces and
    /// energies to rounding, and the same binary collision as [`hertz_impact`] (whose rounded
    /// factor 2.9433 is 1.4e-5 above the exact one).
    #[test]
    fn reduces_to_hertz() {
        let steel = Material::new(8000.0, 193e9, 0.30).unwrap();
        let (a, b) = (
            Body::sphere(9.525e-3, steel).unwrap(),
            Body::sphere(4.76e-3, steel).unwrap(),
        );
        let law = TensionCutoff(PowerLaw::from_modulus(4.0 / 3.0, 1.5).unwrap());
        let hertz = TensionCutoff(HertzSphereSphere);
        let (p, q) = (
            law.pair_params(&a, &b).unwrap(),
            hertz.pair_params(&a, &b).unwrap(),
        );
        let rel = |x: f64, y: f64| ((x - y) / y).abs();
        assert!(rel(p.k, q.k) < 1e-14);
        for d in [1e-7, 3e-6, 2e-5] {
            assert!(rel(law.force(&p, d), hertz.force(&q, d)) < 1e-14);
            assert!(rel(law.energy(&p, d), hertz.energy(&q, d)) < 1e-14);
            assert!(rel(law.stiffness(&p, d), hertz.stiffness(&q, d)) < 1e-14);
        }
        assert_eq!(law.force(&p, -1e-6), 0.0);
        let mu = dem_core::reduced_mass(a.mass, b.mass);
        let (got, want) = (
            law.impact_scale(&p, mu, 0.73).unwrap(),
            hertz_impact(q.k, mu, 0.73),
        );
        assert!(rel(got.peak_overlap, want.peak_overlap) < 1e-13);
        assert!(rel(got.omega, want.omega) < 1e-13);
        assert!(rel(got.contact_time, want.contact_time) < 2e-5);
    }

    /// `F = dU/dδ` and `dF/dδ` = the stiffness, by central differences, on both sides of 0.
    #[test]
    fn force_is_the_derivative_of_the_energy() {
        let law = PowerLaw::new(3e9, 1.8).unwrap();
        let p = PowerLawParams { k: 3e9 };
        for d in [-2e-5f64, -1e-6, 1e-6, 2e-5] {
            let h = 1e-6 * d.abs();
            let df = (law.energy(&p, d + h) - law.energy(&p, d - h)) / (2.0 * h);
            let dk = (law.force(&p, d + h) - law.force(&p, d - h)) / (2.0 * h);
            assert!((df / law.force(&p, d) - 1.0).abs() < 1e-7, "δ {d}");
            assert!((dk / law.stiffness(&p, d) - 1.0).abs() < 1e-7, "δ {d}");
        }
    }

    #[test]
    fn refuses_bad_constants() {
        assert!(PowerLaw::new(0.0, 1.8).is_err());
        assert!(PowerLaw::new(1.0, 0.9).is_err());
        assert!(PowerLaw::new(1.0, f64::NAN).is_err());
        assert!(PowerLaw::from_modulus(-1.0, 2.0).is_err());
        let steel = Material::new(8000.0, 193e9, 0.30).unwrap();
        let w = Body::wall(steel).unwrap();
        let law = PowerLaw::from_modulus(1.0, 2.0).unwrap();
        assert!(law.pair_params(&w, &w).is_err());
        let s = Body::sphere(0.01, steel).unwrap();
        assert!(law.pair_params(&s, &w).is_ok());
    }
}
