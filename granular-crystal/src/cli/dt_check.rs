//! `granular-crystal dt-check`: the dt-halving check of the automatic step.
use crate::model::error::AppResult;
use crate::model::scene::{IntegratorKind, SYSTEMS};

/// Runs `dt-check`: prints the halving table of every system and integrator.
pub fn run() -> AppResult<()> {
    let rows = crate::study::dt_check::halving_checks(&SYSTEMS.map(|s| s.0), &IntegratorKind::ALL)?;
    crate::report::accuracy::print_halving(&rows);
    Ok(())
}
