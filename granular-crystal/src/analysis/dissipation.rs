//! What contact damping does to the leading pulse: peak ratios and arrival delays against the
//! elastic crystal along a line of positions, and the decay of a chain's leading pulse.
use crate::analysis::pulse::{Paired, Pulse, PulseRecord};
use serde::Serialize;

/// One position of a line, damped against elastic: the damped run's pulse paired by time with
/// the elastic crystal's leading pulse there ([`Paired`]), so that both sides are the same
/// physical pulse.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Compared {
    /// Column X, row Y (1-based).
    pub x: usize,
    /// Row Y.
    pub y: usize,
    /// Leading-pulse peak |a|, m/s² (damped run, the pulse paired with the elastic one).
    pub peak_m_s2: Option<f64>,
    /// Peak over the elastic crystal's peak there.
    pub peak_ratio: Option<f64>,
    /// Arrival time (0.1 of the peak on the rising edge) minus the elastic crystal's there, s.
    pub arrival_delay_s: Option<f64>,
    /// Peak time minus the elastic crystal's there, s (under damping the arrival moves earlier
    /// while the peak arrives later).
    pub peak_time_delay_s: Option<f64>,
    /// How the damped pulse was paired: `"one"`, `"none"`, `"ambiguous"` (several candidates in
    /// the window: not compared) or `"no reference"` (no elastic pulse there).
    pub matched: &'static str,
    /// Candidates in the window.
    pub in_window: usize,
    /// Whether the paired pulse differs from the one the damped run's own rule took (re-running
    /// the rule on each record would have compared different pulses here).
    pub own_rule_differs: bool,
}

/// Compares the pulse records `damped` with the pulses `elastic` at the positions `at` (all
/// three alike long), pairing by time.
pub fn compare(
    at: &[(usize, usize)],
    damped: &[PulseRecord],
    elastic: &[Option<Pulse>],
) -> Vec<Compared> {
    at.iter()
        .zip(damped.iter().zip(elastic))
        .map(|(&(x, y), (d, e))| {
            let paired = Paired::of(*e, d);
            let both = paired.pulse.zip(*e);
            Compared {
                x,
                y,
                peak_m_s2: paired.pulse.map(|p| p.peak),
                peak_ratio: both.map(|(d, e)| d.peak / e.peak),
                arrival_delay_s: both.map(|(d, e)| d.arrival_time - e.arrival_time),
                peak_time_delay_s: both.map(|(d, e)| d.peak_time - e.peak_time),
                matched: paired.matched,
                in_window: paired.in_window,
                own_rule_differs: paired.differs_from_own,
            }
        })
        .collect()
}

/// The least-squares decay rate `λ` of `peaks[k] ∝ exp(−λ k)` (per contact), from the positive
/// peaks; 0 with fewer than two.
pub fn decay_rate(peaks: &[f64]) -> f64 {
    let pts: Vec<(f64, f64)> = peaks
        .iter()
        .enumerate()
        .filter(|(_, p)| **p > 0.0)
        .map(|(k, p)| (k as f64, p.ln()))
        .collect();
    if pts.len() < 2 {
        return 0.0;
    }
    let n = pts.len() as f64;
    let (mx, my) = pts
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let sxy: f64 = pts.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = pts.iter().map(|(x, _)| (x - mx) * (x - mx)).sum();
    -sxy / sxx
}

/// One system at one restitution.
#[derive(Debug, Clone)]
pub struct DampedSystem {
    /// System name.
    pub system: String,
    /// Restitution (Kuwabara–Kono: of the striker's sphere–sphere contact at the striker
    /// speed, from the law's scaled collision).
    pub restitution: f64,
    /// Kuwabara–Kono's damping time `A`, s (none for Tsuji or elastic).
    pub damping_time_s: Option<f64>,
    /// X1, X2, X3 against the elastic crystal.
    pub lines: [Vec<Compared>; 3],
    /// The paper's sensors against the elastic crystal.
    pub sensors: Vec<(String, Compared)>,
    /// Dissipated energy over the striker's kinetic energy.
    pub dissipated_fraction: f64,
    /// Energy balance error (kinetic + potential + dissipated).
    pub energy_error: f64,
}

/// The chain at one restitution.
#[derive(Debug, Clone)]
pub struct ChainDecay {
    /// Restitution (Kuwabara–Kono: of the chain's steel pair at its striker speed).
    pub restitution: f64,
    /// Kuwabara–Kono's damping time `A`, s (none for Tsuji or elastic).
    pub damping_time_s: Option<f64>,
    /// Leading-pulse peak of the (elastic part of the) contact force at every contact, N.
    pub peaks: Vec<f64>,
    /// Fitted decay rate per contact over the middle third (where the wave has formed).
    pub decay_per_contact: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An exact exponential gives its rate; ratios and delays are damped over elastic.
    #[test]
    fn decay_and_comparison() {
        let peaks: Vec<f64> = (0..10).map(|k| 3.0 * (-0.02 * k as f64).exp()).collect();
        assert!((decay_rate(&peaks) - 0.02).abs() < 1e-12);
        let p = |peak, t| Pulse {
            peak,
            peak_time: t,
            arrival_time: t - 1.0,
        };
        let record = |ps: Vec<Pulse>, taken: usize| PulseRecord {
            taken: Some(dem_core::pulse::Taken {
                pulse: ps[taken],
                index: taken,
                distinct: true,
                passed_over: None,
            }),
            distinct: ps,
        };
        // The damped run's own rule took its first pulse (at 3.2); the elastic one's pulse is
        // at 5: the damped pulse at 5.5 is paired with it, within its rise time of 1.
        let damped = record(vec![p(3.0, 3.2), p(2.0, 5.5)], 0);
        let c = compare(&[(1, 2)], &[damped], &[Some(p(4.0, 5.0))]);
        assert_eq!(c[0].peak_ratio, Some(0.5));
        assert_eq!(c[0].arrival_delay_s, Some(0.5));
        assert_eq!(c[0].peak_time_delay_s, Some(0.5));
        assert_eq!((c[0].matched, c[0].own_rule_differs), ("one", true));
        // Two damped pulses within the window: flagged, not compared.
        let two = record(vec![p(3.0, 4.6), p(2.0, 5.5)], 0);
        let c = compare(&[(1, 2)], &[two], &[Some(p(4.0, 5.0))]);
        assert_eq!(
            (c[0].matched, c[0].in_window, c[0].peak_ratio),
            ("ambiguous", 2, None)
        );
        // No elastic pulse: nothing to compare.
        let one = record(vec![p(3.0, 4.6)], 0);
        let c = compare(&[(1, 2)], &[one], &[None]);
        assert_eq!((c[0].matched, c[0].peak_ratio), ("no reference", None));
    }
}
