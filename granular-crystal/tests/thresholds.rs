//! Every classification threshold of the regime map, tested from both sides.
//!
//! Each case sits a few percent inside or outside one threshold, so that moving any threshold
//! by 10 % changes at least one decision here (each was planted once, ±10 %, and failed a case).
//! The rules are tested on their metrics (`decide`); the two thresholds that enter the metrics
//! themselves (the front level and the sector width) on synthetic force fields
//! (`classify_field`). The thresholds are the module's: axis share 0.8, distinct lead 20,
//! convexity 0.9, square ratio 1.2, diamond ratio 0.85, front level 0.01, sector half-width 15°.
use dem_core::Vec2;
use granular_crystal::analysis::regime::{FrontShape, Metrics, Regime, classify_field, decide};

/// Metrics of a clear pulsed, circular front; each case moves one of them.
fn pulsed_circular() -> Metrics {
    Metrics {
        max_force_n: 1.0,
        reach_axis: 10.0,
        reach_diagonal: 10.0,
        reach_ratio: 1.0,
        lead_axis_n: 0.5,
        lead_diagonal_n: 0.5,
        trough_axis_n: 0.01,
        trough_diagonal_n: 0.01,
        axis_share: 0.5,
        lead_over_trough: 50.0,
        convexity: 0.99,
    }
}

#[test]
fn regime_rules_decide_on_both_sides() {
    type Edit = fn(&mut Metrics);
    let cases: [(&str, Edit, Regime, FrontShape); 10] = [
        (
            "axis_share 0.83",
            |m| m.axis_share = 0.83,
            Regime::Directional,
            FrontShape::Cross,
        ),
        (
            "axis_share 0.77",
            |m| m.axis_share = 0.77,
            Regime::Pulsed,
            FrontShape::Circular,
        ),
        (
            "lead 21",
            |m| m.lead_over_trough = 21.0,
            Regime::Pulsed,
            FrontShape::Circular,
        ),
        (
            "lead 19",
            |m| m.lead_over_trough = 19.0,
            Regime::Transitional,
            FrontShape::Circular,
        ),
        (
            "convexity 0.93",
            |m| m.convexity = 0.93,
            Regime::Pulsed,
            FrontShape::Circular,
        ),
        (
            "convexity 0.87",
            |m| m.convexity = 0.87,
            Regime::Transitional,
            FrontShape::Circular,
        ),
        (
            "reach 1.24",
            |m| m.reach_ratio = 1.24,
            Regime::Pulsed,
            FrontShape::Square,
        ),
        (
            "reach 1.16",
            |m| m.reach_ratio = 1.16,
            Regime::Pulsed,
            FrontShape::Circular,
        ),
        (
            "reach 0.82",
            |m| m.reach_ratio = 0.82,
            Regime::Pulsed,
            FrontShape::Diamond,
        ),
        (
            "reach 0.88",
            |m| m.reach_ratio = 0.88,
            Regime::Pulsed,
            FrontShape::Circular,
        ),
    ];
    for (what, edit, regime, shape) in cases {
        let mut m = pulsed_circular();
        edit(&mut m);
        assert_eq!(decide(&m), (regime, shape), "{what}");
    }
}

/// A field on unit spacing: force 1 along both axes and both diagonals out to ρ = 10 (so the
/// two sectors are alike), plus the particles `extra` as `(ρ, φ degrees, force)`.
fn field(extra: &[(f64, f64, f64)]) -> (Vec<Vec2>, Vec<f64>) {
    let mut pts: Vec<(f64, f64, f64)> = Vec::new();
    for k in 3..=10 {
        for phi in [0.0, 45.0] {
            pts.push((k as f64 + 0.5, phi, 1.0));
        }
    }
    pts.extend_from_slice(extra);
    let pos = pts
        .iter()
        .map(|&(r, phi, _)| {
            let a = f64::to_radians(phi);
            Vec2::new(r * a.cos(), r * a.sin())
        })
        .collect();
    (pos, pts.iter().map(|p| p.2).collect())
}

#[test]
fn front_level_decides_on_both_sides() {
    // A faint particle ahead of the axis front at 5 % above or below the level.
    for (force, reach) in [(0.0105, 12.5), (0.0095, 10.5)] {
        let (pos, f) = field(&[(12.5, 0.0, force)]);
        let c = classify_field(1.0, &pos, &f);
        assert_eq!(
            c.metrics.reach_axis, reach,
            "force {force}: {:?}",
            c.metrics
        );
        assert_eq!(c.metrics.reach_diagonal, 10.5);
    }
}

#[test]
fn sector_width_decides_on_both_sides() {
    // A particle ahead of the front, 0.8° inside or outside the axis sector's edge (15°) ...
    for (phi, reach) in [(14.2, 12.5), (15.8, 10.5)] {
        let (pos, f) = field(&[(12.5, phi, 1.0)]);
        let c = classify_field(1.0, &pos, &f);
        assert_eq!(c.metrics.reach_axis, reach, "phi {phi}: {:?}", c.metrics);
        assert_eq!(c.metrics.reach_diagonal, 10.5, "phi {phi}");
    }
    // ... and the diagonal sector's (30°).
    for (phi, reach) in [(30.8, 12.5), (29.2, 10.5)] {
        let (pos, f) = field(&[(12.5, phi, 1.0)]);
        let c = classify_field(1.0, &pos, &f);
        assert_eq!(
            c.metrics.reach_diagonal, reach,
            "phi {phi}: {:?}",
            c.metrics
        );
        assert_eq!(c.metrics.reach_axis, 10.5, "phi {phi}");
    }
}
