//! One chain run with its outputs (`granular-crystal chain`): `summary.json` and `chain.csv`.
use crate::model::error::AppResult;
use crate::report::output::{OutDir, chain_csv, chain_summary};
use crate::run::chain::{ChainRun, ChainSpec, run_chain};
use indicatif::ProgressBar;
use std::path::Path;

/// Runs the chain `spec` and writes `summary.json` and `chain.csv` into `out` (checked for
/// writability first, written atomically); warns on standard error when the energy error is above
/// the accuracy target.
pub fn run_and_write_chain(
    spec: &ChainSpec,
    out: &Path,
    pb: Option<ProgressBar>,
) -> AppResult<ChainRun> {
    let dir = OutDir::prepare(out)?;
    if let Some(p) = &pb {
        p.set_prefix("chain");
    }
    let r = run_chain(spec, pb.as_ref())?;
    if let Some(p) = &pb {
        p.finish_and_clear();
    }
    if let Some(w) = crate::model::timestep::energy_warning(
        spec.integrator.name(),
        r.dt,
        r.scales.dt,
        r.energy_error,
    ) {
        eprintln!("warning: chain: {w}");
    }
    if let Some(n) = spec
        .damping
        .filter(|d| d.dissipates())
        .and_then(|d| crate::model::accuracy_rule::damped_note(d.restitution()))
    {
        eprintln!("note: chain: {n}");
    }
    dir.write(
        "summary.json",
        serde_json::to_string_pretty(&chain_summary(&r))
            .expect("serialisable")
            .as_bytes(),
    )?;
    dir.write("chain.csv", chain_csv(&r).as_bytes())?;
    dir.commit()?;
    Ok(r)
}
