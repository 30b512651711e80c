//! A newcomer's study through the library crates only: a 30 × 30 square packing struck along
//! its middle row, with three contact laws.
//!
//! Steel spheres (R = 9.525 mm, ρ = 8000 kg/m³, E = 193 GPa, ν = 0.3) in a plain square packing
//! ([`CenteredSquare::square`], no intruders); a steel sphere of the same size strikes the left
//! edge sphere of row 15 (0-based) at 1 m/s along +x ([`SystemBuilder::add_striker`]). The laws:
//! elastic Hertz with the tension cut-off; Hertz with Tsuji's dashpot for a restitution of 0.9;
//! and a power law of the user's own, `F = k δ²`, its `k` matched to the Hertz force of the pair
//! at 10 µm (a [`Contact`] written here, with its binary collision for the automatic step).
//! Velocity Verlet at each law's automatic step. Each run records the row's spheres 5, 10, 15 and
//! 20 places from the struck one, stops once the pulse has passed the farthest
//! ([`PulsePassed`]), and prints each sphere's leading pulse and the energy balance
//! ([`Simulation::energy_balance`]).
//!
//! ```sh
//! cargo run --release -p dem-lattices --example square_study
//! ```
//!
//! The walk-through and the numbers are in `docs/library.md`.
use dem_contacts::{Damped, Hertz, TensionCutoff, Tsuji, k_sphere_sphere};
use dem_core::{
    Body, Contact, DemError, ImpactScale, Material, ParticleRecorder, PulsePassed, Report,
    Simulation, SystemBuilder, Vec2, leading_pulse,
};
use dem_integrators::VelocityVerlet;
use dem_lattices::CenteredSquare;

/// Columns and rows.
const N: usize = 30;
/// The struck row (0-based).
const ROW: usize = 15;
/// Striker speed, m/s.
const SPEED: f64 = 1.0;
/// Places from the struck sphere at which the pulse is measured.
const PLACES: [usize; 4] = [5, 10, 15, 20];

/// `F = k δ^p` for `δ > 0` (0 apart), `k` matched to the pair's Hertz force `k_H δ^{3/2}` at
/// the overlap `matched_at`: `k = k_H matched_at^{3/2 − p}`.
#[derive(Debug, Clone, Copy)]
struct PowerLaw {
    exponent: f64,
    matched_at: f64,
}

impl Contact for PowerLaw {
    type Params = f64;
    fn name(&self) -> &'static str {
        "power law"
    }
    fn pair_params(&self, a: &Body, b: &Body) -> dem_core::Result<f64> {
        let k_hertz = k_sphere_sphere(
            a.material.effective_modulus(&b.material),
            a.radius,
            b.radius,
        );
        Ok(k_hertz * self.matched_at.powf(1.5 - self.exponent))
    }
    fn force(&self, k: &f64, d: f64) -> f64 {
        if d > 0.0 {
            k * d.powf(self.exponent)
        } else {
            0.0
        }
    }
    fn energy(&self, k: &f64, d: f64) -> f64 {
        if d > 0.0 {
            k * d.powf(self.exponent + 1.0) / (self.exponent + 1.0)
        } else {
            0.0
        }
    }
    fn stiffness(&self, k: &f64, d: f64) -> f64 {
        if d > 0.0 {
            self.exponent * k * d.powf(self.exponent - 1.0)
        } else {
            0.0
        }
    }
    fn compressive_only(&self) -> bool {
        true
    }
    /// The binary collision: `δ_max = ((p+1) μ V² / (2k))^{1/(p+1)}` from the energy, and
    /// `t_c = 2 (δ_max / V) ∫₀¹ dx / √(1 − x^{p+1})`, the integral by the midpoint rule after
    /// `x = 1 − u²` (which removes the end point's singularity).
    fn impact_scale(&self, k: &f64, mu: f64, v: f64) -> Option<ImpactScale> {
        let n = self.exponent + 1.0;
        let peak = (n * mu * v * v / (2.0 * k)).powf(1.0 / n);
        let m = 2000;
        let integral: f64 = (0..m)
            .map(|i| {
                let u = (i as f64 + 0.5) / m as f64;
                2.0 * u / (1.0 - (1.0 - u * u).powf(n)).sqrt()
            })
            .sum::<f64>()
            / m as f64;
        Some(ImpactScale {
            peak_overlap: peak,
            omega: (self.stiffness(k, peak) / mu).sqrt(),
            contact_time: 2.0 * peak / v * integral,
        })
    }
}

fn main() -> Result<(), Report> {
    let steel = Material::new(8000.0, 193e9, 0.3)?;
    println!(
        "square_study: {N} x {N} square packing of steel spheres, row {ROW} struck at {SPEED} m/s"
    );
    println!("  place   peak |v| (m/s)   peak time (s)   arrival (s)");
    run("elastic Hertz", TensionCutoff(Hertz), steel)?;
    let tsuji = Damped::new(TensionCutoff(Hertz), Tsuji::from_restitution(0.9)?);
    run("Hertz + Tsuji, e = 0.9", tsuji, steel)?;
    let power = PowerLaw {
        exponent: 2.0,
        matched_at: 1e-5,
    };
    run("power law F = k d^2", power, steel)?;
    Ok(())
}

/// One run with `law` on every contact, the striker's included; prints its table.
fn run<C: Contact>(name: &str, law: C, steel: Material) -> Result<(), DemError> {
    let lattice = CenteredSquare::square(N, N, 9.525e-3);
    let mut b = SystemBuilder::new();
    let first = b.add_lattice(&lattice, Vec2::zeros(), |_, s| {
        Body::sphere(s.radius, steel)
    })?;
    b.add_lattice_contacts(law.clone(), &lattice, first)?;
    let row: Vec<usize> = lattice
        .row(ROW)
        .expect("inside")
        .iter()
        .map(|s| first + s)
        .collect();
    let striker = Body::sphere(lattice.sphere_radius, steel)?;
    b.add_striker(striker, row[0], Vec2::new(1.0, 0.0), SPEED, law)?;
    let scales = b.time_scales(SPEED)?;
    let (state, model) = b.build();

    let watched: Vec<usize> = PLACES.iter().map(|&p| row[p]).collect();
    let mut rec = ParticleRecorder::new(watched.clone(), 1)?;
    let mut sim = Simulation::new(state, model, VelocityVerlet::new(), scales.dt)?;
    let passed = PulsePassed::new(*watched.last().expect("places"), 1e-4 * SPEED)?;
    let end = sim.run_until_stop(2_000_000, &mut rec, passed)?;
    let e = sim.energy_balance()?;

    println!(
        "{name}: dt = {:.4e} s (t_c,min/{:.0}), {} steps to t = {:.4e} s ({:?})",
        scales.dt,
        scales.t_contact_min / scales.dt,
        end.stats.steps,
        sim.state().time(),
        end.reason
    );
    for (k, place) in PLACES.iter().enumerate() {
        match leading_pulse(rec.times(), &rec.speed_series(k)) {
            Some(p) => println!(
                "  {place:>5}   {:>14.6e}   {:>13.6e}   {:>11.6e}",
                p.peak, p.peak_time, p.arrival_time
            ),
            None => println!("  {place:>5}   no leading pulse in the record"),
        }
    }
    println!(
        "  energy (J): initial {:.6e}, kinetic {:.6e}, potential {:.6e}, dissipated {:.6e}; \
         balance error {:.3e}",
        e.initial,
        e.kinetic,
        e.potential,
        e.dissipated,
        e.relative_error.unwrap_or(f64::NAN)
    );
    Ok(())
}
