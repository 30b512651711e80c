//! Writes one demo of every figure type and both trajectory formats into a directory:
//!
//! ```text
//! cargo run -p dem-viz --example gallery -- /tmp/gallery
//! ```
//!
//! The data are synthetic (a Gaussian force front crossing a 20×20 centred-square-like
//! arrangement of discs, and smooth pulses arriving at four sensors); nothing here is a
//! simulation result.

use std::path::{Path, PathBuf};

use dem_viz::trajectory::{ExtXyzWriter, Frame, LammpsDumpWriter};
use dem_viz::{
    Axes, ErrorBand, ErrorStyle, ParticleField, Series, line_plot, offset_traces, particle_field,
    particle_field_panels, profile_plot, profile_plot_with_errors,
};

/// Spheres on a square lattice of pitch `a` plus small discs in the square centres.
struct Crystal {
    x: Vec<f64>,
    y: Vec<f64>,
    r: Vec<f64>,
    species: Vec<usize>,
}

fn crystal(n: usize) -> Crystal {
    let a = 0.019; // m
    let (rs, rc) = (0.0095, 0.0038);
    let mut c = Crystal {
        x: vec![],
        y: vec![],
        r: vec![],
        species: vec![],
    };
    for i in 0..n {
        for j in 0..n {
            c.x.push(i as f64 * a);
            c.y.push(j as f64 * a);
            c.r.push(rs);
            c.species.push(0);
        }
    }
    for i in 0..n - 1 {
        for j in 0..n - 1 {
            c.x.push((i as f64 + 0.5) * a);
            c.y.push((j as f64 + 0.5) * a);
            c.r.push(rc);
            c.species.push(1);
        }
    }
    c
}

/// Force (N) of a Gaussian front that started at the middle of the left edge at t = 0.
fn front(c: &Crystal, t: f64) -> Vec<f64> {
    let (x0, y0) = (0.0, 0.019 * 9.5);
    let (speed, width) = (600.0, 0.012); // m/s, m
    c.x.iter()
        .zip(&c.y)
        .map(|(&x, &y)| {
            let d = ((x - x0).powi(2) + (y - y0).powi(2)).sqrt();
            let s = (d - speed * t) / width;
            60.0 * (-s * s).exp() * (1.0 + 0.3 * (y / 0.05).sin())
        })
        .collect()
}

/// A smooth pulse of peak `amp` arriving at `t0` (µs) followed by a weak tail oscillation.
fn pulse(t_us: f64, t0: f64, amp: f64) -> f64 {
    let s = (t_us - t0) / 25.0;
    amp * (-s * s).exp() - 0.15 * amp * (-(s - 1.5).powi(2)).exp() * (0.2 * (t_us - t0)).cos()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from(
        std::env::args()
            .nth(1)
            .ok_or("usage: gallery <output-dir>")?,
    );
    std::fs::create_dir_all(&dir)?;
    let mut written: Vec<PathBuf> = vec![];

    let t: Vec<f64> = (0..=800).map(|i| i as f64 * 0.5).collect(); // µs
    let sensors = [
        ("1A", 60.0, 4200.0),
        ("1B", 120.0, 3100.0),
        ("1C", 180.0, 2500.0),
        ("1D", 240.0, 2000.0),
    ];
    let traces: Vec<Series> = sensors
        .iter()
        .map(|&(name, t0, amp)| {
            Series::new(
                name,
                t.clone(),
                t.iter().map(|&ti| pulse(ti, t0, amp)).collect(),
            )
        })
        .collect();

    written.extend(line_plot(
        &dir.join("line_plot"),
        &Axes::new(
            "Acceleration at the sensors",
            "time (µs)",
            "acceleration (m/s²)",
        ),
        &traces,
    )?);
    // Raw SI units (seconds, large accelerations): both axes get a shared power of ten.
    let t_s: Vec<f64> = t.iter().map(|us| us * 1e-6).collect();
    let strong: Vec<Series> = traces
        .iter()
        .map(|s| {
            Series::new(
                s.label.clone(),
                t_s.clone(),
                s.y.iter().map(|v| v * 60.0).collect(),
            )
        })
        .collect();
    written.extend(line_plot(
        &dir.join("line_plot_si"),
        &Axes::new(
            "Same traces in SI units, 60× stronger",
            "time (s)",
            "acceleration (m/s²)",
        ),
        &strong,
    )?);
    written.extend(offset_traces(
        &dir.join("offset_traces"),
        &Axes::new(
            "Sensor traces, shifted by 3000 m/s² each",
            "time (µs)",
            "acceleration (m/s²)",
        ),
        &traces,
        3000.0,
    )?);

    // Peak acceleration along a line of 12 particles: mean with min/max over "realizations".
    let pos: Vec<f64> = (1..=12).map(|i| i as f64).collect();
    let ideal: Vec<f64> = pos.iter().map(|&p| 9000.0 * (-p / 6.0).exp()).collect();
    let disordered: Vec<f64> = pos.iter().map(|&p| 8200.0 * (-p / 5.0).exp()).collect();
    let band = ErrorBand {
        lower: disordered.iter().map(|v| v * 0.8).collect(),
        upper: disordered.iter().map(|v| v * 1.2).collect(),
    };
    let profiles = [
        Series::new("ideal", pos.clone(), ideal),
        Series::new("disordered (mean)", pos.clone(), disordered),
    ];
    let axes = Axes::new(
        "Peak acceleration along the impact line",
        "particle index X",
        "peak acceleration (m/s²)",
    );
    written.extend(profile_plot(&dir.join("profile"), &axes, &profiles, true)?);
    written.extend(profile_plot_with_errors(
        &dir.join("profile_bars"),
        &axes,
        &profiles,
        &[None, Some(band.clone())],
        ErrorStyle::Bars,
        true,
    )?);
    written.extend(profile_plot_with_errors(
        &dir.join("profile_band"),
        &axes,
        &profiles,
        &[None, Some(band)],
        ErrorStyle::Band,
        true,
    )?);

    let c = crystal(20);
    let f = front(&c, 2.0e-4);
    let field = ParticleField {
        x: &c.x,
        y: &c.y,
        radius: &c.r,
        value: &f,
    };
    written.extend(particle_field(
        &dir.join("particle_field"),
        "Compressive force at t = 200 µs",
        "total compressive force (N)",
        &field,
        None,
    )?);

    let times = [1.0e-4, 2.0e-4, 3.0e-4];
    let values: Vec<Vec<f64>> = times.iter().map(|&t| front(&c, t)).collect();
    let fields: Vec<ParticleField> = values
        .iter()
        .map(|v| ParticleField {
            x: &c.x,
            y: &c.y,
            radius: &c.r,
            value: v,
        })
        .collect();
    let titles: Vec<String> = times
        .iter()
        .map(|t| format!("t = {:.0} µs", t * 1e6))
        .collect();
    written.extend(particle_field_panels(
        &dir.join("particle_field_panels"),
        &titles,
        "total compressive force (N)",
        &fields,
        Some((0.0, 80.0)),
    )?);
    // More than four snapshots wrap into rows.
    let times6 = [0.5e-4, 1.0e-4, 1.5e-4, 2.0e-4, 2.5e-4, 3.0e-4];
    let values6: Vec<Vec<f64>> = times6.iter().map(|&t| front(&c, t)).collect();
    let fields6: Vec<ParticleField> = values6
        .iter()
        .map(|v| ParticleField {
            x: &c.x,
            y: &c.y,
            radius: &c.r,
            value: v,
        })
        .collect();
    let titles6: Vec<String> = times6
        .iter()
        .map(|t| format!("t = {:.0} µs", t * 1e6))
        .collect();
    written.extend(particle_field_panels(
        &dir.join("particle_field_grid"),
        &titles6,
        "total compressive force (N)",
        &fields6,
        None,
    )?);
    // A colour bar with a shared power of ten.
    let big: Vec<f64> = f.iter().map(|v| v * 1e4).collect();
    let field = ParticleField {
        x: &c.x,
        y: &c.y,
        radius: &c.r,
        value: &big,
    };
    written.extend(particle_field(
        &dir.join("particle_field_si"),
        "Large values",
        "stress (Pa)",
        &field,
        None,
    )?);

    written.extend(write_trajectories(&dir, &c)?);
    for p in &written {
        println!("{}", p.display());
    }
    Ok(())
}

fn write_trajectories(dir: &Path, c: &Crystal) -> Result<Vec<PathBuf>, dem_viz::VizError> {
    let names = ["sphere", "cylinder"];
    let mut xyz = ExtXyzWriter::new(dir.join("demo.extxyz"))?;
    let mut dump = LammpsDumpWriter::new(dir.join("demo.lammpstrj"))?;
    let zeros = vec![0.0; c.x.len()];
    for k in 0..5 {
        let t = k as f64 * 1e-4;
        let force = front(c, t);
        let vx: Vec<f64> = force.iter().map(|f| f * 1e-3).collect();
        let frame = Frame {
            step: k * 1000,
            time: t,
            species: &c.species,
            species_names: &names,
            x: &c.x,
            y: &c.y,
            vx: &vx,
            vy: &zeros,
            radius: &c.r,
            force: &force,
            bounds: None,
            lattice: None,
            accel: None,
        };
        xyz.write_frame(&frame)?;
        dump.write_frame(&frame)?;
    }
    Ok(vec![xyz.finish()?, dump.finish()?])
}
