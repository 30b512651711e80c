//! The files of `compare`: `compare.csv` (one row per compared pair of sets and sensor),
//! `compare.json` (the chain, the time zero, the definitions, the rows, the interval checks) and
//! `figures/overlay_<config>_<quantity>` (Fig. 7 style: A's traces solid, B's light, offset per
//! sensor, one figure per sensor configuration of Fig. 1).
use crate::analysis::compare::{
    Acquired, FLOOR_FRACTION, GRID, IntervalCheck, Quantity, SensorComparison, TimeZero,
    WINDOW_AFTER, WINDOW_BEFORE,
};
use crate::analysis::signal::Acquisition;
use crate::model::error::{AppError, AppResult};
use crate::report::figures::CONFIGS;
use crate::report::output::OutDir;
use dem_viz::{Axes, Series};
use serde_json::{Value, json};
use std::fmt::Write;
use std::path::PathBuf;

/// One compared row: A's label, B's label, the sensor's comparison.
pub type Row = (String, String, SensorComparison);

fn cell(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x:e}"))
}

/// `compare.csv`.
pub fn compare_csv(rows: &[Row], q: Quantity) -> String {
    let u = q.unit();
    let mut s = format!(
        "a,b,sensor,quantity,peak_a_{u},peak_b_{u},peak_ratio,arrival_a_s,arrival_b_s,d_arrival_s,\
         peak_time_a_s,peak_time_b_s,d_peak_time_s,xcorr,xcorr_lag_s,rms_diff_{u},rms_diff_rel,\
         window_start_s,window_end_s\n"
    )
    .replace("m/s^2", "m_s2");
    for (a, b, c) in rows {
        let _ = writeln!(
            s,
            "{a},{b},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            c.sensor,
            q.name(),
            cell(c.peak_a),
            cell(c.peak_b),
            cell(c.peak_ratio),
            cell(c.arrival_a_s),
            cell(c.arrival_b_s),
            cell(c.d_arrival_s),
            cell(c.peak_time_a_s),
            cell(c.peak_time_b_s),
            cell(c.d_peak_time_s),
            cell(c.xcorr),
            cell(c.xcorr_lag_s),
            cell(c.rms_diff),
            cell(c.rms_diff_rel),
            cell(c.window_s.map(|w| w[0])),
            cell(c.window_s.map(|w| w[1])),
        );
    }
    s
}

/// `compare.json`.
pub fn compare_json(
    rows: &[Row],
    (intervals, arrivals): (&[IntervalCheck], &[IntervalCheck]),
    q: Quantity,
    (chain, zero): (&Acquisition, &TimeZero),
    warnings: &[String],
) -> Value {
    json!({
        "quantity": q.name(),
        "unit": q.unit(),
        "acquisition": {
            "sample_rate_hz": chain.sample_rate_hz,
            "lowpass": chain.lowpass,
            "description": chain.describe(),
        },
        "time_zero": zero.describe(),
        "rows": rows.iter().map(|(a, b, c)| json!({"a": a, "b": b, "comparison": c})).collect::<Vec<_>>(),
        "intervals": intervals.iter().map(|i| json!({
            "sensor": i.sensor, "n": i.n, "measured_peak_mean": i.mean, "measured_peak_std": i.std,
            "against": i.against.iter().map(|(r, inside, overlap)| json!({
                "ensemble": r.label, "mean": r.mean, "std": r.std, "min": r.min, "max": r.max,
                "mean_inside_range": inside, "mean_pm_std_overlaps_range": overlap,
            })).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "arrival_intervals": arrivals.iter().map(|i| json!({
            "sensor": i.sensor, "n": i.n, "measured_arrival_rel_mean_s": i.mean, "measured_arrival_rel_std_s": i.std,
            "against": i.against.iter().map(|(r, inside, overlap)| json!({
                "ensemble": r.label, "mean_s": r.mean, "std_s": r.std, "min_s": r.min, "max_s": r.max,
                "mean_inside_range": inside, "mean_pm_std_overlaps_range": overlap,
            })).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "warnings": warnings,
        "definitions": {
            "leading_pulse": format!("dem_core::pulse::leading_pulse_in_box of |y| after the acquisition chain, floor {FLOOR_FRACTION} x the record's largest |y|: the first local maximum above the floor reaching half of every sample up to 1.25 x its time from the record's start and falling to half before anything exceeds it; arrival where the rising edge crosses 10 % of the peak"),
            "peak_ratio": "peak_b / peak_a",
            "d_arrival_s": "arrival_b - arrival_a, each from its own set's time zero",
            "d_peak_time_s": "peak_time_b - peak_time_a",
            "window": format!("A's leading pulse: [arrival - {WINDOW_BEFORE} r, peak_time + {WINDOW_AFTER} r], r = peak_time - arrival (unless --window)"),
            "xcorr": format!("largest over lags up to half the window of sum a(t) b(t+lag) / sqrt(sum a^2 sum b(t+lag)^2), signed traces on {GRID} + 1 points of the window; xcorr_lag_s > 0: B later"),
            "rms_diff": "sqrt(mean (b - a)^2) over the window at zero lag; rms_diff_rel = rms_diff / peak_a",
            "intervals": "the measured impacts' mean peak (and sample std) per sensor against each simulated ensemble's [min, max] of member peaks (ensemble.json, unfiltered |a|)",
            "arrival_intervals": "per sensor, the measured impacts' arrival minus the same impact's arrival at X8Y10 (location 1A; after the chain, whatever the time zero), mean and sample std, against each simulated ensemble's [min, max] of member arrivals relative to X8Y10 (ensemble.json arrival_rel, unfiltered |a|)",
        },
    })
}

fn nice(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(x.log10().floor());
    let m = x / p;
    let f = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .find(|f| m <= *f * 1.5)
        .unwrap_or(10.0);
    f * p
}

/// The overlay figures of A against the sets `bs` (one figure per sensor configuration with at
/// least two sensors in both, else one of every common sensor).
pub fn overlay_figures(
    a: &Acquired,
    bs: &[Acquired],
    q: Quantity,
    (chain, zero): (&Acquisition, &TimeZero),
    stem_prefix: &str,
    out: &OutDir,
) -> AppResult<Vec<PathBuf>> {
    let common: Vec<&str> = a
        .traces
        .iter()
        .map(|t| t.0.as_str())
        .filter(|s| bs.iter().all(|b| b.traces.iter().any(|t| t.0 == *s)))
        .collect();
    let mut groups: Vec<(String, Vec<&str>)> = CONFIGS
        .iter()
        .map(|(cfg, names)| {
            (
                cfg.to_string(),
                names
                    .iter()
                    .copied()
                    .filter(|n| common.contains(n))
                    .collect::<Vec<_>>(),
            )
        })
        .filter(|(_, v)| v.len() >= 2)
        .collect();
    if groups.is_empty() && !common.is_empty() {
        groups.push(("sensors".into(), common.iter().take(8).copied().collect()));
    }
    // Configuration 2 as the paper gives it for delrin–steel only where configuration 2 itself
    // cannot be drawn.
    if groups.iter().any(|g| g.0 == "config2") {
        groups.retain(|g| g.0 != "config2_delrin_steel");
    }
    let files_of: Vec<&str> = bs
        .iter()
        .map(|b| b.label.split('#').next().unwrap_or(&b.label))
        .collect();
    let b_name = match bs.len() {
        1 => bs[0].label.clone(),
        n if files_of.iter().all(|f| *f == files_of[0]) => format!("{} ({n} impacts)", files_of[0]),
        n => format!("{n} sets"),
    };
    let mut files = Vec::new();
    for (cfg, names) in groups {
        let series = |acq: &Acquired, n: &str, label: &str| -> Series {
            let t = acq.traces.iter().find(|t| t.0 == n).expect("common sensor");
            Series::new(label, t.1.iter().map(|s| s * 1e6).collect(), t.2.clone())
        };
        let means: Vec<Series> = names.iter().map(|n| series(a, n, n)).collect();
        let members: Vec<Vec<Series>> = names
            .iter()
            .map(|n| bs.iter().map(|b| series(b, n, &b.label)).collect())
            .collect();
        let amp = means
            .iter()
            .chain(members.iter().flatten())
            .flat_map(|s| s.y.iter())
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let offset = nice(0.8 * amp);
        let unit = if q == Quantity::Force { "N" } else { "m/s²" };
        let axes = Axes::new(
            format!(
                "{}: solid {}, light {}, offset {offset} {unit}",
                q.label(),
                a.label,
                b_name
            ),
            format!("time from {}, {} (µs)", zero.short(), chain.short()),
            format!("{} + offset ({unit})", q.label()),
        );
        let stem = out.staged(&format!("figures/{stem_prefix}{cfg}_{}", q.name()))?;
        files.extend(
            dem_viz::offset_ensemble_traces(&stem, &axes, &means, &members, offset)
                .map_err(|e| AppError::Write(e.to_string()))?,
        );
    }
    Ok(files)
}

/// The paper's Figs. 4, 6, 8, 9 for a measured ensemble: per sensor (numbered in the order of
/// `compare.json`'s `intervals`), each simulated ensemble's `[min, max]` as a bar about its mean
/// and the measured mean ± sample std as points; one figure of peaks, one of arrivals relative
/// to X8Y10.
pub fn interval_figures(
    peaks: &[IntervalCheck],
    arrivals: &[IntervalCheck],
    chain: &Acquisition,
    out: &OutDir,
) -> AppResult<Vec<PathBuf>> {
    let mut files = Vec::new();
    let measured = if chain.is_identity() {
        "measured".to_string()
    } else {
        format!("measured ({})", chain.short())
    };
    for (checks, stem, what, unit, scale) in [
        (
            peaks,
            "figures/intervals_peak",
            "leading peak |a|",
            "m/s²",
            1.0,
        ),
        (
            arrivals,
            "figures/intervals_arrival",
            "arrival − arrival at X8Y10",
            "µs",
            1e6,
        ),
    ] {
        if checks.is_empty() {
            continue;
        }
        let order: Vec<&str> = peaks.iter().map(|c| c.sensor.as_str()).collect();
        let k_of = |s: &str| order.iter().position(|n| *n == s).unwrap_or(order.len()) as f64 + 1.0;
        let mut labels: Vec<String> = Vec::new();
        for c in checks {
            for (r, _, _) in &c.against {
                if !labels.contains(&r.label) {
                    labels.push(r.label.clone());
                }
            }
        }
        let mut series = Vec::new();
        let mut errors = Vec::new();
        let n = labels.len() as f64;
        for (j, l) in labels.iter().enumerate() {
            // Side by side about the sensor's number, the measured points at its centre.
            let dx = 0.12 * (j as f64 + 1.0 - (n + 1.0) / 2.0) - 0.1;
            let mut s = Series::points(format!("{l}: mean, [min, max]"), vec![], vec![]);
            let mut b = dem_viz::ErrorBand::default();
            for c in checks {
                if let Some((r, _, _)) = c.against.iter().find(|(r, _, _)| &r.label == l) {
                    s.x.push(k_of(&c.sensor) + dx);
                    s.y.push(r.mean * scale);
                    b.lower.push(r.min * scale);
                    b.upper.push(r.max * scale);
                }
            }
            series.push(s);
            errors.push(Some(b));
        }
        let mut s = Series::points(format!("{measured}: mean ± std"), vec![], vec![]);
        let mut b = dem_viz::ErrorBand::default();
        for c in checks {
            let sd = c.std.unwrap_or(0.0);
            s.x.push(k_of(&c.sensor) + 0.15);
            s.y.push(c.mean * scale);
            b.lower.push((c.mean - sd) * scale);
            b.upper.push((c.mean + sd) * scale);
        }
        series.push(s);
        errors.push(Some(b));
        let axes = Axes::new(
            format!("{what}: measured impacts against the simulated ensembles' ranges"),
            format!("sensor k ({})", sensor_key(&order)),
            format!("{what} ({unit})"),
        );
        let p = out.staged(stem)?;
        files.extend(
            dem_viz::profile_plot_with_errors(
                &p,
                &axes,
                &series,
                &errors,
                dem_viz::ErrorStyle::Bars,
                true,
            )
            .map_err(|e| AppError::Write(e.to_string()))?,
        );
    }
    Ok(files)
}

/// `1 = X8Y10, 2 = X8Y7, …` for an axis label (the first six, then where the rest are listed).
fn sensor_key(order: &[&str]) -> String {
    let mut key: Vec<String> = order
        .iter()
        .take(6)
        .enumerate()
        .map(|(k, n)| format!("{} = {n}", k + 1))
        .collect();
    if order.len() > 6 {
        key.push("… as in compare.json's intervals".into());
    }
    key.join(", ")
}
