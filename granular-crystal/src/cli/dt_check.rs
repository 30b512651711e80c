//! `granular-crystal dt-check`: the dt-halving check of the automatic step.
use crate::model::error::AppResult;
use crate::model::scene::{IntegratorKind, SYSTEMS};
use clap::Args;

/// Options of `dt-check`.
#[derive(Debug, Args)]
pub struct DtCheckArgs {
    /// Which pulse is the leading one (of the dt/2 run; the dt run's is paired with it by time).
    #[command(flatten)]
    pub lead: crate::cli::lead_pulse::LeadPulseArgs,
}

/// Runs `dt-check`: prints the halving table of every system and integrator.
pub fn run(a: &DtCheckArgs) -> AppResult<()> {
    let lead = a.lead.choice()?.unwrap_or_default();
    let rows = crate::study::dt_check::halving_checks_with(
        &SYSTEMS.map(|s| s.0),
        &IntegratorKind::ALL,
        lead,
    )?;
    crate::report::accuracy::print_halving(&rows);
    Ok(())
}
