//! The tolerance sweep's reading: for each tolerance scale, the paper's six findings on weak
//! disorder checked against the ensembles' X1 figures and their 95 % bootstrap intervals.
//!
//! The findings (Leonard et al. 2012, sec. III.B), as tested here:
//! 1. `mr_slightly_below_ideal`: the MR-SI mean along X1 is *slightly* below the ideal: the X1
//!    mean / ideal in [0.8, 1) (0.8: "slightly" read as at most 20 % below).
//! 2. `mr_spread_exceeds_sr`: MR-SI's spread (line average of std / mean) exceeds SR-MI's.
//! 3. `sr_deviates_more_than_mr`: a single realization deviates more from the ideal than the MR
//!    mean does (RMS deviation from the box ideal, SR-MI above MR-SI).
//! 4. `steel_steel_more_uniform`: steel–steel's MR-SI mean profile is more uniform than the ideal
//!    (its CV below the ideal's); only for steel–steel.
//! 5. `delrin_steel_more_squared`: delrin–steel's MR-SI front is more squared than the ideal
//!    (p(Y4)/p(Y10) above the ideal's); only for delrin–steel.
//! 6. `scatter_larger_at_sides`: the MR-SI scatter (std / mean) is larger at the sides of the
//!    front (rows 1–5 and 16–20 of X1) than in the middle (rows 8–13); point estimates only.
//!
//! Each is `holds`, `fails`, `undecided` (the interval straddles the threshold, or two intervals
//! overlap: more members would decide it) or `n/a` (the mode or system it needs is not in the
//! sweep).
use crate::analysis::bootstrap::Interval;
use crate::analysis::ensemble::EnsembleStats;
use serde::Serialize;

/// One row of a sweep: a tolerance scale and one mode's ensemble there.
#[derive(Debug)]
pub struct SweepRow {
    /// Tolerance scale.
    pub scale: f64,
    /// The ensemble.
    pub stats: EnsembleStats,
}

/// The findings' names, in order.
pub const FINDINGS: [&str; 6] = [
    "mr_slightly_below_ideal",
    "mr_spread_exceeds_sr",
    "sr_deviates_more_than_mr",
    "steel_steel_more_uniform",
    "delrin_steel_more_squared",
    "scatter_larger_at_sides",
];

/// A finding's verdict at one scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// Holds, beyond the intervals.
    Holds,
    /// Fails, beyond the intervals.
    Fails,
    /// The intervals do not decide it.
    Undecided,
    /// Not applicable (mode or system missing).
    #[serde(rename = "n/a")]
    NotApplicable,
}

impl Verdict {
    /// The verdict's word.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::Fails => "fails",
            Verdict::Undecided => "undecided",
            Verdict::NotApplicable => "n/a",
        }
    }
}

/// `value > threshold` judged on the interval: above entirely, below entirely, or straddling.
fn above(ci: Option<Interval>, threshold: Option<f64>) -> Verdict {
    match (ci, threshold) {
        (Some([lo, _]), Some(t)) if lo > t => Verdict::Holds,
        (Some([_, hi]), Some(t)) if hi <= t => Verdict::Fails,
        (Some(_), Some(_)) => Verdict::Undecided,
        _ => Verdict::NotApplicable,
    }
}

/// `a > b` judged on two intervals.
fn exceeds(a: Option<Interval>, b: Option<Interval>) -> Verdict {
    match (a, b) {
        (Some(a), Some(b)) if a[0] > b[1] => Verdict::Holds,
        (Some(a), Some(b)) if a[1] < b[0] => Verdict::Fails,
        (Some(_), Some(_)) => Verdict::Undecided,
        _ => Verdict::NotApplicable,
    }
}

fn not(v: Verdict) -> Verdict {
    match v {
        Verdict::Holds => Verdict::Fails,
        Verdict::Fails => Verdict::Holds,
        v => v,
    }
}

fn and(a: Verdict, b: Verdict) -> Verdict {
    use Verdict::*;
    match (a, b) {
        (NotApplicable, _) | (_, NotApplicable) => NotApplicable,
        (Fails, _) | (_, Fails) => Fails,
        (Holds, Holds) => Holds,
        _ => Undecided,
    }
}

/// Line average of std / mean over the X1 rows in `rows` (1-based, inclusive).
fn scatter(e: &EnsembleStats, rows: &[std::ops::RangeInclusive<usize>]) -> Option<f64> {
    let v: Vec<f64> = e.lines[0]
        .iter()
        .filter(|p| rows.iter().any(|r| r.contains(&p.y)))
        .filter_map(|p| p.peak.and_then(|s| Some(s.std? / s.mean)))
        .collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// The six findings at one scale of system `system`, from its MR-SI and SR-MI ensembles.
pub fn findings(
    system: &str,
    mr: Option<&EnsembleStats>,
    sr: Option<&EnsembleStats>,
) -> Vec<(&'static str, Verdict)> {
    let na = Verdict::NotApplicable;
    let ci = |e: Option<&EnsembleStats>, f: &str| e.and_then(|e| e.x1_ci(f));
    let mx = mr.map(EnsembleStats::x1_summary);
    let f1 = and(
        above(ci(mr, "mean_over_ideal"), mr.map(|_| 0.8)),
        not(above(ci(mr, "mean_over_ideal"), mr.map(|_| 1.0))),
    );
    let f2 = exceeds(ci(mr, "mean_relative_std"), ci(sr, "mean_relative_std"));
    let f3 = exceeds(
        ci(sr, "rms_deviation_from_ideal_box"),
        ci(mr, "rms_deviation_from_ideal_box"),
    );
    let f4 = if system == "steel-steel" {
        not(above(
            ci(mr, "uniformity_cv"),
            mx.and_then(|x| x.ideal_uniformity_cv),
        ))
    } else {
        na
    };
    let f5 = if system == "delrin-steel" {
        above(ci(mr, "r_edge"), mx.and_then(|x| x.ideal_r_edge))
    } else {
        na
    };
    let f6 = match mr.map(|e| (scatter(e, &[1..=5, 16..=20]), scatter(e, &[8..=13]))) {
        Some((Some(side), Some(mid))) if side > mid => Verdict::Holds,
        Some((Some(_), Some(_))) => Verdict::Fails,
        _ => na,
    };
    FINDINGS.into_iter().zip([f1, f2, f3, f4, f5, f6]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The interval judgements by hand: beyond, within and straddling thresholds and intervals.
    #[test]
    fn verdicts_by_hand() {
        assert_eq!(above(Some([0.9, 0.95]), Some(0.8)), Verdict::Holds);
        assert_eq!(above(Some([0.7, 0.75]), Some(0.8)), Verdict::Fails);
        assert_eq!(above(Some([0.7, 0.85]), Some(0.8)), Verdict::Undecided);
        assert_eq!(above(None, Some(0.8)), Verdict::NotApplicable);
        assert_eq!(exceeds(Some([2.0, 3.0]), Some([0.0, 1.0])), Verdict::Holds);
        assert_eq!(exceeds(Some([0.0, 1.0]), Some([2.0, 3.0])), Verdict::Fails);
        assert_eq!(
            exceeds(Some([0.0, 2.5]), Some([2.0, 3.0])),
            Verdict::Undecided
        );
        // [0.8, 1): below 1 entirely and above 0.8 entirely.
        let f1 = |ci| and(above(Some(ci), Some(0.8)), not(above(Some(ci), Some(1.0))));
        assert_eq!(f1([0.85, 0.95]), Verdict::Holds);
        assert_eq!(f1([0.5, 0.6]), Verdict::Fails);
        assert_eq!(f1([0.95, 1.05]), Verdict::Undecided);
        assert_eq!(f1([1.01, 1.05]), Verdict::Fails);
    }
}
