//! Axis scales: linear, or base-10 logarithmic for quantities that span decades.
//!
//! Every chart axis is an [`AxisCoord`]: a plotters coordinate that either is plotters' own
//! linear `f64` coordinate (so linear charts draw exactly as they always did) or maps
//! `log10(v)` linearly and puts its ticks at powers of ten. Data stay in their own units on
//! both; only the mapping and the tick labels differ.

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::VizError;
use crate::style::{Sc, TickFormat, de, padded_range, superscript};

/// How a chart axis maps data values to positions; set per axis on [`Axes`](crate::Axes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scale {
    /// Equal distances for equal differences (the default).
    #[default]
    Linear,
    /// Base-10 logarithmic: equal distances for equal ratios. Every value drawn on such an
    /// axis must be > 0 (anything else is a [`VizError::NonPositiveOnLogAxis`]). Ticks are
    /// labelled as powers of ten (`10⁻³`, `10⁰`, `10²`; every second or third power when
    /// there are many decades), with `2×10ⁿ` and `5×10ⁿ` labels too when the axis spans less
    /// than two decades; light grid lines mark the unlabelled 2…9 × 10ⁿ.
    Log,
}

/// A log axis is widened to at least this many decades, so that it always has two labels.
const MIN_DECADES: f64 = 0.7;

/// Below this many decades the 2× and 5× ticks are labelled as well.
const LABEL_MANTISSAS_BELOW: f64 = 2.0;

impl Scale {
    /// The value in the axis' linear space: `v` itself or `log10(v)`.
    pub(crate) fn fwd(self, v: f64) -> f64 {
        match self {
            Scale::Linear => v,
            Scale::Log => v.log10(),
        }
    }

    /// Inverse of [`fwd`](Self::fwd).
    pub(crate) fn inv(self, t: f64) -> f64 {
        match self {
            Scale::Linear => t,
            Scale::Log => 10f64.powf(t),
        }
    }

    /// The axis range for data spanning `lo..=hi`: padded by `pad` of the span (of the
    /// decades spanned, on a log axis); a zero span is widened so the axis is drawable.
    /// On a log axis `lo` must be > 0.
    pub(crate) fn padded(self, lo: f64, hi: f64, pad: f64) -> (f64, f64) {
        match self {
            Scale::Linear => padded_range(lo, hi, pad),
            Scale::Log => {
                let (a, b) = (lo.log10(), hi.log10());
                let span = b - a;
                let (mut a, mut b) = if span > 0.0 {
                    (a - pad * span, b + pad * span)
                } else {
                    (a, b)
                };
                if b - a < MIN_DECADES {
                    let mid = 0.5 * (a + b);
                    a = mid - 0.5 * MIN_DECADES;
                    b = mid + 0.5 * MIN_DECADES;
                }
                (10f64.powf(a), 10f64.powf(b))
            }
        }
    }

    /// Checks that every value can be drawn on this scale (finite values are checked
    /// elsewhere): on a log axis each must be > 0. `what` names the slice in the error.
    pub(crate) fn check(self, what: &str, values: &[f64]) -> Result<(), VizError> {
        if self == Scale::Log
            && let Some(index) = values.iter().position(|&v| v <= 0.0)
        {
            return Err(VizError::NonPositiveOnLogAxis {
                what: what.to_string(),
                index,
                value: values[index],
            });
        }
        Ok(())
    }
}

/// The ticks of a log axis: the labelled ones and the light (unlabelled) grid positions.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LogTicks {
    /// Labelled tick values, ascending.
    pub labelled: Vec<f64>,
    /// Unlabelled grid values, ascending.
    pub minor: Vec<f64>,
    /// Label as plain decimals (`20`, `0.05`) rather than powers of ten: set when the axis
    /// spans less than two decades and every label lies in 10⁻³ … 10⁵ (the range where a
    /// linear axis prints plain numbers too).
    pub plain: bool,
}

/// `m × 10^k` for the tick value `v` (mantissa rounded to an integer 1…9).
fn split(v: f64) -> (u32, i32) {
    let k = (v.log10() + 1e-9).floor() as i32;
    let m = (v / 10f64.powi(k)).round().clamp(1.0, 9.0) as u32;
    (m, k)
}

/// A tick value `m × 10ᵏ` as a plain decimal with just its digits (`20`, `0.05`).
pub(crate) fn plain_label(v: f64) -> String {
    if !(v.is_finite() && v > 0.0) {
        return String::new();
    }
    let (_, k) = split(v);
    format!("{v:.decimals$}", decimals = (-k).max(0) as usize)
}

/// The tick label of a log axis at `v`: `10ᵏ` for powers of ten, `m×10ᵏ` otherwise.
pub(crate) fn log_label(v: f64) -> String {
    if !(v.is_finite() && v > 0.0) {
        return String::new();
    }
    let (m, k) = split(v);
    if m == 1 {
        format!("10{}", superscript(k))
    } else {
        format!("{m}×10{}", superscript(k))
    }
}

/// Ticks of a log axis over `lo..hi` (both > 0) with at most `max_labels` labels.
///
/// * Two decades or more: the powers of ten are labelled (every `s`-th one, `s` the smallest
///   step that keeps to `max_labels`, counted from 10⁰); the other powers are light lines,
///   and so are 2…9 × 10ᵏ when every power is labelled.
/// * Less than two decades: 1, 2 and 5 × 10ᵏ are labelled (3 × 10ᵏ too if that gives fewer
///   than four labels, all of 1…9 × 10ᵏ if still fewer, thinned so that neighbours stay
///   apart), the rest of 1…9 × 10ᵏ are light lines. Such labels are plain decimals (`20`,
///   `0.05`) when they all lie in 10⁻³ … 10⁵.
///
/// An axis that cannot be a log axis (`lo <= 0`, not finite, or `hi <= lo`: never after
/// validation) gets no ticks rather than a loop over every `i32` decade.
pub(crate) fn log_ticks(lo: f64, hi: f64, max_labels: usize) -> LogTicks {
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return LogTicks {
            labelled: Vec::new(),
            minor: Vec::new(),
            plain: false,
        };
    }
    let max_labels = max_labels.max(2);
    let (a, b) = (lo.log10(), hi.log10());
    let eps = 1e-9;
    let inside = |v: f64| v.log10() >= a - eps && v.log10() <= b + eps;
    let (k0, k1) = ((a - eps).ceil() as i32, (b + eps).floor() as i32);
    // 1…9 × 10ᵏ over every decade touching the axis.
    let all: Vec<f64> = ((a - eps).floor() as i32..=k1)
        .flat_map(|k| (1..=9).map(move |m| m as f64 * 10f64.powi(k)))
        .filter(|&v| inside(v))
        .collect();
    let span = b - a;
    if span >= LABEL_MANTISSAS_BELOW {
        let decades: Vec<i32> = (k0..=k1).collect();
        let mut s = 1;
        while decades.iter().filter(|k| k.rem_euclid(s) == 0).count() > max_labels {
            s += 1;
        }
        let labelled: Vec<f64> = decades
            .iter()
            .filter(|k| k.rem_euclid(s) == 0)
            .map(|&k| 10f64.powi(k))
            .collect();
        let minor: Vec<f64> = if s == 1 {
            all.iter().copied().filter(|&v| split(v).0 != 1).collect()
        } else {
            decades
                .iter()
                .filter(|k| k.rem_euclid(s) != 0)
                .map(|&k| 10f64.powi(k))
                .collect()
        };
        return LogTicks {
            labelled,
            minor,
            plain: false,
        };
    }
    let priority = |v: f64| match split(v).0 {
        1 => 0,
        2 | 5 => 1,
        3 => 2,
        _ => 3,
    };
    let tier = |p: u32| -> Vec<f64> { all.iter().copied().filter(|&v| priority(v) <= p).collect() };
    let mut cand = tier(1);
    if cand.len() < 4 {
        cand = tier(2);
    }
    if cand.len() < 4 {
        cand = tier(3);
    }
    // Greedy by priority: a label is kept if it is far enough (in decades) from every kept one.
    cand.sort_by(|&x, &y| priority(x).cmp(&priority(y)).then(x.total_cmp(&y)));
    let min_gap = 0.6 * span / max_labels as f64;
    let mut labelled: Vec<f64> = Vec::new();
    for v in cand {
        if labelled
            .iter()
            .all(|&w| (v.log10() - w.log10()).abs() >= min_gap - eps)
        {
            labelled.push(v);
        }
    }
    labelled.sort_by(f64::total_cmp);
    let minor = all
        .into_iter()
        .filter(|v| !labelled.iter().any(|w| (w / v - 1.0).abs() < 1e-9))
        .collect();
    let plain = labelled.iter().all(|v| (1e-3..1e5).contains(v));
    LogTicks {
        labelled,
        minor,
        plain,
    }
}

/// One chart axis: plotters' linear coordinate, or a log one with [`log_ticks`].
#[derive(Clone)]
pub(crate) struct AxisCoord {
    scale: Scale,
    lo: f64,
    hi: f64,
    /// Linear map of the axis' linear space (`v`, or `log10 v`).
    lin: RangedCoordf64,
    /// Ticks of a log axis (`None` when linear).
    ticks: Option<LogTicks>,
    /// Labels plotters is asked for (linear) or at most (log).
    n_labels: usize,
}

impl AxisCoord {
    /// The axis `lo..hi` (> 0 on a log axis) with about `n_labels` labels.
    pub(crate) fn new(scale: Scale, lo: f64, hi: f64, n_labels: usize) -> Self {
        let lin = (scale.fwd(lo)..scale.fwd(hi)).into();
        let ticks = (scale == Scale::Log).then(|| log_ticks(lo, hi, n_labels));
        Self {
            scale,
            lo,
            hi,
            lin,
            ticks,
            n_labels,
        }
    }

    /// Position of `v` along the axis as a fraction of its length (0 at `lo`, 1 at `hi`).
    #[cfg(test)]
    pub(crate) fn frac(&self, v: f64) -> f64 {
        let (a, b) = (self.scale.fwd(self.lo), self.scale.fwd(self.hi));
        (self.scale.fwd(v) - a) / (b - a)
    }

    /// The labelled tick values.
    pub(crate) fn labelled(&self) -> Vec<f64> {
        match &self.ticks {
            Some(t) => t.labelled.clone(),
            None => self.lin.key_points(self.n_labels),
        }
    }

    /// The unlabelled ticks of a log axis (none on a linear one).
    pub(crate) fn minor(&self) -> &[f64] {
        self.ticks.as_ref().map_or(&[], |t| &t.minor)
    }

    /// The shared-exponent format of a linear axis (`None` on a log axis, whose labels
    /// carry their own powers of ten).
    pub(crate) fn tick_format(&self) -> Option<TickFormat> {
        (self.scale == Scale::Linear).then(|| TickFormat::new(self.lo, self.hi, self.n_labels))
    }

    /// The label function of this axis' ticks.
    pub(crate) fn formatter(&self) -> impl Fn(&f64) -> String + use<> {
        let linear = self.tick_format();
        let plain = self.ticks.as_ref().is_some_and(|t| t.plain);
        move |v: &f64| match &linear {
            Some(f) => f.label(*v),
            None if plain => plain_label(*v),
            None => log_label(*v),
        }
    }
}

/// Short outward tick marks at the unlabelled ticks of the log axes of `chart` (x along
/// the bottom, y along the left), so the uneven spacing of 2…9 × 10ᵏ shows on the axis
/// itself, not only in the faint grid.
pub(crate) fn draw_minor_ticks<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &ChartContext<'_, DB, Cartesian2d<AxisCoord, AxisCoord>>,
    sc: Sc,
) -> Result<(), String> {
    let (xc, yc) = (chart.x_range(), chart.y_range());
    let (xs, ys) = {
        let spec = chart.plotting_area().as_coord_spec();
        (
            spec.x_spec().minor().to_vec(),
            spec.y_spec().minor().to_vec(),
        )
    };
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let (bx, by) = root.get_base_pixel();
    let style = BLACK.stroke_width(sc.px(1));
    let len = sc.i(4);
    for v in xs {
        let x = chart.backend_coord(&(v, yc.start)).0 - bx;
        let y = yr.end - by;
        root.draw(&PathElement::new(vec![(x, y), (x, y + len)], style))
            .map_err(de)?;
    }
    for v in ys {
        let y = chart.backend_coord(&(xc.start, v)).1 - by;
        let x = xr.start - bx;
        root.draw(&PathElement::new(vec![(x - len, y), (x, y)], style))
            .map_err(de)?;
    }
    Ok(())
}

impl Ranged for AxisCoord {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let t = if self.scale == Scale::Log && *v <= 0.0 {
            // Never reached with validated data; keeps a stray value at the low end.
            f64::NEG_INFINITY
        } else {
            self.scale.fwd(*v)
        };
        self.lin.map(&t, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        match &self.ticks {
            None => self.lin.key_points(hint),
            Some(t) if hint.weight().allow_light_points() => t.minor.clone(),
            Some(t) => t.labelled.clone(),
        }
    }

    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(lo: f64, hi: f64, n: usize) -> Vec<String> {
        log_ticks(lo, hi, n)
            .labelled
            .into_iter()
            .map(log_label)
            .collect()
    }

    #[test]
    fn log_mapping_puts_powers_of_ten_at_equal_steps() {
        let ax = AxisCoord::new(Scale::Log, 1e-3, 1e2, 8);
        // Five decades on 1000 pixels: 10^k at (k + 3) / 5 of the way.
        for k in -3..=2 {
            let want = (k + 3) * 200;
            assert_eq!(ax.map(&10f64.powi(k), (0, 1000)), want, "10^{k}");
            assert!((ax.frac(10f64.powi(k)) - (k + 3) as f64 / 5.0).abs() < 1e-12);
        }
        // 2e-3 is log10(2) = 0.301 of a decade above 1e-3.
        assert_eq!(ax.map(&2e-3, (0, 1000)), 60);
        // Screen y runs downwards: plotters passes (bottom, top).
        assert_eq!(ax.map(&1e-3, (800, 0)), 800);
        assert_eq!(ax.map(&1e2, (800, 0)), 0);
        assert_eq!(ax.map(&1e0, (800, 0)), 320);
        // A linear axis is plotters' own.
        let lin = AxisCoord::new(Scale::Linear, 0.0, 10.0, 8);
        assert_eq!(lin.map(&2.5, (0, 1000)), 250);
    }

    #[test]
    fn log_tick_labels_are_powers_of_ten() {
        assert_eq!(
            labels(1e-3, 1e2, 8),
            ["10⁻³", "10⁻²", "10⁻¹", "10⁰", "10¹", "10²"]
        );
        // Padded ends that are not powers: only the powers inside are labelled.
        assert_eq!(labels(3e-4, 2e3, 10).len(), 7);
        // Many decades: every second (or third) power, counted from 10⁰.
        assert_eq!(
            labels(1e-12, 1e3, 8),
            [
                "10⁻¹²",
                "10⁻¹⁰",
                "10⁻⁸",
                "10⁻⁶",
                "10⁻⁴",
                "10⁻²",
                "10⁰",
                "10²"
            ]
        );
        let t = log_ticks(1e-12, 1e3, 8);
        assert!(t.minor.contains(&1e-11) && t.minor.contains(&1e3));
        // Every power labelled: light lines at 2…9 × 10ᵏ.
        let t = log_ticks(1e-3, 1e2, 8);
        assert_eq!(t.minor.len(), 5 * 8);
        assert!(t.minor.iter().any(|&v| (v / 3e-2 - 1.0).abs() < 1e-9));
    }

    #[test]
    fn short_log_ranges_label_2x_and_5x() {
        // 1.2 decades: 1-2-5 labels.
        assert_eq!(
            labels(0.015, 0.25, 8),
            ["2×10⁻²", "5×10⁻²", "10⁻¹", "2×10⁻¹"]
        );
        // Under half a decade: every integer mantissa that fits.
        assert_eq!(
            labels(3.0, 9.5, 8),
            [
                "3×10⁰", "4×10⁰", "5×10⁰", "6×10⁰", "7×10⁰", "8×10⁰", "9×10⁰"
            ]
        );
        // The unlabelled ones are light lines, none lost.
        let t = log_ticks(0.015, 0.25, 8);
        assert_eq!(t.labelled.len() + t.minor.len(), 8 + 2);
    }

    #[test]
    fn log_padding_and_degenerate_ranges() {
        let (lo, hi) = Scale::Log.padded(1e-3, 1e2, 0.1);
        assert!((lo.log10() + 3.5).abs() < 1e-12 && (hi.log10() - 2.5).abs() < 1e-12);
        // One value: widened to MIN_DECADES around it, still two labels.
        let (lo, hi) = Scale::Log.padded(3e-4, 3e-4, 0.1);
        assert!(((hi / lo).log10() - MIN_DECADES).abs() < 1e-9);
        assert!(log_ticks(lo, hi, 8).labelled.len() >= 2);
        // A range no log axis can have (only reachable without validation): no ticks, at once.
        assert!(log_ticks(0.0, 1.0, 8).labelled.is_empty());
        assert!(log_ticks(1.0, f64::INFINITY, 8).minor.is_empty());
    }

    #[test]
    fn non_positive_values_are_rejected_on_log_axes_only() {
        assert!(Scale::Linear.check("y", &[1.0, 0.0, -1.0]).is_ok());
        assert!(Scale::Log.check("y", &[1.0, 2e-9]).is_ok());
        match Scale::Log.check("series 'verlet' y", &[1.0, 0.0]) {
            Err(VizError::NonPositiveOnLogAxis { what, index, value }) => {
                assert_eq!((what.as_str(), index, value), ("series 'verlet' y", 1, 0.0));
            }
            other => panic!("{other:?}"),
        }
    }
}
