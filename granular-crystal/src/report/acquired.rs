//! A run's own sensor records through the scene's acquisition chain (`[acquisition]`,
//! docs/experiments.md): `sensors_acquired.csv` (in `compare --experiment`'s format, the chain
//! in its header), `summary.json`'s `acquisition` (raw and acquired leading pulses side by side)
//! and `figures/acquired_*` (raw solid, acquired light, the chain in the x label).
use crate::analysis::compare::{Acquired, Quantity, TimeZero, TraceSet, acquire};
use crate::analysis::signal::{Acquisition, LowPass, Phase, uniform_rate};
use crate::model::acquisition::AcquisitionChoice;
use crate::model::error::{AppError, AppResult, num};
use crate::report::compare::overlay_figures;
use crate::report::compare_csv::Record;
use crate::report::output::OutDir;
use crate::run::crystal::CrystalRun;
use dem_core::pulse::Pulse;
use std::fmt::Write as _;

/// The chain, the time zero and the quantity of a resolved `[acquisition]`.
pub fn chain_of(c: &AcquisitionChoice) -> (Acquisition, TimeZero, Quantity) {
    let chain = Acquisition {
        sample_rate_hz: c.sample_rate_hz,
        lowpass: c.lowpass.map(|l| LowPass {
            cutoff_hz: l.cutoff_hz,
            order: l.order,
            phase: if l.zero_phase {
                Phase::ZeroPhase
            } else {
                Phase::Causal
            },
        }),
    };
    let zero = c
        .time_zero
        .as_ref()
        .map_or(TimeZero::Record, |s| TimeZero::Arrival(s.clone()));
    let q = Quantity::parse(&c.quantity).unwrap_or(Quantity::Abs);
    (chain, zero, q)
}

/// The run's records of `q` as a trace set (`abs` is `|a|` of each recorded step).
pub fn run_set(r: &CrystalRun, q: Quantity, label: &str) -> AppResult<TraceSet> {
    let mut columns = Vec::new();
    for (k, p) in r.scene.sensors.iter().enumerate() {
        let (ax, ay) = &r.traces[k];
        columns.push((p.name.clone(), Quantity::Ax, ax.clone()));
        columns.push((p.name.clone(), Quantity::Ay, ay.clone()));
        if let Some(f) = r.sensor_forces.as_ref().and_then(|f| f.get(k)) {
            columns.push((p.name.clone(), Quantity::Force, f.clone()));
        }
    }
    Record {
        label: label.to_string(),
        t: r.times.clone(),
        columns,
    }
    .set(q)
}

/// What the chain made of a run: the acquired set (times from the time zero), the raw set on
/// the same clock, the zero on the run's clock, and warnings.
pub struct AcquiredRun {
    /// Through the chain, times from the time zero.
    pub acquired: Acquired,
    /// The raw records, times from the same zero.
    pub raw: Acquired,
    /// The chain as run.
    pub chain: Acquisition,
    /// The time zero as run (the impact when the chosen sensor's acquired trace is silent).
    pub zero: TimeZero,
    /// The quantity.
    pub quantity: Quantity,
    /// What looked wrong, one line each.
    pub warnings: Vec<String>,
}

/// Runs the chain over a run's records (refusing a low-pass at or above the record's own
/// Nyquist frequency when no sample rate is given, naming the field).
pub fn acquire_run(r: &CrystalRun, c: &AcquisitionChoice) -> AppResult<AcquiredRun> {
    let (chain, mut zero, q) = chain_of(c);
    if let (Some(l), None) = (chain.lowpass, chain.sample_rate_hz) {
        let rate = uniform_rate(&r.times).unwrap_or(0.0);
        // A rate of 0 (no uniform record) refuses any cut-off.
        if l.cutoff_hz >= rate / 2.0 {
            return Err(AppError::invalid(
                c.field("lowpass_hz"),
                num(l.cutoff_hz),
                format!(
                    "a cut-off below the record's Nyquist frequency {} Hz (half its rate, one sample per sensor interval), or a sample rate",
                    num(rate / 2.0)
                ),
            ));
        }
    }
    let set = run_set(r, q, "acquired")?;
    let mut warnings = Vec::new();
    let acquired = match acquire(&set, &chain, &zero) {
        Ok(a) => a,
        Err(_) if zero != TimeZero::Record => {
            warnings.push(format!(
                "acquisition: the time zero's sensor ({}) has no leading pulse after the chain; t = 0 is the impact instead",
                c.time_zero.as_deref().unwrap_or("")
            ));
            zero = TimeZero::Record;
            acquire(&set, &chain, &zero)?
        }
        Err(e) => return Err(e),
    };
    let raw_set = TraceSet {
        label: "raw".into(),
        ..set
    };
    let mut raw = acquire(&raw_set, &Acquisition::default(), &TimeZero::Record)?;
    let z = acquired.zero_s;
    for tr in &mut raw.traces {
        tr.1.iter_mut().for_each(|t| *t -= z);
        tr.3 = tr.3.map(|p| shifted(p, z));
    }
    raw.zero_s = z;
    Ok(AcquiredRun {
        acquired,
        raw,
        chain,
        zero,
        quantity: q,
        warnings,
    })
}

fn shifted(p: Pulse, z: f64) -> Pulse {
    Pulse {
        peak: p.peak,
        peak_time: p.peak_time - z,
        arrival_time: p.arrival_time - z,
    }
}

fn unit_header(q: Quantity) -> &'static str {
    match q {
        Quantity::Force => "N",
        _ => "m/s^2",
    }
}

/// `sensors_acquired.csv`: `#` lines stating the chain, then `t [s],<sensor> <q> [unit],…`
/// (readable by `compare --experiment`).
pub fn acquired_csv(a: &AcquiredRun) -> String {
    let q = a.quantity;
    let mut s = String::new();
    let _ = writeln!(s, "# acquisition chain: {}", a.chain.describe());
    let _ = writeln!(
        s,
        "# time zero: {} (at {:e} s of the run's clock)",
        a.zero.describe(),
        a.acquired.zero_s
    );
    let _ = writeln!(
        s,
        "# quantity: {} ({}); the raw records are sensors.csv",
        q.name(),
        q.label()
    );
    s.push_str("t [s]");
    for tr in &a.acquired.traces {
        let _ = write!(s, ",{} {} [{}]", tr.0, q.name(), unit_header(q));
    }
    s.push('\n');
    let Some(first) = a.acquired.traces.first() else {
        return s;
    };
    for (i, t) in first.1.iter().enumerate() {
        let _ = write!(s, "{t:e}");
        for tr in &a.acquired.traces {
            let _ = write!(s, ",{:e}", tr.2[i]);
        }
        s.push('\n');
    }
    s
}

fn pulse_json(p: Option<Pulse>) -> serde_json::Value {
    serde_json::json!({
        "peak": p.map(|p| p.peak),
        "peak_time_s": p.map(|p| p.peak_time),
        "arrival_time_s": p.map(|p| p.arrival_time),
    })
}

/// `summary.json`'s `acquisition`: the chain, the time zero, and per sensor the leading pulse
/// of the raw and of the acquired trace (times from the same zero).
pub fn acquisition_json(a: &AcquiredRun) -> serde_json::Value {
    let sensors: Vec<serde_json::Value> = a
        .acquired
        .traces
        .iter()
        .zip(&a.raw.traces)
        .map(|(acq, raw)| {
            serde_json::json!({
                "name": acq.0,
                "raw": pulse_json(raw.3),
                "acquired": pulse_json(acq.3),
            })
        })
        .collect();
    serde_json::json!({
        "chain": a.chain.describe(),
        "chain_short": a.chain.short(),
        "sample_rate_hz": a.chain.sample_rate_hz,
        "lowpass": a.chain.lowpass,
        "time_zero": a.zero.describe(),
        "time_zero_s": a.acquired.zero_s,
        "quantity": a.quantity.name(),
        "unit": a.quantity.unit(),
        "file": "sensors_acquired.csv",
        "pulse_rule": format!(
            "raw and acquired alike: the box rule against {} x the trace's largest |y| (analysis::compare; the leading pulse of `compare`), times from the time zero",
            crate::analysis::compare::FLOOR_FRACTION
        ),
        "warnings": a.warnings,
        "sensors": sensors,
    })
}

/// Writes `sensors_acquired.csv` and (with `figures`) `figures/acquired_*`; returns the
/// summary's `acquisition` block.
pub fn write_acquired(
    r: &CrystalRun,
    c: &AcquisitionChoice,
    dir: &OutDir,
    figures: bool,
) -> AppResult<serde_json::Value> {
    let a = acquire_run(r, c)?;
    for w in &a.warnings {
        eprintln!("warning: {}: {w}", r.scene.name);
    }
    dir.write("sensors_acquired.csv", acquired_csv(&a).as_bytes())?;
    if figures {
        overlay_figures(
            &a.raw,
            std::slice::from_ref(&a.acquired),
            a.quantity,
            (&a.chain, &a.zero),
            "acquired_",
            dir,
        )?;
    }
    Ok(acquisition_json(&a))
}
