//! Line-type charts: plain lines with legend, profiles with markers and error bars/bands,
//! and vertically offset traces.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::HPos;

use crate::marks::{
    SAMPLE_SLOT, dashes, draw_hairline, draw_line, draw_markers, legend_sample, look,
};
use crate::scale::{AxisCoord, Scale, draw_minor_ticks};
use crate::style::{
    Figure, LABEL_PX, LEGEND_PX, LINE_FIG, Sc, TICK_PX, TITLE_PX, de, draw_axis_labels,
    draw_exponents, draw_rich, plain_text, render, rich_width, series_color, text_width,
    title_strip,
};
use crate::{Axes, Series, VizError, check_finite, check_len, check_series_on};

/// Lower and upper bounds of a series' uncertainty, in the same units as its `y`
/// (absolute values, e.g. mean − std and mean + std, or min and max over realizations).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ErrorBand {
    /// Lower bound at each `x` of the series; must be ≤ `upper`.
    pub lower: Vec<f64>,
    /// Upper bound at each `x` of the series.
    pub upper: Vec<f64>,
}

/// How [`profile_plot_with_errors`] draws an [`ErrorBand`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ErrorStyle {
    /// A vertical bar with caps at each point.
    #[default]
    Bars,
    /// A translucent shaded band between the bounds.
    Band,
}

/// Writes `<stem>.svg` and `<stem>.png`; returns both paths. Lines with legend.
///
/// Series with an empty label are drawn but get no legend entry. The legend goes to the
/// corner of the plot with the fewest data points.
///
/// Each series has its own colour; every series after the first is drawn dashed (its own
/// pattern) over a hairline of its colour, so a series identical to an earlier one still
/// shows (the legend samples are drawn the same way). Either axis may be logarithmic
/// ([`Axes::x_scale`], [`Axes::y_scale`]); every value on a log axis must then be > 0
/// ([`VizError::NonPositiveOnLogAxis`] otherwise).
pub fn line_plot(stem: &Path, axes: &Axes, series: &[Series]) -> Result<Vec<PathBuf>, VizError> {
    check_series_on(series, axes)?;
    render(stem, &LineFigure::new(axes, series, Kind::Lines))
}

/// Line plot with markers and optional error bars/bands (for peak acceleration vs position
/// along a line). With `markers == false` this is [`line_plot`].
///
/// Series `k` gets its own marker shape (circle, square, triangle, diamond, …) as well as
/// its own colour and line (see [`line_plot`]); the first series' markers are filled, later
/// ones are outlines, so coinciding series all stay visible. Log axes as in [`line_plot`].
pub fn profile_plot(
    stem: &Path,
    axes: &Axes,
    series: &[Series],
    markers: bool,
) -> Result<Vec<PathBuf>, VizError> {
    check_series_on(series, axes)?;
    render(
        stem,
        &LineFigure::new(
            axes,
            series,
            Kind::Profile {
                markers,
                errors: &[],
                style: ErrorStyle::Bars,
            },
        ),
    )
}

/// [`profile_plot`] with an uncertainty per series: `errors[k]` belongs to `series[k]`
/// (`None` for a series without one; `errors` may be shorter than `series`). On a log y axis
/// the bounds must be > 0 as well.
pub fn profile_plot_with_errors(
    stem: &Path,
    axes: &Axes,
    series: &[Series],
    errors: &[Option<ErrorBand>],
    style: ErrorStyle,
    markers: bool,
) -> Result<Vec<PathBuf>, VizError> {
    check_series_on(series, axes)?;
    check_errors(axes, series, errors)?;
    render(
        stem,
        &LineFigure::new(
            axes,
            series,
            Kind::Profile {
                markers,
                errors,
                style,
            },
        ),
    )
}

/// Checks that `errors` fit `series`: at most one per series, parallel to it, finite,
/// `lower <= upper`, and > 0 on a log y axis.
fn check_errors(
    axes: &Axes,
    series: &[Series],
    errors: &[Option<ErrorBand>],
) -> Result<(), VizError> {
    if errors.len() > series.len() {
        return Err(VizError::InvalidArgument {
            what: "errors.len()".into(),
            value: errors.len().to_string(),
            allowed: format!(
                "at most one error band per series ({} series)",
                series.len()
            ),
        });
    }
    for (k, band) in errors.iter().enumerate() {
        let Some(band) = band else { continue };
        let s = &series[k];
        let name = format!("error band of series '{}'", s.label);
        check_len(
            &format!("{name} lower"),
            band.lower.len(),
            s.x.len(),
            "the series x",
        )?;
        check_len(
            &format!("{name} upper"),
            band.upper.len(),
            s.x.len(),
            "the series x",
        )?;
        check_finite(&format!("{name} lower"), &band.lower)?;
        check_finite(&format!("{name} upper"), &band.upper)?;
        axes.y_scale.check(&format!("{name} lower"), &band.lower)?;
        axes.y_scale.check(&format!("{name} upper"), &band.upper)?;
        if let Some(i) = (0..band.lower.len()).find(|&i| band.lower[i] > band.upper[i]) {
            return Err(VizError::InvalidArgument {
                what: format!("{name} at index {i}"),
                value: format!("lower {} > upper {}", band.lower[i], band.upper[i]),
                allowed: "lower <= upper".into(),
            });
        }
    }
    Ok(())
}

/// Offset traces are shifted by adding `k * offset`, which only a linear y axis shows as a shift.
fn linear_y_for_offsets(axes: &Axes, function: &str) -> Result<(), VizError> {
    if axes.y_scale == Scale::Linear {
        return Ok(());
    }
    Err(VizError::InvalidArgument {
        what: format!("axes.y_scale of {function}"),
        value: format!("{:?}", axes.y_scale),
        allowed: "Scale::Linear (the traces are shifted by adding k * offset)".into(),
    })
}

/// Stacked traces, each shifted by k*offset (Fig. 7a style of the paper: acceleration–time
/// at several sensors), labelled at the right of each trace with its series label.
///
/// Trace `k` is drawn at `y + k * offset`; a thin grey baseline marks each `k * offset`, and
/// the y axis keeps its numeric ticks (as in the paper, where traces are "shifted by
/// 1000, 2000, 3000 m/s²"). A negative `offset` stacks downwards.
///
/// The traces are drawn solid (they never coincide). The x axis may be logarithmic; the
/// y axis must be linear, since the traces are shifted by adding `k * offset`.
pub fn offset_traces(
    stem: &Path,
    axes: &Axes,
    series: &[Series],
    offset: f64,
) -> Result<Vec<PathBuf>, VizError> {
    linear_y_for_offsets(axes, "offset_traces")?;
    check_series_on(series, axes)?;
    check_finite("offset", &[offset])?;
    render(
        stem,
        &LineFigure::new(
            axes,
            series,
            Kind::Offset {
                offset,
                members: &[],
            },
        ),
    )
}

/// [`offset_traces`] of an ensemble, as the paper's Fig. 7 draws one: trace `k` is the mean
/// over the members, drawn solid in its colour at `k * offset` and labelled at its right, over
/// `members[k]` (each member's trace at the same sensor) drawn as thin lines in a light tint of
/// that colour. `members` may be shorter than `means` (a trace without members).
pub fn offset_ensemble_traces(
    stem: &Path,
    axes: &Axes,
    means: &[Series],
    members: &[Vec<Series>],
    offset: f64,
) -> Result<Vec<PathBuf>, VizError> {
    if members.len() > means.len() {
        return Err(VizError::InvalidArgument {
            what: "members.len()".into(),
            value: members.len().to_string(),
            allowed: format!(
                "at most one set of members per mean ({} means)",
                means.len()
            ),
        });
    }
    linear_y_for_offsets(axes, "offset_ensemble_traces")?;
    check_series_on(means, axes)?;
    for m in members.iter().filter(|m| !m.is_empty()) {
        check_series_on(m, axes)?;
    }
    check_finite("offset", &[offset])?;
    render(
        stem,
        &LineFigure::new(axes, means, Kind::Offset { offset, members }),
    )
}

/// Prepares a polyline for drawing at the pixel mapping `to_px`.
///
/// * Points sharing a pixel column within a run are reduced to the first, lowest, highest
///   and last of them (min/max decimation): a 10⁵-sample trace draws exactly as before,
///   peaks included, at a fraction of the SVG size.
/// * Consecutive points on the same pixel are merged: plotters' thick-line rasteriser
///   divides by the segment length and sends zero-length segments off to the image edge.
/// * The path is split where it turns back by more than ~100°, because the rasteriser's
///   mitre at such a vertex shoots far past the line.
///
/// Returns pieces of ≥ 2 points (a lone point becomes a zero-length piece of two copies so
/// it still shows).
pub(crate) fn drawable_pieces(
    pts: &[(f64, f64)],
    to_px: impl Fn(&(f64, f64)) -> (i32, i32),
) -> Vec<Vec<(f64, f64)>> {
    let px: Vec<(i32, i32)> = pts.iter().map(&to_px).collect();
    // 1. Min/max decimation per run of equal pixel columns.
    let mut keep: Vec<usize> = Vec::with_capacity(pts.len().min(8192));
    let mut i = 0;
    while i < pts.len() {
        let mut j = i;
        let (mut lo, mut hi) = (i, i);
        while j + 1 < pts.len() && px[j + 1].0 == px[i].0 {
            j += 1;
            if px[j].1 < px[lo].1 {
                lo = j;
            }
            if px[j].1 > px[hi].1 {
                hi = j;
            }
        }
        let mut run = [i, lo, hi, j];
        run.sort_unstable();
        for k in run {
            if keep.last() != Some(&k) {
                keep.push(k);
            }
        }
        i = j + 1;
    }
    // 2. Merge points on the same pixel.
    keep.dedup_by(|b, a| px[*a] == px[*b]);
    if keep.len() == 1 {
        return vec![vec![pts[keep[0]], pts[keep[0]]]];
    }
    // 3. Split at sharp reversals.
    let mut pieces = Vec::new();
    let mut cur = vec![pts[keep[0]]];
    for w in 1..keep.len() {
        let b = px[keep[w]];
        cur.push(pts[keep[w]]);
        if w + 1 < keep.len() {
            let a = px[keep[w - 1]];
            let c = px[keep[w + 1]];
            let (d1, d2) = ((b.0 - a.0, b.1 - a.1), (c.0 - b.0, c.1 - b.1));
            let dot = d1.0 as f64 * d2.0 as f64 + d1.1 as f64 * d2.1 as f64;
            let n = (d1.0 as f64).hypot(d1.1 as f64) * (d2.0 as f64).hypot(d2.1 as f64);
            if dot < -0.17 * n {
                pieces.push(std::mem::replace(&mut cur, vec![pts[keep[w]]]));
            }
        }
    }
    if cur.len() >= 2 {
        pieces.push(cur);
    }
    pieces
}

enum Kind<'a> {
    Lines,
    Profile {
        markers: bool,
        errors: &'a [Option<ErrorBand>],
        style: ErrorStyle,
    },
    Offset {
        offset: f64,
        /// Thin traces drawn under each offset trace (ensemble members).
        members: &'a [Vec<Series>],
    },
}

struct LineFigure<'a> {
    axes: &'a Axes,
    series: &'a [Series],
    kind: Kind<'a>,
    /// The x range shared by stacked panels (`None`: from this chart's data).
    x_range: Option<(f64, f64)>,
    /// Whether the x axis label is drawn (stacked panels label only the bottom one).
    x_label: bool,
    /// Width reserved for the y tick labels at least (base pixels): stacked panels take their
    /// widest, so that their plot areas line up.
    min_tick_w: u32,
}

impl<'a> LineFigure<'a> {
    fn new(axes: &'a Axes, series: &'a [Series], kind: Kind<'a>) -> Self {
        Self {
            axes,
            series,
            kind,
            x_range: None,
            x_label: true,
            min_tick_w: 0,
        }
    }

    /// Width of the widest y tick label (base pixels).
    fn y_tick_width(&self) -> u32 {
        let (_, (ylo, yhi)) = self.ranges();
        let yc = AxisCoord::new(self.axes.y_scale, ylo, yhi, Y_TICKS);
        let yf = yc.formatter();
        (yc.labelled().iter().map(&yf))
            .map(|s| text_width(&s, TICK_PX))
            .max()
            .unwrap_or(0)
    }

    fn shift(&self, k: usize) -> f64 {
        match self.kind {
            Kind::Offset { offset, .. } => k as f64 * offset,
            _ => 0.0,
        }
    }

    fn band(&self, k: usize) -> Option<&ErrorBand> {
        match &self.kind {
            Kind::Profile { errors, .. } => errors.get(k).and_then(|b| b.as_ref()),
            _ => None,
        }
    }

    /// The members drawn under series `k` (offset ensemble traces), or none.
    fn members(&self, k: usize) -> &[Series] {
        match &self.kind {
            Kind::Offset { members, .. } => members.get(k).map_or(&[], Vec::as_slice),
            _ => &[],
        }
    }

    /// Whether series `s` gets markers in this chart.
    fn has_markers(&self, s: &Series) -> bool {
        s.markers_only || matches!(self.kind, Kind::Profile { markers: true, .. })
    }

    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let (mut xlo, mut xhi, mut ylo, mut yhi) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for (k, s) in self.series.iter().enumerate() {
            let d = self.shift(k);
            for (&x, &y) in s.x.iter().zip(&s.y) {
                xlo = xlo.min(x);
                xhi = xhi.max(x);
                ylo = ylo.min(y + d);
                yhi = yhi.max(y + d);
            }
            if let Some(b) = self.band(k) {
                for (&l, &u) in b.lower.iter().zip(&b.upper) {
                    ylo = ylo.min(l);
                    yhi = yhi.max(u);
                }
            }
            for m in self.members(k) {
                for (&x, &y) in m.x.iter().zip(&m.y) {
                    xlo = xlo.min(x);
                    xhi = xhi.max(x);
                    ylo = ylo.min(y + d);
                    yhi = yhi.max(y + d);
                }
            }
            if matches!(self.kind, Kind::Offset { .. }) {
                ylo = ylo.min(d);
                yhi = yhi.max(d);
            }
        }
        for r in &self.axes.x_refs {
            xlo = xlo.min(r.at);
            xhi = xhi.max(r.at);
        }
        for r in &self.axes.y_refs {
            ylo = ylo.min(r.at);
            yhi = yhi.max(r.at);
        }
        // Markers and error-bar caps would be cut at the frame: pad x where there are any.
        let xpad = if matches!(self.kind, Kind::Profile { .. })
            || self.series.iter().any(|s| s.markers_only)
        {
            0.04
        } else {
            0.0
        };
        let x = self
            .x_range
            .unwrap_or_else(|| self.axes.x_scale.padded(xlo, xhi, xpad));
        (x, self.axes.y_scale.padded(ylo, yhi, 0.06))
    }

    /// The corner where a legend box of `box_frac` (width, height as fractions of the plot
    /// area) covers the fewest drawn cells, and how many it covers (0: it hides nothing).
    ///
    /// Coverage is the set of cells of a coarse grid that the drawn data pass through (lines,
    /// markers with their radius `mark` as fractions of the plot, error bars and bands,
    /// reference lines), not a point count, so a dense trace does not outweigh a sparse
    /// profile whose straight segments cross a corner.
    fn legend_corner(
        &self,
        (xlo, xhi): (f64, f64),
        (ylo, yhi): (f64, f64),
        box_frac: (f64, f64),
        mark_r: (f64, f64),
    ) -> (SeriesLabelPosition, usize) {
        const G: usize = 48;
        let mut cell = vec![false; G * G];
        let (sx, sy) = (self.axes.x_scale, self.axes.y_scale);
        let (u0, u1, v0, v1) = (sx.fwd(xlo), sx.fwd(xhi), sy.fwd(ylo), sy.fwd(yhi));
        let to_uv = |x: f64, y: f64| ((sx.fwd(x) - u0) / (u1 - u0), (sy.fwd(y) - v0) / (v1 - v0));
        let mut mark = |u: f64, v: f64| {
            if (0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v) {
                let i = ((u * G as f64) as usize).min(G - 1);
                let j = ((v * G as f64) as usize).min(G - 1);
                cell[j * G + i] = true;
            }
        };
        let path = |pts: &[(f64, f64)], r: (f64, f64), mark: &mut dyn FnMut(f64, f64)| {
            for &(u, v) in pts {
                for (du, dv) in [
                    (0.0, 0.0),
                    (-r.0, -r.1),
                    (r.0, -r.1),
                    (-r.0, r.1),
                    (r.0, r.1),
                ] {
                    mark(u + du, v + dv);
                }
            }
            for w in pts.windows(2) {
                let ((u0, v0), (u1, v1)) = (w[0], w[1]);
                // Half-cell steps along the segment, bounded for very long jumps.
                let n = (((u1 - u0).abs().max((v1 - v0).abs()) * G as f64 * 2.0).ceil() as usize)
                    .clamp(1, 4 * G);
                for t in 0..=n {
                    let f = t as f64 / n as f64;
                    mark(u0 + f * (u1 - u0), v0 + f * (v1 - v0));
                }
            }
        };
        for (k, s) in self.series.iter().enumerate() {
            let d = self.shift(k);
            let pts: Vec<(f64, f64)> =
                s.x.iter()
                    .zip(&s.y)
                    .map(|(&x, &y)| to_uv(x, y + d))
                    .collect();
            let r = if self.has_markers(s) {
                mark_r
            } else {
                (0.0, 0.0)
            };
            if s.markers_only {
                for p in &pts {
                    path(std::slice::from_ref(p), r, &mut mark);
                }
            } else {
                path(&pts, r, &mut mark);
            }
            if let Some(b) = self.band(k) {
                let lo: Vec<(f64, f64)> =
                    s.x.iter()
                        .zip(&b.lower)
                        .map(|(&x, &y)| to_uv(x, y))
                        .collect();
                let hi: Vec<(f64, f64)> =
                    s.x.iter()
                        .zip(&b.upper)
                        .map(|(&x, &y)| to_uv(x, y))
                        .collect();
                for (l, h) in lo.iter().zip(&hi) {
                    path(&[*l, *h], (0.0, 0.0), &mut mark);
                }
                if !s.markers_only {
                    path(&lo, (0.0, 0.0), &mut mark);
                    path(&hi, (0.0, 0.0), &mut mark);
                }
            }
        }
        for r in &self.axes.x_refs {
            let (u, _) = to_uv(r.at, yhi);
            path(&[(u, 0.0), (u, 1.0)], (0.0, 0.0), &mut mark);
        }
        for r in &self.axes.y_refs {
            let (_, v) = to_uv(xhi, r.at);
            path(&[(0.0, v), (1.0, v)], (0.0, 0.0), &mut mark);
        }
        let (bw, bh) = (box_frac.0.clamp(0.05, 1.0), box_frac.1.clamp(0.05, 1.0));
        let count = |right: bool, top: bool| -> usize {
            let (mut n, cols, rows) = (
                0,
                (bw * G as f64).ceil() as usize,
                (bh * G as f64).ceil() as usize,
            );
            for j in 0..rows.min(G) {
                for i in 0..cols.min(G) {
                    let ci = if right { G - 1 - i } else { i };
                    let cj = if top { G - 1 - j } else { j };
                    n += cell[cj * G + ci] as usize;
                }
            }
            n
        };
        let options = [
            (SeriesLabelPosition::UpperRight, count(true, true)),
            (SeriesLabelPosition::UpperLeft, count(false, true)),
            (SeriesLabelPosition::LowerRight, count(true, false)),
            (SeriesLabelPosition::LowerLeft, count(false, false)),
        ];
        // First minimum wins, so ties keep the conventional upper-right place.
        let mut best = 0;
        for (i, o) in options.iter().enumerate() {
            if o.1 < options[best].1 {
                best = i;
            }
        }
        options[best].clone()
    }
}

/// Padding inside a legend box, gap between sample and text, and the box's distance from
/// the plot's frame (base pixels).
const LEGEND_PAD: u32 = 10;
const LEGEND_GAP: u32 = 10;
const LEGEND_MARGIN: u32 = 12;

/// Where a chart's legend goes and how large it is (pixels at the drawing scale).
struct LegendPlan {
    /// Labelled series, in order.
    entries: Vec<usize>,
    /// Box width and height.
    w: i32,
    h: i32,
    /// Row height.
    row: i32,
    /// `Some(corner)` inside the plot, `None`: outside it (every corner would cover data).
    inside: Option<SeriesLabelPosition>,
    /// Outside, under the x axis in columns (each entry at this `(x, y)` offset in the box)
    /// rather than one column right of the plot: when that column would take much of the width.
    below: Option<Vec<(i32, i32)>>,
}

/// Gap (base pixels) between entries of a legend laid out in one row.
const LEGEND_COL_GAP: i32 = 28;

impl Figure for LineFigure<'_> {
    fn size(&self) -> (u32, u32) {
        LINE_FIG
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        sc: Sc,
    ) -> Result<(), String> {
        let area = if self.axes.title.is_empty() {
            root.clone()
        } else {
            title_strip(root, &self.axes.title, TITLE_PX, TITLE_PX * 2, sc)?
        };
        let ((xlo, xhi), (ylo, yhi)) = self.ranges();
        // Log labels (`2×10⁻³`) are wider than plain ones: fewer of them along x.
        let nx = match self.axes.x_scale {
            Scale::Linear => 8,
            Scale::Log => 7,
        };
        let ny = Y_TICKS;
        let xc = AxisCoord::new(self.axes.x_scale, xlo, xhi, nx);
        let yc = AxisCoord::new(self.axes.y_scale, ylo, yhi, ny);
        let (xt, yt) = (xc.tick_format(), yc.tick_format());
        let xf = xc.formatter();
        let yf = yc.formatter();

        // Reserve room for the widest y tick label plus the rotated axis title.
        let widest = self.y_tick_width().max(self.min_tick_w);
        let y_area = widest + LABEL_PX + 30;
        let x_area = LABEL_PX + TICK_PX + 36;
        let offset = matches!(self.kind, Kind::Offset { .. });
        let mut right = if offset {
            self.series
                .iter()
                .map(|s| text_width(&plain_text(&s.label), LEGEND_PX))
                .max()
                .unwrap_or(0)
                + 30
        } else {
            40
        };
        let legend =
            self.plan_legend(&area, ((xlo, xhi), (ylo, yhi)), (y_area, x_area, right), sc)?;
        let mut bottom = 10;
        if let Some(l) = &legend
            && l.inside.is_none()
        {
            if l.below.is_some() {
                bottom += (l.h / sc.0 as i32) as u32 + LEGEND_MARGIN;
            } else {
                right = (l.w / sc.0 as i32) as u32 + 2 * LEGEND_MARGIN;
            }
        }

        let mut chart = ChartBuilder::on(&area)
            .margin_top(sc.px(16))
            .margin_left(sc.px(16))
            .margin_bottom(sc.px(bottom))
            .margin_right(sc.px(right))
            .x_label_area_size(sc.px(x_area))
            .y_label_area_size(sc.px(y_area))
            .build_cartesian_2d(xc, yc)
            .map_err(de)?;

        chart
            .configure_mesh()
            .x_labels(nx)
            .y_labels(ny)
            .x_label_formatter(&xf)
            .y_label_formatter(&yf)
            .label_style(sc.text(TICK_PX))
            .bold_line_style(RGBColor(220, 220, 220))
            .light_line_style(RGBColor(242, 242, 242))
            .axis_style(BLACK.stroke_width(sc.px(2)))
            .set_all_tick_mark_size(sc.px(6))
            .draw()
            .map_err(de)?;
        let plot = chart.plotting_area().get_pixel_range();
        crate::audit::plot_area((plot.0.start, plot.1.start, plot.0.end, plot.1.end));
        draw_axis_labels(
            root,
            plot.clone(),
            self.x_label.then_some(self.axes.x_label.as_str()),
            &self.axes.y_label,
            widest + LABEL_PX / 2 + 18,
            sc,
        )?;
        draw_exponents(root, plot.clone(), xt.as_ref(), yt.as_ref(), false, sc)?;
        draw_minor_ticks(root, &chart, sc)?;
        self.draw_refs(root, &chart, (xlo, (ylo, yhi)), sc)?;
        self.draw_backgrounds(&mut chart, (xlo, xhi), sc)?;

        // Members first, thin and light, so that every mean shows whole over them.
        for k in 0..self.series.len() {
            let tint = series_color(k).mix(0.35);
            let d = self.shift(k);
            for m in self.members(k) {
                let pts: Vec<(f64, f64)> =
                    m.x.iter().zip(&m.y).map(|(&x, &y)| (x, y + d)).collect();
                if crate::audit::active() {
                    crate::audit::points(pts.iter().map(|p| chart.backend_coord(p)));
                }
                let pieces = drawable_pieces(&pts, |p| chart.backend_coord(p));
                chart
                    .draw_series(
                        pieces
                            .into_iter()
                            .map(|p| PathElement::new(p, tint.stroke_width(sc.px(1)))),
                    )
                    .map_err(de)?;
            }
        }
        let mut drawn = Vec::with_capacity(self.series.len());
        for (k, s) in self.series.iter().enumerate() {
            let d = self.shift(k);
            let pts: Vec<(f64, f64)> = s.x.iter().zip(&s.y).map(|(&x, &y)| (x, y + d)).collect();
            let pieces = if s.markers_only {
                Vec::new()
            } else {
                drawable_pieces(&pts, |p| chart.backend_coord(p))
            };
            if !offset {
                draw_hairline(&mut chart, &pieces, &look(k), sc)?;
            }
            if crate::audit::active() {
                crate::audit::points(pts.iter().map(|p| chart.backend_coord(p)));
                if !s.markers_only {
                    crate::audit::line(pts.iter().map(|p| chart.backend_coord(p)));
                }
            }
            drawn.push((pts, pieces));
        }
        for (k, (s, (pts, pieces))) in self.series.iter().zip(&drawn).enumerate() {
            let lk = look(k);
            draw_line(&mut chart, pieces, &lk, offset, sc)?;
            if self.has_markers(s) {
                draw_markers(&mut chart, pts, &lk, sc)?;
            }
            if offset && !s.label.is_empty() {
                let (bx, by) = root.get_base_pixel();
                let (px, py) = chart.backend_coord(&(xhi, self.shift(k)));
                draw_rich(
                    root,
                    &s.label,
                    (px - bx + sc.i(10), py - by),
                    LEGEND_PX,
                    HPos::Left,
                    false,
                    lk.color,
                    sc,
                )?;
            }
        }
        if let Some(l) = legend {
            self.draw_legend(root, plot, x_area, &l, sc)?;
        }
        Ok(())
    }
}

impl LineFigure<'_> {
    /// Sizes the legend of the labelled series and picks its place: the corner of the plot
    /// where it covers no data, else outside the plot (a row under it, or a column right of
    /// it). `(y_area, x_area, right)` are the
    /// label areas and right margin (base pixels) the plot would have with the legend inside.
    fn plan_legend<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        ranges: ((f64, f64), (f64, f64)),
        (y_area, x_area, right): (u32, u32, u32),
        sc: Sc,
    ) -> Result<Option<LegendPlan>, String> {
        if matches!(self.kind, Kind::Offset { .. }) {
            return Ok(None);
        }
        let entries: Vec<usize> = (0..self.series.len())
            .filter(|&k| !self.series[k].label.is_empty())
            .collect();
        if entries.is_empty() {
            return Ok(None);
        }
        let mut widths = Vec::with_capacity(entries.len());
        for &k in &entries {
            // The font's estimate runs up to a tenth short of the drawn text: room for that.
            let w = rich_width(area, &self.series[k].label, LEGEND_PX, sc)?;
            widths.push(w + w / 10);
        }
        let text_w = widths.iter().copied().max().unwrap_or(0);
        let row = sc.i((LEGEND_PX + 10) as i32);
        let w = sc.i((2 * LEGEND_PAD + LEGEND_GAP) as i32 + SAMPLE_SLOT) + text_w;
        let h = sc.i(2 * LEGEND_PAD as i32) + entries.len() as i32 * row;
        let (aw, ah) = area.dim_in_pixel();
        let pw = aw as f64 - sc.f((16 + right + y_area) as f64);
        let ph = ah as f64 - sc.f((26 + x_area) as f64);
        let m = sc.f(LEGEND_MARGIN as f64);
        let frac = ((w as f64 + m) / pw.max(1.0), (h as f64 + m) / ph.max(1.0));
        let r = sc.f(8.0);
        let (corner, covered) =
            self.legend_corner(ranges.0, ranges.1, frac, (r / pw.max(1.0), r / ph.max(1.0)));
        if covered == 0 {
            return Ok(Some(LegendPlan {
                entries,
                w,
                h,
                row,
                inside: Some(corner),
                below: None,
            }));
        }
        // Outside: under the x axis, in as many columns as fit the width, when a column on the
        // right would take more than a quarter of the width; else that column.
        if w as f64 > 0.25 * aw as f64 {
            let entry = sc.i(SAMPLE_SLOT + LEGEND_GAP as i32) + text_w;
            let gap = sc.i(LEGEND_COL_GAP);
            let avail = aw as i32 - sc.i(40) - 2 * sc.i(LEGEND_PAD as i32);
            let cols = (((avail + gap) / (entry + gap)).max(1) as usize).min(entries.len());
            let rows = entries.len().div_ceil(cols);
            let offsets: Vec<(i32, i32)> = (0..entries.len())
                .map(|i| {
                    (
                        sc.i(LEGEND_PAD as i32) + (i % cols) as i32 * (entry + gap),
                        (i / cols) as i32 * row,
                    )
                })
                .collect();
            return Ok(Some(LegendPlan {
                entries,
                w: 2 * sc.i(LEGEND_PAD as i32) + cols as i32 * entry + (cols as i32 - 1) * gap,
                h: sc.i(2 * LEGEND_PAD as i32) + rows as i32 * row,
                row,
                inside: None,
                below: Some(offsets),
            }));
        }
        Ok(Some(LegendPlan {
            entries,
            w,
            h,
            row,
            inside: None,
            below: None,
        }))
    }

    /// Draws the legend box of `l` in its place beside or inside the plot area `plot`
    /// (absolute pixels), and notes it for [`crate::audit`].
    fn draw_legend<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        plot: (std::ops::Range<i32>, std::ops::Range<i32>),
        x_area: u32,
        l: &LegendPlan,
        sc: Sc,
    ) -> Result<(), String> {
        let m = sc.i(LEGEND_MARGIN as i32);
        let (xr, yr) = plot;
        let (x0, y0) = match &l.inside {
            None if l.below.is_some() => {
                // Centred under the plot, but inside the figure.
                let (bx, _) = root.get_base_pixel();
                let right = bx + root.dim_in_pixel().0 as i32 - sc.i(4);
                let x = ((xr.start + xr.end) / 2 - l.w / 2).min(right - l.w);
                (x.max(bx + sc.i(4)), yr.end + sc.i(x_area as i32) + sc.i(4))
            }
            None => (xr.end + m, yr.start),
            Some(SeriesLabelPosition::UpperLeft) => (xr.start + m, yr.start + m),
            Some(SeriesLabelPosition::LowerRight) => (xr.end - m - l.w, yr.end - m - l.h),
            Some(SeriesLabelPosition::LowerLeft) => (xr.start + m, yr.end - m - l.h),
            Some(_) => (xr.end - m - l.w, yr.start + m),
        };
        crate::audit::legend((x0, y0, x0 + l.w, y0 + l.h));
        let (bx, by) = root.get_base_pixel();
        let (x0, y0) = (x0 - bx, y0 - by);
        root.draw(&Rectangle::new(
            [(x0, y0), (x0 + l.w, y0 + l.h)],
            WHITE.filled(),
        ))
        .map_err(de)?;
        root.draw(&Rectangle::new(
            [(x0, y0), (x0 + l.w, y0 + l.h)],
            RGBColor(120, 120, 120).stroke_width(sc.px(1)),
        ))
        .map_err(de)?;
        let pad = sc.i(LEGEND_PAD as i32);
        for (i, &k) in l.entries.iter().enumerate() {
            let s = &self.series[k];
            let (x, y) = match &l.below {
                Some(at) => (x0 + at[i].0, y0 + pad + at[i].1 + l.row / 2),
                None => (x0 + pad, y0 + pad + i as i32 * l.row + l.row / 2),
            };
            let sample = legend_sample(look(k), self.has_markers(s), !s.markers_only, sc, (x, y));
            root.draw(&sample.into_dyn()).map_err(de)?;
            draw_rich(
                root,
                &s.label,
                (x + sc.i(SAMPLE_SLOT + LEGEND_GAP as i32), y),
                LEGEND_PX,
                HPos::Left,
                false,
                BLACK,
                sc,
            )?;
        }
        Ok(())
    }

    /// The reference lines of the axes: thin dotted grey verticals with their labels at the
    /// top, right of the line (left of it near the right edge), and horizontals with theirs at
    /// the right end, above the line.
    fn draw_refs<DB: DrawingBackend, X, Y>(
        &self,
        root: &DrawingArea<DB, Shift>,
        chart: &ChartContext<'_, DB, Cartesian2d<X, Y>>,
        (x_any, (ylo, yhi)): (f64, (f64, f64)),
        sc: Sc,
    ) -> Result<(), String>
    where
        X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
        Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    {
        let (bx, by) = root.get_base_pixel();
        let grey = RGBColor(110, 110, 110);
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        for r in &self.axes.y_refs {
            // Any x gives the line's pixel row; it spans the whole plot area.
            let y = chart.backend_coord(&(x_any, r.at)).1;
            let (a, b) = ((xr.start, y), (xr.end, y));
            for d in dashes(&[a, b], sc.f(5.0), sc.f(5.0)) {
                let rel: Vec<(i32, i32)> = d.iter().map(|p| (p.0 - bx, p.1 - by)).collect();
                root.draw(&PathElement::new(rel, grey.stroke_width(sc.px(2))))
                    .map_err(de)?;
            }
            // The label above the line at the right end, below it when the line is at the top.
            let above = y - sc.i(TICK_PX as i32) > yr.start;
            let ly = if above {
                y - sc.i(TICK_PX as i32 / 2 + 4)
            } else {
                y + sc.i(TICK_PX as i32 / 2 + 4)
            };
            draw_rich(
                root,
                &r.label,
                (xr.end - sc.i(8) - bx, ly - by),
                TICK_PX,
                HPos::Right,
                false,
                grey,
                sc,
            )?;
        }
        for r in &self.axes.x_refs {
            let (a, b) = (
                chart.backend_coord(&(r.at, yhi)),
                chart.backend_coord(&(r.at, ylo)),
            );
            for d in dashes(&[a, b], sc.f(5.0), sc.f(5.0)) {
                let rel: Vec<(i32, i32)> = d.iter().map(|p| (p.0 - bx, p.1 - by)).collect();
                root.draw(&PathElement::new(rel, grey.stroke_width(sc.px(2))))
                    .map_err(de)?;
            }
            let w = rich_width(root, &r.label, TICK_PX, sc)?;
            let (x, h) = if a.0 + sc.i(8) + w < xr.end {
                (a.0 + sc.i(8), HPos::Left)
            } else {
                (a.0 - sc.i(8), HPos::Right)
            };
            draw_rich(
                root,
                &r.label,
                (x - bx, a.1 - by + sc.i(TICK_PX as i32)),
                TICK_PX,
                h,
                false,
                grey,
                sc,
            )?;
        }
        Ok(())
    }

    /// Offset baselines and error bars/bands, drawn before any line so that no band covers
    /// another series' line.
    fn draw_backgrounds<DB: DrawingBackend, X, Y>(
        &self,
        chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
        (xlo, xhi): (f64, f64),
        sc: Sc,
    ) -> Result<(), String>
    where
        X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
        Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    {
        for (k, s) in self.series.iter().enumerate() {
            let color = series_color(k);
            let d = self.shift(k);
            if let Kind::Offset { .. } = self.kind {
                let grey = RGBColor(170, 170, 170);
                chart
                    .draw_series(LineSeries::new(
                        [(xlo, d), (xhi, d)],
                        grey.stroke_width(sc.px(1)),
                    ))
                    .map_err(de)?;
            }
            let (Some(b), Kind::Profile { style, .. }) = (self.band(k), &self.kind) else {
                continue;
            };
            if crate::audit::active() {
                crate::audit::points(
                    (0..s.x.len())
                        .flat_map(|i| [(s.x[i], b.lower[i]), (s.x[i], b.upper[i])])
                        .map(|p| chart.backend_coord(&p)),
                );
            }
            match style {
                ErrorStyle::Band if !s.markers_only => {
                    let mut poly: Vec<(f64, f64)> =
                        s.x.iter().copied().zip(b.upper.iter().copied()).collect();
                    poly.extend(s.x.iter().copied().zip(b.lower.iter().copied()).rev());
                    chart
                        .draw_series(std::iter::once(Polygon::new(poly, color.mix(0.2).filled())))
                        .map_err(de)?;
                }
                _ => {
                    // Plotters' ErrorBar also draws a ring at the mean; draw the bar and
                    // its caps only, so that the markers alone decide about point symbols.
                    // Points without a line between them get bars, never a band.
                    let style = color.stroke_width(sc.px(2));
                    let cap = sc.i(7);
                    chart
                        .draw_series((0..s.x.len()).map(|i| {
                            PathElement::new(
                                vec![(s.x[i], b.lower[i]), (s.x[i], b.upper[i])],
                                style,
                            )
                        }))
                        .map_err(de)?;
                    chart
                        .draw_series((0..s.x.len()).flat_map(|i| {
                            [b.lower[i], b.upper[i]].map(|yv| {
                                EmptyElement::at((s.x[i], yv))
                                    + PathElement::new(vec![(-cap, 0), (cap, 0)], style)
                            })
                        }))
                        .map_err(de)?;
                }
            }
        }
        Ok(())
    }
}

/// One panel of [`profile_panels`]: its axes (the x label is drawn under the bottom panel
/// only; the x scale is the first panel's), its series and their uncertainties.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Title (may be empty), axis labels and scales of the panel.
    pub axes: Axes,
    /// The series drawn in this panel.
    pub series: Vec<Series>,
    /// `errors[k]` belongs to `series[k]` (may be shorter), as in [`profile_plot_with_errors`].
    pub errors: Vec<Option<ErrorBand>>,
}

/// Labelled ticks asked for on a chart's y axis.
const Y_TICKS: usize = 8;

/// Height (base pixels) of one stacked panel.
const PANEL_H: u32 = 470;

struct PanelsFigure<'a> {
    title: &'a str,
    charts: Vec<LineFigure<'a>>,
}

impl Figure for PanelsFigure<'_> {
    fn size(&self) -> (u32, u32) {
        let title = if self.title.is_empty() {
            0
        } else {
            TITLE_PX * 2
        };
        (LINE_FIG.0, title + PANEL_H * self.charts.len() as u32)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        sc: Sc,
    ) -> Result<(), String> {
        let area = if self.title.is_empty() {
            root.clone()
        } else {
            title_strip(root, self.title, TITLE_PX, TITLE_PX * 2, sc)?
        };
        let rows = area.split_evenly((self.charts.len(), 1));
        for (chart, cell) in self.charts.iter().zip(&rows) {
            chart.draw(cell, sc)?;
        }
        Ok(())
    }
}

/// Writes `<stem>.svg` and `<stem>.png`: panels stacked one above the other, one quantity
/// each, sharing one x axis (its range spans every panel's data; its label is drawn under
/// the bottom panel), each with its own y axis and legend. Series and errors as in
/// [`profile_plot_with_errors`]; a [`Series::points`] series is drawn as markers with error
/// bars and nothing between the sampled points.
pub fn profile_panels(
    stem: &Path,
    title: &str,
    panels: &[Panel],
    style: ErrorStyle,
    markers: bool,
) -> Result<Vec<PathBuf>, VizError> {
    if panels.is_empty() {
        return Err(VizError::EmptyData {
            what: "panels".into(),
        });
    }
    let x_scale = panels[0].axes.x_scale;
    let axes: Vec<Axes> = panels
        .iter()
        .map(|p| Axes {
            x_scale,
            ..p.axes.clone()
        })
        .collect();
    for (p, a) in panels.iter().zip(&axes) {
        check_series_on(&p.series, a)?;
        check_errors(a, &p.series, &p.errors)?;
    }
    let mut charts: Vec<LineFigure> = panels
        .iter()
        .zip(&axes)
        .map(|(p, a)| {
            LineFigure::new(
                a,
                &p.series,
                Kind::Profile {
                    markers,
                    errors: &p.errors,
                    style,
                },
            )
        })
        .collect();
    let (lo, hi) = charts
        .iter()
        .map(|c| c.ranges().0)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, b| {
            (a.0.min(b.0), a.1.max(b.1))
        });
    let n = charts.len();
    for (i, c) in charts.iter_mut().enumerate() {
        c.x_range = Some((lo, hi));
        c.x_label = i + 1 == n;
    }
    // One left edge for every panel's plot area, so that the shared x axis lines up.
    let w = charts
        .iter()
        .map(LineFigure::y_tick_width)
        .max()
        .unwrap_or(0);
    for c in &mut charts {
        c.min_tick_w = w;
    }
    render(stem, &PanelsFigure { title, charts })
}

#[cfg(test)]
mod tests {
    use super::{Kind, LineFigure, drawable_pieces};
    use crate::style::{Figure, Sc, ensure_font, series_color};
    use crate::{Axes, Series};
    use plotters::prelude::*;

    /// Draws `fig` into an RGB buffer at scale 1 (no supersampling, so every pixel of a
    /// line or marker has its series' exact colour) and counts the pixels of each colour.
    fn pixel_counts(fig: &LineFigure, colors: &[RGBColor]) -> Vec<usize> {
        ensure_font().unwrap();
        let (w, h) = fig.size();
        let mut buf = vec![0u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            root.fill(&WHITE).unwrap();
            fig.draw(&root, Sc(1)).unwrap();
            root.present().unwrap();
        }
        colors
            .iter()
            .map(|c| {
                buf.chunks_exact(3)
                    .filter(|p| (p[0], p[1], p[2]) == (c.0, c.1, c.2))
                    .count()
            })
            .collect()
    }

    #[test]
    fn an_identical_series_does_not_hide_the_one_below() {
        // Unlabelled series: no legend, so every counted pixel is a drawn line or marker.
        let x: Vec<f64> = (0..12).map(|i| 10f64.powf(i as f64 * 0.4)).collect();
        let y: Vec<f64> = x.iter().map(|x| 1.0 / (x * x)).collect();
        let a = Series::new("", x.clone(), y.clone());
        let axes = Axes::new("", "cost", "error").log_x().log_y();
        let (c0, c1) = (series_color(0), series_color(1));
        for kind in [
            || Kind::Lines,
            || Kind::Profile {
                markers: true,
                errors: &[],
                style: super::ErrorStyle::Bars,
            },
        ] {
            let alone = [a.clone()];
            let fig = LineFigure::new(&axes, &alone, kind());
            let base = pixel_counts(&fig, &[c0, c1]);
            assert!(base[0] > 1000 && base[1] == 0, "{base:?}");
            let pair = [a.clone(), a.clone()];
            let fig = LineFigure::new(&axes, &pair, kind());
            let both = pixel_counts(&fig, &[c0, c1]);
            // Both colours keep a good share of what the first one covers alone.
            assert!(
                both[0] * 4 > base[0] && both[1] * 4 > base[0],
                "first alone {} px; with an identical second: {} and {} px",
                base[0],
                both[0],
                both[1]
            );
        }
    }

    fn corner(series: &[Series]) -> SeriesLabelPosition {
        let axes = Axes::default();
        let fig = LineFigure::new(&axes, series, Kind::Lines);
        fig.legend_corner((0.0, 1.0), (0.0, 1.0), (0.3, 0.2), (0.0, 0.0))
            .0
    }

    #[test]
    fn legend_avoids_drawn_corners() {
        // Empty plot region everywhere but the upper right: the conventional corner is taken
        // when nothing is there, another one when a curve passes through it.
        let low = Series::new("", vec![0.0, 1.0], vec![0.5, 0.5]);
        assert_eq!(corner(&[low]), SeriesLabelPosition::UpperRight);
        // Two points only, but the straight segment crosses the lower-left and upper-right
        // corners: the legend goes to the first free one, upper left.
        let diag = Series::new("", vec![0.0, 1.0], vec![0.0, 1.0]);
        assert_eq!(corner(&[diag]), SeriesLabelPosition::UpperLeft);
        // A decaying profile fills the upper left and the bottom: upper right is free.
        let x: Vec<f64> = (0..=10).map(|i| i as f64 / 10.0).collect();
        let y: Vec<f64> = x.iter().map(|x| (-5.0 * x).exp()).collect();
        assert_eq!(
            corner(&[Series::new("", x.clone(), y)]),
            SeriesLabelPosition::UpperRight
        );
        // A rising one: upper right is taken, upper left is free.
        let y: Vec<f64> = x.iter().map(|x| x * x).collect();
        assert_eq!(
            corner(&[Series::new("", x, y)]),
            SeriesLabelPosition::UpperLeft
        );
    }

    /// Pixel mapping used by the tests: 1 data unit = 1 pixel, y flipped like a screen.
    fn px(p: &(f64, f64)) -> (i32, i32) {
        (p.0.round() as i32, (-p.1).round() as i32)
    }

    #[test]
    fn decimation_keeps_extremes_and_order() {
        // 1000 samples squeezed into 10 pixel columns, with a spike and a dip.
        let mut pts: Vec<(f64, f64)> = (0..1000)
            .map(|i| (i as f64 / 100.0, (i % 7) as f64))
            .collect();
        pts[431].1 = 50.0;
        pts[777].1 = -40.0;
        let pieces = drawable_pieces(&pts, px);
        let all: Vec<(f64, f64)> = pieces.concat();
        assert!(
            all.len() <= 10 * 4 + pieces.len(),
            "decimated to ≤ 4 points per column: {}",
            all.len()
        );
        let ymax = all.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        let ymin = all.iter().map(|p| p.1).fold(f64::MAX, f64::min);
        assert_eq!((ymin, ymax), (-40.0, 50.0));
        // x never goes backwards across the kept points.
        assert!(all.windows(2).all(|w| w[1].0 >= w[0].0));
        // First and last samples survive.
        assert_eq!(all.first(), pts.first());
        assert_eq!(all.last(), pts.last());
    }

    #[test]
    fn duplicates_merged_and_reversals_split() {
        let pts = [
            (0.0, 0.0),
            (0.2, 0.1),
            (10.0, 0.0),
            (20.0, 0.0),
            (5.0, 0.0),
            (5.0, 10.0),
        ];
        let pieces = drawable_pieces(&pts, px);
        // (0,0) and (0.2,0.1) share a pixel; the path reverses at x = 20.
        assert_eq!(
            pieces,
            vec![
                vec![(0.0, 0.0), (10.0, 0.0), (20.0, 0.0)],
                vec![(20.0, 0.0), (5.0, 0.0), (5.0, 10.0)]
            ]
        );
        for p in &pieces {
            assert!(
                p.windows(2).all(|w| px(&w[0]) != px(&w[1])),
                "no zero-length segments"
            );
        }
    }

    #[test]
    fn single_point_still_drawn() {
        assert_eq!(
            drawable_pieces(&[(3.0, 4.0)], px),
            vec![vec![(3.0, 4.0), (3.0, 4.0)]]
        );
        assert_eq!(
            drawable_pieces(&[(3.0, 4.0), (3.1, 4.1)], px),
            vec![vec![(3.0, 4.0), (3.0, 4.0)]]
        );
    }
}
