//! How the series of one chart are told apart, so that none can hide another.
//!
//! Series `k` has its own colour *and* its own marker shape, and every series after the
//! first is drawn with hollow markers and a dashed line (its own dash pattern) over a
//! hairline of its colour. Two identical series therefore both stay visible: the first
//! one's solid line shows between the second one's dashes, its filled markers inside the
//! second one's outlines. The hairline keeps every point of a dashed series drawn (no
//! peak can fall into a gap). The legend draws each sample exactly like that.

use plotters::element::{DashedPathElement, IntoDynElement};
use plotters::prelude::*;
use plotters::style::ShapeStyle;

use crate::style::{Sc, series_color};

/// Marker shapes, in the order series get them (cycles after eight).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Shape {
    Circle,
    Square,
    TriangleUp,
    Diamond,
    TriangleDown,
    Star,
    Pentagon,
    Hexagon,
}

const SHAPES: [Shape; 8] = [
    Shape::Circle,
    Shape::Square,
    Shape::TriangleUp,
    Shape::Diamond,
    Shape::TriangleDown,
    Shape::Star,
    Shape::Pentagon,
    Shape::Hexagon,
];

/// Dash patterns `(dash, gap)` in base pixels of series 1, 2, … (series 0 is solid).
const DASHES: [(u32, u32); 7] = [(12, 9), (6, 6), (18, 10), (3, 5), (9, 12), (14, 6), (4, 9)];

/// Line width of the series (base pixels) and of the hairline under a dashed one.
pub(crate) const LINE_W: u32 = 3;
const HAIRLINE_W: u32 = 1;

/// Length of the legend's line sample slot (base pixels); the text starts after it.
/// Long enough for three dashes and two gaps of the longest pattern, so that a gap shows on
/// either side of a marker drawn in the middle.
pub(crate) const SAMPLE_SLOT: i32 = 74;

/// Everything that tells series `k` apart from the others.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Look {
    /// Line and marker colour.
    pub color: RGBColor,
    /// Marker shape.
    pub shape: Shape,
    /// Filled marker (series 0) or outline only (later series).
    pub filled: bool,
    /// `None`: solid line; `Some((dash, gap))` in base pixels: dashes over a hairline.
    pub dash: Option<(u32, u32)>,
}

/// The look of series `k`.
pub(crate) fn look(k: usize) -> Look {
    Look {
        color: series_color(k),
        shape: SHAPES[k % SHAPES.len()],
        filled: k == 0,
        dash: (k > 0).then(|| DASHES[(k - 1) % DASHES.len()]),
    }
}

/// Vertices of a polygonal shape around (0, 0), screen y downwards, `sc` applied.
fn vertices(shape: Shape, sc: Sc) -> Vec<(f64, f64)> {
    let ring = |n: usize, r: f64, rot_deg: f64| -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| {
                let a = (rot_deg + 360.0 * i as f64 / n as f64).to_radians();
                (r * a.cos(), r * a.sin())
            })
            .collect()
    };
    let pts = match shape {
        Shape::Circle => Vec::new(),
        Shape::Square => ring(4, 8.5, 45.0),
        Shape::TriangleUp => ring(3, 9.0, -90.0),
        Shape::Diamond => ring(4, 8.5, -90.0),
        Shape::TriangleDown => ring(3, 9.0, 90.0),
        Shape::Pentagon => ring(5, 8.0, -90.0),
        Shape::Hexagon => ring(6, 8.0, 0.0),
        Shape::Star => {
            let (outer, inner) = (ring(5, 10.0, -90.0), ring(5, 4.2, -54.0));
            outer
                .into_iter()
                .zip(inner)
                .flat_map(|(o, i)| [o, i])
                .collect()
        }
    };
    pts.into_iter().map(|(x, y)| (sc.f(x), sc.f(y))).collect()
}

/// The outline band of the polygon `v` (either orientation, convex or not), `w` pixels wide
/// inside it, as one polygon: the outline, then the inset outline backwards (a hole under
/// both the non-zero and the even-odd rule). Drawn as a fill, so no thick-line joins are
/// needed (plotters' rasteriser fills a self-touching thick path with stray spans).
fn band(v: &[(f64, f64)], w: f64) -> Vec<(f64, f64)> {
    let n = v.len();
    let area2: f64 = (0..n)
        .map(|i| {
            let (a, b) = (v[i], v[(i + 1) % n]);
            a.0 * b.1 - b.0 * a.1
        })
        .sum();
    // Unit normal of edge i pointing into the polygon.
    let normal = |i: usize| {
        let (a, b) = (v[i], v[(i + 1) % n]);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let l = dx.hypot(dy);
        let s = if area2 > 0.0 { 1.0 } else { -1.0 };
        (-dy / l * s, dx / l * s)
    };
    let inner: Vec<(f64, f64)> = (0..n)
        .map(|i| {
            let (p, q) = (normal((i + n - 1) % n), normal(i));
            let k = w / (1.0 + p.0 * q.0 + p.1 * q.1);
            (v[i].0 + k * (p.0 + q.0), v[i].1 + k * (p.1 + q.1))
        })
        .collect();
    let mut out: Vec<(f64, f64)> = v.to_vec();
    out.push(v[0]);
    out.push(inner[0]);
    out.extend(inner[1..].iter().rev());
    out.push(inner[0]);
    out
}

/// The two parts of a marker, in pixels: a fill and an edge on top of it. Hollow markers
/// have a transparent fill and an edge of their colour; filled ones a fill of their colour
/// and a thin white edge.
pub(crate) enum Glyph {
    /// A circle of radius `r` pixels.
    Circle {
        r: u32,
        fill: ShapeStyle,
        edge: ShapeStyle,
    },
    /// A polygon; `band` is its edge as a polygon of its own (see [`band`]).
    Poly {
        vertices: Vec<(i32, i32)>,
        band: Vec<(i32, i32)>,
        fill: ShapeStyle,
        edge: ShapeStyle,
    },
}

impl Glyph {
    /// The marker of `look` at scale `sc`, centred on `(dx, dy)` pixels.
    pub(crate) fn new(look: &Look, sc: Sc, (dx, dy): (i32, i32)) -> Self {
        let c = look.color;
        let (fill, edge_color, w) = if look.filled {
            (c.filled(), WHITE, 1)
        } else {
            (TRANSPARENT.filled(), c, 2)
        };
        if look.shape == Shape::Circle {
            return Glyph::Circle {
                r: sc.px(7),
                fill,
                edge: edge_color.stroke_width(sc.px(w)),
            };
        }
        let v = vertices(look.shape, sc);
        let px = |p: &(f64, f64)| {
            (
                (p.0 + dx as f64).round() as i32,
                (p.1 + dy as f64).round() as i32,
            )
        };
        Glyph::Poly {
            vertices: v.iter().map(px).collect(),
            band: band(&v, sc.f(w as f64)).iter().map(px).collect(),
            fill,
            edge: edge_color.filled(),
        }
    }
}

/// Draws the markers of `look` at the data points `pts` on `chart`.
pub(crate) fn draw_markers<DB: DrawingBackend, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    pts: &[(f64, f64)],
    look: &Look,
    sc: Sc,
) -> Result<(), String>
where
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    let de = crate::style::de;
    match Glyph::new(look, sc, (0, 0)) {
        Glyph::Circle { r, fill, edge } => chart
            .draw_series(pts.iter().map(|&p| {
                EmptyElement::at(p) + Circle::new((0, 0), r, fill) + Circle::new((0, 0), r, edge)
            }))
            .map(|_| ())
            .map_err(de),
        Glyph::Poly {
            vertices,
            band,
            fill,
            edge,
        } => chart
            .draw_series(pts.iter().map(|&p| {
                EmptyElement::at(p)
                    + Polygon::new(vertices.clone(), fill)
                    + Polygon::new(band.clone(), edge)
            }))
            .map(|_| ())
            .map_err(de),
    }
}

/// Splits the pixel path `path` into dashes of `dash` pixels separated by gaps of `gap`
/// (the pattern runs on across vertices). Points are rounded to whole pixels; repeated
/// points are merged and dashes shorter than a pixel dropped (plotters' rasteriser
/// mishandles zero-length segments).
pub(crate) fn dashes(path: &[(i32, i32)], dash: f64, gap: f64) -> Vec<Vec<(i32, i32)>> {
    let mut out: Vec<Vec<(i32, i32)>> = Vec::new();
    if path.len() < 2 || dash <= 0.0 {
        return out;
    }
    let f = |p: (i32, i32)| (p.0 as f64, p.1 as f64);
    let mut on = true;
    let mut left = dash; // length left in the current dash or gap
    let mut cur: Vec<(f64, f64)> = vec![f(path[0])];
    let mut flush = |cur: &mut Vec<(f64, f64)>| {
        let mut d: Vec<(i32, i32)> = cur
            .iter()
            .map(|p| (p.0.round() as i32, p.1.round() as i32))
            .collect();
        d.dedup();
        if d.len() >= 2 {
            out.push(d);
        }
        cur.clear();
    };
    for w in path.windows(2) {
        let (mut a, b) = (f(w[0]), f(w[1]));
        let mut seg = (b.0 - a.0).hypot(b.1 - a.1);
        while seg > 0.0 {
            let step = left.min(seg);
            let t = step / seg;
            a = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
            seg -= step;
            left -= step;
            if on {
                cur.push(a);
            }
            if left <= 1e-9 {
                if on {
                    flush(&mut cur);
                } else {
                    cur.push(a);
                }
                on = !on;
                left = if on { dash } else { gap };
            }
        }
    }
    if on {
        flush(&mut cur);
    }
    out
}

/// The legend sample of `look` with its left end at `(x, y)`: its line (solid, or dashes
/// over a hairline) across the sample slot when `line`, with its marker in the middle when
/// `markers`.
///
/// One element type for every look (plotters' legend wants a single type, and a boxed
/// element cannot be nested here): the parts a look does not use are transparent, which
/// both backends skip.
pub(crate) fn legend_sample<'a, DB: DrawingBackend + 'a>(
    look: Look,
    markers: bool,
    line: bool,
    sc: Sc,
    (x, y): (i32, i32),
) -> impl IntoDynElement<'a, DB, (i32, i32)> {
    // No line: both of its parts transparent (and so skipped).
    let c = if line { look.color } else { RGBColor(0, 0, 0) };
    let line_style = |w: u32| -> ShapeStyle {
        if line {
            c.stroke_width(w)
        } else {
            TRANSPARENT.stroke_width(w)
        }
    };
    let slot = sc.i(SAMPLE_SLOT);
    // Points below are offsets from (x, y).
    let full = vec![(0, 0), (slot, 0)];
    let mid = (slot / 2, 0);
    let (base, dashed) = match look.dash {
        None => (
            PathElement::new(full, line_style(sc.px(LINE_W))),
            DashedPathElement::new(Vec::new(), 1, 1, TRANSPARENT),
        ),
        Some((d, g)) => {
            // A whole number of dashes, centred in the slot: every dash and gap ends on a
            // whole pixel, so plotters' own dashing of this straight line is exact.
            let (d, g) = (sc.i(d as i32), sc.i(g as i32));
            let n = ((slot + g) / (d + g)).max(1);
            let len = n * d + (n - 1) * g;
            let x0 = (slot - len) / 2;
            (
                PathElement::new(full, line_style(sc.px(HAIRLINE_W))),
                DashedPathElement::new(
                    vec![(x0, 0), (x0 + len, 0)],
                    d,
                    g,
                    line_style(sc.px(LINE_W)),
                ),
            )
        }
    };
    let none: ShapeStyle = TRANSPARENT.into();
    let (circle, poly) = match markers.then(|| Glyph::new(&look, sc, mid)) {
        None => ((1, none, none), (Vec::new(), Vec::new(), none, none)),
        Some(Glyph::Circle { r, fill, edge }) => {
            ((r, fill, edge), (Vec::new(), Vec::new(), none, none))
        }
        Some(Glyph::Poly {
            vertices,
            band,
            fill,
            edge,
        }) => ((1, none, none), (vertices, band, fill, edge)),
    };
    EmptyElement::at((x, y))
        + base
        + dashed
        + Circle::new(mid, circle.0, circle.1)
        + Circle::new(mid, circle.0, circle.2)
        + Polygon::new(poly.0, poly.2)
        + Polygon::new(poly.1, poly.3)
}

/// Draws the hairline of a dashed look through `pieces` (nothing for a solid one).
///
/// The hairlines of all series go down before any series' line: where a dashed series
/// runs over an earlier one, the earlier line then shows whole in the gaps, and where it
/// runs alone its hairline joins its dashes.
pub(crate) fn draw_hairline<DB: DrawingBackend, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    pieces: &[Vec<(f64, f64)>],
    look: &Look,
    sc: Sc,
) -> Result<(), String>
where
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    if look.dash.is_some() {
        let style = look.color.stroke_width(sc.px(HAIRLINE_W));
        chart
            .draw_series(pieces.iter().map(|p| PathElement::new(p.clone(), style)))
            .map_err(crate::style::de)?;
    }
    Ok(())
}

/// Draws series `k`'s line through the drawable `pieces` (data coordinates) on `chart`:
/// solid, or its dashes (the hairline is [`draw_hairline`]'s). `solid` forces a solid line
/// (offset traces, which never coincide).
pub(crate) fn draw_line<DB: DrawingBackend, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    pieces: &[Vec<(f64, f64)>],
    look: &Look,
    solid: bool,
    sc: Sc,
) -> Result<(), String>
where
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    let de = crate::style::de;
    let c = look.color;
    match look.dash {
        Some((d, g)) if !solid => {
            let (d, g) = (sc.f(d as f64), sc.f(g as f64));
            let mut elems = Vec::new();
            for p in pieces {
                let anchor = p[0];
                let a = chart.backend_coord(&anchor);
                let px: Vec<(i32, i32)> = p.iter().map(|q| chart.backend_coord(q)).collect();
                if px.iter().all(|q| *q == a) {
                    // A lone point (drawable_pieces' two copies) has no length to dash: it
                    // is drawn as the solid line draws it, a dot of the line width.
                    elems.push(
                        EmptyElement::at(anchor)
                            + PathElement::new(vec![(0, 0), (0, 0)], c.stroke_width(sc.px(LINE_W))),
                    );
                    continue;
                }
                for dash in dashes(&px, d, g) {
                    let rel: Vec<(i32, i32)> =
                        dash.iter().map(|q| (q.0 - a.0, q.1 - a.1)).collect();
                    elems.push(
                        EmptyElement::at(anchor)
                            + PathElement::new(rel, c.stroke_width(sc.px(LINE_W))),
                    );
                }
            }
            chart.draw_series(elems).map_err(de)?;
        }
        _ => {
            chart
                .draw_series(
                    pieces
                        .iter()
                        .map(|p| PathElement::new(p.clone(), c.stroke_width(sc.px(LINE_W)))),
                )
                .map_err(de)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn legend_samples_fit_three_dashes() {
        for (d, g) in DASHES {
            assert!(3 * d + 2 * g <= SAMPLE_SLOT as u32, "({d}, {g})");
        }
    }

    #[test]
    fn every_series_looks_different() {
        for j in 0..8 {
            for k in j + 1..8 {
                let (a, b) = (look(j), look(k));
                assert_ne!(a.shape, b.shape, "series {j} and {k}");
                assert_ne!(a.color, b.color, "series {j} and {k}");
                assert_ne!(a.dash, b.dash, "series {j} and {k}");
            }
        }
        assert!(look(0).filled && look(0).dash.is_none());
        assert!(!look(1).filled && look(1).dash.is_some());
    }

    #[test]
    fn dashes_follow_the_path_and_skip_the_gaps() {
        // 0..40 along x with dash 10, gap 5: [0,10], [15,25], [30,40].
        let d = dashes(&[(0, 0), (40, 0)], 10.0, 5.0);
        assert_eq!(
            d,
            vec![
                vec![(0, 0), (10, 0)],
                vec![(15, 0), (25, 0)],
                vec![(30, 0), (40, 0)]
            ]
        );
        // The pattern runs on round a corner: the second dash bends.
        let d = dashes(&[(0, 0), (12, 0), (12, 20)], 10.0, 4.0);
        assert_eq!(d[0], vec![(0, 0), (10, 0)]);
        assert_eq!(d[1], vec![(12, 2), (12, 12)]);
        assert_eq!(d[1..].concat().last(), Some(&(12, 20)));
        // No zero-length pieces, even from a tail shorter than a pixel.
        let d = dashes(&[(0, 0), (15, 0), (15, 0), (31, 0)], 10.0, 5.0);
        assert!(
            d.iter()
                .all(|p| p.len() >= 2 && p.windows(2).all(|w| w[0] != w[1]))
        );
    }
}
