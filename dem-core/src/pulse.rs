//! Leading-pulse analysis of a sampled, non-negative series `m(t)`: the speed `|v|` of a
//! particle ([`crate::ParticleRecorder::speed_series`]), the magnitude of its acceleration
//! `|a|` ([`crate::AccelerationSensors`], [`magnitude`]), a compressive force
//! ([`crate::ForceModel::compressive_force`]), or anything else that rises from rest as a wave
//! arrives. Nothing here assumes a unit: the peak has the series' unit.
//!
//! Definitions:
//! * **Leading pulse** ([`leading_pulse`]): the first local maximum of `m` (in time) that reaches
//!   at least [`LEAD_FRACTION`] of the largest `m` in the record. Smaller earlier bumps
//!   (precursors, ripples) are passed over; later, larger bumps do not hide an earlier distinct
//!   pulse. For records that may hold reflections larger than the pulse, use
//!   [`leading_pulse_in_box`], which does not depend on the record's length.
//! * **Peak** and **peak time**: that maximum refined by a parabola through the sample and its
//!   two neighbours (removes most of the sampling error of a discrete record).
//! * **Arrival time**: on the leading pulse's rising edge, the last time before the peak at which
//!   `m` crosses [`ARRIVAL_FRACTION`] of the peak, linearly interpolated between samples.
//!
//! These are the definitions (and the same arithmetic, bit for bit) of `granular-crystal`'s
//! `analysis` module, which measured the accelerometer traces of Leonard et al. 2012 with them.
//!
//! ```
//! use dem_core::leading_pulse;
//!
//! // A bump of 0.2 at t = 50, then the pulse, 1.0 at t = 150, sampled once per unit of time.
//! let t: Vec<f64> = (0..300).map(|i| i as f64).collect();
//! let bump = |s: f64, c: f64, a: f64| a * (-((s - c) / 5.0).powi(2)).exp();
//! let m: Vec<f64> = t.iter().map(|&s| bump(s, 50.0, 0.2) + bump(s, 150.0, 1.0)).collect();
//! let p = leading_pulse(&t, &m).expect("a pulse");
//! assert!((p.peak - 1.0).abs() < 1e-3 && (p.peak_time - 150.0).abs() < 1e-6);
//! // 10 % of the peak on the rising edge: exp(-u²) = 0.1 at u = √ln 10.
//! assert!((p.arrival_time - (150.0 - 5.0 * 10f64.ln().sqrt())).abs() < 0.1);
//! ```
use serde::{Deserialize, Serialize};

/// A local maximum must reach this fraction of the record's largest value to count as the
/// leading pulse.
pub const LEAD_FRACTION: f64 = 0.5;
/// The arrival time is where the rising edge crosses this fraction of the leading peak.
pub const ARRIVAL_FRACTION: f64 = 0.1;
/// [`leading_pulse_in_box`] compares a candidate with the record up to `(1 + LOOKAHEAD)` times
/// its own time (from the record's start).
pub const LOOKAHEAD: f64 = 0.25;

/// The leading pulse of one series.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pulse {
    /// Peak value, in the series' unit (m/s for a speed, m/s² for `|a|`, N for a force).
    pub peak: f64,
    /// Time of the peak, s.
    pub peak_time: f64,
    /// Arrival time, s.
    pub arrival_time: f64,
}

/// `√(x² + y²)` of a series given as `x, y` component slices (e.g. `|a|` of an acceleration
/// trace), as long as the shorter one.
pub fn magnitude(x: &[f64], y: &[f64]) -> Vec<f64> {
    x.iter().zip(y).map(|(a, b)| a.hypot(*b)).collect()
}

/// The first local maximum of `m(t)` (sampled at times `t`, uniform spacing; `m ≥ 0`) that reaches
/// [`LEAD_FRACTION`] of the record's largest value, or `None` when the record is silent (all
/// zero or not finite), shorter than three samples, or the pulse has no sample on both sides.
/// Right for records without reflections larger than the pulse; otherwise see
/// [`leading_pulse_in_box`].
pub fn leading_pulse(t: &[f64], m: &[f64]) -> Option<Pulse> {
    let n = m.len().min(t.len());
    if n < 3 {
        return None;
    }
    let global = m[..n].iter().cloned().fold(0.0, f64::max);
    if !(global > 0.0 && global.is_finite()) {
        return None;
    }
    let level = LEAD_FRACTION * global;
    let i = (1..n - 1).find(|&i| m[i] >= level && m[i] >= m[i - 1] && m[i] > m[i + 1])?;
    Some(refine(t, m, i))
}

/// The leading pulse of a record that may hold later reflections (a crystal in a box): the first
/// local maximum `m_i` that
/// * reaches `floor` (a fixed signal scale in the series' unit, e.g. a small fraction of the
///   excitation's peak, so that rounding noise and faint precursors never count),
/// * reaches [`LEAD_FRACTION`] of every sample up to `(1 + `[`LOOKAHEAD`]`) t_i` (smaller earlier
///   bumps and a slightly later, larger main pulse are passed over, as [`leading_pulse`] does),
/// * and is followed by a fall below [`LEAD_FRACTION`]` · m_i` before anything exceeds it
///   (ripples on a rising edge are passed over).
///
/// Nothing after `(1 + LOOKAHEAD) t_i` or after the pulse has fallen away enters the decision, so
/// the result does not depend on the record's length or on what arrives after the front passed.
/// Times are counted from the record's first sample `t[0]`; start the record at the excitation.
/// `None` when no maximum qualifies, the record is shorter than three samples or `floor` is not
/// finite and > 0.
pub fn leading_pulse_in_box(t: &[f64], m: &[f64], floor: f64) -> Option<Pulse> {
    let n = m.len().min(t.len());
    if n < 3 || !(floor.is_finite() && floor > 0.0) {
        return None;
    }
    let t0 = t[0];
    // Running maximum with a moving end: samples up to the window's end are folded in lazily.
    let mut window_end = 0;
    let mut window_max = 0.0f64;
    for i in 1..n - 1 {
        let local_max = m[i] >= m[i - 1] && m[i] > m[i + 1];
        if !(local_max && m[i] >= floor) {
            continue;
        }
        let horizon = t0 + (1.0 + LOOKAHEAD) * (t[i] - t0);
        while window_end < n && t[window_end] <= horizon {
            window_max = window_max.max(m[window_end]);
            window_end += 1;
        }
        if m[i] < LEAD_FRACTION * window_max {
            continue;
        }
        let fall = LEAD_FRACTION * m[i];
        let distinct = m[i + 1..n]
            .iter()
            .find(|&&x| x > m[i] || x < fall)
            .is_none_or(|&x| x < fall);
        if distinct {
            return Some(refine(t, m, i));
        }
    }
    None
}

/// Which pulse of a record is taken as the leading one ([`Leading::analyse`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LeadRule {
    /// The paper's rule: [`leading_pulse`] on a free record, [`leading_pulse_in_box`] on a record
    /// that may hold reflections. The default, and what every published number used.
    Paper,
    /// The first distinct pulse ([`distinct_pulses`]) that reaches the stated fraction
    /// ([`Leading::fraction`]) of the paper's pulse; the paper's pulse when none does before it.
    First,
}

impl LeadRule {
    /// The name (`"paper"` or `"first"`).
    pub fn name(self) -> &'static str {
        match self {
            LeadRule::Paper => "paper",
            LeadRule::First => "first",
        }
    }

    /// The rule named `s` (`"paper"` or `"first"`).
    pub fn parse(s: &str) -> Option<LeadRule> {
        match s {
            "paper" => Some(LeadRule::Paper),
            "first" => Some(LeadRule::First),
            _ => None,
        }
    }
}

/// The default of [`Leading::fraction`]: an earlier distinct pulse reaching a quarter of the
/// taken one is reported (and taken by [`LeadRule::First`]).
pub const PASSED_OVER_FRACTION: f64 = 0.25;

/// How the leading pulse of a record is chosen, and what is reported beside it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Leading {
    /// The rule.
    pub rule: LeadRule,
    /// In (0, 1]: an earlier distinct pulse reaching this fraction of the taken one is reported
    /// as passed over ([`Taken::passed_over`]); [`LeadRule::First`] takes the first distinct
    /// pulse reaching this fraction of the paper's pulse.
    pub fraction: f64,
    /// A distinct pulse must reach this value (series unit, > 0): rounding noise and faint
    /// precursors are no pulses. Also the floor of [`leading_pulse_in_box`] when `boxed`.
    pub floor: f64,
    /// Whether the record may hold reflections larger than the pulse (a crystal in a box): the
    /// paper's rule is then [`leading_pulse_in_box`], else [`leading_pulse`].
    pub boxed: bool,
}

/// The leading pulse taken from a record, with what the choice passed over.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Taken {
    /// The pulse.
    pub pulse: Pulse,
    /// How many of the record's distinct pulses peak before it (its index among them when it is
    /// one of them, see `distinct`).
    pub index: usize,
    /// Whether the taken pulse is one of the record's distinct pulses (the paper's rule on a
    /// free record may take a maximum that is not: a shoulder of a larger pulse).
    pub distinct: bool,
    /// The earliest distinct pulse before the taken one that reaches [`Leading::fraction`] of
    /// it: a pulse the rule passed over, which a reader may have called the leading one.
    pub passed_over: Option<Pulse>,
}

/// A record's pulses: the one taken and every distinct pulse (for matching by time,
/// [`match_by_time`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PulseRecord {
    /// The leading pulse, `None` when the rule finds none.
    pub taken: Option<Taken>,
    /// Every distinct pulse of the record ([`distinct_pulses`]), in time order.
    pub distinct: Vec<Pulse>,
}

impl PulseRecord {
    /// The taken pulse.
    pub fn pulse(&self) -> Option<Pulse> {
        self.taken.map(|t| t.pulse)
    }

    /// The pulses a comparison may pair with a reference: the distinct ones and the taken one
    /// (if it is not among them), in time order.
    pub fn candidates(&self) -> Vec<Pulse> {
        let mut c = self.distinct.clone();
        if let Some(t) = self.taken.filter(|t| !t.distinct) {
            c.insert(t.index, t.pulse);
        }
        c
    }
}

impl Leading {
    /// The paper's rule with the default fraction: free records.
    pub fn paper(floor: f64) -> Leading {
        Leading {
            rule: LeadRule::Paper,
            fraction: PASSED_OVER_FRACTION,
            floor,
            boxed: false,
        }
    }

    /// The leading pulse of `m(t)` by this rule, what it passed over, and the record's distinct
    /// pulses. With [`LeadRule::Paper`] the taken pulse is bit for bit [`leading_pulse`]'s (or
    /// [`leading_pulse_in_box`]'s when `boxed`).
    pub fn analyse(&self, t: &[f64], m: &[f64]) -> PulseRecord {
        let distinct = distinct_pulses(t, m, self.floor);
        let paper = if self.boxed {
            leading_pulse_in_box(t, m, self.floor)
        } else {
            leading_pulse(t, m)
        };
        let taken = paper.map(|p| {
            let pulse = match self.rule {
                LeadRule::Paper => p,
                LeadRule::First => distinct
                    .iter()
                    .take_while(|q| q.peak_time < p.peak_time)
                    .find(|q| q.peak >= self.fraction * p.peak)
                    .copied()
                    .unwrap_or(p),
            };
            let index = distinct
                .iter()
                .take_while(|q| q.peak_time < pulse.peak_time)
                .count();
            Taken {
                pulse,
                index,
                distinct: distinct.get(index) == Some(&pulse),
                passed_over: distinct[..index]
                    .iter()
                    .find(|q| q.peak >= self.fraction * pulse.peak)
                    .copied(),
            }
        });
        PulseRecord { taken, distinct }
    }
}

/// The distinct pulses of `m(t)`, in time order: the local maxima `m_i ≥ floor` that stand out
/// on both sides, i.e. on each side the series falls below [`LEAD_FRACTION`]` · m_i` before it
/// reaches `m_i` again (or the record ends). Ripples on an edge and shoulders of a larger pulse
/// are not distinct; of two equal maxima without such a fall between them, the first is. Peak
/// and arrival are refined as by [`leading_pulse`]. Empty for records shorter than three
/// samples or a `floor` that is not finite and > 0.
pub fn distinct_pulses(t: &[f64], m: &[f64], floor: f64) -> Vec<Pulse> {
    let n = m.len().min(t.len());
    if n < 3 || !(floor.is_finite() && floor > 0.0) {
        return Vec::new();
    }
    let stands_out = |i: usize| {
        let (top, fall) = (m[i], LEAD_FRACTION * m[i]);
        let after = m[i + 1..n]
            .iter()
            .find(|&&x| x > top || x < fall)
            .is_none_or(|&x| x < fall);
        // Backwards, past the flat top the sample belongs to; an equal earlier maximum wins.
        let plateau = m[..i].iter().rev().take_while(|&&x| x == top).count();
        let before = m[..i - plateau]
            .iter()
            .rev()
            .find(|&&x| x >= top || x < fall)
            .is_none_or(|&x| x < fall);
        after && before
    };
    (1..n - 1)
        .filter(|&i| m[i] >= floor && m[i].is_finite() && m[i] >= m[i - 1] && m[i] > m[i + 1])
        .filter(|&i| stands_out(i))
        .map(|i| refine(t, m, i))
        .collect()
}

/// How a pulse of one record is paired with a reference pulse of another ([`match_by_time`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "match", rename_all = "lowercase")]
pub enum TimeMatch {
    /// Exactly one candidate peaks within the window of the reference's peak time.
    One {
        /// The candidate.
        pulse: Pulse,
    },
    /// No candidate peaks within the window.
    None,
    /// Several candidates peak within the window: no pairing is made.
    Ambiguous {
        /// Their peak times, s.
        peak_times: Vec<f64>,
    },
}

impl TimeMatch {
    /// The paired pulse, if exactly one matched.
    pub fn pulse(&self) -> Option<Pulse> {
        match self {
            TimeMatch::One { pulse } => Some(*pulse),
            _ => None,
        }
    }

    /// `"one"`, `"none"` or `"ambiguous"`.
    pub fn name(&self) -> &'static str {
        match self {
            TimeMatch::One { .. } => "one",
            TimeMatch::None => "none",
            TimeMatch::Ambiguous { .. } => "ambiguous",
        }
    }
}

/// The match window of a reference pulse, s: [`MATCH_WINDOW`] times its rise time (peak time
/// minus arrival time), the pulse's own time scale.
pub fn match_window(reference: &Pulse) -> f64 {
    MATCH_WINDOW * (reference.peak_time - reference.arrival_time)
}

/// [`match_window`] in rise times of the reference pulse.
pub const MATCH_WINDOW: f64 = 1.0;

/// Pairs a reference pulse (the elastic crystal's, the ideal's, the finer step's) with the same
/// physical pulse among `candidates` (another record's pulses, e.g. [`PulseRecord::candidates`]):
/// the candidate nearest in peak time, if it lies within [`match_window`] of the reference's
/// peak time. When another candidate in the window is less than [`AMBIGUITY_RATIO`] times as far
/// as the nearest, the match is ambiguous; no candidate in the window is no match. Neither is
/// ever silently paired.
pub fn match_by_time(reference: &Pulse, candidates: &[Pulse]) -> TimeMatch {
    let w = match_window(reference);
    let dist = |c: &Pulse| (c.peak_time - reference.peak_time).abs();
    let mut near: Vec<Pulse> = candidates
        .iter()
        .filter(|c| dist(c) <= w)
        .copied()
        .collect();
    near.sort_by(|a, b| dist(a).total_cmp(&dist(b)));
    match near.as_slice() {
        [] => TimeMatch::None,
        [one, rest @ ..]
            if rest
                .first()
                .is_none_or(|r| dist(r) >= AMBIGUITY_RATIO * dist(one)) =>
        {
            TimeMatch::One { pulse: *one }
        }
        _ => TimeMatch::Ambiguous {
            peak_times: near
                .iter()
                .take_while(|c| dist(c) < AMBIGUITY_RATIO * dist(&near[0]))
                .map(|p| p.peak_time)
                .collect(),
        },
    }
}

/// [`match_by_time`]: a second candidate in the window less than this many times as far from the
/// reference's peak time as the nearest makes the match ambiguous.
pub const AMBIGUITY_RATIO: f64 = 2.0;

/// Peak by a parabola through sample `i` and its neighbours; arrival on the rising edge.
fn refine(t: &[f64], m: &[f64], i: usize) -> Pulse {
    let (a, b, c) = (m[i - 1], m[i], m[i + 1]);
    let h = t[i + 1] - t[i];
    let denom = a - 2.0 * b + c;
    let (shift, peak) = if denom < 0.0 {
        let s = 0.5 * (a - c) / denom;
        (s, b - 0.25 * (a - c) * s)
    } else {
        (0.0, b)
    };
    let peak_time = t[i] + shift * h;
    let thr = ARRIVAL_FRACTION * peak;
    let mut arrival_time = t[0];
    for j in (0..i).rev() {
        if m[j] < thr {
            let f = (thr - m[j]) / (m[j + 1] - m[j]);
            arrival_time = t[j] + f * (t[j + 1] - t[j]);
            break;
        }
    }
    Pulse {
        peak,
        peak_time,
        arrival_time,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parabolic_peak_of_a_sampled_gaussian() {
        // A Gaussian pulse sampled coarsely: the refined peak is far closer than the best sample.
        let t: Vec<f64> = (0..200).map(|i| i as f64 * 1e-6).collect();
        let m: Vec<f64> = t
            .iter()
            .map(|&s| 5.0 * (-((s - 1.0037e-4) / 1e-5).powi(2)).exp())
            .collect();
        let p = leading_pulse(&t, &m).unwrap();
        assert!((p.peak - 5.0).abs() < 5.0 * 1e-4, "{p:?}");
        assert!((p.peak_time - 1.0037e-4).abs() < 2e-8, "{p:?}");
        // Rising edge at 10 %: exp(-u²) = 0.1 → u = √ln10.
        let expect = 1.0037e-4 - 1e-5 * (10f64.ln()).sqrt();
        assert!(
            (p.arrival_time - expect).abs() < 1e-7,
            "{} vs {expect}",
            p.arrival_time
        );
    }

    #[test]
    fn small_precursor_is_skipped_and_later_larger_pulse_is_not_leading() {
        let t: Vec<f64> = (0..400).map(|i| i as f64).collect();
        let g = |s: f64, c: f64, a: f64| a * (-((s - c) / 5.0).powi(2)).exp();
        let m: Vec<f64> = t
            .iter()
            .map(|&s| g(s, 50.0, 0.2) + g(s, 150.0, 0.8) + g(s, 300.0, 1.0))
            .collect();
        let p = leading_pulse(&t, &m).unwrap();
        assert!((p.peak_time - 150.0).abs() < 0.5, "{p:?}");
    }

    /// A box record: leading pulse of 500 m/s² at 0.5 ms, a wall reflection of 1550 m/s² at 2 ms
    /// (the steel–steel X8Y7 case), sampled every 1 µs, with a ripple on the rising edge.
    fn box_record(len: usize) -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..len).map(|i| i as f64 * 1e-6).collect();
        let g = |s: f64, c: f64, w: f64, a: f64| a * (-((s - c) / w).powi(2)).exp();
        let m = t
            .iter()
            .map(|&s| {
                g(s, 0.5e-3, 3e-5, 500.0) + g(s, 0.44e-3, 5e-6, 60.0) + g(s, 2e-3, 5e-5, 1550.0)
            })
            .collect();
        (t, m)
    }

    #[test]
    fn later_larger_reflection_leaves_the_leading_pulse_alone() {
        let (t, m) = box_record(3000);
        let p = leading_pulse_in_box(&t, &m, 10.0).unwrap();
        assert!((p.peak - 500.0).abs() < 0.5, "{p:?}");
        assert!((p.peak_time - 0.5e-3).abs() < 1e-7, "{p:?}");
        // The record-relative definition is fooled: 500 < 0.5 · 1550.
        let q = leading_pulse(&t, &m).unwrap();
        assert!((q.peak_time - 2e-3).abs() < 1e-6, "{q:?}");
    }

    #[test]
    fn leading_pulse_in_box_does_not_depend_on_the_record_length() {
        let (t, m) = box_record(3000);
        let full = leading_pulse_in_box(&t, &m, 10.0).unwrap();
        // Any record that reaches past (1 + LOOKAHEAD) t_peak and the pulse's fall gives the same
        // pulse, to the bit: 0.7 ms is enough, with or without the reflection.
        for len in [700, 1000, 1900, 2000, 2500] {
            let p = leading_pulse_in_box(&t[..len], &m[..len], 10.0).unwrap();
            assert_eq!(p, full, "length {len}");
        }
    }

    #[test]
    fn magnitude_is_the_euclidean_norm_as_long_as_the_shorter_series() {
        assert_eq!(magnitude(&[3.0, 0.0, -5.0], &[4.0, -2.0]), vec![5.0, 2.0]);
    }

    /// The edges of the definition: three samples are enough; a record that only rises (the
    /// peak not yet recorded) or only falls (the pulse already passing at its start) has no
    /// leading pulse, nor has a record with an infinite sample; of a flat top the last sample is
    /// the maximum (the parabola then leans to the side the record falls more slowly).
    #[test]
    fn record_edges() {
        let t: Vec<f64> = (0..6).map(|i| i as f64).collect();
        let three = leading_pulse(&t[..3], &[0.0, 1.0, 0.0]).unwrap();
        assert_eq!((three.peak, three.peak_time), (1.0, 1.0));
        let boxed = leading_pulse_in_box(&t[..3], &[0.0, 1.0, 0.0], 0.5).unwrap();
        assert_eq!(boxed, three);
        assert!(leading_pulse(&t[..2], &[0.0, 1.0]).is_none());
        let rising = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0];
        assert!(leading_pulse(&t, &rising).is_none());
        assert!(leading_pulse_in_box(&t, &rising, 0.1).is_none());
        let falling = [1.0, 0.8, 0.5, 0.2, 0.1, 0.0];
        assert!(leading_pulse(&t, &falling).is_none());
        assert!(leading_pulse_in_box(&t, &falling, 0.1).is_none());
        assert!(leading_pulse(&t, &[0.0, 1.0, f64::INFINITY, 1.0, 0.0, 0.0]).is_none());
        // Flat top at samples 2 and 3: the parabola through samples 2, 3, 4 (1, 1, 0.6).
        let plateau = leading_pulse(&t, &[0.0, 0.2, 1.0, 1.0, 0.6, 0.0]).unwrap();
        assert!((plateau.peak - 1.05).abs() < 1e-12, "{plateau:?}");
        assert!((plateau.peak_time - 2.5).abs() < 1e-12, "{plateau:?}");
    }

    /// A signal scale other than 1, so that a fraction multiplied and divided differ.
    const SCALE: f64 = 3.7;

    /// The boxed rule's edges: times count from the record's first sample (a shifted record
    /// gives shifted times and the same decisions); a sample exactly at `(1 + LOOKAHEAD) t_i`
    /// is inside the window; a candidate of exactly half the window's largest value leads (as
    /// in [`leading_pulse`]); of a flat top the last sample is the maximum.
    #[test]
    fn boxed_record_edges() {
        for (later, leads) in [(1235.0, false), (1265.0, true)] {
            let (t, m) = spikes(1600, &[(1000.0, 0.3), (later, 1.0)]);
            let shifted: Vec<f64> = t.iter().map(|s| s + 5000.0).collect();
            let p = leading_pulse_in_box(&t, &m, 0.01).unwrap();
            let q = leading_pulse_in_box(&shifted, &m, 0.01).unwrap();
            assert_eq!(q.peak, p.peak, "later {later}");
            assert!(
                (q.peak_time - p.peak_time - 5000.0).abs() < 1e-9,
                "later {later}"
            );
            let expect = if leads { 1000.0 } else { later };
            assert!((p.peak_time - expect).abs() < 1e-6, "later {later}: {p:?}");
        }
        let t: Vec<f64> = (0..2000).map(|i| i as f64).collect();
        let spike_at = |pairs: &[(usize, f64)]| {
            let mut m = vec![0.0; 2000];
            pairs.iter().for_each(|&(i, a)| m[i] = SCALE * a);
            m
        };
        // A larger single-sample spike at exactly 1.25 × 1000.
        let m = spike_at(&[(1000, 0.3), (1250, 1.0)]);
        let p = leading_pulse_in_box(&t, &m, 0.01).unwrap();
        assert_eq!(p.peak_time, 1250.0, "{p:?}");
        // Exactly half of the window's largest.
        let m = spike_at(&[(1000, 0.5), (1100, 1.0)]);
        let p = leading_pulse_in_box(&t, &m, 0.01).unwrap();
        assert_eq!(p.peak_time, 1000.0, "{p:?}");
        // A pulse whose look-ahead window reaches past the record's end is still found.
        let late = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5, 1.0, 0.2].map(|x| SCALE * x);
        let p = leading_pulse_in_box(&t[..10], &late, 0.01).unwrap();
        assert!((p.peak_time - 8.0).abs() < 0.5, "{p:?}");
        // Twin maxima of equal height with a shallow dip between: the first leads (the second
        // does not exceed it before the fall).
        let twin = [0.0, 1.0, 0.8, 0.7, 0.8, 1.0, 0.8, 0.2, 0.0].map(|x| SCALE * x);
        let p = leading_pulse_in_box(&t[..9], &twin, 0.01).unwrap();
        assert!((p.peak_time - 1.0).abs() < 0.5, "{p:?}");
        // Flat top: as `leading_pulse`.
        let top = [0.0, 0.2, 1.0, 1.0, 0.6, 0.0].map(|x| SCALE * x);
        let p = leading_pulse_in_box(&t[..6], &top, 0.01).unwrap();
        assert!((p.peak - 1.05 * SCALE).abs() < 1e-12, "{p:?}");
    }

    /// Narrow pulses (width 2 samples) of `(centre, amplitude × SCALE)` on a unit-spaced record.
    fn spikes(len: usize, pulses: &[(f64, f64)]) -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..len).map(|i| i as f64).collect();
        let m = t
            .iter()
            .map(|&s| {
                pulses
                    .iter()
                    .map(|&(c, a)| SCALE * a * (-((s - c) / 2.0).powi(2)).exp())
                    .sum()
            })
            .collect();
        (t, m)
    }

    /// [`LEAD_FRACTION`] from both sides, 6 % away: an earlier bump of 0.53 of the record's
    /// largest value leads, one of 0.47 does not. Moving the fraction by 10 % (0.45 or 0.55)
    /// flips one of the two.
    #[test]
    fn lead_fraction_decides_on_both_sides() {
        for (first, leads) in [(0.53, true), (0.47, false)] {
            let (t, m) = spikes(400, &[(100.0, first), (300.0, 1.0)]);
            let p = leading_pulse(&t, &m).unwrap();
            let expect = if leads { 100.0 } else { 300.0 };
            assert!((p.peak_time - expect).abs() < 1e-6, "first {first}: {p:?}");
            // In a box the same fraction compares with the look-ahead window's largest value:
            // the larger pulse 10 % later is inside the window.
            let (t, m) = spikes(1400, &[(1000.0, first), (1100.0, 1.0)]);
            let q = leading_pulse_in_box(&t, &m, 0.01).unwrap();
            let expect = if leads { 1000.0 } else { 1100.0 };
            assert!(
                (q.peak_time - expect).abs() < 1e-6,
                "box, first {first}: {q:?}"
            );
        }
    }

    /// [`LOOKAHEAD`] from both sides: a pulse of 0.3 at t = 1000 is passed over when a pulse
    /// three times larger follows at 1.235 t (inside the window up to 1.25 t), and leads when it
    /// follows at 1.265 t. A look-ahead of 0.225 or 0.275 flips one of the two.
    #[test]
    fn lookahead_decides_on_both_sides() {
        for (later, leads) in [(1235.0, false), (1265.0, true)] {
            let (t, m) = spikes(1600, &[(1000.0, 0.3), (later, 1.0)]);
            let p = leading_pulse_in_box(&t, &m, 0.01).unwrap();
            let expect = if leads { 1000.0 } else { later };
            assert!((p.peak_time - expect).abs() < 1e-6, "later {later}: {p:?}");
        }
    }

    /// The fall a boxed pulse must make before anything exceeds it, from both sides: a dip to
    /// 0.47 of the peak separates it from a larger pulse just behind, a dip to 0.53 does not (the
    /// two are one pulse with a shoulder, and the larger maximum leads).
    #[test]
    fn distinct_pulse_fall_decides_on_both_sides() {
        for (dip, separate) in [(0.47, true), (0.53, false)] {
            let mut m = vec![0.0; 200];
            // A steep rise (the sample before the peak below half of it), so that only what
            // follows the peak decides.
            m[98..103].copy_from_slice(&[0.2, 0.45, 1.0, 0.9, dip]);
            m[103..110].fill(dip);
            m[110..115].copy_from_slice(&[0.9, 1.1, 1.2, 1.1, 0.6]);
            m.iter_mut().for_each(|x| *x *= SCALE);
            let t: Vec<f64> = (0..200).map(|i| i as f64).collect();
            let p = leading_pulse_in_box(&t, &m, 0.01).unwrap();
            let expect = if separate { 100.0 } else { 112.0 };
            assert!((p.peak_time - expect).abs() < 0.5, "dip {dip}: {p:?}");
        }
    }

    #[test]
    fn leading_pulse_in_box_skips_ripples_and_faint_precursors() {
        let t: Vec<f64> = (0..400).map(|i| i as f64).collect();
        let g = |s: f64, c: f64, a: f64| a * (-((s - c) / 5.0).powi(2)).exp();
        let m: Vec<f64> = t
            .iter()
            .map(|&s| g(s, 50.0, 0.2) + g(s, 150.0, 0.8) + g(s, 300.0, 1.0))
            .collect();
        // A floor above the precursor: the main pulse, not the later larger one.
        let p = leading_pulse_in_box(&t, &m, 0.3).unwrap();
        assert!((p.peak_time - 150.0).abs() < 0.5, "{p:?}");
        // A ripple on the rising edge is passed over.
        let narrow = |s: f64| 0.05 * (-((s - 140.0) / 1.0).powi(2)).exp();
        let r: Vec<f64> = t.iter().map(|&s| g(s, 150.0, 1.0) + narrow(s)).collect();
        let q = leading_pulse_in_box(&t, &r, 0.01).unwrap();
        assert!((q.peak_time - 150.0).abs() < 0.5, "{q:?}");
        // Silence and a non-positive floor give nothing.
        assert!(leading_pulse_in_box(&t, &vec![0.0; 400], 0.1).is_none());
        assert!(leading_pulse_in_box(&t, &m, 0.0).is_none());
    }

    /// The delrin–PTFE X16Y10 record in outline (elastic crystal): a distinct 382 m/s² pulse
    /// at 1.53 ms, then a 767 m/s² pulse at 1.87 ms; the first is below half the record's
    /// largest |a|, so the paper's rule takes the second.
    fn two_pulse_record() -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..4000).map(|i| i as f64 * 1e-6).collect();
        let g = |s: f64, c: f64, w: f64, a: f64| a * (-((s - c) / w).powi(2)).exp();
        let m = t
            .iter()
            .map(|&s| g(s, 1.53e-3, 4e-5, 382.0) + g(s, 1.87e-3, 4e-5, 767.0))
            .collect();
        (t, m)
    }

    #[test]
    fn paper_rule_flags_the_pulse_it_passed_over_and_first_takes_it() {
        let (t, m) = two_pulse_record();
        for boxed in [false, true] {
            let rule = Leading {
                boxed,
                ..Leading::paper(10.0)
            };
            let r = rule.analyse(&t, &m);
            assert_eq!(r.distinct.len(), 2, "{r:?}");
            let taken = r.taken.unwrap();
            // Bit for bit the paper's pulse.
            let paper = if boxed {
                leading_pulse_in_box(&t, &m, 10.0)
            } else {
                leading_pulse(&t, &m)
            };
            assert_eq!(Some(taken.pulse), paper);
            assert!((taken.pulse.peak_time - 1.87e-3).abs() < 1e-7, "{taken:?}");
            assert_eq!((taken.index, taken.distinct), (1, true));
            let passed = taken.passed_over.expect("the 382 m/s² pulse is flagged");
            assert!((passed.peak - 382.0).abs() < 0.5 && (passed.peak_time - 1.53e-3).abs() < 1e-7);
            // `first` takes it, and then nothing earlier is passed over.
            let first = Leading {
                rule: LeadRule::First,
                ..rule
            };
            let f = first.analyse(&t, &m).taken.unwrap();
            assert_eq!(f.pulse, passed);
            assert_eq!((f.index, f.passed_over), (0, None));
            // A fraction above 382/767 = 0.498: no flag, and `first` is the paper's pulse.
            let strict = Leading {
                fraction: 0.52,
                ..first
            };
            let s = strict.analyse(&t, &m).taken.unwrap();
            assert_eq!((s.pulse, s.passed_over), (taken.pulse, None));
            let flagless = Leading {
                fraction: 0.52,
                ..rule
            };
            assert_eq!(flagless.analyse(&t, &m).taken.unwrap().passed_over, None);
            // Just below the ratio, flagged again.
            let loose = Leading {
                fraction: 0.48,
                ..rule
            };
            assert!(loose.analyse(&t, &m).taken.unwrap().passed_over.is_some());
        }
    }

    /// Distinct pulses stand out by a fall below half their peak on both sides: a ripple on a
    /// rising edge, a shoulder and a faint precursor below the floor are not pulses; a pulse
    /// on the tail of a larger one, separated by a dip below its half, is.
    #[test]
    fn distinct_pulses_stand_out_on_both_sides() {
        let t: Vec<f64> = (0..1000).map(|i| i as f64).collect();
        let g = |s: f64, c: f64, w: f64, a: f64| a * (-((s - c) / w).powi(2)).exp();
        let m: Vec<f64> = t
            .iter()
            .map(|&s| {
                g(s, 50.0, 5.0, 0.05) // below the floor
                    + g(s, 200.0, 10.0, 1.0)
                    + g(s, 190.0, 1.0, 0.02) // ripple on the rising edge
                    + g(s, 400.0, 10.0, 2.0)
                    + g(s, 418.0, 6.0, 1.5) // shoulder: no dip below half
                    + g(s, 600.0, 10.0, 0.6) // separate, on nothing
            })
            .collect();
        let d = distinct_pulses(&t, &m, 0.1);
        let times: Vec<f64> = d.iter().map(|p| p.peak_time.round()).collect();
        assert_eq!(times.len(), 3, "{d:?}");
        assert!(
            (times[0] - 200.0).abs() <= 1.0 && (times[2] - 600.0).abs() <= 1.0,
            "{times:?}"
        );
        assert!((400.0..418.0).contains(&times[1]), "{times:?}");
        // Twin maxima without a dip below half between them: only the first.
        let twin = [0.0, 1.0, 0.8, 0.7, 0.8, 1.0, 0.8, 0.2, 0.0];
        let p = distinct_pulses(&t[..9], &twin, 0.1);
        assert_eq!(p.len(), 1);
        assert!((p[0].peak_time - 1.0).abs() < 0.5, "{p:?}");
        // A flat top is one pulse.
        let top = [0.0, 0.2, 1.0, 1.0, 0.6, 0.0];
        assert_eq!(distinct_pulses(&t[..6], &top, 0.1).len(), 1);
        assert!(distinct_pulses(&t, &m, 0.0).is_empty());
    }

    /// A shifted copy of a record: the same physical pulse is found by time, not by re-running
    /// the rule. The compared record's own rule would take its first pulse (it is now above
    /// half the largest); matching pairs the reference's second pulse with the second.
    #[test]
    fn matching_by_time_pairs_the_same_physical_pulse() {
        let (t, m) = two_pulse_record();
        let reference = Leading::paper(10.0).analyse(&t, &m).taken.unwrap().pulse;
        // Damped-like: the first pulse a little smaller, the second much smaller and 5 µs later.
        let g = |s: f64, c: f64, w: f64, a: f64| a * (-((s - c) / w).powi(2)).exp();
        let damped: Vec<f64> = t
            .iter()
            .map(|&s| g(s, 1.532e-3, 4e-5, 300.0) + g(s, 1.875e-3, 4e-5, 290.0))
            .collect();
        let rec = Leading::paper(10.0).analyse(&t, &damped);
        let own = rec.pulse().unwrap();
        assert!(
            (own.peak_time - 1.532e-3).abs() < 1e-6,
            "the rule's own pick: {own:?}"
        );
        let matched = match_by_time(&reference, &rec.candidates());
        let p = matched.pulse().expect("one match");
        assert!((p.peak_time - 1.875e-3).abs() < 1e-6, "{matched:?}");
        assert!((p.peak - 290.0).abs() < 0.5);
        // The window is the reference's rise time: nothing 342 µs away matches on its own.
        let early = [rec.distinct[0]];
        assert_eq!(match_by_time(&reference, &early), TimeMatch::None);
        // Two candidates inside the window: ambiguous, not paired.
        let w = match_window(&reference);
        let near = |dt: f64| Pulse {
            peak_time: reference.peak_time + dt,
            ..reference
        };
        let both = [near(-0.5 * w), near(0.5 * w)];
        match match_by_time(&reference, &both) {
            TimeMatch::Ambiguous { peak_times } => assert_eq!(peak_times.len(), 2),
            other => panic!("{other:?}"),
        }
        // A second candidate in the window, from both sides of twice the nearest's distance.
        let clear = [near(0.9 * w), near(-0.42 * w)];
        assert_eq!(
            match_by_time(&reference, &clear).pulse(),
            Some(near(-0.42 * w))
        );
        let close = [near(0.78 * w), near(-0.42 * w)];
        assert!(matches!(
            match_by_time(&reference, &close),
            TimeMatch::Ambiguous { .. }
        ));
        // The reference's own record: itself, even with a neighbour inside the window.
        assert_eq!(
            match_by_time(&reference, &[reference, near(0.99 * w)]).pulse(),
            Some(reference)
        );
        // The window's edge from both sides.
        assert!(
            match_by_time(&reference, &[near(0.98 * w)])
                .pulse()
                .is_some()
        );
        assert_eq!(
            match_by_time(&reference, &[near(-1.02 * w)]),
            TimeMatch::None
        );
    }
}
