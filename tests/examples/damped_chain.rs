//! A damped chain through the library alone (docs/library.md, "Dissipation"): 40 steel spheres
//! under Tsuji's dashpot on a power law `F = k δ^{1.8}` (`e = 0.9` at every impact speed), hit
//! by a striker at 0.73 m/s.
//!
//! The automatic step (`SystemBuilder::time_scales`, `t_c,min/100`) is made for elastic Hertz
//! contacts; with a dashpot, velocity Verlet's errors are first order in the step near each
//! contact's onset, and the energy balance (kinetic + potential + dissipated) second order. The
//! step recommended for 1e-5 on the leading-pulse peaks and on the energy balance is velocity
//! Verlet at an eighth of the automatic step (RK4 is more accurate on the peaks at the same step
//! but not on the balance, whose dissipated part is summed by the trapezoidal rule at its steps,
//! and costs four evaluations a step: docs/dissipation.md, "The step with damping"). This example
//! runs it, checks it against RK4 at a sixteenth (the reference), and prints both errors; it
//! exits 1 if either is above 1e-5.
//!
//! `cargo run --release -p dem-tests --example damped_chain` (a few seconds);
//! `... -- --sweep` prints the errors of Verlet and RK4 at 1, 1/2, 1/4 and 1/8 of the automatic
//! step instead.
use dem_contacts::{Damped, PowerLaw, TensionCutoff, Tsuji};
use dem_core::{
    AccelerationSensors, Body, Integrator, Material, Result, Simulation, SystemBuilder, Vec2,
    leading_pulse,
};
use dem_integrators::{RungeKutta4, VelocityVerlet};

const N: usize = 40;
const R: f64 = 9.525e-3;
const SPEED: f64 = 0.73;
/// Spheres whose leading pulse is compared (0 is the striker).
const SENSORS: [usize; 4] = [5, 10, 20, 30];

/// The chain, its automatic step and the time the pulse needs to pass the last sensor.
fn chain() -> Result<(dem_core::State, dem_core::ForceModel, f64)> {
    let steel = Material::new(8000.0, 193e9, 0.30)?;
    let sphere = Body::sphere(R, steel)?;
    let mut b = SystemBuilder::new();
    for i in 0..=N {
        let v = if i == 0 { SPEED } else { 0.0 };
        b.add_particle(
            sphere,
            Vec2::new(2.0 * R * i as f64, 0.0),
            Vec2::new(v, 0.0),
            0,
        )?;
    }
    // k = (4/3) E* R_eff^{2−n}: the sphere–sphere Hertz constant's form for n = 1.8.
    let law = Damped::new(
        TensionCutoff(PowerLaw::from_modulus(4.0 / 3.0, 1.8)?),
        Tsuji::from_restitution(0.9)?,
    );
    let pairs: Vec<[usize; 2]> = (0..N).map(|i| [i, i + 1]).collect();
    b.add_contacts(law, &pairs)?;
    let dt_auto = b.time_scales(SPEED)?.dt;
    let (state, model) = b.build();
    Ok((state, model, dt_auto))
}

/// Leading-pulse peaks of `|a|` at [`SENSORS`] and the largest relative energy-balance error
/// `|E_k + E_p + E_dissipated − E_0| / E_0` over the run, at step `dt`.
fn run<I: Integrator>(integrator: I, dt: f64, t_end: f64) -> Result<(Vec<f64>, f64)> {
    let (state, model, _) = chain()?;
    let n = state.len();
    let mut sim = Simulation::new(state, model, integrator, dt)?;
    let names = SENSORS.iter().map(|i| format!("sphere {i}")).collect();
    let mut sensors = AccelerationSensors::new(names, SENSORS.to_vec(), 1, n)?;
    let e0 = sim.accounted_energy();
    let mut balance = 0.0f64;
    let steps = (t_end / dt).ceil() as u64;
    let chunk = 50;
    let mut done = 0;
    while done < steps {
        let k = chunk.min(steps - done);
        sim.run(k, &mut sensors)?;
        done += k;
        balance = balance.max((sim.accounted_energy() - e0).abs() / e0);
    }
    let peaks = (0..SENSORS.len())
        .map(|k| {
            let m: Vec<f64> = sensors.series(k).iter().map(|a| a.norm()).collect();
            leading_pulse(sensors.times(), &m).map_or(f64::NAN, |p| p.peak)
        })
        .collect();
    Ok((peaks, balance))
}

fn worst_peak_error(peaks: &[f64], reference: &[f64]) -> f64 {
    peaks
        .iter()
        .zip(reference)
        .map(|(p, r)| (p / r - 1.0).abs())
        .fold(0.0, f64::max)
}

fn main() -> Result<()> {
    let (_, _, dt_auto) = chain()?;
    // The pulse travels at a few hundred m/s: 2 ms passes sphere 30 (0.57 m) with room to spare.
    let t_end = 2e-3;
    let (reference, _) = run(RungeKutta4::new(), dt_auto / 16.0, t_end)?;
    if std::env::args().any(|a| a == "--sweep") {
        println!("integrator  dt/dt_auto  peak error  energy balance");
        for r in [1.0, 0.5, 0.25, 0.125] {
            let (p, b) = run(VelocityVerlet::new(), r * dt_auto, t_end)?;
            println!(
                "verlet      {r:<10}  {:.2e}    {b:.2e}",
                worst_peak_error(&p, &reference)
            );
            let (p, b) = run(RungeKutta4::new(), r * dt_auto, t_end)?;
            println!(
                "rk4         {r:<10}  {:.2e}    {b:.2e}",
                worst_peak_error(&p, &reference)
            );
        }
        return Ok(());
    }
    let (peaks, balance) = run(VelocityVerlet::new(), dt_auto / 8.0, t_end)?;
    let error = worst_peak_error(&peaks, &reference);
    println!("automatic step {dt_auto:.4e} s; velocity Verlet at an eighth of it:");
    println!("  peaks {peaks:.6?} m/s^2");
    println!("  largest peak error {error:.2e}, energy balance {balance:.2e} (target 1e-5)");
    if !(error <= 1e-5 && balance <= 1e-5) {
        eprintln!("above 1e-5");
        std::process::exit(1);
    }
    Ok(())
}
