//! Shared look: embedded font, colours, tick formatting, and the SVG+PNG renderer.

use std::fmt::Display;
use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{FontStyle, register_font};

use crate::VizError;
use crate::atomic::{check_parent, persist, temp_beside, with_suffix};

/// The font family name the figures use; the embedded DejaVu Sans is registered under it.
pub(crate) const FONT: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static FONT_ONCE: Once = Once::new();
static FONT_OK: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Registers the embedded TTF with plotters' ab_glyph text renderer, once per process.
/// Both backends need it: the SVG backend too asks the font for text extents (legend boxes,
/// label alignment), even though the SVG itself only names the family.
pub(crate) fn ensure_font() -> Result<(), VizError> {
    FONT_ONCE.call_once(|| {
        let ok = register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok()
            && register_font(FONT, FontStyle::Bold, FONT_BYTES).is_ok();
        FONT_OK.store(ok, std::sync::atomic::Ordering::SeqCst);
    });
    if FONT_OK.load(std::sync::atomic::Ordering::SeqCst) {
        Ok(())
    } else {
        Err(VizError::Font)
    }
}

/// Font sizes (pixels) for a 1000 × 700 figure printed at a journal column's width (8.5 cm,
/// 118 px/cm): ticks and legend 6.3 pt, axis labels 7.3 pt, title 7.8 pt; at full page width
/// (17.8 cm) twice that.
pub(crate) const TITLE_PX: u32 = 32;
pub(crate) const LABEL_PX: u32 = 30;
pub(crate) const TICK_PX: u32 = 26;
pub(crate) const LEGEND_PX: u32 = 26;

/// Default figure size for the line-type charts.
pub(crate) const LINE_FIG: (u32, u32) = (1000, 700);

/// Colour-blind-friendly qualitative palette (Okabe–Ito, with black moved last).
const PALETTE: [(u8, u8, u8); 8] = [
    (0, 114, 178),   // blue
    (213, 94, 0),    // vermillion
    (0, 158, 115),   // bluish green
    (204, 121, 167), // reddish purple
    (230, 159, 0),   // orange
    (86, 180, 233),  // sky blue
    (120, 120, 120), // grey (instead of the yellow, which is unreadable on white)
    (0, 0, 0),       // black
];

/// The `k`-th line colour (cycles).
pub(crate) fn series_color(k: usize) -> RGBColor {
    let (r, g, b) = PALETTE[k % PALETTE.len()];
    RGBColor(r, g, b)
}

/// Viridis colour map (perceptually uniform, readable in grey-scale print), sampled from
/// matplotlib's table at 17 evenly spaced points and linearly interpolated.
///
/// Kept instead of plotters' `colormaps::ViridisRGB`: that one interpolates only 8 control
/// points, which departs from matplotlib's map by up to 38 levels in one channel (at t = 0.875,
/// green-yellow (172, 221, 55) where matplotlib has (210, 226, 27)); this table stays within a
/// few levels of it everywhere.
const VIRIDIS: [(u8, u8, u8); 17] = [
    (68, 1, 84),
    (72, 26, 108),
    (71, 47, 125),
    (65, 68, 135),
    (57, 86, 140),
    (49, 104, 142),
    (42, 120, 142),
    (35, 137, 142),
    (31, 152, 139),
    (34, 168, 132),
    (53, 183, 121),
    (84, 197, 104),
    (122, 209, 81),
    (165, 219, 54),
    (210, 226, 27),
    (236, 229, 27),
    (253, 231, 37),
];

/// Viridis colour for `t` in `[0, 1]` (clamped; NaN maps to the low end) as RGB bytes.
pub fn viridis(t: f64) -> (u8, u8, u8) {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let pos = t * (VIRIDIS.len() - 1) as f64;
    let i = (pos.floor() as usize).min(VIRIDIS.len() - 2);
    let f = pos - i as f64;
    let lerp = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    (lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

pub(crate) fn viridis_color(t: f64) -> RGBColor {
    let (r, g, b) = viridis(t);
    RGBColor(r, g, b)
}

/// `n` in Unicode superscript digits (`-3` → `⁻³`); DejaVu Sans has all of these glyphs.
pub(crate) fn superscript(n: i32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if n < 0 {
        s.push('⁻');
    }
    for c in n.unsigned_abs().to_string().chars() {
        s.push(DIGITS[c.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

/// Tick labelling of one axis, matplotlib style: plain decimals when the axis magnitude
/// is between 1e-3 and 1e5, otherwise one shared power of ten (shown once, at the end of the
/// axis, by [`TickFormat::exponent_label`]) and short mantissas on the ticks. Every label has
/// just enough digits to tell neighbouring ticks apart.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickFormat {
    /// Distance between neighbouring ticks (data units).
    pub step: f64,
    /// Shared power of ten of the labels (0: plain numbers).
    pub exponent: i32,
}

impl TickFormat {
    /// The format for the ticks plotters places on `lo..hi` when asked for about `n`.
    pub fn new(lo: f64, hi: f64, n: usize) -> Self {
        let range: RangedCoordf64 = (lo..hi).into();
        let pts = range.key_points(n);
        let step = if pts.len() >= 2 {
            (pts[1] - pts[0]).abs()
        } else {
            (hi - lo).abs()
        };
        let scale = lo.abs().max(hi.abs());
        let exponent = if !(scale.is_finite() && scale > 0.0) || (1e-3..1e5).contains(&scale) {
            0
        } else {
            scale.log10().floor() as i32
        };
        Self { step, exponent }
    }

    /// The label of the tick at `v` (mantissa only when [`exponent`](Self::exponent) ≠ 0).
    pub fn label(&self, v: f64) -> String {
        if !v.is_finite() {
            return String::new();
        }
        let p = 10f64.powi(self.exponent);
        let (m, step) = (v / p, self.step / p);
        // Values that are zero up to the tick generator's rounding noise print as 0.
        if m == 0.0 || (step > 0.0 && m.abs() < step * 1e-9) {
            return "0".into();
        }
        let mut decimals = 0usize;
        if step > 0.0 && step.is_finite() {
            let e = step.log10().floor() as i32;
            decimals = (-e).max(0) as usize;
            // A step like 0.25 needs one digit more than its magnitude suggests.
            let lead = step / 10f64.powi(e);
            if (lead - lead.round()).abs() > 1e-6 {
                decimals += 1;
            }
        }
        let s = format!("{m:.decimals$}", decimals = decimals.min(12));
        if s.trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            "0".into()
        } else {
            s
        }
    }

    /// `×10ⁿ` to show once next to the axis, or `None` for plain labels.
    pub fn exponent_label(&self) -> Option<String> {
        (self.exponent != 0).then(|| format!("×10{}", superscript(self.exponent)))
    }
}

/// `(lo, hi)` of all values, padded by `pad` of the span; a zero span is widened so the
/// axis is still drawable.
pub(crate) fn padded_range(lo: f64, hi: f64, pad: f64) -> (f64, f64) {
    let span = hi - lo;
    if span <= 0.0 || !span.is_finite() {
        let w = if lo.abs() > 0.0 { lo.abs() * 0.1 } else { 1.0 };
        return (lo - w, hi + w);
    }
    (lo - pad * span, hi + pad * span)
}

/// Drawing scale: 1 for SVG, [`SUPERSAMPLE`] for the PNG, which is drawn large and then
/// box-filtered down because plotters' bitmap backend does not anti-alias lines.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Sc(pub u32);

impl Sc {
    /// `v` base pixels at this scale.
    pub(crate) fn px(self, v: u32) -> u32 {
        v * self.0
    }
    /// `v` base pixels at this scale, signed.
    pub(crate) fn i(self, v: i32) -> i32 {
        v * self.0 as i32
    }
    /// `v` base pixels at this scale, fractional.
    pub(crate) fn f(self, v: f64) -> f64 {
        v * self.0 as f64
    }
    /// The figure font at `px` base pixels.
    pub(crate) fn text(self, px: u32) -> TextStyle<'static> {
        (FONT, self.px(px)).into_font().color(&BLACK)
    }
}

/// PNG supersampling factor (each output pixel averages SUPERSAMPLE² drawn pixels).
pub(crate) const SUPERSAMPLE: u32 = 2;

/// Box-filters an RGB buffer of `(w*k) × (h*k)` pixels down to `w × h`.
fn downsample(src: &[u8], (w, h): (u32, u32), k: u32) -> Vec<u8> {
    let (w, h, k) = (w as usize, h as usize, k as usize);
    let sw = w * k;
    let mut out = vec![0u8; w * h * 3];
    let n = (k * k) as u32;
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0u32; 3];
            for dy in 0..k {
                let row = (y * k + dy) * sw;
                for dx in 0..k {
                    let p = (row + x * k + dx) * 3;
                    acc[0] += src[p] as u32;
                    acc[1] += src[p + 1] as u32;
                    acc[2] += src[p + 2] as u32;
                }
            }
            let o = (y * w + x) * 3;
            for c in 0..3 {
                out[o + c] = ((acc[c] + n / 2) / n) as u8;
            }
        }
    }
    out
}

/// Splits a strip of `strip` base pixels off the top of `area`, writes `title` centred in it
/// (plotters' own `titled` hugs the top edge so tall glyphs get clipped), and returns the rest.
/// A title too wide for the strip is set smaller (down to [`MIN_TITLE_PX`]) and, if still too
/// wide, broken into two lines at the space nearest its middle.
pub(crate) fn title_strip<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    px: u32,
    strip: u32,
    sc: Sc,
) -> Result<DrawingArea<DB, Shift>, String> {
    let (top, rest) = area.split_vertically(sc.px(strip));
    if title.is_empty() {
        return Ok(rest);
    }
    let (w, h) = top.dim_in_pixel();
    let avail = w.saturating_sub(sc.px(40));
    let fits = |t: &str, px: u32| -> Result<bool, String> {
        Ok(rich_width(&top, t, px, sc)? as u32 <= avail)
    };
    // Lines broken by the caller (`\n`) are kept; each is shrunk to fit like a title.
    let mut lines: Vec<String> = title.split('\n').map(str::to_string).collect();
    for l in &lines {
        crate::audit::title(&plain_text(l));
    }
    let fits_all = |px: u32| -> Result<bool, String> {
        for l in &lines {
            if !fits(l, px)? {
                return Ok(false);
            }
        }
        Ok(true)
    };
    let mut size = px;
    while size > MIN_TITLE_PX && !fits_all(size)? {
        size -= 1;
    }
    if lines.len() == 1 && !fits(title, size)? {
        crate::audit::wrapped(&plain_text(title));
        let mid = title.len() / 2;
        let split = title
            .char_indices()
            .filter(|&(_, c)| c == ' ')
            .map(|(i, _)| i)
            .min_by_key(|&i| i.abs_diff(mid));
        if let Some(i) = split {
            lines = vec![title[..i].to_string(), title[i + 1..].to_string()];
        }
    }
    let line_h = sc.f(size as f64 * 1.15);
    let n = lines.len() as f64;
    for (k, line) in lines.into_iter().enumerate() {
        let y = h as f64 / 2.0 + sc.f(4.0) + (k as f64 - (n - 1.0) / 2.0) * line_h;
        draw_rich(
            &top,
            &line,
            ((w / 2) as i32, y.round() as i32),
            size,
            HPos::Center,
            false,
            BLACK,
            sc,
        )?;
    }
    Ok(rest)
}

/// Smallest font size a title is shrunk to before it is wrapped.
pub(crate) const MIN_TITLE_PX: u32 = 22;

/// Rough pixel width of `s` in the sans font at `px` base pixels (DejaVu Sans averages
/// ~0.6 em per glyph); only used to reserve margins before a chart exists, so
/// over-estimating slightly is harmless.
pub(crate) fn text_width(s: &str, px: u32) -> u32 {
    (s.chars().count() as f64 * px as f64 * 0.62).ceil() as u32
}

/// Writes the shared `×10ⁿ` of scientific axes once: the x one right-aligned under the
/// x tick labels, the y one just above the top of the y axis (left or right side).
pub(crate) fn draw_exponents<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    plot: (std::ops::Range<i32>, std::ops::Range<i32>),
    x: Option<&TickFormat>,
    y: Option<&TickFormat>,
    y_on_right: bool,
    sc: Sc,
) -> Result<(), String> {
    // `plot` is in absolute backend pixels; `root` may be a sub-area.
    let (bx, by) = root.get_base_pixel();
    let (xr, yr) = (
        (plot.0.start - bx)..(plot.0.end - bx),
        (plot.1.start - by)..(plot.1.end - by),
    );
    if let Some(e) = x.and_then(TickFormat::exponent_label) {
        let style = sc.text(TICK_PX).pos(Pos::new(HPos::Right, VPos::Top));
        root.draw(&Text::new(
            e,
            (xr.end, yr.end + sc.i(TICK_PX as i32 + 16)),
            style,
        ))
        .map_err(de)?;
    }
    if let Some(e) = y.and_then(TickFormat::exponent_label) {
        let (h, px) = if y_on_right {
            (HPos::Right, xr.end + sc.i(60))
        } else {
            (HPos::Left, xr.start)
        };
        let style = sc.text(TICK_PX).pos(Pos::new(h, VPos::Bottom));
        root.draw(&Text::new(e, (px, yr.start - sc.i(6)), style))
            .map_err(de)?;
    }
    Ok(())
}

/// `s` split into runs of normal and subscript text: `m_c` sets `c` as a subscript,
/// `E_{max}` sets `max`; `\_` is a literal underscore. Runs are `(text, subscript)`.
pub(crate) fn rich_runs(s: &str) -> Vec<(String, bool)> {
    let mut runs: Vec<(String, bool)> = Vec::new();
    let push = |c: char, sub: bool, runs: &mut Vec<(String, bool)>| match runs.last_mut() {
        Some((t, s)) if *s == sub => t.push(c),
        _ => runs.push((c.to_string(), sub)),
    };
    let mut it = s.chars().peekable();
    while let Some(c) = it.next() {
        match c {
            '\\' if it.peek() == Some(&'_') => {
                it.next();
                push('_', false, &mut runs);
            }
            '_' => match it.next() {
                Some('{') => {
                    for d in it.by_ref() {
                        if d == '}' {
                            break;
                        }
                        push(d, true, &mut runs);
                    }
                }
                Some(d) => push(d, true, &mut runs),
                None => push('_', false, &mut runs),
            },
            _ => push(c, false, &mut runs),
        }
    }
    runs
}

/// `s` as displayed: the subscript markers (`m_c`, `E_{max}`) removed, `\_` made `_`.
pub fn plain_text(s: &str) -> String {
    rich_runs(s).into_iter().map(|r| r.0).collect()
}

/// Size of subscripts relative to the text they belong to.
const SUB_SCALE: f64 = 0.72;

/// The pixel width of `s` (with its subscripts) set at `px` base pixels on `area`.
pub(crate) fn rich_width<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &str,
    px: u32,
    sc: Sc,
) -> Result<i32, String> {
    let mut w = 0;
    for (t, sub) in rich_runs(s) {
        let size = if sub { sub_px(px) } else { px };
        w += area.estimate_text_size(&t, &sc.text(size)).map_err(de)?.0 as i32;
    }
    Ok(w)
}

fn sub_px(px: u32) -> u32 {
    ((px as f64 * SUB_SCALE).round() as u32).max(8)
}

/// Draws `s` with its subscripts ([`rich_runs`]) on `area`, its vertical centre at `(x, y)`
/// (pixels relative to `area`), left-aligned, centred or right-aligned on `x` by `h`;
/// `rotated` sets it reading upwards (a y-axis label), centred on `(x, y)` along its length
/// whatever `h`. Returns the width drawn (pixels).
#[allow(clippy::too_many_arguments)]
pub(crate) fn draw_rich<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &str,
    (x, y): (i32, i32),
    px: u32,
    h: HPos,
    rotated: bool,
    color: RGBColor,
    sc: Sc,
) -> Result<i32, String> {
    let total = rich_width(area, s, px, sc)?;
    let start = match (rotated, h) {
        (true, _) | (false, HPos::Center) => -total / 2,
        (false, HPos::Left) => 0,
        (false, HPos::Right) => -total,
    };
    let mut at = start;
    let drop = (sc.px(px) as f64 * 0.32).round() as i32;
    for (t, sub) in rich_runs(s) {
        let size = if sub { sub_px(px) } else { px };
        let mut style = sc
            .text(size)
            .color(&color)
            .pos(Pos::new(HPos::Left, VPos::Center));
        let shift = if sub { drop } else { 0 };
        let w = area.estimate_text_size(&t, &style).map_err(de)?.0 as i32;
        let p = if rotated {
            style = style.transform(plotters::style::FontTransform::Rotate270);
            (x + shift, y - at)
        } else {
            (x + at, y + shift)
        };
        area.draw(&Text::new(t, p, style)).map_err(de)?;
        at += w;
    }
    Ok(total)
}

/// Draws the x label centred under the plot area `plot` (absolute backend pixels) and the y
/// label, reading upwards, `y_gap` base pixels left of it; both with subscripts, both noted
/// for [`crate::audit`]. `x_label == None`: an x axis shared with the panel below, labelled
/// there.
pub(crate) fn draw_axis_labels<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    plot: (std::ops::Range<i32>, std::ops::Range<i32>),
    x_label: Option<&str>,
    y_label: &str,
    y_gap: u32,
    sc: Sc,
) -> Result<(), String> {
    let (bx, by) = root.get_base_pixel();
    let (xr, yr) = (
        (plot.0.start - bx)..(plot.0.end - bx),
        (plot.1.start - by)..(plot.1.end - by),
    );
    crate::audit::axis_label(&plain_text(y_label));
    if let Some(x_label) = x_label {
        crate::audit::axis_label(&plain_text(x_label));
        let below = yr.end + sc.i((TICK_PX + 14 + LABEL_PX / 2 + 6) as i32);
        draw_rich(
            root,
            x_label,
            ((xr.start + xr.end) / 2, below),
            LABEL_PX,
            HPos::Center,
            false,
            BLACK,
            sc,
        )?;
    }
    let left = xr.start - sc.i(y_gap as i32);
    draw_rich(
        root,
        y_label,
        (left, (yr.start + yr.end) / 2),
        LABEL_PX,
        HPos::Center,
        true,
        BLACK,
        sc,
    )?;
    Ok(())
}

/// Converts any displayable error to the string the renderer reports.
pub(crate) fn de<E: Display>(e: E) -> String {
    e.to_string()
}

/// A figure that can be drawn onto any plotters backend.
pub(crate) trait Figure {
    /// Pixel size of both outputs.
    fn size(&self) -> (u32, u32);
    /// Draws the whole figure onto `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, sc: Sc)
    -> Result<(), String>;
}

/// Draws `fig` to `<stem>.svg` and `<stem>.png` (both atomically) and returns their paths.
pub(crate) fn render(stem: &Path, fig: &impl Figure) -> Result<Vec<PathBuf>, VizError> {
    ensure_font()?;
    let svg_path = with_suffix(stem, "svg");
    let png_path = with_suffix(stem, "png");
    check_parent(&svg_path)?;
    let size = fig.size();

    let mut svg = String::new();
    // Only the SVG pass is recorded: the PNG is the same picture at twice the pixels.
    crate::audit::begin(size);
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        let drawn = root
            .fill(&WHITE)
            .map_err(de)
            .and_then(|_| fig.draw(&root, Sc(1)))
            .and_then(|_| root.present().map_err(de));
        if let Err(message) = drawn {
            crate::audit::abandon();
            return Err(VizError::Drawing {
                path: svg_path.clone(),
                message,
            });
        }
    }
    crate::audit::end(svg_path.clone());
    crate::atomic::write_atomic(&svg_path, svg.as_bytes())?;

    // Draw large into memory, shrink, then hand the pixels to the PNG encoder. The encoder
    // chooses the format from the extension, so the temp file ends in .png.
    let k = SUPERSAMPLE;
    let mut big = vec![0u8; (size.0 * k) as usize * (size.1 * k) as usize * 3];
    let drawn = {
        let root =
            BitMapBackend::with_buffer(&mut big, (size.0 * k, size.1 * k)).into_drawing_area();
        root.fill(&WHITE)
            .map_err(de)
            .and_then(|_| fig.draw(&root, Sc(k)))
            .and_then(|_| root.present().map_err(de))
    };
    drawn.map_err(|message| VizError::Drawing {
        path: png_path.clone(),
        message,
    })?;
    let small = downsample(&big, size, k);
    drop(big);
    let tmp = temp_beside(&png_path, ".png")?;
    let drawn = {
        let mut backend = BitMapBackend::new(tmp.path(), size);
        backend
            .blit_bitmap((0, 0), size, &small)
            .map_err(de)
            .and_then(|_| backend.present().map_err(de))
    };
    if let Err(message) = drawn {
        // Dropping `tmp` removes the temporary file.
        return Err(VizError::Drawing {
            path: png_path,
            message,
        });
    }
    persist(tmp, &png_path)?;
    Ok(vec![svg_path, png_path])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_plain_and_scientific() {
        // Plain axes: as many decimals as the step needs.
        let f = TickFormat {
            step: 0.5,
            exponent: 0,
        };
        assert_eq!(
            (f.label(0.0), f.label(1.5), f.label(-2.0)),
            ("0".into(), "1.5".into(), "-2.0".into())
        );
        assert_eq!(
            TickFormat {
                step: 0.25,
                exponent: 0
            }
            .label(0.75),
            "0.75"
        );
        assert_eq!(
            TickFormat {
                step: 1000.0,
                exponent: 0
            }
            .label(3000.0),
            "3000"
        );
        // Rounding noise of the tick generator must not print as a tiny number or "-0".
        assert_eq!(f.label(1e-17), "0");
        assert_eq!(f.label(-1e-17), "0");
        assert_eq!(f.exponent_label(), None);
        // Shared exponent: mantissas only.
        let t = TickFormat {
            step: 2e-5,
            exponent: -4,
        };
        assert_eq!(
            (t.label(2e-5), t.label(1.2e-4)),
            ("0.2".into(), "1.2".into())
        );
        assert_eq!(t.exponent_label().as_deref(), Some("×10⁻⁴"));
        let a = TickFormat {
            step: 1e5,
            exponent: 5,
        };
        assert_eq!(
            (a.label(3e5), a.exponent_label().unwrap()),
            ("3".into(), "×10⁵".into())
        );
    }

    #[test]
    fn tick_format_picks_exponent_from_axis_magnitude() {
        let t = TickFormat::new(0.0, 2e-4, 10);
        assert_eq!(t.exponent, -4);
        // At most 10 ticks on a 2e-4 span: plotters' nice step is 5e-5 (2e-5 would give 11).
        assert!((t.step - 5e-5).abs() < 1e-12, "step {}", t.step);
        assert_eq!(TickFormat::new(-500.0, 9000.0, 8).exponent, 0);
        assert_eq!(TickFormat::new(0.0, 2.5e5, 8).exponent, 5);
        assert_eq!(TickFormat::new(0.001, 0.002, 8).exponent, 0);
    }

    #[test]
    fn viridis_ends_and_clamping() {
        assert_eq!(viridis(0.0), (68, 1, 84));
        assert_eq!(viridis(1.0), (253, 231, 37));
        assert_eq!(viridis(-3.0), viridis(0.0));
        assert_eq!(viridis(7.0), viridis(1.0));
        // Midpoint between two table entries is their average.
        let mid = viridis(0.5 / 16.0);
        assert_eq!(mid, (70, 14, 96));
    }

    #[test]
    fn padded_range_handles_degenerate_span() {
        assert_eq!(padded_range(0.0, 10.0, 0.1), (-1.0, 11.0));
        let (lo, hi) = padded_range(5.0, 5.0, 0.1);
        assert!(lo < 5.0 && hi > 5.0);
        let (lo, hi) = padded_range(0.0, 0.0, 0.1);
        assert!(lo < 0.0 && hi > 0.0);
    }
}
