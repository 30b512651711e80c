//! `granular-crystal scaling`: time per step against size and thread count, memory per particle.
use crate::model::error::AppResult;
use crate::report::output::OutDir;
use clap::Args;
use std::path::PathBuf;

/// Options of `scaling`.
#[derive(Debug, Args)]
pub struct ScalingArgs {
    /// Output folder.
    #[arg(long, default_value = "results/scaling", value_name = "DIR")]
    pub out: PathBuf,
    /// Lattice sizes N (spheres per side, even; N^2 + (N-1)^2 particles), comma-separated
    /// (default 8,22,70,224,708: about 1e2, 1e3, 1e4, 1e5, 1e6 particles).
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "N,...",
        allow_hyphen_values = true
    )]
    pub sizes: Vec<usize>,
    /// rayon thread counts, comma-separated (default: every count the machine has, 1..=cores).
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "T,...",
        allow_hyphen_values = true
    )]
    pub threads: Vec<usize>,
    /// Timed steps per size and thread count (default: 3e7 / particles, within 10..=50000).
    #[arg(long, allow_hyphen_values = true)]
    pub steps: Option<u64>,
    /// Skip the figure.
    #[arg(long)]
    pub no_figures: bool,
}

/// Runs `scaling` with these flags.
pub fn run(a: &ScalingArgs, quiet: bool) -> AppResult<()> {
    use crate::analysis::scaling::AmdahlFit;
    use crate::report::scaling::{TABLE_HEADER, amdahl_line, table_line, write_scaling};
    use crate::study::scaling::{ScalingOptions, machine_cores, run_scaling};
    let d = ScalingOptions::default();
    let opts = ScalingOptions {
        sizes: if a.sizes.is_empty() {
            d.sizes
        } else {
            a.sizes.clone()
        },
        threads: if a.threads.is_empty() {
            d.threads
        } else {
            a.threads.clone()
        },
        steps: a.steps,
    };
    opts.validate()?;
    let dir = OutDir::prepare(&a.out)?;
    if !quiet {
        println!("{TABLE_HEADER}");
    }
    let rows = run_scaling(&opts, &mut |r| {
        if !quiet {
            println!("{}", table_line(r));
        }
    })?;
    let cores = machine_cores();
    write_scaling(&rows, cores, dir, !a.no_figures)?;
    if !quiet {
        for fit in AmdahlFit::fit_all(&rows, cores) {
            println!("{}", amdahl_line(&fit));
        }
        println!("results written to {}/", a.out.display());
    }
    Ok(())
}
