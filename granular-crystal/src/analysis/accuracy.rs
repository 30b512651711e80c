//! The records of the accuracy study and what is derived from them: one run's observation at the
//! sensors, its errors against a reference, the work–precision, stability and precision rows, the
//! convergence orders, and the dt-halving check's changes.

use crate::model::scene::IntegratorKind;
use serde::Serialize;

/// The accuracy target: relative error of peaks and arrival times.
pub const TARGET: f64 = 1e-3;

/// What one run gave.
#[derive(Debug, Clone)]
pub struct Observed {
    /// Step, s.
    pub dt: f64,
    /// End time, s.
    pub t_end: f64,
    /// Steps × evaluations per step.
    pub force_evals: u64,
    /// Wall time of the time loop, s.
    pub wall_time_s: f64,
    /// Largest relative energy error.
    pub energy_error: f64,
    /// Per measured point: the leading-pulse peak (m/s² or N).
    pub peaks: Vec<Option<f64>>,
    /// Per measured point: the arrival time, s.
    pub arrivals: Vec<Option<f64>>,
    /// The watched trace, one sample per step.
    pub trace: Vec<f64>,
    /// The automatic step of the scene, s.
    pub auto_dt: f64,
    /// Shortest binary contact time, s.
    pub t_contact_min: f64,
    /// Largest contact frequency at the striker speed, rad/s.
    pub omega_max: f64,
    /// Per measured point: its name (a sensor, or `contact c` of the chain).
    pub names: Vec<String>,
    /// Per measured point: the pulse record (taken pulse and distinct pulses), for pairing the
    /// same physical pulse of two runs by time ([`halving_change`]).
    pub records: Vec<crate::analysis::pulse::PulseRecord>,
}

/// Errors of one run against the reference.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Errors {
    /// Largest relative peak error.
    pub peak_error: f64,
    /// Largest absolute arrival-time error, s.
    pub arrival_error_s: f64,
    /// Largest arrival-time error relative to the reference arrival time.
    pub arrival_error_rel: f64,
    /// Relative L2 error of the watched trace on the coarse samples (NaN-free: 0 when not comparable).
    pub trace_l2_rel: f64,
}

/// Compares `run` with `reference`. A point with a pulse in one run and none in the other counts
/// as a relative error of 1 (the pulse was lost).
pub fn compare(run: &Observed, reference: &Observed) -> Errors {
    let mut e = Errors {
        peak_error: 0.0,
        arrival_error_s: 0.0,
        arrival_error_rel: 0.0,
        trace_l2_rel: 0.0,
    };
    for k in 0..reference.peaks.len() {
        match (run.peaks[k], reference.peaks[k]) {
            (Some(a), Some(b)) => e.peak_error = e.peak_error.max(((a - b) / b).abs()),
            (None, None) => {}
            _ => e.peak_error = e.peak_error.max(1.0),
        }
        match (run.arrivals[k], reference.arrivals[k]) {
            (Some(a), Some(b)) => {
                e.arrival_error_s = e.arrival_error_s.max((a - b).abs());
                e.arrival_error_rel = e.arrival_error_rel.max(((a - b) / b).abs());
            }
            (None, None) => {}
            _ => e.arrival_error_rel = e.arrival_error_rel.max(1.0),
        }
    }
    let ratio = run.dt / reference.dt;
    let stride = ratio.round() as usize;
    if stride >= 1 && (ratio - stride as f64).abs() < 1e-9 * ratio {
        let (mut num, mut den) = (0.0, 0.0);
        for (j, a) in run.trace.iter().enumerate() {
            if let Some(b) = reference.trace.get(j * stride) {
                num += (a - b) * (a - b);
                den += b * b;
            }
        }
        if den > 0.0 {
            e.trace_l2_rel = (num / den).sqrt();
        }
    }
    e
}

/// One row of `accuracy.csv`.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Scene.
    pub system: String,
    /// Integrator name.
    pub integrator: &'static str,
    /// Step, s.
    pub dt_s: f64,
    /// Step over the automatic step.
    pub dt_over_auto: f64,
    /// Force evaluations.
    pub force_evals: u64,
    /// Wall time, s.
    pub wall_time_s: f64,
    /// Errors against the reference.
    pub errors: Errors,
    /// Largest relative energy error.
    pub energy_error: f64,
}

/// One run of the stability scan.
#[derive(Debug, Clone, Serialize)]
pub struct StabilityRow {
    /// Scene.
    pub system: String,
    /// Integrator.
    pub integrator: &'static str,
    /// Step over the automatic step.
    pub dt_over_auto: f64,
    /// Step, s.
    pub dt_s: f64,
    /// Energy error of a completed run, or the size of the change at which an unstable run was stopped
    /// (`None` when it was not finite).
    pub energy_error: Option<f64>,
    /// `"ok"`, `"unstable"`, `"non-finite"`, `"energy"` (completed above [`STABILITY_ENERGY`]) or
    /// `"failed"` (another error, e.g. no pulse found).
    pub status: &'static str,
}

/// The critical step of one integrator on one scene.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Critical {
    /// Integrator.
    pub integrator: &'static str,
    /// Largest step that passed, over the automatic step.
    pub over_auto: f64,
    /// The same over the shortest binary contact time.
    pub over_contact_time: f64,
    /// The critical step, s.
    pub dt_s: f64,
}

/// The whole study of one scene.
#[derive(Debug, Clone, Serialize)]
pub struct SystemStudy {
    /// Scene.
    pub system: String,
    /// The automatic step, s.
    pub auto_dt_s: f64,
    /// Shortest binary contact time, s.
    pub t_contact_min_s: f64,
    /// The fixed end time of the crystal runs, s (the chain uses its stopping rule).
    pub t_end_s: f64,
    /// The reference step, s.
    pub reference_dt_s: f64,
    /// Errors of RK4 at twice the reference step, against the reference.
    pub reference_check: Errors,
    /// Work–precision rows.
    pub rows: Vec<Row>,
    /// Stability scan.
    pub stability: Vec<StabilityRow>,
    /// Critical steps.
    pub critical: Vec<Critical>,
    /// Verlet with f32 contact forces against Verlet in f64 at the same steps.
    pub f32_vs_f64: Vec<PrecisionRow>,
    /// The dt-halving check of the automatic step ([`crate::study::dt_check`]), per integrator.
    pub dt_check: Vec<HalvingCheck>,
    /// Runs at the steps `--accuracy` gives ([`crate::model::accuracy_rule`]) for each of
    /// [`RULE_ACCURACIES`], per integrator: the rule's points on the work–precision charts.
    pub rule_points: Vec<RulePoint>,
}

/// The accuracies whose rule steps the study runs and charts.
pub const RULE_ACCURACIES: [f64; 2] = [1e-3, 1e-4];

/// One run at the step the accuracy rule gives.
#[derive(Debug, Clone, Serialize)]
pub struct RulePoint {
    /// The accuracy asked for.
    pub accuracy: f64,
    /// The run (its `dt_over_auto` is the rule's factor).
    pub row: Row,
}

/// The chart label of Verlet with f32 contact forces (displacement form).
pub const VERLET_F32: &str = "verlet-f32";

/// Verlet in f32 against Verlet in f64 at one step: the precision's own effect, separated from
/// the time-stepping error both share.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct PrecisionRow {
    /// Step over the automatic step.
    pub dt_over_auto: f64,
    /// f32 against f64 (both Verlet, same step).
    pub difference: Errors,
    /// Wall time of the f32 run over that of the f64 run (whole time loop, one run each).
    pub wall_time_ratio: f64,
}

/// One point of the order study.
#[derive(Debug, Clone, Serialize)]
pub struct OrderPoint {
    /// `"linear spring"` or `"hertz collision"`.
    pub problem: &'static str,
    /// Integrator.
    pub integrator: &'static str,
    /// Step, s.
    pub dt_s: f64,
    /// Error (see [`crate::study::accuracy::spring_error`], [`crate::study::accuracy::collision_error`]).
    pub error: f64,
    /// `log2(error(2 dt) / error(dt))`, from the second point on.
    pub order: Option<f64>,
}

/// Least-squares slope of `log error` against `log dt` for one problem and integrator.
pub fn fitted_order(points: &[OrderPoint], problem: &str, integrator: &str) -> Option<f64> {
    let (x, y): (Vec<f64>, Vec<f64>) = points
        .iter()
        .filter(|p| p.problem == problem && p.integrator == integrator && p.error > 0.0)
        .map(|p| (p.dt_s.ln(), p.error.ln()))
        .unzip();
    if x.len() < 2 {
        return None;
    }
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    Some(sxy / sxx)
}

/// One scene and integrator: how much halving the automatic step moves the results.
#[derive(Debug, Clone, Serialize)]
pub struct HalvingCheck {
    /// Scene.
    pub system: String,
    /// Integrator.
    pub integrator: &'static str,
    /// The automatic step, s.
    pub dt_s: f64,
    /// `ω_max dt`.
    pub omega_dt: f64,
    /// Largest relative change of a peak.
    pub max_peak_change: f64,
    /// The point where it is.
    pub worst_point: String,
    /// Largest relative change of an arrival time.
    pub max_arrival_change: f64,
    /// Largest relative change of a peak time.
    pub max_peak_time_change: f64,
    /// Points whose coarse pulse could not be paired by time with the finer run's (name and
    /// why: `none` or `ambiguous`); they are left out of the changes.
    pub unpaired: Vec<String>,
}

/// Compares a run at the automatic step with one at half of it.
pub fn halving_change(system: &str, coarse: &Observed, fine: &Observed) -> HalvingCheck {
    let (mut dp, mut da, mut dpt) = (0.0f64, 0.0f64, 0.0f64);
    let mut worst = String::new();
    let mut unpaired = Vec::new();
    for (k, name) in coarse.names.iter().enumerate() {
        // The coarse run's pulse paired by time with the finer run's (the same physical pulse);
        // without records (none kept), the rule's own pulses.
        let (a, b) = match (coarse.records.get(k), fine.records.get(k)) {
            (Some(c), Some(f)) => {
                let paired = crate::analysis::pulse::Paired::of(f.pulse(), c);
                if f.pulse().is_some() && paired.pulse.is_none() {
                    unpaired.push(format!("{name} ({})", paired.matched));
                }
                (paired.pulse, f.pulse())
            }
            _ => {
                let p = |o: &Observed| {
                    o.peaks[k].zip(o.arrivals[k]).map(|(peak, arrival_time)| {
                        crate::analysis::pulse::Pulse {
                            peak,
                            peak_time: f64::NAN,
                            arrival_time,
                        }
                    })
                };
                (p(coarse), p(fine))
            }
        };
        if let Some((a, b)) = a.zip(b) {
            let rel = ((a.peak - b.peak) / b.peak).abs();
            if rel > dp {
                dp = rel;
                worst = name.clone();
            }
            da = da.max(((a.arrival_time - b.arrival_time) / b.arrival_time).abs());
            let t = ((a.peak_time - b.peak_time) / b.peak_time).abs();
            if t.is_finite() {
                dpt = dpt.max(t);
            }
        }
    }
    HalvingCheck {
        system: system.into(),
        integrator: "",
        dt_s: coarse.dt,
        omega_dt: coarse.omega_max * coarse.dt,
        max_peak_change: dp,
        worst_point: worst,
        max_arrival_change: da,
        max_peak_time_change: dpt,
        unpaired,
    }
}

/// The lines of the work–precision charts: each integrator, then Verlet in f32.
pub fn line_names() -> Vec<&'static str> {
    IntegratorKind::ALL
        .iter()
        .map(|k| k.name())
        .chain([VERLET_F32])
        .collect()
}

/// A completed run whose energy error exceeds this counts as failed in the stability scan.
pub const STABILITY_ENERGY: f64 = 1e-2;

#[cfg(test)]
mod halving_tests {
    use super::*;
    use crate::analysis::pulse::{Pulse, PulseRecord, Taken};

    fn observed(dt: f64, pulses: &[Pulse], taken: usize) -> Observed {
        let record = PulseRecord {
            taken: Some(Taken {
                pulse: pulses[taken],
                index: taken,
                distinct: true,
                passed_over: None,
            }),
            distinct: pulses.to_vec(),
        };
        Observed {
            dt,
            t_end: 1.0,
            force_evals: 0,
            wall_time_s: 0.0,
            energy_error: 0.0,
            peaks: vec![Some(pulses[taken].peak)],
            arrivals: vec![Some(pulses[taken].arrival_time)],
            trace: Vec::new(),
            auto_dt: dt,
            t_contact_min: 1.0,
            omega_max: 1.0,
            names: vec!["X16Y10".into()],
            records: vec![record],
        }
    }

    /// The coarse run's pulse paired by time with the finer run's: when the coarse run's own
    /// rule took another pulse, the change is still that of the same pulse; two candidates in
    /// the window leave the point out, named.
    #[test]
    fn halving_compares_the_same_pulse() {
        let p = |peak, t: f64| Pulse {
            peak,
            peak_time: t,
            arrival_time: t - 0.1,
        };
        let fine = observed(0.5, &[p(1.0, 1.0), p(2.0, 2.0)], 1);
        let coarse = observed(1.0, &[p(1.1, 1.0), p(2.002, 2.001)], 0);
        let c = halving_change("s", &coarse, &fine);
        assert!((c.max_peak_change - 1e-3).abs() < 1e-12, "{c:?}");
        assert!((c.max_peak_time_change - 5e-4).abs() < 1e-12, "{c:?}");
        assert!(c.unpaired.is_empty());
        let twin = observed(1.0, &[p(2.1, 1.96), p(2.002, 2.04)], 0);
        let c = halving_change("s", &twin, &fine);
        assert_eq!(c.unpaired, vec!["X16Y10 (ambiguous)".to_string()]);
        assert_eq!(c.max_peak_change, 0.0);
    }
}
