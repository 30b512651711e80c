//! Charts with logarithmic axes and coinciding series, written into a directory:
//!
//! ```text
//! cargo run -p dem-viz --example logaxes -- /tmp/logaxes
//! ```
//!
//! The data are synthetic stand-ins for the decade-spanning charts of `granular-crystal`
//! (work–precision, stability, convergence orders, scaling, regime map); nothing here is a
//! simulation result. `verlet-f32` is deliberately identical to `verlet`, as in the real
//! work–precision charts, to show that a coinciding series stays visible.

use std::path::PathBuf;

use dem_viz::{Axes, Cell, Marker, Series, category_map, line_plot, profile_plot};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "/tmp/logaxes".into()),
    );
    std::fs::create_dir_all(&dir)?;
    let mut files = Vec::new();

    // Work–precision: error ∝ evals^-order, over three decades of cost and eight of error.
    let evals: Vec<f64> = (0..7).map(|i| 2e3 * 2f64.powi(i)).collect();
    let line = |c: f64, order: i32| -> Vec<f64> {
        evals.iter().map(|&n| c * (n / 2e3).powi(-order)).collect()
    };
    // The real charts' order: IntegratorKind::ALL, then verlet-f32.
    let wp = vec![
        Series::new("verlet", evals.clone(), line(3e-2, 2)),
        Series::new("rk4", evals.clone(), line(2e-2, 4)),
        Series::new("yoshida4", evals.clone(), line(5e-3, 4)),
        Series::new("verlet-f32", evals.clone(), line(3e-2, 2)),
    ];
    let axes = Axes::new(
        "work–precision (synthetic): peak error against cost, target 1e-3",
        "force evaluations",
        "max relative peak error",
    )
    .log_x()
    .log_y();
    files.extend(profile_plot(&dir.join("work_precision"), &axes, &wp, true)?);

    // Stability: energy error against dt / automatic dt (1.2 decades: 1-2-5 labels).
    let dt: Vec<f64> = vec![0.25, 0.35, 0.5, 0.7, 1.0, 1.4, 2.0, 2.8, 4.0];
    let cliff = |p: f64, at: f64| -> Vec<f64> {
        dt.iter()
            .map(|&d| (1e-9 * d.powf(p) * if d > at { 1e6 } else { 1.0 }).min(1.0))
            .collect()
    };
    let st = vec![
        Series::new("verlet", dt.clone(), cliff(2.0, 2.0)),
        Series::new("rk4", dt.clone(), cliff(4.0, 2.8)),
        Series::new("yoshida4", dt.clone(), cliff(5.0, 1.4)),
        Series::new("run stopped (1 %)", vec![0.25, 4.0], vec![1e-2; 2]),
    ];
    let axes = Axes::new(
        "stability (synthetic): energy error against dt (errors above 1 drawn at 1)",
        "dt / automatic dt",
        "relative energy error",
    )
    .log_x()
    .log_y();
    files.extend(profile_plot(&dir.join("stability"), &axes, &st, true)?);

    // Orders: error against dt over twelve decades of error.
    let h: Vec<f64> = (0..8).map(|i| 1e-4 / 2f64.powi(i)).collect();
    let ord = |c: f64, p: i32| -> Vec<f64> { h.iter().map(|&d| c * (d / 1e-4).powi(p)).collect() };
    let orders = vec![
        Series::new("verlet (order 2.00)", h.clone(), ord(1e-3, 2)),
        Series::new("rk4 (order 4.00)", h.clone(), ord(1e-2, 4)),
        Series::new("yoshida4 (order 4.01)", h.clone(), ord(3e-2, 4)),
    ];
    let axes = Axes::new(
        "linear spring (synthetic): error against dt",
        "dt (s)",
        "error",
    )
    .log_x()
    .log_y();
    files.extend(profile_plot(&dir.join("orders"), &axes, &orders, true)?);

    // Scaling: ns per particle-step against particles; y spans less than half a decade.
    let n: Vec<f64> = vec![181.0, 761.0, 3_121.0, 12_641.0, 50_881.0, 204_161.0];
    let ns1: Vec<f64> = vec![52.0, 47.0, 45.0, 46.0, 49.0, 55.0];
    let ns2: Vec<f64> = ns1.iter().map(|v| v * 0.62).collect();
    let sc = vec![
        Series::new("1 thread", n.clone(), ns1.clone()),
        Series::new("2 threads", n.clone(), ns2),
        Series::new(
            "linear in N (from 1 thread)",
            vec![n[0], n[n.len() - 1]],
            vec![ns1[0]; 2],
        ),
    ];
    let axes = Axes::new(
        "scaling (synthetic): wall time per particle-step",
        "particles",
        "wall time per particle-step (ns)",
    )
    .log_x()
    .log_y();
    files.extend(profile_plot(&dir.join("scaling"), &axes, &sc, true)?);

    // Eight identical series (every shape, colour and dash): all of them must show.
    let x: Vec<f64> = vec![1e-2, 1e-1, 1.0, 1e1, 1e2];
    let y: Vec<f64> = vec![3e2, 1e1, 1.0, 4e-2, 1e-3];
    let same: Vec<Series> = (0..8)
        .map(|k| Series::new(format!("series {k}"), x.clone(), y.clone()))
        .collect();
    let axes = Axes::new("eight identical series", "x", "y")
        .log_x()
        .log_y();
    files.extend(profile_plot(
        &dir.join("identical_eight"),
        &axes,
        &same,
        true,
    )?);

    // Two identical traces without markers on linear axes: both must show.
    let t: Vec<f64> = (0..400).map(|i| i as f64 * 0.5).collect();
    let a: Vec<f64> = t
        .iter()
        .map(|&t| 1e3 * (-((t - 80.0) / 15.0).powi(2)).exp() * (t / 6.0).cos())
        .collect();
    let tr = vec![
        Series::new("f64", t.clone(), a.clone()),
        Series::new("f32 (identical)", t.clone(), a),
    ];
    let axes = Axes::new("coinciding traces", "time (µs)", "acceleration (m/s²)");
    files.extend(line_plot(&dir.join("coinciding_lines"), &axes, &tr)?);

    // Regime map over mass and stiffness ratios 10⁻² … 10², regular in log10.
    let ratios: Vec<f64> = (0..=16)
        .map(|i| 10f64.powf(-2.0 + 0.25 * i as f64))
        .collect();
    let mut cells = Vec::new();
    for &m in &ratios {
        for &k in &ratios {
            let s = m.log10() - 0.5 * k.log10();
            let category = if s < -0.6 {
                0
            } else if s < 0.6 {
                1
            } else {
                2
            };
            cells.push(Cell {
                x: m,
                y: k,
                category,
            });
        }
    }
    let markers = vec![
        Marker {
            label: "PTFE".into(),
            x: 0.2,
            y: 0.004,
        },
        Marker {
            label: "steel".into(),
            x: 1.0,
            y: 1.0,
        },
        Marker {
            label: "brass".into(),
            x: 12.0,
            y: 0.9,
        },
    ];
    let names: Vec<String> = ["directional", "transitional", "pulsed"]
        .map(String::from)
        .to_vec();
    let axes = Axes::new(
        "regimes (synthetic) over the mass and stiffness ratios",
        "mass ratio m_c/m_s",
        "stiffness ratio E_c/E_s",
    )
    .log_x()
    .log_y();
    files.extend(category_map(
        &dir.join("regime_map"),
        &axes,
        &names,
        &cells,
        (0.125, 0.125),
        &markers,
    )?);

    for f in files {
        println!("{}", f.display());
    }
    Ok(())
}
