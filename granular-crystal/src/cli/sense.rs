//! `--strict`, shared by every subcommand that runs a scene: the scene's warnings (values far
//! outside engineering solids, see [`crate::model::sense`]) are printed, one line each, or with
//! `--strict` refused (exit 2) before anything runs.
use crate::model::error::AppResult;
use clap::Args;

/// `--strict`.
#[derive(Debug, Clone, Copy, Default, Args)]
pub struct SenseArgs {
    /// Treat every warning about implausible input (a radius, modulus, density, Poisson ratio or
    /// speed far outside engineering solids) as an error: exit 2 before anything runs.
    #[arg(long)]
    pub strict: bool,
}

impl SenseArgs {
    /// Refuses `warnings` with `--strict`; otherwise prints them on stderr (`name` labels them).
    pub fn review(&self, name: &str, warnings: &[String]) -> AppResult<()> {
        crate::model::sense::enforce(self.strict, warnings)?;
        for w in warnings {
            eprintln!("warning: {name}: {w}");
        }
        Ok(())
    }
}
