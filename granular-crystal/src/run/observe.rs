//! One run of a named system (the four crystals or the chain) at a chosen integrator, step and
//! precision, observed at its sensors: what the accuracy study and the dt-check compare.
use crate::analysis::accuracy::Observed;
use crate::model::error::AppResult;
use crate::model::lead::LeadChoice;
use crate::model::materials::MaterialTable;
use crate::model::precision::Precision;
use crate::model::scene::{IntegratorKind, Scene};
use crate::run::chain::{ChainSpec, chain_record, run_chain};
use crate::run::crystal::run_crystal;

/// Runs `system` with `integrator` at step `dt` (automatic when `None`) to `t_end` (automatic
/// when `None`; the chain always uses its own stopping rule), contact forces in f64.
pub fn observe(
    system: &str,
    integrator: IntegratorKind,
    dt: Option<f64>,
    t_end: Option<f64>,
) -> AppResult<Observed> {
    observe_at(system, integrator, Precision::F64, dt, t_end)
}

/// [`observe`] with the contact forces at `precision`.
pub fn observe_at(
    system: &str,
    integrator: IntegratorKind,
    precision: Precision,
    dt: Option<f64>,
    t_end: Option<f64>,
) -> AppResult<Observed> {
    observe_with(
        system,
        integrator,
        precision,
        dt,
        t_end,
        LeadChoice::default(),
    )
}

/// [`observe_at`] with the leading pulse chosen by `lead`.
pub fn observe_with(
    system: &str,
    integrator: IntegratorKind,
    precision: Precision,
    dt: Option<f64>,
    t_end: Option<f64>,
    lead: LeadChoice,
) -> AppResult<Observed> {
    let evals = u64::from(dem_core::Integrator::evaluations_per_step(
        &integrator.build(),
    ));
    if system == "chain" {
        let table = MaterialTable::default();
        let spec = ChainSpec {
            n: CHAIN_N,
            material_name: "steel".into(),
            material: table.get("material", "steel")?,
            radius: 19.05e-3 / 2.0,
            velocity: 0.73,
            integrator,
            dt,
            accuracy: None,
            precision,
            damping: None,
            lead,
        };
        let r = run_chain(&spec, None)?;
        let (mut peaks, mut arrivals, mut records) = (Vec::new(), Vec::new(), Vec::new());
        for c in r.contacts[0]..=r.contacts[1] {
            let f: Vec<f64> = r.forces.iter().map(|f| f[c]).collect();
            let rec = chain_record(&lead, &r.times, &f);
            let p = rec.pulse();
            peaks.push(p.map(|p| p.peak));
            arrivals.push(p.map(|p| p.arrival_time));
            records.push(rec);
        }
        return Ok(Observed {
            dt: r.dt,
            t_end: r.t_end,
            force_evals: r.steps * evals,
            wall_time_s: r.wall_time_s,
            energy_error: r.energy_error,
            peaks,
            arrivals,
            trace: r.forces.iter().map(|f| f[r.contacts[1]]).collect(),
            auto_dt: r.scales.dt,
            t_contact_min: r.scales.t_contact_min,
            omega_max: r.scales.omega_max,
            names: (r.contacts[0]..=r.contacts[1])
                .map(|c| format!("contact {c}"))
                .collect(),
            records,
        });
    }
    let mut s = Scene::for_system(system)?.resolve()?;
    s.integrator = integrator;
    s.precision = precision;
    s.dt = dt;
    s.t_end = t_end;
    s.figures = false;
    s.lead = lead;
    let r = run_crystal(&s, None, None)?;
    let watched = r.sensor("X8Y10").unwrap_or(0);
    let (ax, ay) = &r.traces[watched];
    Ok(Observed {
        dt: r.dt,
        t_end: r.t_end,
        force_evals: r.steps * evals,
        wall_time_s: r.wall_time_s,
        energy_error: r.energy_error,
        peaks: r.pulses.iter().map(|p| p.map(|p| p.peak)).collect(),
        arrivals: r.pulses.iter().map(|p| p.map(|p| p.arrival_time)).collect(),
        trace: ax.iter().zip(ay).map(|(x, y)| x.hypot(*y)).collect(),
        auto_dt: r.scales.dt,
        t_contact_min: r.scales.t_contact_min,
        omega_max: r.scales.omega_max,
        names: r.scene.sensors.iter().map(|p| p.name.clone()).collect(),
        records: r.records.sensors.clone(),
    })
}

/// Spheres in the study's chain.
pub const CHAIN_N: usize = 40;
