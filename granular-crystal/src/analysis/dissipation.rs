//! What contact damping does to the leading pulse: peak ratios and arrival delays against the
//! elastic crystal along a line of positions, and the decay of a chain's leading pulse.
use crate::analysis::pulse::Pulse;
use serde::Serialize;

/// One position of a line, damped against elastic.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Compared {
    /// Column X, row Y (1-based).
    pub x: usize,
    /// Row Y.
    pub y: usize,
    /// Leading-pulse peak |a|, m/s² (damped run).
    pub peak_m_s2: Option<f64>,
    /// Peak over the elastic crystal's peak there.
    pub peak_ratio: Option<f64>,
    /// Arrival time minus the elastic crystal's arrival there, s.
    pub arrival_delay_s: Option<f64>,
}

/// Compares the pulses `damped` with `elastic` at the positions `at` (all three alike long).
pub fn compare(
    at: &[(usize, usize)],
    damped: &[Option<Pulse>],
    elastic: &[Option<Pulse>],
) -> Vec<Compared> {
    at.iter()
        .zip(damped.iter().zip(elastic))
        .map(|(&(x, y), (d, e))| Compared {
            x,
            y,
            peak_m_s2: d.map(|p| p.peak),
            peak_ratio: d.zip(*e).map(|(d, e)| d.peak / e.peak),
            arrival_delay_s: d.zip(*e).map(|(d, e)| d.arrival_time - e.arrival_time),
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
    /// Restitution.
    pub restitution: f64,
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
    /// Restitution.
    pub restitution: f64,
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
        let p = |peak, t| {
            Some(Pulse {
                peak,
                peak_time: t,
                arrival_time: t,
            })
        };
        let c = compare(&[(1, 2)], &[p(2.0, 5.0)], &[p(4.0, 3.0)]);
        assert_eq!(c[0].peak_ratio, Some(0.5));
        assert_eq!(c[0].arrival_delay_s, Some(2.0));
    }
}
