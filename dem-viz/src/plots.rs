//! Line-type charts: plain lines with legend, profiles with markers and error bars/bands,
//! and vertically offset traces.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::marks::{SAMPLE_SLOT, draw_hairline, draw_line, draw_markers, legend_sample, look};
use crate::scale::{AxisCoord, Scale, draw_minor_ticks};
use crate::style::{
    Figure, LABEL_PX, LEGEND_PX, LINE_FIG, Sc, TICK_PX, TITLE_PX, de, draw_exponents, render,
    series_color, text_width, title_strip,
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
    render(
        stem,
        &LineFigure {
            axes,
            series,
            kind: Kind::Lines,
        },
    )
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
        &LineFigure {
            axes,
            series,
            kind: Kind::Profile {
                markers,
                errors: &[],
                style: ErrorStyle::Bars,
            },
        },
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
    render(
        stem,
        &LineFigure {
            axes,
            series,
            kind: Kind::Profile {
                markers,
                errors,
                style,
            },
        },
    )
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
    if axes.y_scale != Scale::Linear {
        return Err(VizError::InvalidArgument {
            what: "axes.y_scale of offset_traces".into(),
            value: format!("{:?}", axes.y_scale),
            allowed: "Scale::Linear (the traces are shifted by adding k * offset)".into(),
        });
    }
    check_series_on(series, axes)?;
    check_finite("offset", &[offset])?;
    render(
        stem,
        &LineFigure {
            axes,
            series,
            kind: Kind::Offset { offset },
        },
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
    },
}

struct LineFigure<'a> {
    axes: &'a Axes,
    series: &'a [Series],
    kind: Kind<'a>,
}

impl LineFigure<'_> {
    fn shift(&self, k: usize) -> f64 {
        match self.kind {
            Kind::Offset { offset } => k as f64 * offset,
            _ => 0.0,
        }
    }

    fn band(&self, k: usize) -> Option<&ErrorBand> {
        match &self.kind {
            Kind::Profile { errors, .. } => errors.get(k).and_then(|b| b.as_ref()),
            _ => None,
        }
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
            if matches!(self.kind, Kind::Offset { .. }) {
                ylo = ylo.min(d);
                yhi = yhi.max(d);
            }
        }
        // Markers and error-bar caps would be cut at the frame: pad x for profiles only.
        let xpad = if matches!(self.kind, Kind::Profile { .. }) {
            0.04
        } else {
            0.0
        };
        (
            self.axes.x_scale.padded(xlo, xhi, xpad),
            self.axes.y_scale.padded(ylo, yhi, 0.06),
        )
    }

    /// The corner where a legend box of `box_frac` (width, height as fractions of the plot
    /// area) covers the fewest drawn cells, so the legend hides as little as possible.
    ///
    /// Coverage is the set of cells of a coarse grid that the polylines pass through (not a
    /// point count, so a dense trace does not outweigh a sparse profile whose straight
    /// segments cross a corner).
    fn legend_corner(
        &self,
        (xlo, xhi): (f64, f64),
        (ylo, yhi): (f64, f64),
        box_frac: (f64, f64),
    ) -> SeriesLabelPosition {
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
        for (k, s) in self.series.iter().enumerate() {
            let d = self.shift(k);
            let pts: Vec<(f64, f64)> =
                s.x.iter()
                    .zip(&s.y)
                    .map(|(&x, &y)| to_uv(x, y + d))
                    .collect();
            if let [p] = pts.as_slice() {
                mark(p.0, p.1);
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
        options[best].0.clone()
    }
}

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
            Scale::Linear => 10,
            Scale::Log => 8,
        };
        let ny = 8;
        let xc = AxisCoord::new(self.axes.x_scale, xlo, xhi, nx);
        let yc = AxisCoord::new(self.axes.y_scale, ylo, yhi, ny);
        let (xt, yt) = (xc.tick_format(), yc.tick_format());
        let xf = xc.formatter();
        let yf = yc.formatter();

        // Reserve room for the widest y tick label plus the rotated axis title.
        let y_ticks: Vec<String> = yc.labelled().iter().map(&yf).collect();
        let widest = y_ticks
            .iter()
            .map(|s| text_width(s, TICK_PX))
            .max()
            .unwrap_or(0);
        let y_area = widest + LABEL_PX + 30;
        let right = match self.kind {
            Kind::Offset { .. } => {
                self.series
                    .iter()
                    .map(|s| text_width(&s.label, LEGEND_PX))
                    .max()
                    .unwrap_or(0)
                    + 30
            }
            _ => 40,
        };

        let mut chart = ChartBuilder::on(&area)
            .margin_top(sc.px(16))
            .margin_left(sc.px(16))
            .margin_bottom(sc.px(10))
            .margin_right(sc.px(right))
            .x_label_area_size(sc.px(LABEL_PX + TICK_PX + 36))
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
            .axis_desc_style(sc.text(LABEL_PX))
            .x_desc(self.axes.x_label.as_str())
            .y_desc(self.axes.y_label.as_str())
            .bold_line_style(RGBColor(220, 220, 220))
            .light_line_style(RGBColor(242, 242, 242))
            .axis_style(BLACK.stroke_width(sc.px(2)))
            .set_all_tick_mark_size(sc.px(6))
            .draw()
            .map_err(de)?;
        draw_exponents(
            root,
            chart.plotting_area().get_pixel_range(),
            xt.as_ref(),
            yt.as_ref(),
            false,
            sc,
        )?;
        draw_minor_ticks(root, &chart, sc)?;

        let markers = matches!(self.kind, Kind::Profile { markers: true, .. });
        let mut any_label = false;
        // Backgrounds first (baselines, error bars/bands), so no band covers another series' line.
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
            if let (Some(b), Kind::Profile { style, .. }) = (self.band(k), &self.kind) {
                match style {
                    ErrorStyle::Band => {
                        let mut poly: Vec<(f64, f64)> =
                            s.x.iter().copied().zip(b.upper.iter().copied()).collect();
                        poly.extend(s.x.iter().copied().zip(b.lower.iter().copied()).rev());
                        chart
                            .draw_series(std::iter::once(Polygon::new(
                                poly,
                                color.mix(0.2).filled(),
                            )))
                            .map_err(de)?;
                    }
                    ErrorStyle::Bars => {
                        // Plotters' ErrorBar also draws a ring at the mean; draw the bar and
                        // its caps only, so that `markers` alone decides about point symbols.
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
        }
        let offset = matches!(self.kind, Kind::Offset { .. });
        let mut drawn = Vec::with_capacity(self.series.len());
        for (k, s) in self.series.iter().enumerate() {
            let d = self.shift(k);
            let pts: Vec<(f64, f64)> = s.x.iter().zip(&s.y).map(|(&x, &y)| (x, y + d)).collect();
            let pieces = drawable_pieces(&pts, |p| chart.backend_coord(p));
            if !offset {
                draw_hairline(&mut chart, &pieces, &look(k), sc)?;
            }
            drawn.push((pts, pieces));
        }
        for (k, (s, (pts, pieces))) in self.series.iter().zip(&drawn).enumerate() {
            let lk = look(k);
            let color = lk.color;
            let d = self.shift(k);
            draw_line(&mut chart, pieces, &lk, offset, sc)?;
            if !s.label.is_empty() && !offset {
                any_label = true;
                // An empty series drawn only to carry the legend entry.
                chart
                    .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
                    .map_err(de)?
                    .label(s.label.as_str())
                    .legend(move |p| legend_sample(lk, markers, sc, p));
            }
            if markers {
                draw_markers(&mut chart, pts, &lk, sc)?;
            }
            if let Kind::Offset { .. } = self.kind
                && !s.label.is_empty()
            {
                let (px, py) = chart.backend_coord(&(xhi, d));
                let style = sc
                    .text(LEGEND_PX)
                    .color(&color)
                    .pos(Pos::new(HPos::Left, VPos::Center));
                root.draw(&Text::new(s.label.clone(), (px + sc.i(10), py), style))
                    .map_err(de)?;
            }
        }

        if any_label {
            // Legend box size estimate: sample line + widest label, one row per entry.
            let (plot_w, plot_h) = chart.plotting_area().dim_in_pixel();
            let labelled: Vec<&Series> =
                self.series.iter().filter(|s| !s.label.is_empty()).collect();
            let box_w = labelled
                .iter()
                .map(|s| text_width(&s.label, LEGEND_PX))
                .max()
                .unwrap_or(0)
                + SAMPLE_SLOT as u32
                + 52;
            let box_h = labelled.len() as u32 * (LEGEND_PX + 6) + 40;
            let frac = (
                sc.px(box_w) as f64 / plot_w.max(1) as f64,
                sc.px(box_h) as f64 / plot_h.max(1) as f64,
            );
            let corner = self.legend_corner((xlo, xhi), (ylo, yhi), frac);
            chart
                .configure_series_labels()
                .position(corner)
                .margin(sc.px(14))
                .legend_area_size(sc.px(SAMPLE_SLOT as u32 + 12))
                .label_font(sc.text(LEGEND_PX))
                .background_style(WHITE.mix(0.9))
                .border_style(RGBColor(120, 120, 120))
                .draw()
                .map_err(de)?;
        }
        Ok(())
    }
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
            let fig = LineFigure {
                axes: &axes,
                series: &alone,
                kind: kind(),
            };
            let base = pixel_counts(&fig, &[c0, c1]);
            assert!(base[0] > 1000 && base[1] == 0, "{base:?}");
            let pair = [a.clone(), a.clone()];
            let fig = LineFigure {
                axes: &axes,
                series: &pair,
                kind: kind(),
            };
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
        let fig = LineFigure {
            axes: &axes,
            series,
            kind: Kind::Lines,
        };
        fig.legend_corner((0.0, 1.0), (0.0, 1.0), (0.3, 0.2))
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
