//! `granular-crystal compare`: runs side by side, or against measured traces (docs/experiments.md).
use crate::analysis::compare::{Quantity, TimeZero};
use crate::analysis::signal::{Acquisition, LowPass, Phase};
use crate::model::error::{AppError, AppResult};
use crate::study::compare::{CompareSpec, run_compare};
use clap::Args;
use std::path::PathBuf;

/// Options of `compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Run folders (sensors.csv or traces_config1.csv) or ensemble folders (ensemble.json):
    /// RUN_A RUN_B, or runs and ensembles with --experiment.
    #[arg(required = true, value_name = "RUN")]
    pub runs: Vec<PathBuf>,
    /// Measured traces (docs/experiments.md); repeatable, one file per impact or a long format.
    #[arg(long, value_name = "FILE")]
    pub experiment: Vec<PathBuf>,
    /// The quantity compared: ax, ay, abs (|a|) or force.
    #[arg(long, default_value = "abs")]
    pub quantity: String,
    /// The scope's sample rate, Hz (default: the records' own samples).
    #[arg(long, value_name = "HZ", allow_hyphen_values = true)]
    pub sample_rate: Option<f64>,
    /// A Butterworth low-pass at this cut-off, Hz (below the sampling's Nyquist frequency).
    #[arg(long, value_name = "HZ", allow_hyphen_values = true)]
    pub lowpass: Option<f64>,
    /// The low-pass's order.
    #[arg(long, default_value_t = 4)]
    pub order: usize,
    /// causal (one pass, delays the pulse) or zero-phase (forward-backward).
    #[arg(long, default_value = "causal")]
    pub phase: String,
    /// Time zero: "record" (each record's own t = 0) or a sensor whose arrival is t = 0 (Fig. 7: X8Y10).
    #[arg(long, default_value = "record", value_name = "SENSOR")]
    pub time_zero: String,
    /// A fixed window "START,END" in µs from the time zero (default: A's leading pulse).
    #[arg(long, value_name = "US,US", allow_hyphen_values = true)]
    pub window: Option<String>,
    /// Output folder.
    #[arg(long, default_value = "results/compare")]
    pub out: PathBuf,
    /// No figures.
    #[arg(long)]
    pub no_figures: bool,
}

fn window(s: &str) -> AppResult<[f64; 2]> {
    let bad = || AppError::invalid("--window", s, "START,END in µs with START < END");
    let (a, b) = s.split_once(',').ok_or_else(bad)?;
    let (a, b): (f64, f64) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    (a.is_finite() && b.is_finite() && a < b)
        .then_some([a * 1e-6, b * 1e-6])
        .ok_or_else(bad)
}

/// Runs `compare` with these flags.
pub fn run(a: &CompareArgs, quiet: bool) -> AppResult<()> {
    let quantity = Quantity::parse(&a.quantity)
        .ok_or_else(|| AppError::invalid("--quantity", &a.quantity, "ax, ay, abs or force"))?;
    let phase = match a.phase.as_str() {
        "causal" => Phase::Causal,
        "zero-phase" => Phase::ZeroPhase,
        other => return Err(AppError::invalid("--phase", other, "causal or zero-phase")),
    };
    let spec = CompareSpec {
        runs: a.runs.clone(),
        experiments: a.experiment.clone(),
        quantity,
        chain: Acquisition {
            sample_rate_hz: a.sample_rate,
            lowpass: a.lowpass.map(|cutoff_hz| LowPass {
                cutoff_hz,
                order: a.order,
                phase,
            }),
        },
        zero: match a.time_zero.as_str() {
            "record" => TimeZero::Record,
            s => TimeZero::Arrival(s.to_string()),
        },
        window: a.window.as_deref().map(window).transpose()?,
        out: a.out.clone(),
        figures: !a.no_figures,
    };
    let r = run_compare(&spec)?;
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    if quiet {
        return Ok(());
    }
    let f = |v: Option<f64>, s: f64| v.map_or("-".to_string(), |x| format!("{:.4}", x * s));
    println!(
        "{:<14} {:<14} {:<8} {:>8} {:>10} {:>10} {:>7} {:>9}",
        "A", "B", "sensor", "ratio", "Δarr µs", "Δpeak µs", "xcorr", "rms/peak"
    );
    for (ra, rb, c) in &r.rows {
        println!(
            "{ra:<14} {rb:<14} {:<8} {:>8} {:>10} {:>10} {:>7} {:>9}",
            c.sensor,
            f(c.peak_ratio, 1.0),
            f(c.d_arrival_s, 1e6),
            f(c.d_peak_time_s, 1e6),
            f(c.xcorr, 1.0),
            f(c.rms_diff_rel, 1.0)
        );
    }
    for i in &r.intervals {
        for (e, inside, _) in &i.against {
            println!(
                "{}: measured {:.4e} ± {} (n = {}) against {} [{:.4e}, {:.4e}]: {}",
                i.sensor,
                i.mean,
                i.std.map_or("-".into(), |s| format!("{s:.2e}")),
                i.n,
                e.label,
                e.min,
                e.max,
                if *inside { "inside" } else { "outside" }
            );
        }
    }
    println!("{} files in {}", r.files.len(), a.out.display());
    Ok(())
}
