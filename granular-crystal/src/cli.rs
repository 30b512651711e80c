//! The command line.
use crate::chain::{ChainSpec, run_chain};
use crate::disorder::{DisorderSpec, Distribution, EnsembleMode};
use crate::ensemble::{Ensemble, EnsembleStats, run_ensemble};
use crate::error::{AppError, AppResult, positive};
use crate::figures::{TrajectorySink, crystal_figures};
use crate::materials::{MaterialTable, default_striker_speed};
use crate::output::{
    OutDir, chain_csv, chain_summary, crystal_summary, force_field_csv, sensors_csv,
};
use crate::runner::{CrystalRun, FrameSink, run_crystal};
use crate::scene::{IntegratorKind, Resolved, SYSTEMS, Scene, TrajectorySpec, parse_sensor};
use crate::study::{StudyOptions, run_study};
use clap::{Args, Parser, Subcommand};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

const AFTER_HELP: &str = "\
Time step (automatic unless --dt): for every contact, the binary Hertz collision at the striker \
speed V gives the peak overlap d = (5 mu V^2 / (4 k))^(2/5), the linearised frequency \
w = sqrt(1.5 k d^(1/2) / mu) and the contact time t_c = 2.9433 d / V; \
dt = min(0.05 / w_max, t_c,min / 100). From the work-precision study (`granular-crystal accuracy`): against a converged run (RK4 at dt/8) every sensor's peak and arrival time is within 1e-3 (the target) for all four systems and the chain with verlet, rk4 and yoshida4, and the ideal crystals' peaks stay within 3e-4 (Verlet's worst, steel-ptfe, about 2.2e-4; t_c,min/70 would meet 1e-3 with 30 % fewer steps but not 3e-4); the step is 12-34x below the measured stability limits (0.12-0.34 t_c,min). For Hertz contacts w t_c = 4.03 for every contact, so the contact-time limit is the one that binds: w_max dt = 0.040. A run whose energy changes by more than 1 % (grows, or is lost) stops as unstable, naming the integrator, the step and a suggested dt; one that completes with an energy error above 3e-4 warns (stderr and summary.json accuracy_warning).

End time (automatic unless --t-end): the run ends at twice the time t_pass at which the leading \
pulse has passed the farthest sensors (largest X): their |a| fell below 0.2 of its running \
maximum, after that maximum exceeded 1e-4 of the striker's peak acceleration; hard cap 0.05 s.

Analysis (per sensor, on |a| = sqrt(ax^2 + ay^2)): the leading pulse is the first local maximum reaching 0.5 of the record's largest |a|; its peak is refined by a parabola through 3 samples; the arrival time is the last upward crossing of 0.1 x that peak before it (interpolated). Front shape along X1 from the X8 column's peaks p(Y) (mirror rows averaged), r_mid = p(Y7)/p(Y10), r_edge = p(Y4)/p(Y10): squared if r_edge > 1, else directional if r_mid < 0.25, else circular if r_edge >= 0.5, else triangular.

Outputs: DIR/summary.json, DIR/sensors.csv (t_s,<sensor>_ax,<sensor>_ay,... in s and m/s^2), DIR/force_field.csv (eq. 3 total compressive force per particle at the snapshot times), DIR/figures/*.svg|png, and on request DIR/trajectory.xyz or DIR/trajectory.dump (OVITO).

Exit codes: 0 success, 2 bad input (one-line message naming the field), 1 failure during a run.";

/// `granular-crystal`: the experiment-like simulations of Leonard, Daraio, Awasthi, Geubelle (PRE 2012).
///
/// With no subcommand, runs the paper's whole numerical study into ./results/: for each of the four
/// systems the ideal crystal, 15 MR-SI and 15 SR-MI members (three SR-MI for steel-steel).
#[derive(Debug, Parser)]
#[command(name = "granular-crystal", version, after_long_help = AFTER_HELP)]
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
    #[command(after_long_help = AFTER_HELP)]
    Crystal(CrystalArgs),
    /// A straight chain of N spheres struck at one end: the solitary wave.
    Chain(ChainArgs),
    /// Any scene from a TOML file (see granular-crystal/scenes/ for examples).
    #[command(after_long_help = AFTER_HELP)]
    Run(RunArgs),
    /// The paper's whole study (ideal crystals, MR-SI and SR-MI ensembles) with a table; the default.
    #[command(after_long_help = AFTER_HELP)]
    Paper(PaperArgs),
    /// Time-step convergence check: every system and integrator at the automatic dt and at dt/2
    /// (same end time); prints the largest relative change of the sensors' peaks and arrival times.
    DtCheck,
    /// Speed against accuracy: work-precision sweep, stability limits and orders per integrator
    /// (see the `accuracy` module), Verlet with f32 contact forces, the dt-halving check; writes
    /// DIR/accuracy.csv, stability.csv, orders.csv, dt_check.csv, study.json and figures/.
    Accuracy(AccuracyArgs),
    /// The extended crystal of Figs. 2-3 (N x N spheres + intruders, four central spheres excited):
    /// force field, regime and front shape.
    Extended(ExtendedArgs),
    /// The regime map over mass and stiffness ratios (Fig. 3): one extended run per point,
    /// resumable, shardable (`regime-map merge DIR...` joins shards).
    RegimeMap(RegimeMapArgs),
    /// A weakly disordered ensemble: MR-SI (N realizations, one impact each) or SR-MI (one
    /// realization impacted N times), settled in the box; statistics per sensor.
    #[command(after_long_help = ENSEMBLE_HELP)]
    Ensemble(EnsembleArgs),
    /// Time per step against size (~1e2 to ~1e6 particles) and thread count, and memory per
    /// particle, on the steel-steel extended crystal with every particle moving (see the
    /// `scaling` module); writes DIR/scaling.csv and DIR/figures/scaling.svg|png.
    Scaling(ScalingArgs),
}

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
    /// rayon thread counts, comma-separated (default 1,2).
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

/// Options of `regime-map`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct RegimeMapArgs {
    /// `merge DIR...`: join shard folders.
    #[command(subcommand)]
    pub action: Option<RegimeMapAction>,
    /// Mass ratios m_c/m_s: comma-separated, or log:MIN:MAX:COUNT.
    #[arg(long, required = true, allow_hyphen_values = true)]
    pub mass_ratios: Option<String>,
    /// Stiffness ratios E_c/E_s: comma-separated, or log:MIN:MAX:COUNT.
    #[arg(long, required = true, allow_hyphen_values = true)]
    pub stiffness_ratios: Option<String>,
    /// Spheres per side, even, >= 4.
    #[arg(long, default_value_t = crate::extended::DEFAULT_SIZE)]
    pub size: usize,
    /// Sphere material.
    #[arg(long, default_value = "steel")]
    pub sphere_material: String,
    /// Run only every N-th point, starting with the K-th (K/N, 1 <= K <= N).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Skip the figures.
    #[arg(long)]
    pub no_figures: bool,
    /// Step the whole crystal every step (default: only the window the wave has reached).
    #[arg(long)]
    pub no_active_set: bool,
    /// Output folder.
    #[arg(long, default_value = "results/regime-map", value_name = "DIR")]
    pub out: PathBuf,
}

/// Subcommands of `regime-map`.
#[derive(Debug, Subcommand)]
pub enum RegimeMapAction {
    /// Joins shard folders into one map (refuses overlaps, gaps and mismatched parameters).
    Merge(MergeArgs),
}

/// Options of `regime-map merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shard folders.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output folder of the merged map.
    #[arg(long, default_value = "results/regime-map", value_name = "DIR")]
    pub out: PathBuf,
    /// Skip the figures.
    #[arg(long)]
    pub no_figures: bool,
}

/// Options of `extended`.
#[derive(Debug, Args)]
pub struct ExtendedArgs {
    /// One of the four systems (instead of --mass-ratio/--stiffness-ratio).
    #[arg(long, conflicts_with_all = ["mass_ratio", "stiffness_ratio"])]
    pub system: Option<String>,
    /// Intruder-to-sphere mass ratio m_c/m_s.
    #[arg(long, allow_hyphen_values = true, requires = "stiffness_ratio")]
    pub mass_ratio: Option<f64>,
    /// Intruder-to-sphere Young's modulus ratio E_c/E_s.
    #[arg(long, allow_hyphen_values = true, requires = "mass_ratio")]
    pub stiffness_ratio: Option<f64>,
    /// Sphere material (with the ratios).
    #[arg(long, default_value = "steel")]
    pub sphere_material: String,
    /// Intruders' Poisson ratio (with the ratios; default: the sphere's).
    #[arg(long, allow_hyphen_values = true)]
    pub intruder_poisson: Option<f64>,
    /// Spheres per side, even, >= 4.
    #[arg(long, default_value_t = crate::extended::DEFAULT_SIZE)]
    pub size: usize,
    /// Speed of the four excited spheres, m/s.
    #[arg(long, default_value_t = crate::extended::DEFAULT_SPEED, allow_hyphen_values = true)]
    pub speed: f64,
    /// Their direction: outward, inward, x, y.
    #[arg(long, default_value = "outward")]
    pub direction: String,
    /// Run exactly this many steps (default: until the front reaches the boundary region).
    #[arg(long)]
    pub steps: Option<u64>,
    /// Time step, s (default: automatic).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// Times (s, comma-separated) at which to write the force field to force_field.csv
    /// (default: every recorded snapshot up to the analysis time, at most 8).
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "SECONDS",
        allow_hyphen_values = true
    )]
    pub field_times: Vec<f64>,
    /// Write only DIR/summary.json.
    #[arg(long)]
    pub no_output: bool,
    /// Step the whole crystal every step (default: only the window the wave has reached).
    #[arg(long)]
    pub no_active_set: bool,
    /// Skip the figures.
    #[arg(long)]
    pub no_figures: bool,
    /// Output folder (default: results/extended/SCENE).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

const ENSEMBLE_HELP: &str = "\
Outputs: DIR/ensemble.json (per sensor and along X1, X2, X3: mean, sample std, min, max of the \
leading-pulse peak and of the arrival time relative to X8Y10, beside the free ideal crystal's and \
the ideal reference's settled in the same box), DIR/members/NNN/summary.json (the crystal summary \
plus the settled state), DIR/ideal/, DIR/ideal-box/, DIR/manifest.json, DIR/figures/.

Resume: each member is written as it finishes; running the same command again skips finished \
members. Different parameters in an existing DIR are refused unless --restart is given.

Exit codes: 0 success, 2 bad input (one-line message naming the field), 1 failure during a run.";

/// Options of `ensemble`.
#[derive(Debug, Args)]
pub struct EnsembleArgs {
    /// steel-ptfe, delrin-ptfe, steel-steel or delrin-steel.
    #[arg(long)]
    pub system: String,
    /// mr-si (multiple realizations, single impacts) or sr-mi (single realization, multiple impacts).
    #[arg(long)]
    pub mode: String,
    /// Members: realizations (mr-si) or impacts (sr-mi).
    #[arg(long, default_value = "15", allow_hyphen_values = true)]
    pub count: String,
    /// Seed of the realizations (an unsigned integer).
    #[arg(long, default_value = "0", allow_hyphen_values = true)]
    pub seed: String,
    /// sr-mi: the realization struck, an index of the MR set of 15.
    #[arg(long, allow_hyphen_values = true)]
    pub realization: Option<String>,
    /// normal (sigma = tol/3) or uniform (over +-tol).
    #[arg(long, default_value = "normal")]
    pub distribution: String,
    /// Multiplies the paper's diameter tolerances (0: the ideal crystal).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub tolerance_scale: f64,
    /// Output folder (default: results/SYSTEM-mr-si or results/SYSTEM-sr-mi-rK).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Discard earlier results in DIR instead of resuming.
    #[arg(long)]
    pub restart: bool,
    /// Skip the figures.
    #[arg(long)]
    pub no_figures: bool,
}

/// Options of `crystal`.
#[derive(Debug, Args)]
pub struct CrystalArgs {
    /// steel-ptfe, delrin-ptfe, steel-steel or delrin-steel (sphere–cylinder materials).
    #[arg(long)]
    pub system: String,
    /// verlet, rk4 or yoshida4.
    #[arg(long, default_value = "verlet")]
    pub integrator: String,
    /// Contact forces in f64, or f32 in displacement form (see the `precision` module).
    #[arg(long, default_value = "f64")]
    pub precision: String,
    /// Time step, s (default: automatic; see below).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// End time, s (default: automatic; see below).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub t_end: Option<f64>,
    /// Output folder (default: results/SYSTEM, the system name).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Striker speed, m/s (default 0.73 for steel spheres, 0.92 for delrin).
    #[arg(long, value_name = "M_PER_S", allow_hyphen_values = true)]
    pub striker_velocity: Option<f64>,
    /// Columns of spheres (default 20).
    #[arg(long)]
    pub nx: Option<usize>,
    /// Rows of spheres, even (default 20).
    #[arg(long)]
    pub ny: Option<usize>,
    /// Confine the crystal in a box of flat walls (sides and far end).
    #[arg(long = "box")]
    pub boxed: bool,
    /// Wall material of the box (default: the sphere material).
    #[arg(long)]
    pub wall_material: Option<String>,
    /// Extra sensor(s), e.g. --sensor X10Y10 (repeatable).
    #[arg(long = "sensor", value_name = "XnYm")]
    pub sensors: Vec<String>,
    /// Record sensors every this many steps.
    #[arg(long, default_value_t = 1)]
    pub sensor_interval: u64,
    /// Times (s, comma-separated) at which to record the compressive force field.
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "SECONDS",
        allow_hyphen_values = true
    )]
    pub field_times: Vec<f64>,
    /// Write an OVITO-readable trajectory: extxyz or lammps.
    #[arg(long, value_name = "FORMAT")]
    pub trajectory: Option<String>,
    /// Trajectory frame every this many steps.
    #[arg(long, default_value_t = 20)]
    pub trajectory_every: u64,
    /// Skip the figures.
    #[arg(long)]
    pub no_figures: bool,
}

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
    /// verlet, rk4 or yoshida4.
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
}

/// Options of `run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The scene file.
    pub scene: PathBuf,
    /// Output folder (default: results/NAME, the scene name).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Skip the figures (overrides the scene's `output.figures`).
    #[arg(long)]
    pub no_figures: bool,
    /// A scene with a disorder section: discard earlier results in DIR instead of resuming.
    #[arg(long)]
    pub restart: bool,
}

/// Options of `paper`.
#[derive(Debug, Args)]
pub struct PaperArgs {
    /// Output folder; each system goes to DIR/SYSTEM.
    #[arg(long, default_value = "results", value_name = "DIR")]
    pub out: PathBuf,
    /// verlet, rk4 or yoshida4.
    #[arg(long, default_value = "verlet")]
    pub integrator: String,
    /// Skip the figures.
    #[arg(long)]
    pub no_figures: bool,
    /// Members of each ensemble (the paper: 15).
    #[arg(long, default_value = "15", allow_hyphen_values = true)]
    pub count: String,
    /// Only the ideal crystals (no ensembles).
    #[arg(long)]
    pub ideal_only: bool,
    /// Discard earlier ensemble results instead of resuming.
    #[arg(long)]
    pub restart: bool,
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
            eprintln!("error: {}", e.one_line());
            e.exit_code()
        }
    }
}

/// One crystal scene into `out` (default `results/<scene name>`), with its table.
fn run_one(resolved: &Resolved, out: Option<PathBuf>, quiet: bool) -> AppResult<()> {
    let out = out.unwrap_or_else(|| Path::new("results").join(&resolved.name));
    let r = run_and_write(resolved, &out, progress_bar(quiet, None))?;
    if !quiet {
        print_table(std::slice::from_ref(&r));
    }
    Ok(())
}

fn dispatch(cli: Cli) -> AppResult<()> {
    let quiet = cli.quiet;
    match cli.command {
        None => paper(
            &PaperArgs {
                out: "results".into(),
                integrator: "verlet".into(),
                no_figures: false,
                count: "15".into(),
                ideal_only: false,
                restart: false,
            },
            quiet,
        ),
        Some(Command::Paper(a)) => paper(&a, quiet),
        Some(Command::Crystal(a)) => run_one(&crystal_scene(&a)?.resolve()?, a.out.clone(), quiet),
        Some(Command::Run(a)) => {
            let mut scene = Scene::from_file(&a.scene)?;
            if a.no_figures {
                scene.output.figures = false;
            }
            if scene.disorder.is_some() {
                let out = a
                    .out
                    .clone()
                    .unwrap_or_else(|| Path::new("results").join(&scene.name));
                let figures = scene.output.figures;
                let e = Ensemble::new(scene, out, &|f| format!("disorder.{f}"))?;
                return ensemble_and_report(&e, a.restart, figures, quiet);
            }
            run_one(&scene.resolve()?, a.out.clone(), quiet)
        }
        Some(Command::Chain(a)) => chain(&a, quiet),
        Some(Command::DtCheck) => dt_check(),
        Some(Command::Accuracy(a)) => accuracy(&a, quiet),
        Some(Command::Extended(a)) => extended(&a, quiet),
        Some(Command::RegimeMap(a)) => regime_map(&a, quiet),
        Some(Command::Ensemble(a)) => {
            let e = ensemble_of(&a)?;
            ensemble_and_report(&e, a.restart, !a.no_figures, quiet)
        }
        Some(Command::Scaling(a)) => scaling(&a, quiet),
    }
}

fn scaling(a: &ScalingArgs, quiet: bool) -> AppResult<()> {
    use crate::scaling::{ScalingOptions, TABLE_HEADER, run_scaling, table_line, write_scaling};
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
    write_scaling(&rows, dir, !a.no_figures)?;
    if !quiet {
        println!("results written to {}/", a.out.display());
    }
    Ok(())
}

fn accuracy(a: &AccuracyArgs, quiet: bool) -> AppResult<()> {
    use crate::accuracy::{AccuracyOptions, SWEEP, print_study, run_accuracy, study_systems};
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

/// The scene the `crystal` flags describe (validated with the flags' names).
pub fn crystal_scene(a: &CrystalArgs) -> AppResult<Scene> {
    let mut s = Scene::for_system(&a.system)?;
    IntegratorKind::parse("--integrator", &a.integrator)?;
    s.run.integrator = a.integrator.clone();
    crate::precision::Precision::parse("--precision", &a.precision)?;
    s.run.precision = a.precision.clone();
    if let Some(dt) = a.dt {
        s.run.dt = Some(positive("--dt", dt, "s")?);
    }
    if let Some(t) = a.t_end {
        s.run.t_end = Some(positive("--t-end", t, "s")?);
    }
    if let Some(v) = a.striker_velocity {
        s.excitation.striker_velocity = Some(positive("--striker-velocity", v, "m/s")?);
    }
    if let Some(nx) = a.nx {
        if !(2..=2000).contains(&nx) {
            return Err(AppError::invalid("--nx", nx, "an integer in 2..=2000"));
        }
        s.lattice.nx = nx;
    }
    if let Some(ny) = a.ny {
        if !(2..=2000).contains(&ny) || !ny.is_multiple_of(2) {
            return Err(AppError::invalid("--ny", ny, "an even integer in 2..=2000"));
        }
        s.lattice.ny = ny;
    }
    if a.nx.is_some() || a.ny.is_some() {
        // The paper's positions only exist on a large enough crystal; keep those that fit.
        let fits = crate::scene::PAPER_SENSORS
            .iter()
            .all(|n| parse_sensor("", n, s.lattice.nx, s.lattice.ny).is_ok());
        if !fits {
            s.sensors.paper = false;
            s.sensors.extra = crate::scene::PAPER_SENSORS
                .iter()
                .filter(|n| parse_sensor("", n, s.lattice.nx, s.lattice.ny).is_ok())
                .map(|n| n.to_string())
                .collect();
        }
    }
    for n in &a.sensors {
        parse_sensor("--sensor", n, s.lattice.nx, s.lattice.ny)?;
        s.sensors.extra.push(n.clone());
    }
    if s.sensors.extra.is_empty() && !s.sensors.paper {
        return Err(AppError::invalid(
            "--nx/--ny",
            "too small",
            "a lattice holding at least one sensor; add one with --sensor",
        ));
    }
    if a.boxed {
        s.boundaries.kind = "box".into();
        if let Some(m) = &a.wall_material {
            MaterialTable::default().get("--wall-material", m)?;
            s.boundaries.wall_material = Some(m.clone());
        }
    } else if a.wall_material.is_some() {
        return Err(AppError::invalid(
            "--wall-material",
            "given without --box",
            "use together with --box",
        ));
    }
    if a.sensor_interval == 0 {
        return Err(AppError::invalid(
            "--sensor-interval",
            0,
            "an integer >= 1 (steps)",
        ));
    }
    s.run.sensor_interval = a.sensor_interval;
    if !a.field_times.is_empty() {
        for &t in &a.field_times {
            if !(t.is_finite() && t >= 0.0) {
                return Err(AppError::invalid(
                    "--field-times",
                    crate::error::num(t),
                    "finite times >= 0 s",
                ));
            }
        }
        s.output.force_field_times = Some(a.field_times.clone());
    }
    if let Some(f) = &a.trajectory {
        if !matches!(f.as_str(), "extxyz" | "lammps") {
            return Err(AppError::invalid("--trajectory", f, "extxyz, lammps"));
        }
        if a.trajectory_every == 0 {
            return Err(AppError::invalid(
                "--trajectory-every",
                0,
                "an integer >= 1 (steps)",
            ));
        }
        s.output.trajectory = Some(TrajectorySpec {
            format: f.clone(),
            every: a.trajectory_every,
        });
    }
    s.output.figures = !a.no_figures;
    Ok(s)
}

fn progress_bar(quiet: bool, multi: Option<&MultiProgress>) -> Option<ProgressBar> {
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let pb = ProgressBar::with_draw_target(Some(1), ProgressDrawTarget::stderr());
    pb.set_style(
        ProgressStyle::with_template("{prefix:>14} [{bar:30}] {pos}/{len} steps {elapsed} {msg}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    Some(match multi {
        Some(m) => m.add(pb),
        None => pb,
    })
}

/// Runs a resolved scene and writes everything into `out` (checked for writability first).
pub fn run_and_write(s: &Resolved, out: &Path, pb: Option<ProgressBar>) -> AppResult<CrystalRun> {
    let dir = OutDir::prepare(out)?;
    if let Some(p) = &pb {
        p.set_prefix(s.name.clone());
    }
    let mut sink = match s.trajectory {
        Some((format, every)) => {
            // Species and radii of the assembled system (same assembly as the run).
            let a = crate::assemble::assemble(s)?;
            Some(TrajectorySink::new(
                &dir,
                format,
                every,
                a.state.species(),
                a.state.radius(),
            )?)
        }
        None => None,
    };
    let r = run_crystal(
        s,
        pb.as_ref(),
        sink.as_mut().map(|t| t as &mut dyn FrameSink),
    )?;
    if let Some(p) = &pb {
        p.finish_and_clear();
    }
    if let Some(t) = sink {
        t.finish()?;
    }
    if let Some(w) =
        crate::timestep::energy_warning(s.integrator.name(), r.dt, r.scales.dt, r.energy_error)
    {
        eprintln!("warning: {}: {w}", s.name);
    }
    let summary = crystal_summary(&r);
    dir.write(
        "summary.json",
        serde_json::to_string_pretty(&summary)
            .expect("serialisable")
            .as_bytes(),
    )?;
    dir.write("sensors.csv", sensors_csv(&r).as_bytes())?;
    dir.write("force_field.csv", force_field_csv(&r).as_bytes())?;
    if s.figures {
        crystal_figures(&r, &dir)?;
    }
    dir.commit()?;
    Ok(r)
}

fn paper(a: &PaperArgs, quiet: bool) -> AppResult<()> {
    let integrator = IntegratorKind::parse("--integrator", &a.integrator)?;
    let count = if a.ideal_only {
        0
    } else {
        parse_count("--count", &a.count)?
    };
    let o = StudyOptions {
        out: a.out.clone(),
        integrator,
        figures: !a.no_figures,
        count,
        restart: a.restart,
    };
    let multi = MultiProgress::new();
    let bars: Vec<Option<ProgressBar>> = SYSTEMS
        .iter()
        .map(|(name, _, _)| {
            members_bar(quiet, Some(&multi)).inspect(|b| b.set_prefix(name.to_string()))
        })
        .collect();
    let studies = run_study(&o, &bars)?;
    if !quiet {
        let runs: Vec<CrystalRun> = studies.iter().map(|s| s.ideal.clone()).collect();
        let ens: Vec<[Option<&EnsembleStats>; 2]> =
            studies.iter().map(|s| [s.mr(), s.sr()]).collect();
        print_table_with(&runs, &ens);
        if count > 0 {
            print_findings(&studies);
        }
        println!("results written to {}/", a.out.display());
    }
    Ok(())
}

/// A count of members: an integer >= 1.
fn parse_count(field: &str, s: &str) -> AppResult<usize> {
    match s.trim().parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(AppError::invalid(
            field,
            s,
            "an integer >= 1 (members of the ensemble)",
        )),
    }
}

/// The ensemble the `ensemble` flags describe (validated with the flags' names; nothing written).
pub fn ensemble_of(a: &EnsembleArgs) -> AppResult<Ensemble> {
    let mut scene = Scene::for_system(&a.system)?;
    let mode = EnsembleMode::parse("--mode", &a.mode)?;
    let distribution = Distribution::parse("--distribution", &a.distribution)?;
    let count = parse_count("--count", &a.count)?;
    let seed = a.seed.trim().parse::<u64>().map_err(|_| {
        AppError::invalid("--seed", &a.seed, format!("an integer in 0..={}", u64::MAX))
    })?;
    let realization = match (&a.realization, mode) {
        (None, _) => 0,
        (Some(r), EnsembleMode::SrMi) => r.trim().parse::<usize>().map_err(|_| {
            AppError::invalid(
                "--realization",
                r,
                format!(
                    "an integer in 0..={} (a realization of the MR set)",
                    crate::ensemble::MR_SET - 1
                ),
            )
        })?,
        (Some(r), EnsembleMode::MrSi) => {
            return Err(AppError::invalid(
                "--realization",
                r,
                "only with --mode sr-mi (MR-SI uses realizations 0..count)",
            ));
        }
    };
    scene.disorder = Some(DisorderSpec {
        distribution,
        seed,
        tolerance_scale: a.tolerance_scale,
        mode,
        count,
        realization,
        ..DisorderSpec::default()
    });
    let out = a.out.clone().unwrap_or_else(|| {
        let tail = match mode {
            EnsembleMode::MrSi => String::new(),
            EnsembleMode::SrMi => format!("-r{realization}"),
        };
        Path::new("results").join(format!("{}-{}{tail}", scene.name, mode.name()))
    });
    Ensemble::new(scene, out, &|f| format!("--{}", f.replace('_', "-")))
}

fn members_bar(quiet: bool, multi: Option<&MultiProgress>) -> Option<ProgressBar> {
    let pb = progress_bar(quiet, multi)?;
    pb.set_style(
        ProgressStyle::with_template("{prefix:>14} [{bar:30}] {pos}/{len} runs {elapsed}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    Some(pb)
}

fn ensemble_and_report(e: &Ensemble, restart: bool, figures: bool, quiet: bool) -> AppResult<()> {
    let pb = members_bar(quiet, None).inspect(|b| b.set_prefix(e.resolved.name.clone()));
    let stats = run_ensemble(e, restart, figures, pb)?;
    if !quiet {
        print_ensemble_table(&stats);
        println!("results written to {}/", e.dir.display());
    }
    Ok(())
}

fn f3(v: Option<f64>) -> String {
    fmt_opt(v, 1.0, 3)
}

/// Prints, per system, the X1-line figures behind the paper's findings (see
/// [`crate::ensemble::X1Summary`]): MR-SI and SR-MI mean over the ideal peak, their RMS deviation
/// from the box ideal, their mean relative spread, the profile's uniformity (CV) and `r_edge`.
pub fn print_findings(studies: &[crate::study::SystemStudy]) {
    println!();
    println!("X1 line (column X8), mean profiles against the ideal ones:");
    println!(
        "{:<13} {:>7} {:>7} {:>7} {:>8} {:>8} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7}",
        "system",
        "MR/id",
        "MR/box",
        "SR/box",
        "MR rms",
        "SR rms",
        "MR sd",
        "SR sd",
        "CV id",
        "CV MR",
        "r_e id",
        "r_e MR",
        "r_e SR"
    );
    for st in studies {
        let mr = st.mr().map(EnsembleStats::x1_summary);
        let sr = st.sr().map(EnsembleStats::x1_summary);
        println!(
            "{:<13} {:>7} {:>7} {:>7} {:>8} {:>8} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7}",
            st.ideal.scene.name,
            f3(mr.and_then(|m| m.mean_over_ideal)),
            f3(mr.and_then(|m| m.mean_over_ideal_box)),
            f3(sr.and_then(|m| m.mean_over_ideal_box)),
            f3(mr.and_then(|m| m.rms_deviation_from_ideal_box)),
            f3(sr.and_then(|m| m.rms_deviation_from_ideal_box)),
            f3(mr.and_then(|m| m.mean_relative_std)),
            f3(sr.and_then(|m| m.mean_relative_std)),
            f3(mr.and_then(|m| m.ideal_uniformity_cv)),
            f3(mr.and_then(|m| m.uniformity_cv)),
            f3(mr.and_then(|m| m.ideal_r_edge)),
            f3(mr.and_then(|m| m.r_edge)),
            f3(sr.and_then(|m| m.r_edge)),
        );
    }
    println!(
        "(MR/id, MR/box, SR/box: line average of mean peak / ideal peak; rms: RMS of (mean - box \
         ideal)/box ideal; sd: line average of std/mean; CV: coefficient of variation of the \
         profile; r_e: p(Y4)/p(Y10), mirror rows averaged)"
    );
}

/// Prints one ensemble's statistics per sensor beside the ideal values.
pub fn print_ensemble_table(e: &EnsembleStats) {
    println!(
        "{} {}, {} members, seed {}, {} distribution, tolerance x{}",
        e.system,
        e.spec.mode.name(),
        e.spec.count,
        e.spec.seed,
        e.spec.distribution.name(),
        e.spec.tolerance_scale
    );
    println!(
        "{:<7} {:>10} {:>10} {:>10} {:>9} {:>10} {:>10} {:>11} {:>9}",
        "sensor", "ideal", "ideal box", "mean", "std", "min", "max", "Δt mean µs", "Δt std"
    );
    for s in &e.sensors {
        let p = s.peak;
        let t = s.arrival_rel;
        println!(
            "{:<7} {:>10} {:>10} {:>10} {:>9} {:>10} {:>10} {:>11} {:>9}",
            s.name,
            fmt_opt(s.ideal.0, 1.0, 1),
            fmt_opt(s.ideal_box.0, 1.0, 1),
            fmt_opt(p.map(|p| p.mean), 1.0, 1),
            fmt_opt(p.and_then(|p| p.std), 1.0, 1),
            fmt_opt(p.map(|p| p.min), 1.0, 1),
            fmt_opt(p.map(|p| p.max), 1.0, 1),
            fmt_opt(t.map(|t| t.mean), 1e6, 1),
            fmt_opt(t.and_then(|t| t.std), 1e6, 1),
        );
    }
    let x = e.x1_summary();
    println!(
        "X1 line: mean/ideal {}, mean/box ideal {}, rms deviation from box ideal {}, \
         mean std/mean {}, CV ideal {} -> {}, r_edge ideal {} -> {}",
        f3(x.mean_over_ideal),
        f3(x.mean_over_ideal_box),
        f3(x.rms_deviation_from_ideal_box),
        f3(x.mean_relative_std),
        f3(x.ideal_uniformity_cv),
        f3(x.uniformity_cv),
        f3(x.ideal_r_edge),
        f3(x.r_edge),
    );
}

fn fmt_opt(v: Option<f64>, scale: f64, prec: usize) -> String {
    v.map_or("-".into(), |v| format!("{:.*}", prec, v * scale))
}

/// Prints the per-sensor table and the front shapes.
pub fn print_table(runs: &[CrystalRun]) {
    print_table_with(runs, &[]);
}

fn mean_std(s: Option<crate::ensemble::Stats>, scale: f64) -> String {
    match s {
        Some(s) => format!(
            "{:.1} ± {:.1}",
            s.mean * scale,
            s.std.unwrap_or(0.0) * scale
        ),
        None => "-".into(),
    }
}

/// [`print_table`] with ensemble columns: for run `i`, `ensembles[i]` holds its MR-SI and SR-MI
/// statistics (either may be missing): the box ideal's peak and each ensemble's mean ± std of the
/// peak and of the arrival relative to X8Y10.
pub fn print_table_with(runs: &[CrystalRun], ensembles: &[[Option<&EnsembleStats>; 2]]) {
    let extra = !ensembles.is_empty();
    print!(
        "{:<13} {:<7} {:>12} {:>9} {:>12} {:>13}",
        "system", "sensor", "peak (m/s²)", "peak/1A", "arrival (µs)", "Δt vs 1A (µs)"
    );
    if extra {
        print!(
            " {:>10} {:>17} {:>17} {:>16} {:>16}",
            "box ideal", "MR-SI peak", "SR-MI peak", "MR-SI Δt", "SR-MI Δt"
        );
    }
    println!();
    for (i, r) in runs.iter().enumerate() {
        let reference = r.sensor("X8Y10").and_then(|k| r.pulses[k]);
        for (s, p) in r.scene.sensors.iter().zip(&r.pulses) {
            print!(
                "{:<13} {:<7} {:>12} {:>9} {:>12} {:>13}",
                r.scene.name,
                s.name,
                fmt_opt(p.map(|p| p.peak), 1.0, 1),
                fmt_opt(p.zip(reference).map(|(p, q)| p.peak / q.peak), 1.0, 3),
                fmt_opt(p.map(|p| p.arrival_time), 1e6, 1),
                fmt_opt(
                    p.zip(reference)
                        .map(|(p, q)| p.arrival_time - q.arrival_time),
                    1e6,
                    1
                ),
            );
            if let Some([mr, sr]) = ensembles.get(i) {
                let (m, q) = (
                    mr.and_then(|e| e.sensor(&s.name)),
                    sr.and_then(|e| e.sensor(&s.name)),
                );
                print!(
                    " {:>10} {:>17} {:>17} {:>16} {:>16}",
                    fmt_opt(m.or(q).and_then(|x| x.ideal_box.0), 1.0, 1),
                    mean_std(m.and_then(|x| x.peak), 1.0),
                    mean_std(q.and_then(|x| x.peak), 1.0),
                    mean_std(m.and_then(|x| x.arrival_rel), 1e6),
                    mean_std(q.and_then(|x| x.arrival_rel), 1e6),
                );
            }
            println!();
        }
    }
    println!();
    println!(
        "{:<13} {:<12} {:>7} {:>7} {:>7} {:>9} {:>10} {:>7} {:>10} {:>9}",
        "system",
        "front",
        "r_mid",
        "r_edge",
        "r_max",
        "dt (s)",
        "t_end (s)",
        "steps",
        "E error",
        "wall (s)"
    );
    for r in runs {
        println!(
            "{:<13} {:<12} {:>7.3} {:>7.3} {:>7.3} {:>9.3e} {:>10.3e} {:>7} {:>10.2e} {:>9.3}",
            r.scene.name,
            r.front.shape.name(),
            r.front.r_mid,
            r.front.r_edge,
            r.front.r_max,
            r.dt,
            r.t_end,
            r.steps,
            r.energy_error,
            r.wall_time_s
        );
    }
}

fn chain(a: &ChainArgs, quiet: bool) -> AppResult<()> {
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
    let integrator = IntegratorKind::parse("--integrator", &a.integrator)?;
    let spec = ChainSpec {
        n: a.n,
        material_name: name,
        material,
        radius: positive("--radius", a.radius, "m")?,
        velocity,
        integrator,
        dt: a.dt.map(|d| positive("--dt", d, "s")).transpose()?,
        precision: crate::precision::Precision::parse("--precision", &a.precision)?,
    };
    spec.validate()?;
    let dir = OutDir::prepare(&a.out)?;
    let pb = progress_bar(quiet, None);
    if let Some(p) = &pb {
        p.set_prefix("chain");
    }
    let r = run_chain(&spec, pb.as_ref())?;
    if let Some(p) = &pb {
        p.finish_and_clear();
    }
    if let Some(w) =
        crate::timestep::energy_warning(spec.integrator.name(), r.dt, r.scales.dt, r.energy_error)
    {
        eprintln!("warning: chain: {w}");
    }
    dir.write(
        "summary.json",
        serde_json::to_string_pretty(&chain_summary(&r))
            .expect("serialisable")
            .as_bytes(),
    )?;
    dir.write("chain.csv", chain_csv(&r).as_bytes())?;
    dir.commit()?;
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

fn extended(a: &ExtendedArgs, quiet: bool) -> AppResult<()> {
    use crate::extended::{Direction, ExtendedScene, OutputChoice, run_and_write_extended};
    let scene = match (&a.system, a.mass_ratio, a.stiffness_ratio) {
        (Some(s), _, _) => ExtendedScene::for_system(s, a.size)?,
        (None, Some(m), Some(k)) => {
            ExtendedScene::for_ratios(&a.sphere_material, m, k, a.intruder_poisson, a.size)?
        }
        _ => {
            return Err(AppError::invalid(
                "--system",
                "(missing)",
                "--system S, or --mass-ratio M with --stiffness-ratio K",
            ));
        }
    };
    let mut scene =
        scene.with_excitation(a.speed, Direction::parse("--direction", &a.direction)?)?;
    scene.dt = a.dt.map(|d| positive("--dt", d, "s")).transpose()?;
    if a.steps == Some(0) {
        return Err(AppError::invalid("--steps", 0, "an integer >= 1"));
    }
    scene.steps = a.steps;
    scene.active_set = !a.no_active_set;
    for &t in &a.field_times {
        if !(t.is_finite() && t >= 0.0) {
            return Err(AppError::invalid(
                "--field-times",
                crate::error::num(t),
                "finite times >= 0 s",
            ));
        }
    }
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| Path::new("results/extended").join(&scene.name));
    let choice = OutputChoice {
        summary_only: a.no_output,
        figures: !a.no_figures,
        field_times: a.field_times.clone(),
    };
    let r = run_and_write_extended(&scene, &out, &choice)?;
    if !quiet {
        let c = &r.classification;
        println!(
            "{}: {} particles, {} contacts, {} steps of {:.3e} s ({}), wall {:.3} s; regime {}, front {} \
             (axis_share {:.3}, lead_over_trough {:.3}, reach_ratio {:.3}, convexity {:.3}) -> {}",
            scene.name,
            r.particles,
            r.contacts,
            r.steps,
            r.dt,
            r.stop_reason,
            r.wall_time_s,
            c.regime.name(),
            c.shape.name(),
            c.metrics.axis_share,
            c.metrics.lead_over_trough,
            c.metrics.reach_ratio,
            c.metrics.convexity,
            out.display()
        );
    }
    Ok(())
}

fn regime_map(a: &RegimeMapArgs, quiet: bool) -> AppResult<()> {
    use crate::regime_map::{MapSpec, Shard, merge, parse_list, run_map};
    let start = std::time::Instant::now();
    let (out, outcome) = match &a.action {
        Some(RegimeMapAction::Merge(m)) => (m.out.clone(), merge(&m.dirs, &m.out, !m.no_figures)?),
        None => {
            let masses = parse_list("--mass-ratios", a.mass_ratios.as_deref().unwrap_or(""))?;
            let stiff = parse_list(
                "--stiffness-ratios",
                a.stiffness_ratios.as_deref().unwrap_or(""),
            )?;
            let shard = match &a.shard {
                Some(t) => Shard::parse("--shard", t)?,
                None => Shard::ALL,
            };
            let mut spec = MapSpec::new(masses, stiff, a.size, &a.sphere_material, shard)?;
            spec.active_set = !a.no_active_set;
            (a.out.clone(), run_map(&spec, &a.out, !a.no_figures)?)
        }
    };
    if !quiet {
        let count = |r: &str| outcome.points.iter().filter(|p| p.1.regime == r).count();
        println!(
            "regime map: {} points in this folder ({} run now, {} already done), {} directional, {} transitional, {} pulsed; {:.1} s -> {}",
            outcome.points.len(),
            outcome.ran,
            outcome.skipped,
            count("directional"),
            count("transitional"),
            count("pulsed"),
            start.elapsed().as_secs_f64(),
            out.join("regime_map.csv").display()
        );
    }
    Ok(())
}

fn dt_check() -> AppResult<()> {
    let rows = crate::dt_check::halving_checks(&SYSTEMS.map(|s| s.0), &IntegratorKind::ALL)?;
    crate::dt_check::print_halving(&rows);
    Ok(())
}
