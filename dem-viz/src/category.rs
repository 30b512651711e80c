//! A map of categories over a regular grid of two parameters (e.g. propagation regimes over mass
//! and stiffness ratios), with labelled diamond markers for special points.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::scale::{AxisCoord, Scale, draw_minor_ticks};
use crate::style::{
    Figure, LABEL_PX, LEGEND_PX, LINE_FIG, Sc, TICK_PX, TITLE_PX, de, draw_axis_labels, draw_rich,
    series_color, title_strip,
};
use plotters::style::text_anchor::HPos;

/// Distance (base pixels) of the y label's centre left of the plot.
const Y_LABEL_GAP: u32 = 96;
use crate::{Axes, VizError};

/// One grid cell: centre `(x, y)` in axis units and its category (an index into the names).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// Centre x.
    pub x: f64,
    /// Centre y.
    pub y: f64,
    /// Category index.
    pub category: usize,
}

/// A labelled marker drawn as a diamond over the map.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Label next to the marker.
    pub label: String,
    /// x in axis units.
    pub x: f64,
    /// y in axis units.
    pub y: f64,
}

struct CategoryFigure<'a> {
    axes: &'a Axes,
    names: &'a [String],
    cells: &'a [Cell],
    half: (f64, f64),
    markers: &'a [Marker],
}

/// Writes `<stem>.svg` and `<stem>.png`: every cell a filled rectangle of half-widths `half`
/// coloured by its category (legend from `names`), the markers as black diamonds with
/// their labels.
///
/// On a linear axis ([`Axes::x_scale`], [`Axes::y_scale`]) `half` is in axis units. On a
/// logarithmic axis the cells and markers are given in their own units (all > 0) and `half`
/// is in decades: the cell at `x` spans `x·10^(−half.0) … x·10^(half.0)`, so a grid regular
/// in `log10` gets touching cells with `half` = half its step in `log10`.
pub fn category_map(
    stem: &Path,
    axes: &Axes,
    names: &[String],
    cells: &[Cell],
    half: (f64, f64),
    markers: &[Marker],
) -> Result<Vec<PathBuf>, VizError> {
    if cells.is_empty() {
        return Err(VizError::EmptyData {
            what: "cells".into(),
        });
    }
    let finite = cells.iter().all(|c| c.x.is_finite() && c.y.is_finite())
        && markers.iter().all(|m| m.x.is_finite() && m.y.is_finite())
        && half.0.is_finite()
        && half.1.is_finite()
        && half.0 > 0.0
        && half.1 > 0.0;
    if !finite {
        return Err(VizError::InvalidArgument {
            what: "cells/markers/half".into(),
            value: "non-finite or non-positive".into(),
            allowed: "finite coordinates and half-widths > 0".into(),
        });
    }
    let (sx, sy) = (axes.x_scale, axes.y_scale);
    let cx: Vec<f64> = cells.iter().map(|c| c.x).collect();
    let cy: Vec<f64> = cells.iter().map(|c| c.y).collect();
    sx.check("cells x", &cx)?;
    sy.check("cells y", &cy)?;
    for m in markers {
        sx.check(&format!("marker '{}' x", m.label), &[m.x])?;
        sy.check(&format!("marker '{}' y", m.label), &[m.y])?;
    }
    if let Some(c) = cells.iter().find(|c| c.category >= names.len()) {
        return Err(VizError::InvalidArgument {
            what: "cell.category".into(),
            value: c.category.to_string(),
            allowed: format!("an index below {} (the number of names)", names.len()),
        });
    }
    // A pair named twice (a scene file also given as a mark) is drawn and labelled once.
    let mut unique: Vec<Marker> = Vec::with_capacity(markers.len());
    for m in markers {
        if !unique.contains(m) {
            unique.push(m.clone());
        }
    }
    crate::style::render(
        stem,
        &CategoryFigure {
            axes,
            names,
            cells,
            half,
            markers: &unique,
        },
    )
}

impl Figure for CategoryFigure<'_> {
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
        // Extents in each axis' linear space (`v` or `log10 v`), where `half` applies.
        let (sx, sy) = (self.axes.x_scale, self.axes.y_scale);
        let (mut xlo, mut xhi, mut ylo, mut yhi) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for c in self.cells {
            let (x, y) = (sx.fwd(c.x), sy.fwd(c.y));
            xlo = xlo.min(x - self.half.0);
            xhi = xhi.max(x + self.half.0);
            ylo = ylo.min(y - self.half.1);
            yhi = yhi.max(y + self.half.1);
        }
        // Markers outside the grid get a little room, not a whole cell.
        for m in self.markers {
            let (x, y) = (sx.fwd(m.x), sy.fwd(m.y));
            xlo = xlo.min(x - 0.2 * self.half.0);
            xhi = xhi.max(x + 0.2 * self.half.0);
            ylo = ylo.min(y - 0.2 * self.half.1);
            yhi = yhi.max(y + 0.2 * self.half.1);
        }
        let (xlo, xhi, ylo, yhi) = (sx.inv(xlo), sx.inv(xhi), sy.inv(ylo), sy.inv(yhi));
        // plotters' default label count on a linear axis (as before log axes existed).
        let xc = AxisCoord::new(sx, xlo, xhi, 10);
        let yc = AxisCoord::new(sy, ylo, yhi, 10);
        let (xl, yl) = (xc.formatter(), yc.formatter());
        let legend_w = self
            .names
            .iter()
            .map(|s| crate::style::text_width(s, LEGEND_PX))
            .max()
            .unwrap_or(0)
            .max(crate::style::text_width("sampled point", LEGEND_PX))
            + 70;
        let mut chart = ChartBuilder::on(&area)
            .margin_top(sc.px(16))
            .margin_left(sc.px(16))
            .margin_bottom(sc.px(10))
            .margin_right(sc.px(legend_w))
            .x_label_area_size(sc.px(LABEL_PX + TICK_PX + 36))
            .y_label_area_size(sc.px(LABEL_PX + TICK_PX + 64))
            .build_cartesian_2d(xc, yc)
            .map_err(de)?;
        let f = |v: &f64| format!("{v:.1}");
        let fx = |v: &f64| match sx {
            Scale::Linear => f(v),
            Scale::Log => xl(v),
        };
        let fy = |v: &f64| match sy {
            Scale::Linear => f(v),
            Scale::Log => yl(v),
        };
        chart
            .configure_mesh()
            .disable_mesh()
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .label_style(sc.text(TICK_PX))
            .axis_style(BLACK.stroke_width(sc.px(2)))
            .set_all_tick_mark_size(sc.px(6))
            .draw()
            .map_err(de)?;
        let plot = chart.plotting_area().get_pixel_range();
        crate::audit::plot_area((plot.0.start, plot.1.start, plot.0.end, plot.1.end));
        draw_axis_labels(
            root,
            plot,
            Some(&self.axes.x_label),
            &self.axes.y_label,
            Y_LABEL_GAP,
            sc,
        )?;
        draw_minor_ticks(root, &chart, sc)?;
        let (hx, hy) = self.half;
        let span = |s: Scale, v: f64, h: f64| (s.inv(s.fwd(v) - h), s.inv(s.fwd(v) + h));
        chart
            .draw_series(self.cells.iter().map(|c| {
                let ((x0, x1), (y0, y1)) = (span(sx, c.x, hx), span(sy, c.y, hy));
                Rectangle::new([(x0, y0), (x1, y1)], series_color(c.category).filled())
            }))
            .map_err(de)?;
        // The sampled points: a dot at each cell's centre, so that blocks of one colour read
        // as what they are (a few samples), not as boundaries found.
        chart
            .draw_series(self.cells.iter().map(|c| {
                EmptyElement::at((c.x, c.y))
                    + Circle::new((0, 0), sc.px(3), RGBColor(30, 30, 30).filled())
            }))
            .map_err(de)?;
        if crate::audit::active() {
            crate::audit::points(self.cells.iter().map(|c| chart.backend_coord(&(c.x, c.y))));
            crate::audit::points(
                self.markers
                    .iter()
                    .map(|m| chart.backend_coord(&(m.x, m.y))),
            );
        }
        let r = sc.i(11);
        for m in self.markers {
            let d = [(0, -r), (r, 0), (0, r), (-r, 0)];
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((m.x, m.y)) + Polygon::new(d.to_vec(), WHITE.filled()),
                ))
                .map_err(de)?;
            let mut outline = d.to_vec();
            outline.push(d[0]);
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((m.x, m.y))
                        + PathElement::new(outline, BLACK.stroke_width(sc.px(3))),
                ))
                .map_err(de)?;
        }
        // Labels where they fit inside the plot (never under the legend, right of it) and
        // clear of every marker and of each other.
        let (px, py) = chart.plotting_area().get_pixel_range();
        let at: Vec<(i32, i32)> = self
            .markers
            .iter()
            .map(|m| chart.backend_coord(&(m.x, m.y)))
            .collect();
        let mut sizes: Vec<(i32, i32)> = Vec::with_capacity(self.markers.len());
        for m in self.markers {
            let w = crate::style::rich_width(root, &m.label, LEGEND_PX, sc)?;
            sizes.push((w, sc.i(LEGEND_PX as i32 + 4)));
        }
        let area = (px.start, px.end, py.start, py.end);
        // The sampled dots too: a dot through a label's letters makes it hard to read.
        let dots: Vec<(i32, i32)> = (self.cells.iter())
            .map(|c| chart.backend_coord(&(c.x, c.y)))
            .collect();
        let sizes_h = sc.i(LEGEND_PX as i32 + 4);
        for ((m, p), off) in self.markers.iter().zip(&at).zip(place_labels(
            &at,
            &sizes,
            r + sc.i(4),
            area,
            (&dots, sc.i(4)),
        )) {
            draw_rich(
                root,
                &m.label,
                (p.0 + off.0, p.1 + off.1 + sizes_h / 2),
                LEGEND_PX,
                HPos::Left,
                false,
                BLACK,
                sc,
            )?;
        }
        // Legend right of the plot: one swatch per category, then the sample dot.
        let x0 = px.end + sc.i(20);
        let row = |k: usize| py.start + sc.i(10 + 38 * k as i32);
        for (k, name) in self.names.iter().enumerate() {
            let y0 = row(k);
            root.draw(&Rectangle::new(
                [(x0, y0), (x0 + sc.i(26), y0 + sc.i(26))],
                series_color(k).filled(),
            ))
            .map_err(de)?;
            draw_rich(
                root,
                name,
                (x0 + sc.i(36), y0 + sc.i(13)),
                LEGEND_PX,
                HPos::Left,
                false,
                BLACK,
                sc,
            )?;
        }
        let y0 = row(self.names.len()) + sc.i(13);
        root.draw(&Circle::new(
            (x0 + sc.i(13), y0),
            sc.px(3),
            RGBColor(30, 30, 30).filled(),
        ))
        .map_err(de)?;
        draw_rich(
            root,
            "sampled point",
            (x0 + sc.i(36), y0),
            LEGEND_PX,
            HPos::Left,
            false,
            BLACK,
            sc,
        )?;
        let (bx, by) = root.get_base_pixel();
        crate::audit::legend((
            x0 + bx,
            row(0) + by,
            x0 + bx + sc.i(legend_w as i32 - 34),
            y0 + by + sc.i(13),
        ));
        Ok(())
    }
}

/// A pixel box `(x0, y0, x1, y1)`.
type PxBox = (i32, i32, i32, i32);

fn overlap(a: PxBox, b: PxBox) -> i64 {
    let w = (a.2.min(b.2) - a.0.max(b.0)).max(0) as i64;
    let h = (a.3.min(b.3) - a.1.max(b.1)).max(0) as i64;
    w * h
}

/// Top-left offsets of the labels of markers at pixel positions `at` with label sizes `sizes`
/// (`(w, h)`): for each marker in turn, the first of twelve places around it (right, left,
/// above, below, the four corners, `gap` from its centre, then right and left half a label
/// higher and lower) that lies inside `area` (`(x0, x1, y0, y1)`) and covers no marker, no
/// label already placed and no dot (`dots`: the sampled points, boxes of half-width `dot`);
/// if none does, the place with the least covered area (outside `area` counting as covered).
pub(crate) fn place_labels(
    at: &[(i32, i32)],
    sizes: &[(i32, i32)],
    gap: i32,
    area: (i32, i32, i32, i32),
    (dots, dot): (&[(i32, i32)], i32),
) -> Vec<(i32, i32)> {
    let markers: Vec<PxBox> = at
        .iter()
        .map(|&(x, y)| (x - gap, y - gap, x + gap, y + gap))
        .chain(
            dots.iter()
                .map(|&(x, y)| (x - dot, y - dot, x + dot, y + dot)),
        )
        .collect();
    let mut placed: Vec<PxBox> = Vec::new();
    let mut out = Vec::with_capacity(at.len());
    for (k, (&(x, y), &(w, h))) in at.iter().zip(sizes).enumerate() {
        let candidates = [
            (gap, -h / 2),
            (-gap - w, -h / 2),
            (-w / 2, -gap - h),
            (-w / 2, gap),
            (gap, -gap - h),
            (gap, gap),
            (-gap - w, -gap - h),
            (-gap - w, gap),
            (gap, -h),
            (gap, 0),
            (-gap - w, -h),
            (-gap - w, 0),
        ];
        let cost = |&(dx, dy): &(i32, i32)| -> i64 {
            let b = (x + dx, y + dy, x + dx + w, y + dy + h);
            let inside = overlap(b, (area.0, area.2, area.1, area.3));
            let mut c = (w as i64 * h as i64) - inside;
            for (j, m) in markers.iter().enumerate() {
                if j != k {
                    c += overlap(b, *m);
                }
            }
            for p in &placed {
                c += overlap(b, *p);
            }
            c
        };
        let best = candidates
            .iter()
            .min_by_key(|c| cost(c))
            .copied()
            .expect("twelve candidates");
        placed.push((x + best.0, y + best.1, x + best.0 + w, y + best.1 + h));
        out.push(best);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A marker at the right edge puts its label to the left (inside the plot, not under the
    /// legend); two markers close together get labels that do not overlap; labels never cover
    /// a marker.
    #[test]
    fn labels_stay_inside_and_apart() {
        let area = (0, 1000, 0, 600);
        let at = [(990, 300), (500, 300), (500, 320), (20, 20)];
        let sizes = [(120, 20), (120, 20), (120, 20), (120, 20)];
        let off = place_labels(&at, &sizes, 15, area, (&[], 0));
        let boxes: Vec<PxBox> = at
            .iter()
            .zip(&sizes)
            .zip(&off)
            .map(|((p, s), o)| (p.0 + o.0, p.1 + o.1, p.0 + o.0 + s.0, p.1 + o.1 + s.1))
            .collect();
        for b in &boxes {
            assert!(
                b.0 >= area.0 && b.2 <= area.1 && b.1 >= area.2 && b.3 <= area.3,
                "{b:?}"
            );
        }
        for i in 0..boxes.len() {
            for j in 0..boxes.len() {
                let m = (at[j].0 - 15, at[j].1 - 15, at[j].0 + 15, at[j].1 + 15);
                if i != j {
                    assert_eq!(overlap(boxes[i], boxes[j]), 0, "labels {i} and {j}");
                    assert_eq!(overlap(boxes[i], m), 0, "label {i} covers marker {j}");
                }
            }
        }
        assert!(off[0].0 < 0, "the right-edge label goes left: {:?}", off[0]);
    }

    /// A sampled dot right of a marker sends its label elsewhere, clear of the dot (the old
    /// map's dots ran through "delrin–PTFE" and "steel–PTFE").
    #[test]
    fn labels_avoid_the_sampled_dots() {
        let area = (0, 1000, 0, 600);
        let (at, size) = ([(500, 300)], (120, 20));
        let free = place_labels(&at, &[size], 15, area, (&[], 0));
        assert_eq!(
            free[0],
            (15, -10),
            "right of the marker when nothing is in the way"
        );
        let dots = [(560, 300), (560, 260), (560, 340)];
        let off = place_labels(&at, &[size], 15, area, (&dots, 4))[0];
        let b = (
            500 + off.0,
            300 + off.1,
            500 + off.0 + size.0,
            300 + off.1 + size.1,
        );
        for d in dots {
            assert_eq!(
                overlap(b, (d.0 - 4, d.1 - 4, d.0 + 4, d.1 + 4)),
                0,
                "{off:?}, {d:?}"
            );
        }
    }
}
