//! Every figure type is written into a temp dir and checked from the outside: both files
//! exist, the PNG header has the right size, the SVG carries the labels and puts things
//! where the geometry says they must be; bad input gives the named error.

mod common;

use common::*;
use dem_viz::*;

fn pulses() -> Vec<Series> {
    let t: Vec<f64> = (0..200).map(|i| i as f64 * 1e-6).collect();
    ["sensor 1A", "sensor 1B", "sensor 1C"]
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let t0 = 40e-6 + 40e-6 * k as f64;
            let y = t
                .iter()
                .map(|&ti| 3000.0 * (-((ti - t0) / 10e-6).powi(2)).exp())
                .collect();
            Series::new(*name, t.clone(), y)
        })
        .collect()
}

fn check_pair(paths: &[std::path::PathBuf], stem: &std::path::Path) -> String {
    assert_eq!(paths.len(), 2);
    assert_eq!(
        paths[0],
        stem.with_file_name(format!(
            "{}.svg",
            stem.file_name().unwrap().to_string_lossy()
        ))
    );
    assert_eq!(
        paths[1],
        stem.with_file_name(format!(
            "{}.png",
            stem.file_name().unwrap().to_string_lossy()
        ))
    );
    for p in paths {
        assert!(
            std::fs::metadata(p).unwrap().len() > 1000,
            "{} is (nearly) empty",
            p.display()
        );
    }
    let svg = std::fs::read_to_string(&paths[0]).unwrap();
    assert_eq!(
        png_size(&paths[1]),
        svg_size(&svg),
        "PNG and SVG have the same pixel size"
    );
    svg
}

#[test]
fn line_plot_writes_both_files_with_labels() {
    let dir = fresh_dir("line");
    // A dot in the stem must survive (no with_extension surprises).
    let stem = dir.join("accel_v0.5");
    let axes = Axes::new("Sensor accelerations", "time (s)", "acceleration (m/s²)");
    let paths = line_plot(&stem, &axes, &pulses()).unwrap();
    let svg = check_pair(&paths, &stem);
    assert_eq!(png_size(&paths[1]), (1000, 700));
    for label in [
        "Sensor accelerations",
        "time (s)",
        "acceleration (m/s²)",
        "sensor 1A",
        "sensor 1B",
        "sensor 1C",
    ] {
        assert!(text_pos(&svg, label).is_some(), "SVG lacks text {label:?}");
    }
    // Times of ~1e-4 s get scientific tick labels, never a long decimal.
    assert!(svg.contains("×10⁻⁴"), "time ticks in scientific notation");
    // Only the two results remain: temporary files were renamed or removed.
    assert_eq!(listing(&dir), vec!["accel_v0.5.png", "accel_v0.5.svg"]);
}

#[test]
fn overwriting_a_figure_replaces_it() {
    let dir = fresh_dir("overwrite");
    let stem = dir.join("fig");
    let axes = Axes::new("first title", "x (m)", "y (m)");
    line_plot(&stem, &axes, &pulses()).unwrap();
    let axes = Axes::new("second title", "x (m)", "y (m)");
    let paths = line_plot(&stem, &axes, &pulses()).unwrap();
    let svg = std::fs::read_to_string(&paths[0]).unwrap();
    assert!(svg.contains("second title") && !svg.contains("first title"));
    assert_eq!(listing(&dir).len(), 2);
}

#[test]
fn profile_plots_with_markers_bars_and_band() {
    let dir = fresh_dir("profile");
    let x: Vec<f64> = (1..=8).map(f64::from).collect();
    let y: Vec<f64> = x.iter().map(|p| 5000.0 / p).collect();
    let s = [Series::new("mean of 15 realizations", x.clone(), y.clone())];
    let band = ErrorBand {
        lower: y.iter().map(|v| v * 0.9).collect(),
        upper: y.iter().map(|v| v * 1.1).collect(),
    };
    let axes = Axes::new(
        "Peak acceleration",
        "position X",
        "peak acceleration (m/s²)",
    );

    let plain = check_pair(
        &profile_plot(&dir.join("plain"), &axes, &s, true).unwrap(),
        &dir.join("plain"),
    );
    assert!(text_pos(&plain, "mean of 15 realizations").is_some());
    // Markers: one filled circle per point (plus the legend's).
    let filled = elements(&plain, "circle")
        .into_iter()
        .filter(|c| attr_str(c, "fill") != "none")
        .count();
    assert_eq!(filled, x.len() + 1);

    let bars = profile_plot_with_errors(
        &dir.join("bars"),
        &axes,
        &s,
        &[Some(band.clone())],
        ErrorStyle::Bars,
        false,
    )
    .unwrap();
    let bars = check_pair(&bars, &dir.join("bars"));
    let band_svg = profile_plot_with_errors(
        &dir.join("band"),
        &axes,
        &s,
        &[Some(band)],
        ErrorStyle::Band,
        false,
    )
    .unwrap();
    let band_svg = check_pair(&band_svg, &dir.join("band"));
    // The band is one filled polygon; bars and plain plots have none.
    assert_eq!(elements(&band_svg, "polygon").len(), 1);
    assert_eq!(elements(&bars, "polygon").len(), 0);
    assert_eq!(elements(&plain, "polygon").len(), 0);
    // Error bars add three path segments (bar + two caps) per point to the same chart, and no
    // point symbols (markers are off).
    assert_eq!(
        bars.matches("<polyline").count(),
        band_svg.matches("<polyline").count() + 3 * x.len()
    );
    assert!(elements(&bars, "circle").is_empty() && elements(&band_svg, "circle").is_empty());
}

#[test]
fn offset_traces_are_stacked_and_labelled() {
    let dir = fresh_dir("offset");
    let stem = dir.join("traces");
    let axes = Axes::new("Stacked", "time (s)", "acceleration (m/s²)");
    let svg = check_pair(
        &offset_traces(&stem, &axes, &pulses(), 1000.0).unwrap(),
        &stem,
    );
    let ys: Vec<f64> = ["sensor 1A", "sensor 1B", "sensor 1C"]
        .iter()
        .map(|l| text_pos(&svg, l).unwrap_or_else(|| panic!("label {l}")).1)
        .collect();
    // Positive offset: each later trace sits higher (smaller SVG y), equally spaced.
    assert!(
        ys[0] > ys[1] && ys[1] > ys[2],
        "labels stacked upwards: {ys:?}"
    );
    assert!(
        ((ys[0] - ys[1]) - (ys[1] - ys[2])).abs() <= 1.0,
        "equal spacing: {ys:?}"
    );
    // Labels sit right of the plot, i.e. right of every tick label.
    let x_label = text_pos(&svg, "sensor 1A").unwrap().0;
    assert!(x_label > 800.0, "label x = {x_label}");
}

fn field_circles(svg: &str) -> Vec<(f64, f64, f64, String)> {
    elements(svg, "circle")
        .into_iter()
        .filter(|c| attr_str(c, "fill") != "none")
        .map(|c| {
            (
                attr(c, "cx"),
                attr(c, "cy"),
                attr(c, "r"),
                attr_str(c, "fill").to_string(),
            )
        })
        .collect()
}

fn hex((r, g, b): (u8, u8, u8)) -> String {
    format!("#{r:02X}{g:02X}{b:02X}")
}

#[test]
fn particle_field_keeps_true_aspect_ratio_and_colours() {
    let dir = fresh_dir("field");
    // A wide strip: 12 discs along x, 2 rows; pitch 10 mm, radius 4 mm.
    let (mut x, mut y) = (vec![], vec![]);
    for j in 0..2 {
        for i in 0..12 {
            x.push(i as f64 * 0.01);
            y.push(j as f64 * 0.01);
        }
    }
    let r = vec![0.004; x.len()];
    let v: Vec<f64> = (0..x.len()).map(|i| i as f64).collect();
    let f = ParticleField {
        x: &x,
        y: &y,
        radius: &r,
        value: &v,
    };
    let stem = dir.join("strip");
    let svg = check_pair(
        &particle_field(&stem, "strip", "force (N)", &f, Some((0.0, 10.0))).unwrap(),
        &stem,
    );
    assert!(text_pos(&svg, "force (N)").is_some() && text_pos(&svg, "strip").is_some());
    assert!(text_pos(&svg, "x (mm)").is_some() && text_pos(&svg, "y (mm)").is_some());

    let c = field_circles(&svg);
    assert_eq!(c.len(), x.len());
    let dx = c[1].0 - c[0].0; // neighbours along x
    let dy = c[0].1 - c[12].1; // neighbours along y (SVG y grows downwards)
    assert!(dx > 20.0, "discs are drawn large enough: {dx}px pitch");
    // SVG coordinates are rounded to whole pixels: allow 1 px each.
    assert!(
        (dx - dy).abs() <= 1.0,
        "equal scale in x and y: dx={dx} dy={dy}"
    );
    assert!(
        (c[0].2 / dx - 0.4).abs() <= 1.5 / dx,
        "radius/pitch = 0.4: r={} dx={dx}",
        c[0].2
    );

    // Colour scale fixed by the range; values beyond it take the end colours.
    assert_eq!(c[0].3, hex(viridis(0.0)));
    assert_eq!(c[5].3, hex(viridis(0.5)));
    assert_eq!(c[10].3, hex(viridis(1.0)));
    assert_eq!(c[20].3, hex(viridis(1.0)));
}

#[test]
fn particle_field_auto_range_spans_the_data() {
    let dir = fresh_dir("field_auto");
    let x = [0.0, 0.02, 0.04];
    let y = [0.0, 0.0, 0.0];
    let r = [0.009; 3];
    let v = [2.0, 3.0, 4.0];
    let f = ParticleField {
        x: &x,
        y: &y,
        radius: &r,
        value: &v,
    };
    let paths = particle_field(&dir.join("auto"), "", "F (N)", &f, None).unwrap();
    let svg = std::fs::read_to_string(&paths[0]).unwrap();
    let c = field_circles(&svg);
    assert_eq!(
        c.iter().map(|c| c.3.clone()).collect::<Vec<_>>(),
        vec![hex(viridis(0.0)), hex(viridis(0.5)), hex(viridis(1.0))]
    );
}

#[test]
fn particle_field_panels_share_one_colour_bar() {
    let dir = fresh_dir("panels");
    let x: Vec<f64> = (0..25).map(|i| (i % 5) as f64 * 0.02).collect();
    let y: Vec<f64> = (0..25).map(|i| (i / 5) as f64 * 0.02).collect();
    let r = vec![0.0095; 25];
    let values: Vec<Vec<f64>> = (0..3)
        .map(|k| (0..25).map(|i| (i * (k + 1)) as f64).collect())
        .collect();
    let fields: Vec<ParticleField> = values
        .iter()
        .map(|v| ParticleField {
            x: &x,
            y: &y,
            radius: &r,
            value: v,
        })
        .collect();
    let titles: Vec<String> = ["t = 50 µs", "t = 100 µs", "t = 150 µs"]
        .map(String::from)
        .to_vec();
    let stem = dir.join("panels");
    let svg = check_pair(
        &particle_field_panels(&stem, &titles, "force (N)", &fields, None).unwrap(),
        &stem,
    );
    for t in &titles {
        assert!(text_pos(&svg, t).is_some(), "panel title {t}");
    }
    assert_eq!(svg.matches("force (N)").count(), 1, "one colour bar label");
    let c = field_circles(&svg);
    assert_eq!(c.len(), 75);
    // Panels side by side, same scale: disc k of panel 1 is disc k of panel 0 shifted in x only.
    let shift = c[25].0 - c[0].0;
    assert!(shift > 200.0);
    for k in 0..25 {
        assert!((c[25 + k].0 - c[k].0 - shift).abs() <= 1.0);
        assert_eq!(c[25 + k].1, c[k].1);
        assert_eq!(c[25 + k].2, c[k].2);
    }
    // Shared auto range 0..72 spans all panels: the last disc of the last panel is at the top.
    assert_eq!(c[74].3, hex(viridis(1.0)));
    assert_eq!(c[24].3, hex(viridis(24.0 / 72.0)));
}

#[test]
fn nan_and_bad_input_are_named_errors() {
    let dir = fresh_dir("errors");
    let axes = Axes::new("t", "x", "y");
    let mut s = pulses();
    s[1].y[3] = f64::NAN;
    match line_plot(&dir.join("nan"), &axes, &s) {
        Err(VizError::NonFinite { what, index, .. }) => {
            assert!(what.contains("sensor 1B") && what.ends_with('y'), "{what}");
            assert_eq!(index, 3);
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    s[1].y[3] = 0.0;
    s[2].x[7] = f64::INFINITY;
    assert!(matches!(
        offset_traces(&dir.join("inf"), &axes, &s, 1.0),
        Err(VizError::NonFinite { index: 7, .. })
    ));
    assert!(matches!(
        line_plot(&dir.join("e"), &axes, &[]),
        Err(VizError::EmptyData { .. })
    ));
    let short = Series::new("short", vec![1.0, 2.0], vec![1.0]);
    assert!(matches!(
        profile_plot(&dir.join("m"), &axes, &[short], true),
        Err(VizError::LengthMismatch { .. })
    ));
    assert!(matches!(
        offset_traces(&dir.join("o"), &axes, &pulses(), f64::NAN),
        Err(VizError::NonFinite { .. })
    ));
    let y = pulses()[0].y.clone();
    let crossed = ErrorBand {
        lower: y.iter().map(|v| v + 1.0).collect(),
        upper: y.clone(),
    };
    assert!(matches!(
        profile_plot_with_errors(
            &dir.join("b"),
            &axes,
            &pulses()[..1],
            &[Some(crossed)],
            ErrorStyle::Bars,
            true
        ),
        Err(VizError::InvalidArgument { .. })
    ));

    let (x, yy, r) = ([0.0, 1.0], [0.0, 0.0], [0.1, 0.1]);
    let v = [1.0, f64::NAN];
    let f = ParticleField {
        x: &x,
        y: &yy,
        radius: &r,
        value: &v,
    };
    match particle_field(&dir.join("f"), "", "v", &f, None) {
        Err(VizError::NonFinite { what, index, .. }) => {
            assert_eq!((what.as_str(), index), ("field.value", 1))
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    let v = [1.0, 2.0];
    let f = ParticleField {
        x: &x,
        y: &yy,
        radius: &r,
        value: &v,
    };
    assert!(matches!(
        particle_field(&dir.join("f"), "", "v", &f, Some((3.0, 3.0))),
        Err(VizError::InvalidArgument { .. })
    ));
    let neg = [0.1, -0.1];
    let f2 = ParticleField {
        x: &x,
        y: &yy,
        radius: &neg,
        value: &v,
    };
    assert!(matches!(
        particle_field(&dir.join("f"), "", "v", &f2, None),
        Err(VizError::InvalidArgument { .. })
    ));
    match particle_field_panels(&dir.join("p"), &[], "v", &[f, f2], None) {
        Err(VizError::InvalidArgument { what, .. }) => assert_eq!(what, "fields[1].radius[1]"),
        other => panic!("expected InvalidArgument, got {other:?}"),
    }
    // Nothing was written by any failing call.
    assert!(listing(&dir).is_empty(), "{:?}", listing(&dir));
}

#[test]
fn unwritable_paths_are_io_errors_and_never_clobber() {
    let dir = fresh_dir("unwritable");
    let axes = Axes::new("t", "x", "y");
    let missing = dir.join("no_such_dir").join("fig");
    match line_plot(&missing, &axes, &pulses()) {
        Err(VizError::Io { path, .. }) => assert_eq!(path, dir.join("no_such_dir")),
        other => panic!("expected Io, got {other:?}"),
    }
    // A directory standing where the PNG should go: the SVG is written, the PNG rename fails.
    std::fs::create_dir(dir.join("blocked.png")).unwrap();
    match line_plot(&dir.join("blocked"), &axes, &pulses()) {
        Err(VizError::Io { path, .. }) => assert_eq!(path, dir.join("blocked.png")),
        other => panic!("expected Io, got {other:?}"),
    }
    assert!(
        dir.join("blocked.png").is_dir(),
        "the obstacle is untouched"
    );
    // No temporary files left behind.
    assert_eq!(listing(&dir), vec!["blocked.png", "blocked.svg"]);

    // A previous good figure survives a failed (invalid-input) redraw unchanged.
    let good = line_plot(&dir.join("good"), &axes, &pulses()).unwrap();
    let before = std::fs::read(&good[0]).unwrap();
    let mut bad = pulses();
    bad[0].y[0] = f64::NAN;
    assert!(line_plot(&dir.join("good"), &axes, &bad).is_err());
    assert_eq!(std::fs::read(&good[0]).unwrap(), before);
}

#[test]
fn long_titles_shrink_then_wrap() {
    let dir = fresh_dir("titles");
    let size_of = |svg: &str, content: &str| -> f64 {
        let i = svg
            .find(&format!("\n{content}\n</text>"))
            .expect("title text");
        let open = &svg[svg[..i].rfind("<text ").unwrap()..i];
        attr(open, "font-size")
    };
    let short = "Short title";
    let svg = check_pair(
        &line_plot(&dir.join("a"), &Axes::new(short, "x", "y"), &pulses()).unwrap(),
        &dir.join("a"),
    );
    let full = size_of(&svg, short);
    let medium =
        "A rather long title that needs a slightly smaller font to fit the width of the figure";
    let svg = check_pair(
        &line_plot(&dir.join("b"), &Axes::new(medium, "x", "y"), &pulses()).unwrap(),
        &dir.join("b"),
    );
    let smaller = size_of(&svg, medium);
    assert!(smaller < full, "{smaller} < {full}");
    let long = "word ".repeat(60);
    let long = long.trim();
    let svg = check_pair(
        &line_plot(&dir.join("c"), &Axes::new(long, "x", "y"), &pulses()).unwrap(),
        &dir.join("c"),
    );
    let half = "word ".repeat(30);
    let half = half.trim();
    // Two lines of 30 words each, one above the other.
    let texts: Vec<_> = svg.match_indices(&format!("\n{half}\n</text>")).collect();
    assert_eq!(texts.len(), 2, "title wrapped into two equal lines");
}

#[test]
fn dense_traces_are_decimated_but_keep_their_peaks() {
    let dir = fresh_dir("dense");
    let n = 200_000;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-9).collect();
    let mut y: Vec<f64> = (0..n).map(|i| ((i * 7919) % 1000) as f64 - 500.0).collect();
    y[123_457] = 9000.0; // a one-sample spike
    // A second series that only marks the spike's height over the whole time span.
    let marker = Series::new("", vec![t[0], t[n - 1]], vec![9000.0, 9000.0]);
    let stem = dir.join("dense");
    let paths = line_plot(
        &stem,
        &Axes::new("dense", "t (s)", "a (m/s²)"),
        &[Series::new("", t, y), marker],
    )
    .unwrap();
    let svg = check_pair(&paths, &stem);
    // Undecimated, the 2e5 points alone would take ~1.8 MB of SVG.
    assert!(svg.len() < 600_000, "SVG is {} bytes", svg.len());
    let top = |color: &str| -> f64 {
        elements(&svg, "polyline")
            .into_iter()
            .filter(|p| attr_str(p, "stroke") == color && attr(p, "stroke-width") == 3.0)
            .flat_map(|p| {
                attr_str(p, "points")
                    .split_whitespace()
                    .map(|xy| xy.split(',').nth(1).unwrap().parse::<f64>().unwrap())
                    .collect::<Vec<_>>()
            })
            .fold(f64::INFINITY, f64::min)
    };
    // Unlabelled series, so no legend samples: the noise trace (first colour) reaches
    // exactly the pixel row of the level line (second colour).
    let level = top("#D55E00");
    assert_eq!(top("#0072B2"), level, "spike kept after decimation");
}

#[test]
fn many_panels_wrap_into_rows() {
    let dir = fresh_dir("panel_rows");
    let x: Vec<f64> = (0..9).map(|i| (i % 3) as f64 * 0.02).collect();
    let y: Vec<f64> = (0..9).map(|i| (i / 3) as f64 * 0.02).collect();
    let r = vec![0.009; 9];
    let v: Vec<f64> = (0..9).map(f64::from).collect();
    let one = ParticleField {
        x: &x,
        y: &y,
        radius: &r,
        value: &v,
    };
    let stem = dir.join("six");
    let svg = check_pair(
        &particle_field_panels(&stem, &[], "v", &[one; 6], None).unwrap(),
        &stem,
    );
    let c = field_circles(&svg);
    assert_eq!(c.len(), 54);
    let four = check_pair(
        &particle_field_panels(&dir.join("four"), &[], "v", &[one; 4], None).unwrap(),
        &dir.join("four"),
    );
    let (w6, h6) = svg_size(&svg);
    let (w4, h4) = svg_size(&four);
    // Six panels = three rows of two, four = two rows of two (a block, not a strip that
    // shrinks to nothing in a column): same width, half as tall again.
    assert_eq!((w6, 2 * h6), (w4, 3 * h4));
    // Panel 2 starts the second row: same x as panel 0, shifted down by one panel height.
    for k in 0..9 {
        assert_eq!(c[18 + k].0, c[k].0);
        assert!((c[18 + k].1 - c[k].1 - (h4 / 2) as f64).abs() <= 1.0);
    }
}
