//! A pulse along a row of a triangular packing, through the library crates only.
//!
//! A 30 × 30 [`Hexagonal`] lattice of touching steel spheres (R = 9.525 mm, ρ = 8000 kg/m³,
//! E = 193 GPa, ν = 0.3), Hertz contacts with the tension cut-off, no striker: sphere `i = 0` of
//! row `j = 15` (0-based) starts at (1, 0) m/s. Velocity Verlet at the automatic step (the
//! contacts' binary collision at 1 m/s). The run records the positions and velocities of the
//! row's spheres 5, 10, 15 and 20 places from the kicked one, stops once the pulse has passed
//! the farthest of them (a stop condition on the recorder), and prints each sphere's
//! leading-pulse peak speed `|v|`, the relative energy error and the momentum error.
//!
//! ```sh
//! cargo run --release -p dem-lattices --example hex_impact
//! ```
//!
//! The walk-through is in `docs/library.md`.
use dem_contacts::{Hertz, TensionCutoff};
use dem_core::{
    Body, DemError, EnergyTrace, Material, ParticleRecorder, PulsePassed, Report, Simulation,
    StopReason, SystemBuilder, Vec2, leading_pulse,
};
use dem_integrators::VelocityVerlet;
use dem_lattices::Hexagonal;

/// Rows and spheres per row.
const N: usize = 30;
/// The kicked row (0-based).
const ROW: usize = 15;
/// Impact speed, m/s.
const SPEED: f64 = 1.0;
/// Places from the kicked sphere at which the pulse is measured.
const PLACES: [usize; 4] = [5, 10, 15, 20];

// `Report` shows a failure by its message (not its Debug form) and exits with status 1.
fn main() -> Result<(), Report> {
    run()?;
    Ok(())
}

fn run() -> Result<(), DemError> {
    let steel = Material::new(8000.0, 193e9, 0.3)?;
    let hex = Hexagonal::new(N, N, 9.525e-3);

    let mut builder = SystemBuilder::new();
    let offset = builder.add_lattice(&hex, Vec2::zeros(), |_, site| {
        Body::sphere(site.radius, steel)
    })?;
    // Hexagonal is regular (Lattice::grid): this adds a column-by-column GridContacts term.
    builder.add_lattice_contacts(TensionCutoff(Hertz), &hex, offset)?;
    // The kicked row, left to right (0-based, as every lattice's `row`).
    let row = hex.row(ROW).expect("inside the lattice");
    let site = |i: usize| offset + row[i];
    let kicked = site(0);
    builder.set_velocity(kicked, Vec2::new(SPEED, 0.0))?;
    // Every contact's binary collision at the impact speed: t_c, ω_max and the step.
    let scales = builder.time_scales(SPEED)?;
    let (state, model) = builder.build();

    let targets: Vec<usize> = PLACES.iter().map(|&p| site(p)).collect();
    let recorder = ParticleRecorder::new(targets.clone(), 1)?;
    let energy = EnergyTrace::new(10);
    let mut observers = (recorder, energy);
    let mut sim = Simulation::new(state, model, VelocityVerlet::new(), scales.dt)?;
    let p0 = sim.state().momentum();

    // Stop when the farthest sphere's pulse has passed: its speed has fallen below half of its
    // running maximum (once that exceeded a floor far above rounding) at t_pass; run on to
    // 1.5 t_pass, before the reflection from the far edge (9 places beyond) comes back.
    let far = *targets.last().expect("places");
    let passed = PulsePassed::new(far, 1e-4 * SPEED)?;
    let end = sim.run_until_stop(2_000_000, &mut observers, passed)?;
    let (recorder, energy) = observers;

    println!(
        "hex_impact: {N} x {N} Hexagonal steel spheres, sphere (0, {ROW}) kicked at {SPEED} m/s"
    );
    println!(
        "time step: t_c,min = {:.4e} s, omega_max = {:.4e} rad/s, dt = {:.4e} s (t_c,min/{:.0})",
        scales.t_contact_min,
        scales.omega_max,
        scales.dt,
        scales.t_contact_min / scales.dt
    );
    let stopped = match end.reason {
        StopReason::Condition => "the pulse passed sphere 20",
        StopReason::StepLimit => "step limit",
    };
    println!(
        "run: {} steps to t = {:.4e} s (stopped: {stopped})",
        end.stats.steps,
        sim.state().time()
    );
    println!("leading pulse along row {ROW} (speed |v|):");
    println!("  place   peak |v| (m/s)   peak time (s)   arrival (s)");
    for (k, place) in PLACES.iter().enumerate() {
        match leading_pulse(recorder.times(), &recorder.speed_series(k)) {
            Some(p) => println!(
                "  {place:>5}   {:>14.6e}   {:>13.6e}   {:>11.6e}",
                p.peak, p.peak_time, p.arrival_time
            ),
            None => println!("  {place:>5}   no leading pulse in the record"),
        }
    }
    let p1 = sim.state().momentum();
    // Initial, kinetic, potential (and dissipated: none here) energy and their balance.
    let balance = sim.energy_balance()?;
    println!(
        "energy: relative error at the end {:.3e}, largest over the run {:.3e} (every 10 steps)",
        balance.relative_error.map_or(0.0, f64::abs),
        energy.max_relative_error()
    );
    println!(
        "momentum: |P - P0| = {:.3e} kg m/s, relative to |P0| = {:.4e} kg m/s: {:.3e}",
        (p1 - p0).norm(),
        p0.norm(),
        (p1 - p0).norm() / p0.norm()
    );
    Ok(())
}
