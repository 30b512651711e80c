//! How close a classified point is to a boundary of the map: every threshold of
//! [`crate::analysis::regime::decide`] that the point's metrics were tested against, with the
//! factor by which the metric clears (or misses) it, and the nearest regime and shape tests.
use crate::analysis::regime::{
    CONVEX_MIN, Classification, DIAMOND_MAX_RATIO, DIRECTIONAL_AXIS_SHARE, DISTINCT_LEAD,
    FrontShape, Metrics, Regime, SQUARE_MIN_RATIO,
};
use serde::Serialize;

/// One threshold test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Margin {
    /// The metric (a field of [`Metrics`]).
    pub metric: &'static str,
    /// Its value.
    pub value: f64,
    /// The rule's threshold.
    pub threshold: f64,
    /// What holding the rule means, e.g. `"directional if >= 0.8"`.
    pub rule: &'static str,
    /// Whether the rule holds (`value >= threshold`, or `<=` for the diamond rule).
    pub holds: bool,
    /// `value / threshold`: how far the point is from flipping this test, as a factor (1: on
    /// the boundary). The map's axes are logarithmic, so factors, not differences.
    pub factor: f64,
}

impl Margin {
    fn new(metric: &'static str, value: f64, threshold: f64, rule: &'static str, le: bool) -> Self {
        Margin {
            metric,
            value,
            threshold,
            rule,
            holds: if le {
                value <= threshold
            } else {
                value >= threshold
            },
            factor: value / threshold,
        }
    }

    /// Distance from the boundary in log terms (`|ln factor|`; infinite for a zero metric).
    pub fn distance(&self) -> f64 {
        self.factor.ln().abs()
    }

    /// `axis_share 0.912 >= 0.8 (directional if >= 0.8): clears by x1.14`.
    pub fn describe(&self) -> String {
        let (op, verb) = if self.holds {
            (if self.rule.contains("<=") { "<=" } else { ">=" }, "clears")
        } else {
            (if self.rule.contains("<=") { ">" } else { "<" }, "misses")
        };
        let f = if self.factor >= 1.0 {
            self.factor
        } else {
            1.0 / self.factor
        };
        format!(
            "{} {:.3} {op} {} ({}): {verb} by x{f:.2}",
            self.metric, self.value, self.threshold, self.rule
        )
    }
}

/// The tests behind `c`'s regime and shape, in the order `decide` makes them (a directional
/// point's shape is `cross` by definition, so it has no shape test).
pub fn margins(c: &Classification) -> Vec<Margin> {
    let m: &Metrics = &c.metrics;
    let mut out = vec![Margin::new(
        "axis_share",
        m.axis_share,
        DIRECTIONAL_AXIS_SHARE,
        "directional if >= 0.8",
        false,
    )];
    if c.regime == Regime::Directional {
        return out;
    }
    out.push(Margin::new(
        "lead_over_trough",
        m.lead_over_trough,
        DISTINCT_LEAD,
        "pulsed needs >= 20",
        false,
    ));
    out.push(Margin::new(
        "convexity",
        m.convexity,
        CONVEX_MIN,
        "pulsed needs >= 0.9",
        false,
    ));
    out.push(Margin::new(
        "reach_ratio",
        m.reach_ratio,
        SQUARE_MIN_RATIO,
        "square if >= 1.2",
        false,
    ));
    out.push(Margin::new(
        "reach_ratio",
        m.reach_ratio,
        DIAMOND_MAX_RATIO,
        "diamond if <= 0.85",
        true,
    ));
    out
}

/// The regime test nearest to flipping the regime. A transitional point becomes pulsed only
/// when *both* pulsed tests hold: a test it already passes is no boundary, and with both
/// failing the distance is the larger of the two.
pub fn nearest_regime(c: &Classification) -> Margin {
    let all = margins(c);
    let mut regime: Vec<Margin> = all
        .iter()
        .copied()
        .filter(|m| !m.metric.starts_with("reach"))
        .collect();
    if c.regime == Regime::Transitional {
        let far = regime[1..]
            .iter()
            .copied()
            .filter(|m| !m.holds)
            .max_by(|a, b| a.distance().total_cmp(&b.distance()));
        regime = std::iter::once(regime[0]).chain(far).collect();
    }
    regime
        .into_iter()
        .min_by(|a, b| a.distance().total_cmp(&b.distance()))
        .expect("the axis-share test is always made")
}

/// The shape test nearest to flipping the front's shape (`None` for a directional point,
/// whose front is a cross by definition).
pub fn nearest_shape(c: &Classification) -> Option<Margin> {
    if c.shape == FrontShape::Cross {
        return None;
    }
    margins(c)
        .into_iter()
        .filter(|m| m.metric.starts_with("reach"))
        .min_by(|a, b| a.distance().total_cmp(&b.distance()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::regime::decide;

    fn metrics(axis_share: f64, lot: f64, convexity: f64, reach_ratio: f64) -> Metrics {
        Metrics {
            max_force_n: 1.0,
            reach_axis: 10.0,
            reach_diagonal: 10.0 * reach_ratio,
            reach_ratio,
            lead_axis_n: 1.0,
            lead_diagonal_n: 1.0,
            trough_axis_n: 0.1,
            trough_diagonal_n: 0.1,
            axis_share,
            lead_over_trough: lot,
            convexity,
        }
    }

    fn classified(m: Metrics) -> Classification {
        let (regime, shape) = decide(&m);
        Classification {
            regime,
            shape,
            metrics: m,
        }
    }

    /// A metric moved 1 % past the nearest regime threshold, or the nearest shape threshold,
    /// flips the classification.
    #[test]
    fn nearest_threshold_is_the_one_that_flips() {
        for m in [
            metrics(0.85, 5.0, 0.95, 1.0),
            metrics(0.5, 30.0, 0.95, 1.0),
            metrics(0.5, 30.0, 0.95, 1.1),
            metrics(0.5, 5.0, 0.5, 0.9),
            metrics(0.5, 18.0, 0.95, 0.7),
            metrics(0.79, 100.0, 0.99, 1.3),
        ] {
            let c = classified(m);
            for n in std::iter::once(nearest_regime(&c)).chain(nearest_shape(&c)) {
                let mut moved = m;
                let target = if n.factor >= 1.0 {
                    n.threshold * 0.99
                } else {
                    n.threshold * 1.01
                };
                match n.metric {
                    "axis_share" => moved.axis_share = target,
                    "lead_over_trough" => moved.lead_over_trough = target,
                    "convexity" => moved.convexity = target,
                    "reach_ratio" => moved.reach_ratio = target,
                    _ => unreachable!(),
                }
                // Crossing into pulsed needs the other pulsed test to hold too.
                if c.regime == Regime::Transitional && n.metric == "lead_over_trough" {
                    moved.convexity = moved.convexity.max(CONVEX_MIN);
                }
                if c.regime == Regime::Transitional && n.metric == "convexity" {
                    moved.lead_over_trough = moved.lead_over_trough.max(DISTINCT_LEAD);
                }
                let after = classified(moved);
                assert_ne!(
                    (after.regime, after.shape),
                    (c.regime, c.shape),
                    "{m:?}: nearest {n:?} did not flip"
                );
            }
            assert_eq!(margins(&c)[0].holds, c.regime == Regime::Directional);
        }
    }
}
