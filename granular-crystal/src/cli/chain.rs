//! `granular-crystal chain`: the 1D solitary wave in a straight chain.
use crate::model::error::{AppError, AppResult, positive};
use crate::model::materials::{MaterialTable, default_striker_speed};
use crate::model::scene::IntegratorKind;
use crate::report::progress::progress_bar;
use crate::run::chain::ChainSpec;
use crate::study::chain::run_and_write_chain;
use clap::Args;
use std::path::PathBuf;

/// Options of `chain`.
#[derive(Debug, Args)]
pub struct ChainArgs {
    /// Spheres in the chain (striker not counted), at least 12.
    #[arg(long)]
    pub n: usize,
    /// steel, delrin or ptfe.
    #[arg(long)]
    pub material: String,
    /// Striker speed, m/s (default 0.73 for steel, 0.92 for delrin; required otherwise).
    #[arg(long, value_name = "M_PER_S", allow_hyphen_values = true)]
    pub striker_velocity: Option<f64>,
    /// Sphere radius, m.
    #[arg(long, default_value_t = 19.05e-3 / 2.0, allow_hyphen_values = true)]
    pub radius: f64,
    /// verlet, rk4, yoshida4, or auto (with --accuracy: the fewest force evaluations).
    #[arg(long, default_value = "verlet")]
    pub integrator: String,
    /// Contact forces in f64, or f32 in displacement form.
    #[arg(long, default_value = "f64")]
    pub precision: String,
    /// Time step, s (default: automatic).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// Output folder.
    #[arg(long, default_value = "results/chain", value_name = "DIR")]
    pub out: PathBuf,
    /// Contact damping.
    #[command(flatten)]
    pub damping: crate::cli::damping::DampingArgs,
    /// Step from a stated accuracy.
    #[command(flatten)]
    pub step_accuracy: crate::cli::step_accuracy::StepAccuracyArgs,
    /// Warnings as errors.
    #[command(flatten)]
    pub sense: crate::cli::sense::SenseArgs,
    /// Which pulse of a contact's force is the leading one.
    #[command(flatten)]
    pub lead: crate::cli::lead_pulse::LeadPulseArgs,
}

/// Runs `chain` with these flags.
pub fn run(a: &ChainArgs, quiet: bool) -> AppResult<()> {
    let table = MaterialTable::default();
    let material = table.get("--material", &a.material)?;
    let name = table.canonical_name(&a.material);
    let velocity = match a.striker_velocity {
        Some(v) => positive("--striker-velocity", v, "m/s")?,
        None => default_striker_speed(&name).ok_or_else(|| {
            AppError::invalid(
                "--striker-velocity",
                "(missing)",
                format!("a finite number > 0 m/s; required for material '{name}'"),
            )
        })?,
    };
    let accuracy = a.step_accuracy.value()?;
    let damping = a.damping.resolve()?;
    let contacts =
        crate::model::accuracy_rule::Contacts::of(damping.is_some_and(|d| d.dissipates()));
    let integrator = match a.integrator.as_str() {
        "auto" => IntegratorKind::parse(
            "--integrator",
            accuracy.map_or("verlet", |t| {
                crate::model::accuracy_rule::cheapest(t, contacts)
            }),
        )?,
        name => IntegratorKind::parse("--integrator", name)?,
    };
    let spec = ChainSpec {
        n: a.n,
        material_name: name,
        material,
        radius: positive("--radius", a.radius, "m")?,
        velocity,
        integrator,
        dt: a.dt.map(|d| positive("--dt", d, "s")).transpose()?,
        accuracy,
        precision: crate::model::precision::Precision::parse("--precision", &a.precision)?,
        damping,
        lead: a.lead.choice()?.unwrap_or_default(),
    };
    spec.validate()?;
    a.sense.review("chain", &spec.review()?)?;
    let r = run_and_write_chain(&spec, &a.out, progress_bar(quiet, None))?;
    if !quiet {
        println!(
            "chain of {} {} spheres at {} m/s: wave speed {:.2} m/s between contacts {} and {}, peak force {:.2} N; \
             Nesterov long-wave speed {:.2} m/s (ratio {:.4})",
            spec.n,
            spec.material_name,
            spec.velocity,
            r.wave_speed,
            r.contacts[0],
            r.contacts[1],
            r.peak_force,
            r.theory_speed,
            r.wave_speed / r.theory_speed
        );
    }
    Ok(())
}
