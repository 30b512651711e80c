//! `granular-crystal accuracy`: work–precision, stability limits, convergence orders.
use crate::model::error::{AppResult, positive};
use crate::report::output::OutDir;
use clap::Args;
use std::path::PathBuf;

/// Options of `accuracy`.
#[derive(Debug, Args)]
pub struct AccuracyArgs {
    /// One scene: steel-ptfe, delrin-ptfe, steel-steel, delrin-steel or chain (default: all five).
    #[arg(long)]
    pub system: Option<String>,
    /// Output folder.
    #[arg(long, default_value = "results/accuracy", value_name = "DIR")]
    pub out: PathBuf,
    /// Steps of the sweep as multiples of the automatic step (default 0.25,0.5,1,2,4,8,16).
    #[arg(long, value_delimiter = ',', value_name = "FACTORS")]
    pub sweep: Vec<f64>,
    /// Skip the order study (linear spring, Hertz collision).
    #[arg(long)]
    pub no_orders: bool,
}

/// Runs `accuracy` with these flags.
pub fn run(a: &AccuracyArgs, quiet: bool) -> AppResult<()> {
    use crate::report::accuracy::print_study;
    use crate::study::accuracy::{AccuracyOptions, SWEEP, run_accuracy, study_systems};
    for &f in &a.sweep {
        positive("--sweep", f, "(multiples of the automatic step)")?;
    }
    let opts = AccuracyOptions {
        systems: match &a.system {
            Some(s) => vec![s.clone()],
            None => study_systems().iter().map(|s| s.to_string()).collect(),
        },
        sweep: if a.sweep.is_empty() {
            SWEEP.to_vec()
        } else {
            a.sweep.clone()
        },
        orders: !a.no_orders,
    };
    let studies = run_accuracy(&opts, OutDir::prepare(&a.out)?)?;
    if !quiet {
        print_study(&studies);
        println!("results written to {}/", a.out.display());
    }
    Ok(())
}
