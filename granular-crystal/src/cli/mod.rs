//! The command line: one file per subcommand, each declaring its flags and calling one library
//! function of [`crate::study`] (or a run and a report); this file only parses and dispatches.
mod accuracy;
pub mod acquisition;
mod chain;
mod collision;
mod compare;
mod crystal;
pub mod damping;
mod disorder_sweep;
mod dispersion;
mod dissipation;
mod dt_check;
mod ensemble;
mod extended;
mod help;
pub mod lead_pulse;
mod paper;
mod regime;
mod regime_map;
mod run;
mod scaling;
pub mod scene_arg;
pub mod sense;
pub mod settling;
pub mod step_accuracy;

pub use accuracy::AccuracyArgs;
pub use chain::ChainArgs;
pub use crystal::{CrystalArgs, crystal_scene};
pub use disorder_sweep::DisorderSweepArgs;
pub use ensemble::{ENSEMBLE_HELP, EnsembleArgs, ensemble_of};
pub use extended::ExtendedArgs;
pub use paper::PaperArgs;
pub use regime_map::{MergeArgs, RegimeMapAction, RegimeMapArgs};
pub use run::RunArgs;
pub use scaling::ScalingArgs;

use crate::model::error::AppResult;
use clap::{Parser, Subcommand};

/// `granular-crystal`: the experiment-like simulations of Leonard, Daraio, Awasthi, Geubelle (PRE 2012).
///
/// With no subcommand, runs the paper's whole numerical study into ./results/: for each of the four
/// systems the ideal crystal, 15 MR-SI and 15 SR-MI members (three SR-MI for steel-steel).
#[derive(Debug, Parser)]
#[command(name = "granular-crystal", version, after_long_help = help::top())]
pub struct Cli {
    /// No progress bars and no table.
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// The subcommand (default: `paper`).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// One of the paper's four systems, ideal crystal, struck at the mid-line.
    #[command(after_long_help = help::crystal())]
    Crystal(CrystalArgs),
    /// A straight chain of N spheres struck at one end: the solitary wave.
    Chain(ChainArgs),
    /// A head-on collision of a sphere with a sphere, an intruder or a wall, elastic or damped:
    /// measured restitution, contact time and peak overlap, at one speed or a list; or the
    /// damping fitted to a measured restitution at a speed.
    Collision(collision::CollisionArgs),
    /// What contact damping does to the paper's waves: the four ideal crystals (or a scene's) at
    /// a list of restitutions (default 0.95, 0.9, 0.8; Tsuji, or Kuwabara–Kono fitted or by
    /// damping time) against the elastic one along X1/X2/X3, and a chain's leading-pulse decay;
    /// DIR/dissipation.json and DIR/figures/.
    Dissipation(dissipation::DissipationArgs),
    /// Any scene from a TOML file (see granular-crystal/scenes/ for examples).
    #[command(after_long_help = help::run())]
    Run(RunArgs),
    /// The paper's whole study (ideal crystals, MR-SI and SR-MI ensembles) with a table; the default.
    #[command(after_long_help = help::paper())]
    Paper(PaperArgs),
    /// Time-step convergence check: every system and integrator at the automatic dt and at dt/2
    /// (same end time); prints the largest relative change of the sensors' peaks and arrival times.
    DtCheck(dt_check::DtCheckArgs),
    /// Speed against accuracy: work-precision sweep, stability limits and orders per integrator
    /// (see docs/accuracy.md), Verlet with f32 contact forces, the dt-halving check; writes
    /// DIR/accuracy.csv, stability.csv, orders.csv, dt_check.csv, study.json and figures/.
    Accuracy(AccuracyArgs),
    /// The extended crystal of Figs. 2-3 (N x N spheres + intruders, four central spheres excited):
    /// force field, regime and front shape.
    Extended(ExtendedArgs),
    /// Which regime of Fig. 3 a material pair falls in: the extended crystal of a scene file's
    /// materials, answered in one line (ratios, regime, front, metrics, nearest threshold).
    Regime(regime::RegimeArgs),
    /// The regime map over mass and stiffness ratios (Fig. 3): one extended run per point,
    /// resumable, shardable (`regime-map merge DIR...` joins shards).
    RegimeMap(RegimeMapArgs),
    /// A weakly disordered ensemble: MR-SI (N realizations, one impact each) or SR-MI (one
    /// realization impacted N times), settled in the box; statistics per sensor.
    #[command(after_long_help = ENSEMBLE_HELP)]
    Ensemble(EnsembleArgs),
    /// Time per step against size (~1e2 to ~1e6 particles) and thread count, and memory per
    /// particle, on the steel-steel extended crystal with every particle moving (see
    /// docs/performance.md); writes DIR/scaling.csv and DIR/figures/scaling.svg|png.
    Scaling(ScalingArgs),
    /// One system's MR-SI and SR-MI ensembles over a list of tolerance scales: sweep.csv,
    /// sweep.json (X1 figures with 95 % intervals, the paper's six findings per scale) and
    /// figures/sweep.svg|png.
    DisorderSweep(DisorderSweepArgs),
    /// The band structure of a precompressed periodic lattice (chains, the centered square,
    /// the hexagonal packing): bands along the standard path, gaps, JSON, CSV and figures.
    Dispersion(dispersion::DispersionArgs),
    /// Runs side by side, or against measured traces (docs/experiments.md): per sensor peak
    /// ratio, Δarrival, Δpeak time, cross-correlation, RMS difference; a measured ensemble
    /// against simulated ensembles' ranges; DIR/compare.csv, compare.json, figures/.
    Compare(compare::CompareArgs),
}

/// Runs the tool on `args` (program name first) and returns the exit code.
pub fn main_with<I, T>(args: I) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = e.print();
                return 0;
            }
            // Clap's messages span several lines; fold them into one.
            let text = e.to_string();
            let line = text
                .lines()
                .map(str::trim)
                .filter(|l| {
                    !l.is_empty()
                        && !l.starts_with("Usage:")
                        && !l.starts_with("For more information")
                })
                .collect::<Vec<_>>()
                .join(" ");
            eprintln!(
                "{}",
                if line.starts_with("error:") {
                    line
                } else {
                    format!("error: {line}")
                }
            );
            return 2;
        }
    };
    // On a thread of rayon's pool, so that each parallel region of a step is shared with the
    // thread that opens it, instead of being handed to the pool and waited for: two handovers
    // per step were a quarter of a 2-thread `in.perf` run's stepping time.
    match rayon::scope(|_| dispatch(cli)) {
        Ok(()) => 0,
        Err(e) => {
            let e = crate::model::error::with_kept(e, || {
                "nothing kept (this command does not resume: run it again to start over)".into()
            });
            eprintln!("error: {}", e.one_line());
            e.exit_code()
        }
    }
}

fn dispatch(cli: Cli) -> AppResult<()> {
    let quiet = cli.quiet;
    match cli.command {
        None => paper::run(&PaperArgs::default(), quiet),
        Some(Command::Paper(a)) => paper::run(&a, quiet),
        Some(Command::Crystal(a)) => crystal::run(&a, quiet),
        Some(Command::Run(a)) => run::run(&a, quiet),
        Some(Command::Chain(a)) => chain::run(&a, quiet),
        Some(Command::Collision(a)) => collision::run(&a, quiet),
        Some(Command::Dissipation(a)) => dissipation::run(&a, quiet),
        Some(Command::DtCheck(a)) => dt_check::run(&a),
        Some(Command::Accuracy(a)) => accuracy::run(&a, quiet),
        Some(Command::Extended(a)) => extended::run(&a, quiet),
        Some(Command::Regime(a)) => regime::run(&a, quiet),
        Some(Command::RegimeMap(a)) => regime_map::run(&a, quiet),
        Some(Command::Ensemble(a)) => ensemble::run(&a, quiet),
        Some(Command::Scaling(a)) => scaling::run(&a, quiet),
        Some(Command::DisorderSweep(a)) => disorder_sweep::run(&a, quiet),
        Some(Command::Dispersion(a)) => dispersion::run(&a, quiet),
        Some(Command::Compare(a)) => compare::run(&a, quiet),
    }
}
