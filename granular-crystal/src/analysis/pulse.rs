//! Leading-pulse analysis of sensor traces and the wave-front shape.
//!
//! Definitions (all on the magnitude `m(t) = |a(t)| = √(a_x² + a_y²)` of a sensor's acceleration):
//! * **Leading pulse**: the first local maximum of `m` (in time) that reaches at least
//!   [`LEAD_FRACTION`] of the largest `m` in the record. Smaller earlier bumps (precursors, ripples)
//!   are passed over; later, larger reflections do not hide an earlier distinct pulse.
//! * **Peak acceleration** and **peak time**: that maximum refined by a parabola through the
//!   sample and its two neighbours (removes most of the sampling error of a discrete record).
//! * **Arrival time**: on the leading pulse's rising edge, the last time before the peak at which
//!   `m` crosses [`ARRIVAL_FRACTION`] of the peak, linearly interpolated between samples.
//!
//! Wave-front shape along X1, from the leading-pulse peaks `p(Y)` of the X8 column (the paper's
//! X1 sensor line, Fig. 4), each row averaged with its mirror row. With `c` the centre row
//! (`Y = ny/2`, X8Y10 on 20 × 20), `e = c − 6` (X8Y4) and `h = c − 3` (X8Y7):
//! * `r_max = max_{e ≤ Y < c} p(Y)/p(c)`, `r_mid = p(h)/p(c)`, `r_edge = p(e)/p(c)`;
//! * **squared** if `r_edge > 1` (the paper: "the largest amplitudes are now located close to the
//!   crystal edges and the smallest amplitudes at the center");
//! * else **directional** if `r_mid < 0.25` (the central rows dominate; three rows out the
//!   amplitude is below a quarter);
//! * else **circular** if `r_edge ≥ 0.5` (comparable amplitudes across the line);
//! * else **triangular** (a gradual decrease from the centre towards the edges).
//!
//! The thresholds follow the paper's verbal descriptions. (A first version called a front squared
//! when *any* off-centre row exceeded the centre by 10 % (`r_max > 1.1`); that is not the paper's
//! criterion and it would call the ideal steel–steel crystal squared, `r_max` = 1.18, because rows
//! Y8–Y9 peak above Y10. `r_max` is still reported.)
//!
//! The leading pulse itself is the library's ([`dem_core::pulse`], for any non-negative series),
//! chosen by a rule ([`dem_core::pulse::Leading`]: the paper's by default, or the first distinct
//! pulse above a threshold) that also reports what it passed over; this module adds the
//! crystal's floor ([`LEAD_FLOOR`]), a run's records ([`PulseRecords`]), the pairing of two
//! runs' pulses by time ([`Paired`]) and the front shape.
pub use dem_core::pulse::{
    ARRIVAL_FRACTION, LEAD_FRACTION, LOOKAHEAD, Leading, MATCH_WINDOW, Pulse, PulseRecord, Taken,
    TimeMatch, leading_pulse, leading_pulse_in_box, magnitude, match_by_time, match_window,
};
use serde::Serialize;

/// Every pulse record of a crystal run: the sensors (in the scene's order) and the profile
/// lines (X8 column, mid row, diagonal), as [`crate::run::crystal`] records them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PulseRecords {
    /// Per sensor.
    pub sensors: Vec<PulseRecord>,
    /// The X8 column, rows 1..=ny.
    pub column: Vec<PulseRecord>,
    /// The mid row, X = 1..=nx.
    pub row: Vec<PulseRecord>,
    /// The diagonal.
    pub diagonal: Vec<PulseRecord>,
}

/// The rule that pairs two runs' pulses, as the outputs state it.
pub const MATCH_RULE: &str = "the compared run's distinct pulse (or its taken one) nearest in peak time to the reference run's taken pulse, within one rise time (peak time - arrival time) of it; none in that window, or a second one less than twice as far as the nearest: not paired (flagged)";

/// A compared run's pulse paired by time with a reference run's pulse at the same position
/// (damped against elastic, a member against the ideal, dt against dt/2): the same physical
/// pulse, not the rule re-run on each record.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Paired {
    /// The paired pulse (`None` when there is no reference, or no or several candidates).
    pub pulse: Option<Pulse>,
    /// `"one"`, `"none"`, `"ambiguous"` or `"no reference"`.
    pub matched: &'static str,
    /// How many candidates peaked in the window.
    pub in_window: usize,
    /// Whether the paired pulse is not the one the compared run's own rule took.
    pub differs_from_own: bool,
}

impl Paired {
    /// Pairs `record`'s pulses with `reference` ([`match_by_time`]).
    pub fn of(reference: Option<Pulse>, record: &PulseRecord) -> Paired {
        let Some(r) = reference else {
            return Paired {
                pulse: None,
                matched: "no reference",
                in_window: 0,
                differs_from_own: false,
            };
        };
        let m = match_by_time(&r, &record.candidates());
        let in_window = match &m {
            TimeMatch::One { .. } => 1,
            TimeMatch::None => 0,
            TimeMatch::Ambiguous { peak_times } => peak_times.len(),
        };
        let pulse = m.pulse();
        Paired {
            pulse,
            matched: m.name(),
            in_window,
            differs_from_own: pulse.is_some() && pulse != record.pulse(),
        }
    }
}

/// [`leading_pulse_in_box`]'s floor in the crystal runs, as a fraction of the striker's peak
/// acceleration in a binary collision with one edge sphere.
pub const LEAD_FLOOR: f64 = 1e-3;

/// The wave-front classes of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FrontShape {
    /// Central rows dominate.
    Directional,
    /// Gradual decrease from the centre.
    Triangular,
    /// Comparable amplitudes.
    Circular,
    /// Edges larger than the centre.
    Squared,
    /// Not enough rows or no pulse at the centre.
    Undetermined,
}

impl FrontShape {
    /// The name.
    pub fn name(self) -> &'static str {
        match self {
            FrontShape::Directional => "directional",
            FrontShape::Triangular => "triangular",
            FrontShape::Circular => "circular",
            FrontShape::Squared => "squared",
            FrontShape::Undetermined => "undetermined",
        }
    }
}

/// The metric behind a front-shape decision.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrontMetric {
    /// The decision.
    pub shape: FrontShape,
    /// Largest off-centre peak over the centre peak (rows `e..c`).
    pub r_max: f64,
    /// Peak three rows out over the centre peak.
    pub r_mid: f64,
    /// Peak six rows out over the centre peak.
    pub r_edge: f64,
    /// Rows used: centre, mid, edge (1-based).
    pub rows: [usize; 3],
    /// Coefficient of determination of a straight-line fit of `p(Y)/p(c)` over rows `e..=c`
    /// (information only: near 1 for a linear, triangular decay).
    pub linearity_r2: f64,
}

/// Classifies the front from the X8 column peaks `p[Y−1]`, `Y = 1..=ny`.
pub fn front_shape(p: &[f64]) -> FrontMetric {
    let ny = p.len();
    let c = ny / 2;
    let undetermined = FrontMetric {
        shape: FrontShape::Undetermined,
        r_max: f64::NAN,
        r_mid: f64::NAN,
        r_edge: f64::NAN,
        rows: [c, 0, 0],
        linearity_r2: f64::NAN,
    };
    if ny < 4 {
        return undetermined;
    }
    // Row Y averaged with its mirror row ny + 1 − Y.
    let sym = |y: usize| 0.5 * (p[y - 1] + p[ny - y]);
    let e = if c > 6 { c - 6 } else { 1 };
    let h = c - (c - e).div_ceil(2);
    let pc = sym(c);
    if !(pc > 0.0 && pc.is_finite()) {
        return undetermined;
    }
    let r = |y: usize| sym(y) / pc;
    let r_max = (e..c).map(r).fold(0.0, f64::max);
    let (r_mid, r_edge) = (r(h), r(e));
    let shape = if r_edge > 1.0 {
        FrontShape::Squared
    } else if r_mid < 0.25 {
        FrontShape::Directional
    } else if r_edge >= 0.5 {
        FrontShape::Circular
    } else {
        FrontShape::Triangular
    };
    let xs: Vec<f64> = (e..=c).map(|y| y as f64).collect();
    let ys: Vec<f64> = (e..=c).map(r).collect();
    FrontMetric {
        shape,
        r_max,
        r_mid,
        r_edge,
        rows: [c, h, e],
        linearity_r2: r_squared(&xs, &ys),
    }
}

fn r_squared(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let syy: f64 = y.iter().map(|b| (b - my).powi(2)).sum();
    if sxx == 0.0 || syy == 0.0 {
        return f64::NAN;
    }
    sxy * sxy / (sxx * syy)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn front_classes() {
        let col = |f: &dyn Fn(f64) -> f64| -> Vec<f64> {
            (1..=20).map(|y| f((y as f64 - 10.5).abs() - 0.5)).collect()
        };
        assert_eq!(
            front_shape(&col(&|d| (-d).exp() * 10.0)).shape,
            FrontShape::Directional
        );
        // r_edge = 0.28, r_mid = 0.64: well inside the triangular class.
        assert_eq!(
            front_shape(&col(&|d| 1.0 - 0.12 * d)).shape,
            FrontShape::Triangular
        );
        assert_eq!(
            front_shape(&col(&|d| 1.0 - 0.02 * d)).shape,
            FrontShape::Circular
        );
        assert_eq!(
            front_shape(&col(&|d| 1.0 + 0.1 * d)).shape,
            FrontShape::Squared
        );
        assert!((front_shape(&col(&|d| 1.0 - 0.1 * d)).linearity_r2 - 1.0).abs() < 1e-12);
    }

    /// Fewer than four rows cannot be classified; four can (centre row 2, edge and mid row 1).
    #[test]
    fn smallest_column() {
        assert_eq!(front_shape(&[1.0; 3]).shape, FrontShape::Undetermined);
        let four = front_shape(&[0.6, 1.0, 1.0, 0.6]);
        assert_eq!(four.rows, [2, 1, 1]);
        assert_eq!(four.shape, FrontShape::Circular, "{four:?}");
        // Twelve rows: the edge row is six out only from a centre row beyond 6 (here row 1).
        let twelve = front_shape(&[1.0; 12]);
        assert_eq!(twelve.rows, [6, 3, 1]);
        let fourteen = front_shape(&[1.0; 14]);
        assert_eq!(fourteen.rows, [7, 4, 1]);
    }

    /// The rules at exactly their thresholds, as documented (`r_edge > 1` squared, `r_mid <
    /// 0.25` directional, `r_edge ≥ 0.5` circular), and a column without a finite, positive
    /// centre.
    #[test]
    fn front_shape_ties_and_a_silent_centre() {
        let exact = |centre: f64, mid: f64, edge: f64| {
            let mut p = vec![0.7; 20];
            (p[9], p[10], p[6], p[13], p[3], p[16]) = (centre, centre, mid, mid, edge, edge);
            front_shape(&p)
        };
        assert_eq!(exact(1.0, 0.25, 0.1).shape, FrontShape::Triangular);
        assert_eq!(exact(1.0, 0.8, 1.0).shape, FrontShape::Circular);
        assert_eq!(exact(1.0, 0.8, 0.5).shape, FrontShape::Circular);
        assert_eq!(exact(0.0, 0.8, 0.5).shape, FrontShape::Undetermined);
        assert_eq!(
            exact(f64::INFINITY, 0.8, 0.5).shape,
            FrontShape::Undetermined
        );
    }

    /// A 20-row column with the centre rows (10, 11) at 1, rows 7 and 14 (three out) at `mid`,
    /// rows 4 and 17 (six out) at `edge`, the others interpolated.
    fn column_with(mid: f64, edge: f64) -> Vec<f64> {
        let at = |d: usize| -> f64 {
            // d = rows away from the centre pair: 0 at rows 10/11, 3 at 7/14, 6 at 4/17.
            match d {
                0..=3 => 1.0 + (mid - 1.0) * d as f64 / 3.0,
                _ => mid + (edge - mid) * (d as f64 - 3.0) / 3.0,
            }
        };
        (1..=20usize)
            .map(|y| at(if y <= 10 { 10 - y } else { y - 11 }))
            .collect()
    }

    /// Every front-shape threshold from both sides, 4–6 % away from it, so that moving any of
    /// them by 10 % changes one of these decisions.
    #[test]
    fn front_shape_thresholds_decide_on_both_sides() {
        let cases = [
            // r_edge > 1: squared.
            (0.9, 1.04, FrontShape::Squared),
            (0.9, 0.96, FrontShape::Circular),
            // r_mid < 0.25: directional.
            (0.235, 0.1, FrontShape::Directional),
            (0.265, 0.1, FrontShape::Triangular),
            // r_edge >= 0.5: circular.
            (0.7, 0.53, FrontShape::Circular),
            (0.7, 0.47, FrontShape::Triangular),
        ];
        for (mid, edge, shape) in cases {
            let m = front_shape(&column_with(mid, edge));
            assert_eq!(m.rows, [10, 7, 4]);
            assert!(
                (m.r_mid - mid).abs() < 1e-12 && (m.r_edge - edge).abs() < 1e-12,
                "{m:?}"
            );
            assert_eq!(m.shape, shape, "r_mid {mid}, r_edge {edge}");
        }
    }
}
