//! The dissipation study's outputs: `dissipation.json` and its figures (peaks and arrival delays
//! along X1/X2/X3 against the elastic crystal per restitution, the chain's leading-pulse
//! amplitude against distance).
use crate::analysis::dissipation::{ChainDecay, Compared, DampedSystem};
use crate::model::error::{AppError, AppResult};
use crate::report::figures::{log_if_decades, pair_title};
use crate::report::output::OutDir;
use crate::run::crystal::CrystalRun;
use dem_viz::{Axes, Series};

/// The study's records as JSON.
pub fn dissipation_json(
    systems: &[DampedSystem],
    chains: &[ChainDecay],
    damping: &str,
) -> serde_json::Value {
    let line = |v: &[Compared]| serde_json::to_value(v).expect("serialisable");
    let mut json = serde_json::json!({
        "damping": damping,
        "systems": systems.iter().map(|s| serde_json::json!({
            "system": s.system,
            "restitution": s.restitution,
            "dissipated_fraction_of_striker_energy": s.dissipated_fraction,
            "energy_error": s.energy_error,
            "x1_column": line(&s.lines[0]),
            "x2_row": line(&s.lines[1]),
            "x3_diagonal": line(&s.lines[2]),
            "sensors": s.sensors.iter().map(|(n, c)| serde_json::json!({"name": n, "compared": c})).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "chain": chains.iter().map(|c| serde_json::json!({
            "restitution": c.restitution,
            "peak_force_n_per_contact": c.peaks,
            "decay_per_contact_middle_third": c.decay_per_contact,
        })).collect::<Vec<_>>(),
        "definitions": {
            "peak_ratio": "leading-pulse peak |a| of the damped crystal over the elastic crystal's at the same position",
            "arrival_delay_s": "arrival time (0.1 x peak crossing) of the damped crystal minus the elastic crystal's",
            "peak_time_delay_s": "peak time of the damped crystal minus the elastic crystal's (under damping the 0.1 x peak crossing moves earlier while the peak arrives later)",
            "matching": crate::analysis::pulse::MATCH_RULE,
            "matched": "one: paired; none: no damped pulse in the window; ambiguous: several (not compared); no reference: no elastic pulse",
            "own_rule_differs": "the paired pulse is not the one the damped run's own leading-pulse rule took (re-running the rule per record would compare different pulses)",
            "chain_peak": "leading-pulse peak of k d^1.5 (the elastic part of the contact force) at each contact of a 60-sphere steel chain struck at 0.73 m/s",
            "decay_per_contact": "least-squares slope of -ln(peak) against the contact index over the middle third",
        },
    });
    // A damping time only where there is one, so that a Tsuji study's file stays as it was.
    let times = systems.iter().map(|s| s.damping_time_s);
    let chain_times = chains.iter().map(|c| c.damping_time_s);
    for (key, ts) in [
        ("systems", times.collect::<Vec<_>>()),
        ("chain", chain_times.collect()),
    ] {
        if let Some(list) = json[key].as_array_mut() {
            for (entry, t) in list.iter_mut().zip(ts) {
                if let (Some(t), Some(map)) = (t, entry.as_object_mut()) {
                    map.insert("damping_time_s".into(), t.into());
                }
            }
        }
    }
    json
}

/// A curve's label: `e = …`, and the damping time where there is one.
fn level_label(e: f64, damping_time_s: Option<f64>) -> String {
    match damping_time_s {
        Some(a) => format!("e = {e:.3} (A = {a:.2e} s)"),
        None => format!("e = {e}"),
    }
}

fn viz(e: dem_viz::VizError) -> AppError {
    AppError::Write(e.to_string())
}

/// `(x, y)` of the positions of a line with a value.
fn series(
    label: String,
    pts: &[Compared],
    x: impl Fn(&Compared) -> f64,
    y: impl Fn(&Compared) -> Option<f64>,
) -> Series {
    let (xs, ys): (Vec<f64>, Vec<f64>) = pts.iter().filter_map(|c| y(c).map(|v| (x(c), v))).unzip();
    Series::new(label, xs, ys)
}

/// `v` to three significant digits (`0.0125`, `0.0346`; `0` as `0`; below 10⁻³, as the elastic
/// chain's round-off decay, in powers of ten: `2.88e-8`).
fn three_digits(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    if v.abs() < 1e-3 {
        return format!("{v:.2e}");
    }
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$}")
}

/// Per system: X2 peak ratio and arrival delay against X, X1 peaks against Y (all
/// restitutions); the chain's peak force against the contact index.
pub fn dissipation_figures(
    systems: &[DampedSystem],
    _runs: &[Vec<CrystalRun>],
    chains: &[ChainDecay],
    out: &OutDir,
) -> AppResult<()> {
    let mut names: Vec<&str> = systems.iter().map(|s| s.system.as_str()).collect();
    names.dedup();
    for name in names {
        let of: Vec<&DampedSystem> = systems.iter().filter(|s| s.system == name).collect();
        let label = |s: &DampedSystem| level_label(s.restitution, s.damping_time_s);
        let title = pair_title(name);
        let ratio: Vec<Series> = of
            .iter()
            .map(|s| series(label(s), &s.lines[1], |c| c.x as f64, |c| c.peak_ratio))
            .collect();
        let axes = Axes::new(
            format!("{title}: leading-pulse peak along X2 (mid row), damped / elastic"),
            "column X along X2",
            "peak |a| / elastic peak",
        );
        dem_viz::profile_plot(
            &out.staged(&format!("figures/{name}_x2_peak_ratio"))?,
            &axes,
            &ratio,
            true,
        )
        .map_err(viz)?;
        let delay: Vec<Series> = of
            .iter()
            .map(|s| {
                series(
                    label(s),
                    &s.lines[1],
                    |c| c.x as f64,
                    |c| c.arrival_delay_s.map(|d| d * 1e6),
                )
            })
            .collect();
        let axes = Axes::new(
            format!("{title}: arrival delay along X2 against the elastic crystal"),
            "column X along X2",
            "arrival delay (µs)",
        );
        dem_viz::profile_plot(
            &out.staged(&format!("figures/{name}_x2_delay"))?,
            &axes,
            &delay,
            true,
        )
        .map_err(viz)?;
        let x1: Vec<Series> = of
            .iter()
            .map(|s| series(label(s), &s.lines[0], |c| c.y as f64, |c| c.peak_m_s2))
            .collect();
        let axes = Axes::new(
            format!("{title}: leading-pulse peak on the X1 line (column X8)"),
            "row Y on the X1 line (column X8)",
            "peak |a| (m/s²)",
        );
        // Log only over a decade: the damped profiles stay within a few times each other.
        let ys = x1.iter().flat_map(|s| s.y.iter().copied());
        let axes = log_if_decades(axes, ys);
        dem_viz::profile_plot(
            &out.staged(&format!("figures/{name}_x1_peaks"))?,
            &axes,
            &x1,
            true,
        )
        .map_err(viz)?;
    }
    let chain: Vec<Series> = chains
        .iter()
        .map(|c| {
            let (x, y): (Vec<f64>, Vec<f64>) = c
                .peaks
                .iter()
                .enumerate()
                .filter(|(_, p)| **p > 0.0)
                .map(|(k, p)| (k as f64, *p))
                .unzip();
            Series::new(
                format!(
                    "{} (decay λ = {} per contact)",
                    level_label(c.restitution, c.damping_time_s),
                    three_digits(c.decay_per_contact)
                ),
                x,
                y,
            )
        })
        .collect();
    let axes = Axes::new(
        "Steel chain (60 spheres, 0.73 m/s): leading-pulse peak force against distance",
        "contact index (0: striker)",
        "peak contact force (N)",
    )
    .log_y();
    dem_viz::profile_plot(
        &out.staged("figures/chain_peak_decay")?,
        &axes,
        &chain,
        false,
    )
    .map_err(viz)?;
    Ok(())
}
