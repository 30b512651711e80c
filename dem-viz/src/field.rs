//! Colour maps of a per-particle scalar drawn over the particles themselves.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::style::{
    Figure, LABEL_PX, Sc, TICK_PX, TITLE_PX, TickFormat, de, draw_exponents, padded_range, render,
    text_width, title_strip, viridis_color,
};
use crate::{VizError, check_finite, check_len};

/// A per-particle scalar field: particle `i` is a disc of radius `radius[i]` centred at
/// `(x[i], y[i])` carrying `value[i]`. Positions and radii are in metres (drawn in mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParticleField<'a> {
    /// Centre x coordinates (m).
    pub x: &'a [f64],
    /// Centre y coordinates (m).
    pub y: &'a [f64],
    /// Radii (m), each > 0.
    pub radius: &'a [f64],
    /// The scalar to colour by (any unit, named by `value_label`).
    pub value: &'a [f64],
}

impl ParticleField<'_> {
    fn validate(&self, name: &str) -> Result<(), VizError> {
        let n = self.x.len();
        if n == 0 {
            return Err(VizError::EmptyData {
                what: format!("{name}.x"),
            });
        }
        check_len(&format!("{name}.y"), self.y.len(), n, &format!("{name}.x"))?;
        check_len(
            &format!("{name}.radius"),
            self.radius.len(),
            n,
            &format!("{name}.x"),
        )?;
        check_len(
            &format!("{name}.value"),
            self.value.len(),
            n,
            &format!("{name}.x"),
        )?;
        check_finite(&format!("{name}.x"), self.x)?;
        check_finite(&format!("{name}.y"), self.y)?;
        check_finite(&format!("{name}.radius"), self.radius)?;
        check_finite(&format!("{name}.value"), self.value)?;
        if let Some(i) = self.radius.iter().position(|&r| r <= 0.0) {
            return Err(VizError::InvalidArgument {
                what: format!("{name}.radius[{i}]"),
                value: self.radius[i].to_string(),
                allowed: "radii must be > 0".into(),
            });
        }
        Ok(())
    }

    /// Bounding box of the discs in mm: `(xlo, xhi, ylo, yhi)`.
    fn bbox_mm(&self) -> (f64, f64, f64, f64) {
        let mut b = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for i in 0..self.x.len() {
            let (x, y, r) = (self.x[i] * 1e3, self.y[i] * 1e3, self.radius[i] * 1e3);
            b = (
                b.0.min(x - r),
                b.1.max(x + r),
                b.2.min(y - r),
                b.3.max(y + r),
            );
        }
        b
    }

    fn value_range(&self) -> (f64, f64) {
        self.value
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            })
    }
}

/// Colour map of a per-particle scalar over particles drawn as circles of their radius in
/// true aspect ratio (x, y in metres; drawn in mm), with a colour bar labelled
/// `value_label`, colour scale fixed by `range` (or auto from data); e.g. the total
/// compressive force field of a crystal. Values outside `range` get the end colours. Discs
/// smaller than 0.7 × the largest (intruders) get a white edge, so they show in the gaps.
pub fn particle_field(
    stem: &Path,
    title: &str,
    value_label: &str,
    field: &ParticleField,
    range: Option<(f64, f64)>,
) -> Result<Vec<PathBuf>, VizError> {
    particle_field_panels(
        stem,
        &[title.to_string()],
        value_label,
        std::slice::from_ref(field),
        range,
    )
}

/// Several particle fields side by side (snapshots at a few times), one shared colour bar.
/// `titles[k]` heads panel `k` (missing titles are left blank). With `range == None` the
/// colour scale spans all values of all panels, so the panels are comparable.
pub fn particle_field_panels(
    stem: &Path,
    titles: &[String],
    value_label: &str,
    fields: &[ParticleField],
    range: Option<(f64, f64)>,
) -> Result<Vec<PathBuf>, VizError> {
    if fields.is_empty() {
        return Err(VizError::EmptyData {
            what: "fields".into(),
        });
    }
    if titles.len() > fields.len() {
        return Err(VizError::InvalidArgument {
            what: "titles.len()".into(),
            value: titles.len().to_string(),
            allowed: format!("at most one title per field ({} fields)", fields.len()),
        });
    }
    for (k, f) in fields.iter().enumerate() {
        f.validate(&if fields.len() == 1 {
            "field".to_string()
        } else {
            format!("fields[{k}]")
        })?;
    }
    let (vlo, vhi) = match range {
        Some((lo, hi)) => {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(VizError::InvalidArgument {
                    what: "range".into(),
                    value: format!("({lo}, {hi})"),
                    allowed: "finite (lo, hi) with lo < hi".into(),
                });
            }
            (lo, hi)
        }
        None => {
            let (lo, hi) = fields
                .iter()
                .map(|f| f.value_range())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |a, b| {
                    (a.0.min(b.0), a.1.max(b.1))
                });
            if lo < hi {
                (lo, hi)
            } else {
                padded_range(lo, hi, 0.0)
            }
        }
    };
    // One bounding box for all panels, so equal lengths look equal in every panel.
    let bbox = fields.iter().map(|f| f.bbox_mm()).fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |a, b| (a.0.min(b.0), a.1.max(b.1), a.2.min(b.2), a.3.max(b.3)),
    );
    // Colour-bar label area: widest tick label plus the rotated value label.
    let bar_labels = {
        use plotters::coord::ranged1d::Ranged;
        let r: plotters::coord::types::RangedCoordf64 = (vlo..vhi).into();
        let f = TickFormat::new(vlo, vhi, BAR_TICKS);
        r.key_points(BAR_TICKS)
            .iter()
            .map(|&v| text_width(&f.label(v), TICK_PX))
            .max()
            .unwrap_or(0)
            + LABEL_PX
            + 36
    };
    let layout = Layout::new(fields.len(), bbox, bar_labels);
    let fig = FieldFigure {
        titles,
        value_label,
        fields,
        vrange: (vlo, vhi),
        bbox,
        layout,
    };
    render(stem, &fig)
}

/// Pixel layout (base pixels) of the panels and the colour bar. Panels fill rows of at most
/// [`MAX_COLS`] from the top left; the colour bar spans all rows on the right.
struct Layout {
    panel_w: u32,
    panel_h: u32,
    cols: u32,
    rows: u32,
    bar_w: u32,
    bar_labels: u32,
}

/// Most panels in one row; more wrap onto further rows (as evenly filled as possible). Two,
/// so that four snapshots make a 2 × 2 block that stays legible at a page's width, not a
/// strip whose panels shrink to nothing in a column.
const MAX_COLS: usize = 2;

const BAR_TICKS: usize = 8;

/// Discs with a radius below this fraction of the largest are drawn with a white edge.
const SMALL: f64 = 0.7;
const BAR_W: u32 = 40;

const Y_AREA: u32 = 100;
const X_AREA: u32 = LABEL_PX + TICK_PX + 36;
const MARGIN: u32 = 18;
const TITLE_H: u32 = TITLE_PX + 26;

impl Layout {
    fn new(n: usize, (xlo, xhi, ylo, yhi): (f64, f64, f64, f64), bar_labels: u32) -> Self {
        let aspect = ((xhi - xlo) / (yhi - ylo)).clamp(0.2, 5.0);
        // Plot-area height: large for one panel, smaller per panel for several.
        let ph = if n == 1 { 760.0 } else { 560.0 };
        let pw = (ph * aspect).clamp(260.0, 1500.0);
        let ph = (pw / aspect).clamp(200.0, ph);
        let panel_w = pw as u32 + Y_AREA + 2 * MARGIN;
        let panel_h = ph as u32 + X_AREA + 2 * MARGIN + TITLE_H;
        let rows = n.div_ceil(MAX_COLS);
        let cols = n.div_ceil(rows);
        Self {
            panel_w,
            panel_h,
            cols: cols as u32,
            rows: rows as u32,
            bar_w: BAR_W + bar_labels + 30,
            bar_labels,
        }
    }
}

struct FieldFigure<'a> {
    titles: &'a [String],
    value_label: &'a str,
    fields: &'a [ParticleField<'a>],
    vrange: (f64, f64),
    bbox: (f64, f64, f64, f64),
    layout: Layout,
}

impl FieldFigure<'_> {
    fn draw_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        title: &str,
        field: &ParticleField,
        sc: Sc,
    ) -> Result<(), String> {
        let area = title_strip(area, title, TITLE_PX - 4, TITLE_H, sc)?;
        let (w, h) = area.dim_in_pixel();
        // Plot area in pixels, known exactly because margins and label areas are fixed.
        let pw = w.saturating_sub(sc.px(Y_AREA + 2 * MARGIN)).max(1) as f64;
        let ph = h.saturating_sub(sc.px(X_AREA + 2 * MARGIN)).max(1) as f64;
        let (bx0, bx1, by0, by1) = self.bbox;
        let pad = 0.03 * (bx1 - bx0).max(by1 - by0);
        let (bx0, bx1, by0, by1) = (bx0 - pad, bx1 + pad, by0 - pad, by1 + pad);
        // Equal mm-per-pixel on both axes: widen the tighter direction about its centre.
        let scale = (pw / (bx1 - bx0)).min(ph / (by1 - by0)); // px per mm
        let (cx, cy) = ((bx0 + bx1) / 2.0, (by0 + by1) / 2.0);
        let (hw, hh) = (pw / scale / 2.0, ph / scale / 2.0);
        let (xlo, xhi, ylo, yhi) = (cx - hw, cx + hw, cy - hh, cy + hh);

        let mut chart = ChartBuilder::on(&area)
            .margin(sc.px(MARGIN))
            .x_label_area_size(sc.px(X_AREA))
            .y_label_area_size(sc.px(Y_AREA))
            .build_cartesian_2d(xlo..xhi, ylo..yhi)
            .map_err(de)?;
        let (xt, yt) = (TickFormat::new(xlo, xhi, 8), TickFormat::new(ylo, yhi, 8));
        let xf = move |v: &f64| xt.label(*v);
        let yf = move |v: &f64| yt.label(*v);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(8)
            .y_labels(8)
            .x_label_formatter(&xf)
            .y_label_formatter(&yf)
            .label_style(sc.text(TICK_PX))
            .axis_desc_style(sc.text(LABEL_PX))
            .x_desc("x (mm)")
            .y_desc("y (mm)")
            .axis_style(BLACK.stroke_width(sc.px(2)))
            .set_all_tick_mark_size(sc.px(6))
            .draw()
            .map_err(de)?;
        crate::audit::axis_label("x (mm)");
        crate::audit::axis_label("y (mm)");
        let plot = chart.plotting_area().get_pixel_range();
        crate::audit::plot_area((plot.0.start, plot.1.start, plot.0.end, plot.1.end));
        draw_exponents(&area, plot, Some(&xt), Some(&yt), false, sc)?;

        let (vlo, vhi) = self.vrange;
        let outline =
            scale * field.radius.iter().copied().fold(f64::INFINITY, f64::min) * 1e3 >= sc.f(4.0);
        // Discs well below the largest size (intruders among spheres) get a white edge: in the
        // colour of their neighbours they would vanish into the gaps between them.
        let largest = field.radius.iter().copied().fold(0.0, f64::max);
        let small = |r: f64| r < SMALL * largest;
        chart
            .draw_series((0..field.x.len()).map(|i| {
                let t = (field.value[i] - vlo) / (vhi - vlo);
                // At least one pixel, so tiny particles in a large system stay visible.
                let r_px = (field.radius[i] * 1e3 * scale).max(sc.f(1.0));
                let c = (field.x[i] * 1e3, field.y[i] * 1e3);
                let edge = if !outline {
                    TRANSPARENT.stroke_width(sc.px(0))
                } else if small(field.radius[i]) {
                    WHITE.stroke_width(sc.px(2))
                } else {
                    RGBColor(40, 40, 40).stroke_width(sc.px(1))
                };
                EmptyElement::at(c)
                    + Circle::new((0, 0), r_px, viridis_color(t).filled())
                    + Circle::new((0, 0), r_px, edge)
            }))
            .map_err(de)?;
        Ok(())
    }

    fn draw_colorbar<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        sc: Sc,
    ) -> Result<(), String> {
        let (vlo, vhi) = self.vrange;
        // Align the bar with the panels' plot areas (title strip on top, x-label area below).
        let mut chart = ChartBuilder::on(area)
            .margin_top(sc.px(MARGIN + TITLE_H))
            .margin_bottom(sc.px(MARGIN + X_AREA))
            .margin_left(sc.px(10))
            .margin_right(sc.px(20))
            .set_label_area_size(LabelAreaPosition::Right, sc.px(self.layout.bar_labels))
            .build_cartesian_2d(0.0..1.0, vlo..vhi)
            .map_err(de)?;
        let yt = TickFormat::new(vlo, vhi, BAR_TICKS);
        let yf = move |v: &f64| yt.label(*v);
        let steps = 256;
        chart
            .draw_series((0..steps).map(|i| {
                let a = vlo + (vhi - vlo) * i as f64 / steps as f64;
                let b = vlo + (vhi - vlo) * (i + 1) as f64 / steps as f64;
                let t = (i as f64 + 0.5) / steps as f64;
                Rectangle::new([(0.0, a), (1.0, b)], viridis_color(t).filled())
            }))
            .map_err(de)?;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(0.0, vlo), (1.0, vhi)],
                BLACK.stroke_width(sc.px(1)),
            )))
            .map_err(de)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_labels(BAR_TICKS)
            .y_label_formatter(&yf)
            .label_style(sc.text(TICK_PX))
            .axis_desc_style(sc.text(LABEL_PX))
            .y_desc(self.value_label)
            .set_all_tick_mark_size(sc.px(6))
            .draw()
            .map_err(de)?;
        crate::audit::axis_label(self.value_label);
        draw_exponents(
            area,
            chart.plotting_area().get_pixel_range(),
            None,
            Some(&yt),
            true,
            sc,
        )?;
        Ok(())
    }
}

impl Figure for FieldFigure<'_> {
    fn size(&self) -> (u32, u32) {
        let l = &self.layout;
        (l.cols * l.panel_w + l.bar_w, l.rows * l.panel_h)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        sc: Sc,
    ) -> Result<(), String> {
        let l = &self.layout;
        let (panels, bar) = root.split_horizontally(sc.px(l.cols * l.panel_w));
        for (k, field) in self.fields.iter().enumerate() {
            let (col, row) = (k as u32 % l.cols, k as u32 / l.cols);
            let (_, right) = panels.split_horizontally(sc.px(col * l.panel_w));
            let (column, _) = right.split_horizontally(sc.px(l.panel_w));
            let (_, below) = column.split_vertically(sc.px(row * l.panel_h));
            let (panel, _) = below.split_vertically(sc.px(l.panel_h));
            let title = self.titles.get(k).map(String::as_str).unwrap_or("");
            self.draw_panel(&panel, title, field, sc)?;
        }
        self.draw_colorbar(&bar, sc)
    }
}
