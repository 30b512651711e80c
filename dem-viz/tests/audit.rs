//! The figures as a journal would check them ([`dem_viz::audit`]): a legend never covers a
//! data point (it leaves the plot when every corner is taken), labels keep their units, titles
//! their length, and what the audit records is what was drawn.
mod common;

use common::fresh_dir;
use dem_viz::audit::{self, Drawn, Rules};
use dem_viz::{
    Axes, Cell, ErrorBand, ErrorStyle, Marker, Panel, Series, category_map, offset_ensemble_traces,
    profile_panels, profile_plot,
};

/// The tests of this file one at a time: a record collects the figures of every thread, so a
/// figure another test draws meanwhile (even outside its own record) would join it.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

fn clean(d: &Drawn) {
    let f = audit::faults(d, &Rules::default());
    assert!(f.is_empty(), "{f:#?}");
}

fn inside(b: (i32, i32, i32, i32), a: (i32, i32, i32, i32)) -> bool {
    b.0 >= a.0 && b.2 <= a.2 && b.1 >= a.1 && b.3 <= a.3
}

/// Profiles that pass through all four corners of the plot (like the four fronts of
/// front_shapes, where the old legend covered delrin–steel's peak at Y18): the legend goes
/// right of the plot and covers nothing.
#[test]
fn a_legend_with_no_free_corner_goes_outside() {
    let _serial = serial();
    let dir = fresh_dir("audit-outside");
    let x: Vec<f64> = (1..=20).map(f64::from).collect();
    let rising: Vec<f64> = x.iter().map(|v| v / 20.0).collect();
    let falling: Vec<f64> = x.iter().map(|v| 1.0 - v / 20.0).collect();
    let series = [
        Series::new("rising front (long label)", x.clone(), rising),
        Series::new("falling front", x.clone(), falling),
    ];
    let axes = Axes::new("Two fronts", "row Y", "peak |a| / peak at X8Y10");
    let (r, drawn) = audit::record(|| profile_plot(&dir.join("fronts"), &axes, &series, true));
    r.unwrap();
    assert_eq!(drawn.len(), 1);
    let d = &drawn[0];
    clean(d);
    assert_eq!(d.legends.len(), 1);
    assert!(
        !inside(d.legends[0], d.plot_areas[0]),
        "legend {:?} inside the plot {:?}",
        d.legends[0],
        d.plot_areas[0]
    );
    assert_eq!(d.points.len(), 40, "every vertex recorded once");
}

/// With a free corner the legend stays inside, in that corner, and still covers nothing.
#[test]
fn a_free_corner_keeps_the_legend_inside() {
    let _serial = serial();
    let dir = fresh_dir("audit-inside");
    let x: Vec<f64> = (0..=20).map(f64::from).collect();
    let y: Vec<f64> = x.iter().map(|v| (-v / 4.0).exp()).collect();
    let axes = Axes::new("Decay", "time (µs)", "|a| (m/s²)");
    let s = [Series::new("decay", x, y)];
    let (r, drawn) = audit::record(|| profile_plot(&dir.join("decay"), &axes, &s, true));
    r.unwrap();
    clean(&drawn[0]);
    assert!(inside(drawn[0].legends[0], drawn[0].plot_areas[0]));
}

/// Stacked panels (sweep, convergence): one plot area per panel, the x label once, the
/// reference line neither a data point nor a legend entry; markers-only series record their
/// points and the ends of their bars only.
#[test]
fn panels_and_reference_lines() {
    let _serial = serial();
    let dir = fresh_dir("audit-panels");
    let panel = |label: &str, y: Vec<f64>| Panel {
        axes: Axes::new("", "tolerance scale (× the paper's)", label)
            .with_x_ref(1.0, "paper's tolerances"),
        series: vec![Series::points("MR-SI", vec![0.5, 2.0], y.clone())],
        errors: vec![Some(ErrorBand {
            lower: y.iter().map(|v| v - 0.1).collect(),
            upper: y.iter().map(|v| v + 0.1).collect(),
        })],
    };
    let panels = [
        panel("mean / ideal", vec![0.8, 0.4]),
        panel("std / mean", vec![0.2, 0.5]),
    ];
    let (r, drawn) = audit::record(|| {
        profile_panels(
            &dir.join("sweep"),
            "A sweep",
            &panels,
            ErrorStyle::Bars,
            true,
        )
    });
    r.unwrap();
    let d = &drawn[0];
    clean(d);
    assert_eq!(d.plot_areas.len(), 2);
    assert_eq!(d.axis_labels.len(), 3, "{:?}", d.axis_labels);
    assert_eq!(
        d.points.len(),
        2 * (2 + 4),
        "points and bar ends, no reference line"
    );
    assert_eq!(d.legends.len(), 2);
}

/// Ensemble traces: every member and every mean recorded; the sensor labels are no legend.
#[test]
fn ensemble_traces_record_members_and_means() {
    let _serial = serial();
    let dir = fresh_dir("audit-traces");
    let t: Vec<f64> = (0..50).map(f64::from).collect();
    let member = |k: f64| {
        Series::new(
            "",
            t.clone(),
            t.iter().map(|v| (v / 5.0 + k).sin()).collect(),
        )
    };
    let means = [
        Series::new(
            "X8Y10",
            t.clone(),
            t.iter().map(|v| (v / 5.0).sin()).collect(),
        ),
        Series::new(
            "X8Y7",
            t.clone(),
            t.iter().map(|v| (v / 5.0).cos()).collect(),
        ),
    ];
    let members = [vec![member(0.1), member(0.2)], vec![member(0.3)]];
    let axes = Axes::new("Traces", "time (µs)", "a_x + offset (m/s²)");
    let (r, drawn) =
        audit::record(|| offset_ensemble_traces(&dir.join("traces"), &axes, &means, &members, 2.0));
    r.unwrap();
    let d = &drawn[0];
    clean(d);
    assert!(d.legends.is_empty());
    assert_eq!(d.points.len(), 5 * 50);
    assert_eq!(d.axis_labels[0], "ax + offset (m/s²)", "a_x typeset");
}

/// The regime map: typeset axes, a pair given twice drawn once, a dot per point run.
#[test]
fn category_map_typesets_and_draws_each_pair_once() {
    let _serial = serial();
    let dir = fresh_dir("audit-map");
    let cells: Vec<Cell> = [0.1, 1.0]
        .iter()
        .flat_map(|&x| {
            [0.01, 1.0].map(|y| Cell {
                x,
                y,
                category: usize::from(y > 0.1),
            })
        })
        .collect();
    let m = Marker {
        label: "mine".into(),
        x: 0.3,
        y: 0.1,
    };
    let axes = Axes::new("Regimes", "mass ratio m_c/m_s", "stiffness ratio E_c/E_s")
        .log_x()
        .log_y();
    let names = ["directional".to_string(), "pulsed".to_string()];
    let (r, drawn) = audit::record(|| {
        category_map(
            &dir.join("map"),
            &axes,
            &names,
            &cells,
            (0.5, 1.0),
            &[m.clone(), m.clone()],
        )
    });
    r.unwrap();
    let d = &drawn[0];
    clean(d);
    assert_eq!(d.axis_labels, ["stiffness ratio Ec/Es", "mass ratio mc/ms"]);
    assert_eq!(d.points.len(), 4 + 1, "cells and one marker");
    let svg = std::fs::read_to_string(dir.join("map.svg")).unwrap();
    assert_eq!(svg.matches("mine").count(), 1, "the pair labelled once");
    assert!(!svg.contains("m_c"), "no literal underscore");
}

/// Nothing is recorded outside `record`, and a failed figure leaves no record.
#[test]
fn recording_only_inside_record() {
    let _serial = serial();
    let dir = fresh_dir("audit-off");
    let s = [Series::new("a", vec![0.0, 1.0], vec![1.0, 2.0])];
    let axes = Axes::new("t", "x (m)", "y (m)");
    profile_plot(&dir.join("a"), &axes, &s, true).unwrap();
    let bad = [Series::new("a", vec![0.0, 1.0], vec![1.0, f64::NAN])];
    let (r, drawn) = audit::record(|| profile_plot(&dir.join("b"), &axes, &bad, true));
    assert!(r.is_err());
    assert!(drawn.is_empty());
}
