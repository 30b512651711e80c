//! Log axes and coinciding series, checked from the outside: where the SVG puts tick labels
//! and points on a log axis, what the labels say, that non-positive values are named errors
//! that write nothing, and that a series identical to another is still drawn differently
//! (legend included).

mod common;

use common::*;
use dem_viz::*;

/// `(x, y)` of a tick label, or a panic naming it.
fn label_at(svg: &str, text: &str) -> (f64, f64) {
    text_pos(svg, text).unwrap_or_else(|| panic!("no tick label {text:?}"))
}

/// The contents of every `<text>` element.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text ")
        .skip(1)
        .map(|t| {
            let open = t.find('>').unwrap() + 1;
            let close = t.find("</text>").unwrap();
            t[open..close].trim().to_string()
        })
        .collect()
}

/// `(x, y)` of every `<text>` whose content is exactly `content`.
fn all_text_pos(svg: &str, content: &str) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find("<text ") {
        let tail = &rest[i..];
        let close = tail.find("</text>").expect("closing tag");
        if let Some(p) = text_pos(&tail[..close + 7], content) {
            out.push(p);
        }
        rest = &tail[close..];
    }
    out
}

#[test]
fn log_axes_put_powers_of_ten_at_equal_steps_and_points_between_them() {
    let dir = fresh_dir("log-mapping");
    // Cost 1e1 … 1e5, error 1e-8 … 1e0: four and eight decades.
    let x = vec![1e1, 1e2, 1e3, 1e4, 1e5];
    let y = vec![1e0, 1e-2, 1e-4, 1e-6, 1e-8];
    let axes = Axes::new("", "force evaluations", "error").log_x().log_y();
    let paths = profile_plot(
        &dir.join("wp"),
        &axes,
        &[Series::new("", x.clone(), y.clone())],
        true,
    )
    .unwrap();
    let svg = std::fs::read_to_string(&paths[0]).unwrap();
    // x labels 10¹ … 10⁵, equally spaced (a decade is a decade anywhere on the axis).
    let xs: Vec<f64> = ["10¹", "10²", "10³", "10⁴", "10⁵"]
        .iter()
        .map(|t| label_at(&svg, t).0)
        .collect();
    let step = (xs[4] - xs[0]) / 4.0;
    assert!(step > 100.0, "decades are wide: {xs:?}");
    for (k, &px) in xs.iter().enumerate() {
        assert!(
            (px - (xs[0] + k as f64 * step)).abs() <= 1.0,
            "10^{} at {px}, expected {}",
            k + 1,
            xs[0] + k as f64 * step
        );
    }
    // y labels: 8 decades, every second one labelled (10⁰, 10⁻², …), equally spaced.
    let ys: Vec<f64> = ["10⁰", "10⁻²", "10⁻⁴", "10⁻⁶", "10⁻⁸"]
        .iter()
        .map(|t| label_at(&svg, t).1)
        .collect();
    let ystep = (ys[4] - ys[0]) / 4.0;
    assert!(ystep > 50.0, "y grows downwards: {ys:?}");
    for (k, &py) in ys.iter().enumerate() {
        assert!((py - (ys[0] + k as f64 * ystep)).abs() <= 1.0, "{ys:?}");
    }
    // The points sit on their labels: marker k at (10^(k+1), 10^(-2k)).
    let dots: Vec<(f64, f64)> = elements(&svg, "circle")
        .iter()
        .filter(|c| attr_str(c, "fill") != "none")
        .map(|c| (attr(c, "cx"), attr(c, "cy")))
        .collect();
    assert_eq!(dots.len(), 5);
    for (k, &(cx, cy)) in dots.iter().enumerate() {
        assert!((cx - xs[k]).abs() <= 1.0, "point {k} x {cx} vs {}", xs[k]);
        assert!((cy - ys[k]).abs() <= 1.0, "point {k} y {cy} vs {}", ys[k]);
    }

    // 3e3 lies log10(3) = 0.477 of a decade right of 1e3.
    let third = Series::new("", vec![1e1, 3e3, 1e5], vec![1e-8, 1e-4, 1e0]);
    let paths = profile_plot(&dir.join("mid"), &axes, &[third], true).unwrap();
    let svg = std::fs::read_to_string(&paths[0]).unwrap();
    let cx = elements(&svg, "circle")
        .iter()
        .filter(|c| attr_str(c, "fill") != "none")
        .map(|c| attr(c, "cx"))
        .nth(1)
        .unwrap();
    let want = xs[2] + 3f64.log10() * step;
    assert!((cx - want).abs() <= 1.0, "3e3 at {cx}, expected {want}");
}

#[test]
fn short_log_ranges_get_readable_intermediate_labels() {
    let dir = fresh_dir("log-short");
    // dt / auto 0.25 … 4 (1.2 decades) against ns 20 … 60: plain 1-2-(3-)5 labels.
    let s = Series::new("", vec![0.25, 1.0, 4.0], vec![20.0, 45.0, 60.0]);
    let axes = Axes::new("", "dt / automatic dt", "ns").log_x().log_y();
    let paths = profile_plot(&dir.join("short"), &axes, &[s], true).unwrap();
    let svg = std::fs::read_to_string(&paths[0]).unwrap();
    for t in ["0.3", "0.5", "1", "2", "3", "20", "30", "40", "50", "60"] {
        assert!(text_pos(&svg, t).is_some(), "label {t:?} missing");
    }
    // 0.5, 1, 2 are a factor of two apart: equal steps.
    let (a, b, c) = (
        label_at(&svg, "0.5").0,
        label_at(&svg, "1").0,
        label_at(&svg, "2").0,
    );
    assert!(((b - a) - (c - b)).abs() <= 1.0, "{a} {b} {c}");
    // No shared ×10ⁿ on log axes: each label carries its own magnitude.
    assert!(
        texts(&svg).iter().all(|t| !t.starts_with('×')),
        "no shared exponent label"
    );

    // Small values spanning little: mantissa × power labels instead of long decimals.
    let s = Series::new("", vec![1.0, 2.0], vec![2e-6, 9e-6]);
    let axes = Axes::new("", "x", "y").log_y();
    let paths = profile_plot(&dir.join("tiny"), &axes, &[s], false).unwrap();
    let svg = std::fs::read_to_string(&paths[0]).unwrap();
    for t in ["2×10⁻⁶", "5×10⁻⁶", "8×10⁻⁶"] {
        assert!(text_pos(&svg, t).is_some(), "label {t:?} missing");
    }
}

#[test]
fn non_positive_values_on_a_log_axis_are_named_errors_and_write_nothing() {
    let dir = fresh_dir("log-errors");
    let axes = Axes::new("", "dt (s)", "error").log_x().log_y();
    let good = Series::new("rk4", vec![1e-3, 1e-2], vec![1e-9, 1e-5]);
    // An exact zero error (a run equal to its reference) must not vanish silently.
    let zero = Series::new("verlet", vec![1e-3, 1e-2, 1e-1], vec![1e-6, 0.0, 1e-2]);
    let err = profile_plot(&dir.join("a"), &axes, &[good.clone(), zero], true).unwrap_err();
    match &err {
        VizError::NonPositiveOnLogAxis { what, index, value } => {
            assert_eq!(
                (what.as_str(), *index, *value),
                ("series 'verlet' y", 1, 0.0)
            );
        }
        other => panic!("wrong error {other:?}"),
    }
    let msg = err.to_string();
    assert!(
        msg.contains("series 'verlet' y[1] = 0") && msg.contains("logarithmic"),
        "{msg}"
    );
    // x too, and line_plot too; a negative value is named with its sign.
    let neg = Series::new("", vec![1.0, -2.0], vec![1.0, 2.0]);
    match line_plot(&dir.join("b"), &axes, &[neg]).unwrap_err() {
        VizError::NonPositiveOnLogAxis { what, index, value } => {
            assert_eq!((what.as_str(), index, value), ("series #0 x", 1, -2.0));
        }
        other => panic!("wrong error {other:?}"),
    }
    // The same values are fine on linear axes.
    let lin = Axes::new("", "x", "y");
    let ok = Series::new("", vec![1.0, -2.0], vec![0.0, 2.0]);
    line_plot(&dir.join("c"), &lin, &[ok]).unwrap();
    // Error bands on a log y axis: a lower bound of 0 is named.
    let band = ErrorBand {
        lower: vec![0.0, 1e-6],
        upper: vec![1e-8, 1e-4],
    };
    match profile_plot_with_errors(
        &dir.join("d"),
        &axes,
        &[good],
        &[Some(band)],
        ErrorStyle::Bars,
        true,
    )
    .unwrap_err()
    {
        VizError::NonPositiveOnLogAxis { what, index, .. } => {
            assert_eq!(
                (what.as_str(), index),
                ("error band of series 'rk4' lower", 0)
            );
        }
        other => panic!("wrong error {other:?}"),
    }
    // Regime map: a cell or a marker at 0 on a log axis.
    let names = vec!["a".to_string()];
    let cells = [Cell {
        x: 1.0,
        y: 1.0,
        category: 0,
    }];
    let marker = [Marker {
        label: "steel".into(),
        x: 0.0,
        y: 1.0,
    }];
    match category_map(&dir.join("e"), &axes, &names, &cells, (0.1, 0.1), &marker).unwrap_err() {
        VizError::NonPositiveOnLogAxis { what, value, .. } => {
            assert_eq!((what.as_str(), value), ("marker 'steel' x", 0.0));
        }
        other => panic!("wrong error {other:?}"),
    }
    // Offset traces are shifted additively: a log y axis is refused.
    let tr = Series::new("", vec![1.0, 2.0], vec![1.0, 2.0]);
    assert!(matches!(
        offset_traces(&dir.join("f"), &axes, &[tr], 1.0),
        Err(VizError::InvalidArgument { .. })
    ));
    // Nothing was written for any of the refused figures.
    assert_eq!(listing(&dir), vec!["c.png", "c.svg"]);
}

#[test]
fn regime_map_on_log_axes_spans_cells_in_decades() {
    let dir = fresh_dir("log-map");
    let r = [0.01, 0.1, 1.0, 10.0, 100.0];
    let mut cells = Vec::new();
    for (i, &m) in r.iter().enumerate() {
        for &k in &r {
            cells.push(Cell {
                x: m,
                y: k,
                category: i % 2,
            });
        }
    }
    let names = vec!["directional".to_string(), "pulsed".to_string()];
    let axes = Axes::new("", "mass ratio", "stiffness ratio")
        .log_x()
        .log_y();
    let paths = category_map(&dir.join("map"), &axes, &names, &cells, (0.5, 0.5), &[]).unwrap();
    let svg = std::fs::read_to_string(&paths[0]).unwrap();
    // The same labels are on both axes: the x one is the lower.
    let xs: Vec<f64> = ["10⁻²", "10⁻¹", "10⁰", "10¹", "10²"]
        .iter()
        .map(|t| {
            let p = all_text_pos(&svg, t);
            assert_eq!(p.len(), 2, "{t} on both axes");
            p.into_iter().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap().0
        })
        .collect();
    // Cells of half a decade each side: each is exactly one label step wide and centred
    // on its label; neighbouring cells touch.
    let step = xs[1] - xs[0];
    let rects: Vec<(f64, f64)> = elements(&svg, "rect")
        .iter()
        .filter(|e| attr_str(e, "fill") != "#FFFFFF")
        .map(|e| (attr(e, "x"), attr(e, "width")))
        .filter(|&(_, w)| (w - step).abs() <= 2.0)
        .collect();
    assert_eq!(rects.len(), 25, "one rectangle per cell, a decade wide");
    for (k, &x) in xs.iter().enumerate() {
        assert!(
            rects.iter().any(|&(x0, w)| (x0 + w / 2.0 - x).abs() <= 1.0),
            "a cell centred on label {k}"
        );
    }
}

/// One `<polyline>`: stroke colour, stroke width, points.
type Stroke = (String, f64, Vec<(f64, f64)>);

/// Every `<polyline>` of the SVG.
fn strokes(svg: &str) -> Vec<Stroke> {
    elements(svg, "polyline")
        .iter()
        .map(|e| {
            let pts = attr_str(e, "points")
                .split_whitespace()
                .map(|p| {
                    let (x, y) = p.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect();
            (
                attr_str(e, "stroke").to_string(),
                attr(e, "stroke-width"),
                pts,
            )
        })
        .collect()
}

#[test]
fn an_identical_second_series_is_drawn_differently_and_so_is_its_legend() {
    let dir = fresh_dir("coincide");
    let x = vec![1e3, 1e4, 1e5, 1e6];
    let y = vec![1e-2, 1e-4, 1e-6, 1e-8];
    let axes = Axes::new("", "force evaluations", "error").log_x().log_y();
    let one = [Series::new("verlet", x.clone(), y.clone())];
    let two = [
        Series::new("verlet", x.clone(), y.clone()),
        Series::new("verlet-f32", x.clone(), y.clone()),
    ];
    let svg1 =
        std::fs::read_to_string(&profile_plot(&dir.join("one"), &axes, &one, true).unwrap()[0])
            .unwrap();
    let svg2 =
        std::fs::read_to_string(&profile_plot(&dir.join("two"), &axes, &two, true).unwrap()[0])
            .unwrap();
    let (blue, orange) = ("#0072B2", "#D55E00");
    assert!(!svg1.contains(orange));
    // The first series is drawn the same in both: solid line, filled circles.
    let solid = |svg: &str| -> Vec<Vec<(f64, f64)>> {
        strokes(svg)
            .into_iter()
            .filter(|(c, w, _)| c == blue && *w == 3.0)
            .map(|s| s.2)
            .collect()
    };
    assert_eq!(solid(&svg1)[0], solid(&svg2)[0]);
    let filled = |svg: &str, color: &str| {
        elements(svg, "circle")
            .iter()
            .filter(|c| attr_str(c, "fill") == color)
            .count()
    };
    assert_eq!(filled(&svg2, blue), 4 + 1, "four points and the legend");
    // The second: a hairline under dashes, so the first one shows between them.
    let s2 = strokes(&svg2);
    let hair: Vec<_> = s2
        .iter()
        .filter(|(c, w, _)| c == orange && *w == 1.0)
        .collect();
    let dashes: Vec<_> = s2
        .iter()
        .filter(|(c, w, _)| c == orange && *w == 3.0)
        .collect();
    assert_eq!(hair.len(), 2, "one hairline in the plot, one in the legend");
    let len = |p: &[(f64, f64)]| -> f64 {
        p.windows(2)
            .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
            .sum()
    };
    let plot_len = len(&hair[0].2);
    let dashed_len: f64 = dashes.iter().map(|d| len(&d.2)).sum();
    assert!(
        dashes.len() > 10 && dashed_len > 0.3 * plot_len && dashed_len < 0.8 * plot_len,
        "{} dashes covering {dashed_len} of {plot_len} px",
        dashes.len()
    );
    // Its markers are hollow squares (outline bands), not circles: 4 points + legend.
    let squares = elements(&svg2, "polygon")
        .iter()
        .filter(|p| attr_str(p, "fill") == orange)
        .count();
    assert_eq!(squares, 4 + 1);
    assert_eq!(filled(&svg2, orange), 0);
    // The legend sample of the second series is dashed as well: its hairline is the
    // sample slot, and at least two dashes lie on it.
    let (lx, ly) = label_at(&svg2, "verlet-f32");
    let sample = hair
        .iter()
        .find(|h| {
            h.2.len() == 2 && h.2[0].1 == h.2[1].1 && (h.2[0].1 - ly).abs() < 20.0 && h.2[1].0 < lx
        })
        .expect("legend hairline next to the label");
    let on_sample = dashes
        .iter()
        .filter(|d| d.2.iter().all(|p| (p.1 - sample.2[0].1).abs() < 0.5))
        .count();
    assert!(on_sample >= 2, "{on_sample} dashes in the legend sample");
}

#[test]
fn a_lone_point_of_a_dashed_series_is_still_drawn() {
    let dir = fresh_dir("lone-point");
    let series = [
        Series::new("", vec![1.0, 10.0], vec![1.0, 100.0]),
        Series::new("", vec![3.0], vec![9.0]),
    ];
    let axes = Axes::new("", "x", "y").log_x().log_y();
    let paths = line_plot(&dir.join("lone"), &axes, &series).unwrap();
    let svg = std::fs::read_to_string(&paths[0]).unwrap();
    // No dash can be cut from a zero-length path: the point is a dot of the line width.
    let dots = strokes(&svg)
        .into_iter()
        .filter(|(c, w, p)| c == "#D55E00" && *w == 3.0 && p.len() == 2 && p[0] == p[1])
        .count();
    assert_eq!(dots, 1);
}
