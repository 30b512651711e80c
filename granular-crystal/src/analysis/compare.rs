//! Two sets of sensor traces side by side (a run against a run, or against a measured record):
//! per sensor the peak ratio, the differences of arrival and peak time, the normalised
//! cross-correlation of the leading pulses and the RMS difference over a window; and a measured
//! ensemble's per-sensor mean ± std against a simulated ensemble's range.
//!
//! Definitions (docs/experiments.md states them for users):
//! * Each trace goes through the [`Acquisition`] chain first (the same for both sets), then its
//!   times are shifted to the set's time zero ([`TimeZero`]).
//! * The **leading pulse** of a trace is `dem_core::pulse::leading_pulse_in_box` of its
//!   magnitude `|y|` against a floor of [`FLOOR_FRACTION`] × the record's largest `|y|`: the
//!   first local maximum above the floor that reaches half of everything up to 1.25 × its time
//!   (from the record's first sample) and falls to half before anything exceeds it; arrival at
//!   10 % of the peak on its rising edge. A box's reflections (a lab's crystal is in a frame)
//!   can exceed the leading pulse, so the free-crystal rule (half the record's largest value)
//!   would take a reflection there.
//! * The **window** of a sensor is set by A's leading pulse: with the rise `r = t_peak − t_arr`,
//!   `[t_arr − r, t_peak + 2 r]` ([`WINDOW_BEFORE`], [`WINDOW_AFTER`]), unless given.
//! * **Cross-correlation**: on [`GRID`] + 1 points over the window, `ρ(τ) = Σ a(t) b(t+τ) /
//!   √(Σ a(t)² · Σ b(t+τ)²)` of the signed traces, largest over lags `|τ| ≤` half the window (in
//!   grid steps, lag and value refined by a parabola through the best and its neighbours,
//!   capped at 1); 1 for identical shapes whatever their gains.
//! * **RMS difference**: `√(mean (b − a)²)` over the window on the same grid at zero lag, in the
//!   quantity's unit, and over A's peak.
use crate::analysis::signal::{Acquisition, sample_at, shift_times};
use crate::model::error::{AppError, AppResult};
use dem_core::pulse::{Pulse, leading_pulse_in_box};
use serde::Serialize;

/// The window starts this many rise times before A's arrival.
pub const WINDOW_BEFORE: f64 = 1.0;
/// The window ends this many rise times after A's peak.
pub const WINDOW_AFTER: f64 = 2.0;
/// The floor of the leading-pulse rule, as a fraction of the record's largest `|y|` (a measured
/// record has no striker scale to set it; noise and faint precursors stay below it).
pub const FLOOR_FRACTION: f64 = 0.05;
/// Grid intervals over the window for the correlation and the RMS difference.
pub const GRID: usize = 400;

/// What a trace measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Quantity {
    /// Acceleration along x (the propagation axis), m/s².
    Ax,
    /// Acceleration along y, m/s².
    Ay,
    /// `|a|`, m/s² (the quantity of the run's statistics).
    Abs,
    /// The sensor force, N (see `docs/experiments.md`).
    Force,
}

impl Quantity {
    /// Every quantity, in column order.
    pub const ALL: [Quantity; 4] = [Quantity::Ax, Quantity::Ay, Quantity::Abs, Quantity::Force];
    /// Its name in headers and flags.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Ax => "ax",
            Quantity::Ay => "ay",
            Quantity::Abs => "abs",
            Quantity::Force => "force",
        }
    }
    /// Its SI unit.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Force => "N",
            _ => "m/s^2",
        }
    }
    /// Its label in figures.
    pub fn label(self) -> &'static str {
        match self {
            Quantity::Ax => "a_x",
            Quantity::Ay => "a_y",
            Quantity::Abs => "|a|",
            Quantity::Force => "sensor force",
        }
    }
    /// From its name.
    pub fn parse(s: &str) -> Option<Quantity> {
        Quantity::ALL.into_iter().find(|q| q.name() == s)
    }
}

/// One sensor's trace of one quantity (SI units, times in s).
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Sensor name (`X8Y10`).
    pub sensor: String,
    /// Times, s.
    pub t: Vec<f64>,
    /// Values, in the quantity's SI unit.
    pub y: Vec<f64>,
}

/// The traces of one impact (a run, or one measured impact) for one quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceSet {
    /// Where it came from (a folder, a file, `file#impact`).
    pub label: String,
    /// The quantity.
    pub quantity: Quantity,
    /// Per sensor.
    pub traces: Vec<Trace>,
}

impl TraceSet {
    /// The trace of `sensor`.
    pub fn get(&self, sensor: &str) -> Option<&Trace> {
        self.traces.iter().find(|t| t.sensor == sensor)
    }
}

/// Where `t = 0` is.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TimeZero {
    /// The record's own zero (a run's impact, a scope's trigger).
    Record,
    /// Each set's own arrival at this sensor (Fig. 7: sensor 1A, X8Y10).
    Arrival(String),
}

impl TimeZero {
    /// In a few words, for an axis label.
    pub fn short(&self) -> String {
        match self {
            TimeZero::Record => "each record's t = 0".into(),
            TimeZero::Arrival(s) => format!("{s}'s arrival"),
        }
    }

    /// In words.
    pub fn describe(&self) -> String {
        match self {
            TimeZero::Record => {
                "each record's own t = 0 (a run's impact, a scope's trigger)".into()
            }
            TimeZero::Arrival(s) => {
                format!("each set's own arrival at {s} (its leading pulse, 10 % of the peak)")
            }
        }
    }
}

/// One acquired trace: sensor name, times (s, from the time zero), values, leading pulse of
/// `|y|` (times from the time zero).
pub type AcquiredTrace = (String, Vec<f64>, Vec<f64>, Option<Pulse>);

/// A set after the chain and the time zero: per sensor the acquired trace and its pulse.
#[derive(Debug, Clone)]
pub struct Acquired {
    /// The set's label.
    pub label: String,
    /// Per sensor: name, times (s, from the time zero), values, leading pulse of `|y|`.
    pub traces: Vec<AcquiredTrace>,
    /// The time zero, on the record's clock, s.
    pub zero_s: f64,
}

impl Acquired {
    fn get(&self, s: &str) -> Option<&AcquiredTrace> {
        self.traces.iter().find(|t| t.0 == s)
    }
}

/// The leading pulse of a record `m(t) ≥ 0` by the rule of this module (the box rule against
/// [`FLOOR_FRACTION`] × its largest value).
pub fn leading_of(t: &[f64], m: &[f64]) -> Option<Pulse> {
    let top = m.iter().cloned().fold(0.0, f64::max);
    leading_pulse_in_box(t, m, FLOOR_FRACTION * top)
}

/// Runs the chain over a set and shifts it to its time zero.
pub fn acquire(set: &TraceSet, chain: &Acquisition, zero: &TimeZero) -> AppResult<Acquired> {
    let mut traces = Vec::with_capacity(set.traces.len());
    for tr in &set.traces {
        let (t, y) = chain.apply(&tr.t, &tr.y, &set.label)?;
        let m: Vec<f64> = y.iter().map(|v| v.abs()).collect();
        let p = leading_of(&t, &m);
        traces.push((tr.sensor.clone(), t, y, p));
    }
    let zero_s = match zero {
        TimeZero::Record => 0.0,
        TimeZero::Arrival(s) => {
            let tr = traces.iter().find(|t| &t.0 == s).ok_or_else(|| {
                AppError::invalid(
                    "--time-zero",
                    s,
                    format!("a sensor of {} (it has {})", set.label, names(set)),
                )
            })?;
            tr.3.map(|p| p.arrival_time).ok_or_else(|| {
                AppError::invalid(
                    "--time-zero",
                    s,
                    format!(
                        "a sensor with a pulse in {} (its trace is silent)",
                        set.label
                    ),
                )
            })?
        }
    };
    for tr in &mut traces {
        tr.1 = shift_times(&tr.1, zero_s);
        tr.3 = tr.3.map(|p| Pulse {
            peak: p.peak,
            peak_time: p.peak_time - zero_s,
            arrival_time: p.arrival_time - zero_s,
        });
    }
    Ok(Acquired {
        label: set.label.clone(),
        traces,
        zero_s,
    })
}

fn names(set: &TraceSet) -> String {
    set.traces
        .iter()
        .map(|t| t.sensor.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

/// One sensor compared (B against A); `None` where a pulse is missing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensorComparison {
    /// Sensor name.
    pub sensor: String,
    /// A's leading peak of `|y|`.
    pub peak_a: Option<f64>,
    /// B's.
    pub peak_b: Option<f64>,
    /// `peak_b / peak_a`.
    pub peak_ratio: Option<f64>,
    /// A's arrival from its time zero, s.
    pub arrival_a_s: Option<f64>,
    /// B's.
    pub arrival_b_s: Option<f64>,
    /// `arrival_b − arrival_a`, s.
    pub d_arrival_s: Option<f64>,
    /// A's peak time from its time zero, s.
    pub peak_time_a_s: Option<f64>,
    /// B's.
    pub peak_time_b_s: Option<f64>,
    /// `peak_time_b − peak_time_a`, s.
    pub d_peak_time_s: Option<f64>,
    /// Largest normalised cross-correlation of the leading pulses.
    pub xcorr: Option<f64>,
    /// The lag at which it is reached (B later when > 0), s.
    pub xcorr_lag_s: Option<f64>,
    /// RMS of `b − a` over the window, in the quantity's unit.
    pub rms_diff: Option<f64>,
    /// `rms_diff / peak_a`.
    pub rms_diff_rel: Option<f64>,
    /// The window `[start, end]`, s from the time zero.
    pub window_s: Option<[f64; 2]>,
}

/// Compares B with A sensor by sensor, over A's sensors that B has (in A's order); `window`
/// (s from the time zero) replaces the pulse-based window when given.
pub fn compare_sets(a: &Acquired, b: &Acquired, window: Option<[f64; 2]>) -> Vec<SensorComparison> {
    a.traces
        .iter()
        .filter_map(|ta| b.get(&ta.0).map(|tb| compare_one(ta, tb, window)))
        .collect()
}

type Acq = AcquiredTrace;

fn compare_one(ta: &Acq, tb: &Acq, window: Option<[f64; 2]>) -> SensorComparison {
    let (pa, pb) = (ta.3, tb.3);
    let both = pa.zip(pb);
    let win = window.or_else(|| {
        pa.map(|p| {
            let r = (p.peak_time - p.arrival_time).max(0.0);
            [
                p.arrival_time - WINDOW_BEFORE * r,
                p.peak_time + WINDOW_AFTER * r,
            ]
        })
    });
    let (xc, rms) = match win {
        Some(w) if w[1] > w[0] => (
            xcorr(&ta.1, &ta.2, &tb.1, &tb.2, w),
            Some(rms_diff(&ta.1, &ta.2, &tb.1, &tb.2, w)),
        ),
        _ => (None, None),
    };
    SensorComparison {
        sensor: ta.0.clone(),
        peak_a: pa.map(|p| p.peak),
        peak_b: pb.map(|p| p.peak),
        peak_ratio: both.map(|(a, b)| b.peak / a.peak),
        arrival_a_s: pa.map(|p| p.arrival_time),
        arrival_b_s: pb.map(|p| p.arrival_time),
        d_arrival_s: both.map(|(a, b)| b.arrival_time - a.arrival_time),
        peak_time_a_s: pa.map(|p| p.peak_time),
        peak_time_b_s: pb.map(|p| p.peak_time),
        d_peak_time_s: both.map(|(a, b)| b.peak_time - a.peak_time),
        xcorr: xc.map(|c| c.0),
        xcorr_lag_s: xc.map(|c| c.1),
        rms_diff: rms,
        rms_diff_rel: rms.zip(pa).map(|(r, p)| r / p.peak),
        window_s: win,
    }
}

fn grid(w: [f64; 2], from: isize, to: isize) -> Vec<f64> {
    let h = (w[1] - w[0]) / GRID as f64;
    (from..=to).map(|i| w[0] + i as f64 * h).collect()
}

/// The largest normalised cross-correlation over lags up to half the window, and its lag (s).
fn xcorr(ta: &[f64], a: &[f64], tb: &[f64], b: &[f64], w: [f64; 2]) -> Option<(f64, f64)> {
    let h = (w[1] - w[0]) / GRID as f64;
    let n = GRID as isize;
    let half = n / 2;
    let av = sample_at(ta, a, &grid(w, 0, n));
    // B on the window widened by the largest lag at both ends, once.
    let bv = sample_at(tb, b, &grid(w, -half, n + half));
    let saa: f64 = av.iter().map(|v| v * v).sum();
    if saa <= 0.0 {
        return None;
    }
    let rho = |lag: isize| -> f64 {
        let off = (lag + half) as usize;
        let seg = &bv[off..off + av.len()];
        let sab: f64 = av.iter().zip(seg).map(|(x, y)| x * y).sum();
        let sbb: f64 = seg.iter().map(|y| y * y).sum();
        if sbb > 0.0 {
            sab / (saa * sbb).sqrt()
        } else {
            0.0
        }
    };
    let rs: Vec<f64> = (-half..=half).map(rho).collect();
    let (k, &best) = rs.iter().enumerate().max_by(|x, y| x.1.total_cmp(y.1))?;
    // Parabola through the best lag and its neighbours (not at the ends).
    // and its vertex's value, so a lag between grid points does not read as a poorer match.
    let (frac, top) = if k > 0 && k + 1 < rs.len() {
        let (l, c, r) = (rs[k - 1], rs[k], rs[k + 1]);
        let d = l - 2.0 * c + r;
        if d < 0.0 {
            (0.5 * (l - r) / d, c - (l - r) * (l - r) / (8.0 * d))
        } else {
            (0.0, c)
        }
    } else {
        (0.0, best)
    };
    let lag = (k as f64 - half as f64 + frac) * h;
    Some((top.max(best).min(1.0), lag))
}

fn rms_diff(ta: &[f64], a: &[f64], tb: &[f64], b: &[f64], w: [f64; 2]) -> f64 {
    let g = grid(w, 0, GRID as isize);
    let av = sample_at(ta, a, &g);
    let bv = sample_at(tb, b, &g);
    let s: f64 = av.iter().zip(&bv).map(|(x, y)| (y - x) * (y - x)).sum();
    (s / g.len() as f64).sqrt()
}

/// Mean and sample standard deviation (None for fewer than two values).
pub fn mean_std(v: &[f64]) -> Option<(f64, Option<f64>)> {
    if v.is_empty() {
        return None;
    }
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let s = (v.len() > 1)
        .then(|| (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0)).sqrt());
    Some((m, s))
}

/// A simulated ensemble's range at one sensor (from its `ensemble.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnsembleRange {
    /// The ensemble's label (`mr-si`, `sr-mi-r0`, its folder).
    pub label: String,
    /// Mean peak, m/s².
    pub mean: f64,
    /// Standard deviation of the peak, m/s² (None for one member).
    pub std: Option<f64>,
    /// The members' smallest and largest peak, m/s².
    pub min: f64,
    /// Largest.
    pub max: f64,
}

/// One sensor of a measured ensemble against the simulated ensembles' ranges.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IntervalCheck {
    /// Sensor.
    pub sensor: String,
    /// Measured impacts with a pulse.
    pub n: usize,
    /// Their mean peak.
    pub mean: f64,
    /// Their sample standard deviation (None for one impact).
    pub std: Option<f64>,
    /// Per simulated ensemble: its range and whether the measured mean is inside `[min, max]`,
    /// and whether `mean ± std` overlaps it.
    pub against: Vec<(EnsembleRange, bool, bool)>,
}

/// The measured peaks per sensor (one value per impact with a pulse) against each ensemble's
/// range at that sensor.
pub fn interval_checks(
    measured: &[(String, Vec<f64>)],
    ranges: &[(String, Vec<EnsembleRange>)],
) -> Vec<IntervalCheck> {
    measured
        .iter()
        .filter_map(|(s, peaks)| {
            let (mean, std) = mean_std(peaks)?;
            let spread = std.unwrap_or(0.0);
            let against = ranges
                .iter()
                .filter_map(|(rs, list)| (rs == s).then_some(list))
                .flatten()
                .map(|r| {
                    let inside = mean >= r.min && mean <= r.max;
                    let overlap = mean + spread >= r.min && mean - spread <= r.max;
                    (r.clone(), inside, overlap)
                })
                .collect();
            Some(IntervalCheck {
                sensor: s.clone(),
                n: peaks.len(),
                mean,
                std,
                against,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pulse_set(label: &str, shift: f64, gain: f64) -> TraceSet {
        let t: Vec<f64> = (0..4000).map(|i| i as f64 * 1e-7).collect();
        let traces = [("X8Y10", 50e-6), ("X12Y10", 120e-6)]
            .iter()
            .map(|&(s, c)| Trace {
                sensor: s.into(),
                t: t.clone(),
                y: t.iter()
                    .map(|&x| gain * 1e3 * (-((x - c - shift) / 8e-6).powi(2)).exp())
                    .collect(),
            })
            .collect();
        TraceSet {
            label: label.into(),
            quantity: Quantity::Ax,
            traces,
        }
    }

    #[test]
    fn a_set_against_itself_is_ratio_one_and_no_delay() {
        let a = acquire(
            &pulse_set("a", 0.0, 1.0),
            &Acquisition::default(),
            &TimeZero::Record,
        )
        .unwrap();
        for c in compare_sets(&a, &a, None) {
            assert_eq!(c.peak_ratio, Some(1.0));
            assert_eq!(c.d_arrival_s, Some(0.0));
            assert_eq!(c.d_peak_time_s, Some(0.0));
            assert!((c.xcorr.unwrap() - 1.0).abs() < 1e-12);
            assert!(c.xcorr_lag_s.unwrap().abs() < 1e-12);
            assert_eq!(c.rms_diff, Some(0.0));
        }
    }

    #[test]
    fn a_shift_and_a_gain_are_recovered() {
        let a = acquire(
            &pulse_set("a", 0.0, 1.0),
            &Acquisition::default(),
            &TimeZero::Record,
        )
        .unwrap();
        let b = acquire(
            &pulse_set("b", 3.3e-6, 1.7),
            &Acquisition::default(),
            &TimeZero::Record,
        )
        .unwrap();
        for c in compare_sets(&a, &b, None) {
            assert!((c.peak_ratio.unwrap() - 1.7).abs() < 1e-3, "{c:?}");
            assert!((c.d_arrival_s.unwrap() - 3.3e-6).abs() < 2e-8, "{c:?}");
            assert!((c.d_peak_time_s.unwrap() - 3.3e-6).abs() < 2e-8, "{c:?}");
            assert!((c.xcorr_lag_s.unwrap() - 3.3e-6).abs() < 0.05e-6, "{c:?}");
            assert!(c.xcorr.unwrap() > 0.999, "{c:?}");
        }
        // Aligned at X8Y10's arrival the common shift disappears.
        let z = TimeZero::Arrival("X8Y10".into());
        let a = acquire(&pulse_set("a", 0.0, 1.0), &Acquisition::default(), &z).unwrap();
        let b = acquire(&pulse_set("b", 3.3e-6, 1.7), &Acquisition::default(), &z).unwrap();
        for c in compare_sets(&a, &b, None) {
            assert!(c.d_arrival_s.unwrap().abs() < 2e-8, "{c:?}");
            assert!((c.xcorr.unwrap() - 1.0).abs() < 1e-6, "{c:?}");
        }
    }

    #[test]
    fn a_measured_mean_inside_and_outside_a_range() {
        let r = |lo, hi| EnsembleRange {
            label: "mr-si".into(),
            mean: 0.5 * (lo + hi),
            std: None,
            min: lo,
            max: hi,
        };
        let checks = interval_checks(
            &[
                ("X8Y10".into(), vec![9.0, 11.0]),
                ("X12Y10".into(), vec![30.0, 32.0]),
            ],
            &[
                ("X8Y10".into(), vec![r(8.0, 12.0)]),
                ("X12Y10".into(), vec![r(10.0, 20.0)]),
            ],
        );
        assert_eq!(checks[0].mean, 10.0);
        assert!((checks[0].std.unwrap() - 2f64.sqrt()).abs() < 1e-12);
        assert!(checks[0].against[0].1);
        assert!(!checks[1].against[0].1 && !checks[1].against[0].2);
    }
}
