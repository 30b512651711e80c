//! Figures (through `dem-viz`) and the trajectory writer.
//!
//! Per crystal run, in `DIR/figures/`:
//! * `traces_config{1,2,3}_{ax,ay,abs}`: acceleration–time traces (a_x, a_y and |a|, the
//!   quantity the leading-pulse statistics use) of each sensor configuration of Fig. 1, offset
//!   as in Fig. 7a; `traces_config2_delrin_steel_*` (configuration 2 as the paper gives it for
//!   delrin–steel) for the delrin–steel crystal only;
//! * `peaks_x1`, `peaks_x2`, `peaks_x3`: leading-pulse peak against position along X1 (the X8
//!   column), X2 (the mid row) and X3 (the 45° line), Fig. 4/8/9 style, with the sensors marked
//!   (markers only: they need not be adjacent); a log y axis where the peaks span a decade;
//! * `force_field`: colour maps of the total compressive force (eq. 3) at four times.
use crate::analysis::pulse::Pulse;
use crate::model::error::{AppError, AppResult};
use crate::model::scene::TrajectoryFormat;
use crate::report::output::OutDir;
use crate::run::crystal::{CrystalRun, FrameSink};
use dem_core::{State, Vec2};
use dem_viz::trajectory::{ExtXyzWriter, Frame, LammpsDumpWriter};
use dem_viz::{Axes, ParticleField, Series, VizError};
use std::path::PathBuf;

fn viz(e: VizError) -> AppError {
    AppError::Write(e.to_string())
}

/// The sensor configurations of Fig. 1 (the second one as for the delrin–steel crystal too).
pub const CONFIGS: [(&str, &[&str]); 4] = [
    ("config1", &["X8Y10", "X8Y7", "X8Y14", "X8Y4"]),
    ("config2", &["X8Y10", "X12Y10", "X16Y10", "X8Y11"]),
    (
        "config2_delrin_steel",
        &["X4Y10", "X8Y10", "X12Y10", "X4Y11"],
    ),
    ("config3", &["X4Y8", "X6Y6", "X8Y4", "X8Y10"]),
];

/// A pair's name as a figure prints it: the paper's (`steel–PTFE`) for the four systems, the
/// scene's own otherwise.
pub fn pair_title(name: &str) -> String {
    match name {
        "steel-ptfe" => "steel–PTFE".into(),
        "delrin-ptfe" => "delrin–PTFE".into(),
        "steel-steel" => "steel–steel".into(),
        "delrin-steel" => "delrin–steel".into(),
        other => other.to_string(),
    }
}

/// A y axis for values `ys` (all > 0): logarithmic when they span more than a decade, so that
/// one large value does not flatten the rest.
pub fn log_if_decades(axes: Axes, ys: impl IntoIterator<Item = f64>) -> Axes {
    let (lo, hi) = ys
        .into_iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo > 0.0 && hi / lo > 10.0 {
        axes.log_y()
    } else {
        axes
    }
}

/// One trace component from `(a_x, a_y)`.
pub type Component = fn(f64, f64) -> f64;

/// The trace components drawn: `(file suffix, label, value of (a_x, a_y))`; `|a|` is the
/// quantity the leading-pulse statistics use.
pub const COMPONENTS: [(&str, &str, Component); 3] = [
    ("ax", "a_x", |x, _| x),
    ("ay", "a_y", |_, y| y),
    ("abs", "|a|", |x, y| x.hypot(y)),
];

/// A "nice" offset (1, 2 or 5 × 10ⁿ) close to `x`.
fn nice(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(x.log10().floor());
    let m = x / p;
    let f = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    f * p
}

fn peaks_series(label: &str, pts: &[(f64, Option<Pulse>)]) -> Series {
    let (x, y): (Vec<f64>, Vec<f64>) = pts
        .iter()
        .filter_map(|(x, p)| p.map(|p| (*x, p.peak)))
        .unzip();
    Series::new(label, x, y)
}

/// Writes the figures of one crystal run into `out`'s `figures/`.
pub fn crystal_figures(r: &CrystalRun, out: &OutDir) -> AppResult<Vec<PathBuf>> {
    let mut files = Vec::new();
    let sys = pair_title(&r.scene.name);
    let us: Vec<f64> = r.times.iter().map(|t| t * 1e6).collect();
    for (cfg, names) in CONFIGS {
        // Configuration 2 as the paper gives it for delrin–steel is that pair's figure only.
        if cfg == "config2_delrin_steel" && r.scene.name != "delrin-steel" {
            continue;
        }
        let ks: Vec<(usize, &str)> = names
            .iter()
            .filter_map(|n| r.sensor(n).map(|k| (k, *n)))
            .collect();
        if ks.len() < 2 {
            continue;
        }
        let number = &cfg["config".len()..cfg.len().min("config".len() + 1)];
        for (suffix, label, value) in COMPONENTS {
            let series: Vec<Series> = ks
                .iter()
                .map(|&(k, n)| {
                    let (ax, ay) = (&r.traces[k].0, &r.traces[k].1);
                    let v = ax.iter().zip(ay).map(|(&x, &y)| value(x, y)).collect();
                    Series::new(n, us.clone(), v)
                })
                .collect();
            let amp = series
                .iter()
                .flat_map(|s| s.y.iter())
                .fold(0.0f64, |m, v| m.max(v.abs()));
            let offset = nice(0.8 * amp);
            let axes = Axes::new(
                format!(
                    "{sys}: {label} at the sensors of configuration {number}, offset {offset} m/s² each"
                ),
                "time since impact (µs)",
                format!("{label} + offset (m/s²)"),
            );
            let stem = out.staged(&format!("figures/traces_{cfg}_{suffix}"))?;
            files.extend(dem_viz::offset_traces(&stem, &axes, &series, offset).map_err(viz)?);
        }
    }
    // Peak profiles.
    let yc = r.scene.ny / 2;
    let sensors_on = |f: &dyn Fn(usize, usize) -> Option<f64>| -> Vec<(f64, Option<Pulse>)> {
        r.scene
            .sensors
            .iter()
            .zip(&r.pulses)
            .filter_map(|(s, p)| f(s.x, s.y).map(|pos| (pos, *p)))
            .collect()
    };
    let col = r.column_x;
    let x1_line: Vec<(f64, Option<Pulse>)> = r
        .column
        .iter()
        .enumerate()
        .map(|(i, p)| ((i + 1) as f64, *p))
        .collect();
    let x1_s = sensors_on(&|x, y| (x == col).then_some(y as f64));
    let x2_line: Vec<(f64, Option<Pulse>)> = r
        .row
        .iter()
        .enumerate()
        .map(|(i, p)| ((i + 1) as f64, *p))
        .collect();
    let x2_s = sensors_on(&|x, y| (y == yc).then_some(x as f64));
    let x3_line: Vec<(f64, Option<Pulse>)> = r
        .diagonal
        .iter()
        .map(|((x, _), p)| (*x as f64, *p))
        .collect();
    let x3_s = sensors_on(&|x, y| (x + y == yc + 2).then_some(x as f64));
    let profiles = [
        (
            "peaks_x1",
            x1_line,
            x1_s,
            format!("row Y on the X1 line (column X{col})"),
            "X1",
        ),
        (
            "peaks_x2",
            x2_line,
            x2_s,
            format!("column X along X2 (row Y{yc})"),
            "X2",
        ),
        (
            "peaks_x3",
            x3_line,
            x3_s,
            format!("column X along X3 (45° line X + Y = {})", yc + 2),
            "X3",
        ),
    ];
    for (stem, line, sens, xlabel, name) in profiles {
        let mut series = vec![peaks_series("every sphere on the line", &line)];
        let mut sens = sens;
        sens.sort_by(|a, b| a.0.total_cmp(&b.0));
        sens.dedup_by(|a, b| a.0 == b.0);
        // The sensors sit on rows that need not be adjacent: markers, no line between them.
        let mut s = peaks_series("sensors", &sens);
        s.markers_only = true;
        if !s.x.is_empty() {
            series.push(s);
        }
        if series[0].x.is_empty() {
            continue;
        }
        let axes = log_if_decades(
            Axes::new(
                format!("{sys}: leading-pulse peak along {name}"),
                xlabel,
                "peak |a| (m/s²)",
            ),
            series.iter().flat_map(|s| s.y.iter().copied()),
        );
        let p = out.staged(&format!("figures/{stem}"))?;
        files.extend(dem_viz::profile_plot(&p, &axes, &series, true).map_err(viz)?);
    }
    // Force field at four times.
    if !r.fields.is_empty() {
        let chosen = pick_frames(r);
        let x: Vec<f64> = r.positions.iter().map(|p| p.x).collect();
        let y: Vec<f64> = r.positions.iter().map(|p| p.y).collect();
        let fields: Vec<ParticleField> = chosen
            .iter()
            .map(|&k| ParticleField {
                x: &x,
                y: &y,
                radius: &r.radii,
                value: &r.fields[k].force,
            })
            .collect();
        let titles: Vec<String> = chosen
            .iter()
            .map(|&k| format!("{sys}, t = {:.0} µs", r.fields[k].t * 1e6))
            .collect();
        let p = out.staged("figures/force_field")?;
        files.extend(
            dem_viz::particle_field_panels(
                &p,
                &titles,
                "compressive force on the particle (N)",
                &fields,
                None,
            )
            .map_err(viz)?,
        );
    }
    Ok(files)
}

/// Four snapshots spread over the leading pulse's transit: the recorded frames nearest to 1/8, 2/8,
/// 3/8 and 4/8 of the end time (the automatic end time is twice the pass time), or all explicit ones
/// (up to four).
fn pick_frames(r: &CrystalRun) -> Vec<usize> {
    let n = r.fields.len();
    if r.scene.field_times.is_some() || n <= 4 {
        return (0..n.min(4)).collect();
    }
    let mut out: Vec<usize> = (1..=4)
        .map(|q| {
            let target = r.t_end * q as f64 / 8.0;
            (0..n)
                .min_by(|&a, &b| {
                    (r.fields[a].t - target)
                        .abs()
                        .total_cmp(&(r.fields[b].t - target).abs())
                })
                .expect("n > 0")
        })
        .collect();
    out.dedup();
    out
}

/// Figures comparing the four systems of the default run: X8-column peaks normalised by the
/// centre row (the wave-front shapes side by side).
pub fn comparison_figures(runs: &[CrystalRun], out: &OutDir) -> AppResult<Vec<PathBuf>> {
    let series: Vec<Series> = runs
        .iter()
        .filter_map(|r| {
            let c = r.column.get(r.scene.ny / 2 - 1).copied().flatten()?;
            let (x, y): (Vec<f64>, Vec<f64>) = r
                .column
                .iter()
                .enumerate()
                .filter_map(|(i, p)| p.map(|p| ((i + 1) as f64, p.peak / c.peak)))
                .unzip();
            Some(Series::new(
                format!("{} ({})", pair_title(&r.scene.name), r.front.shape.name()),
                x,
                y,
            ))
        })
        .collect();
    if series.is_empty() {
        return Ok(Vec::new());
    }
    // The fronts span three decades (steel–PTFE's edge at 0.007, delrin–steel's at 7).
    let axes = log_if_decades(
        Axes::new(
            "Wave fronts of the ideal crystals on the X1 line (column X8)",
            "row Y on the X1 line (column X8)",
            "peak |a| / peak at X8Y10",
        ),
        series.iter().flat_map(|s| s.y.iter().copied()),
    );
    let p = out.staged("front_shapes")?;
    dem_viz::profile_plot(&p, &axes, &series, true).map_err(viz)
}

/// Writes trajectory frames with a `dem-viz` writer; the first error is kept and reported by
/// [`TrajectorySink::finish`].
pub struct TrajectorySink {
    writer: Writer,
    every: u64,
    species: Vec<usize>,
    radius: Vec<f64>,
    lattice: Vec<[i32; 2]>,
    error: Option<VizError>,
}

enum Writer {
    Xyz(ExtXyzWriter),
    Dump(LammpsDumpWriter),
}

/// Species names in trajectory files (indexed by the species ids of the assembly).
pub const SPECIES_NAMES: [&str; 3] = ["sphere", "cylinder", "striker"];

impl TrajectorySink {
    /// Opens `trajectory.xyz` or `trajectory.dump` in `out`'s staging area; `lattice` holds
    /// each particle's lattice indices (written with its acceleration, see docs/files.md).
    pub fn new(
        out: &OutDir,
        format: TrajectoryFormat,
        every: u64,
        species: &[u32],
        radius: &[f64],
        lattice: Vec<[i32; 2]>,
    ) -> AppResult<Self> {
        let writer = match format {
            TrajectoryFormat::ExtXyz => {
                Writer::Xyz(ExtXyzWriter::new(out.staged("trajectory.xyz")?).map_err(viz)?)
            }
            TrajectoryFormat::Lammps => {
                Writer::Dump(LammpsDumpWriter::new(out.staged("trajectory.dump")?).map_err(viz)?)
            }
        };
        Ok(TrajectorySink {
            writer,
            every,
            species: species.iter().map(|&s| s as usize).collect(),
            radius: radius.to_vec(),
            lattice,
            error: None,
        })
    }

    /// Finishes the file (or reports the first error).
    pub fn finish(self) -> AppResult<PathBuf> {
        if let Some(e) = self.error {
            return Err(viz(e));
        }
        match self.writer {
            Writer::Xyz(w) => w.finish(),
            Writer::Dump(w) => w.finish(),
        }
        .map_err(viz)
    }
}

impl FrameSink for TrajectorySink {
    fn every(&self) -> u64 {
        self.every
    }
    fn frame(&mut self, step: u64, state: &State, force: &[f64], accel: &[Vec2]) {
        if self.error.is_some() {
            return;
        }
        let (ax, ay): (Vec<f64>, Vec<f64>) = accel.iter().map(|a| (a.x, a.y)).unzip();
        let (x, y): (Vec<f64>, Vec<f64>) = state.pos().iter().map(|p| (p.x, p.y)).unzip();
        let (vx, vy): (Vec<f64>, Vec<f64>) = state.vel().iter().map(|v| (v.x, v.y)).unzip();
        let f = Frame {
            step,
            time: state.time(),
            species: &self.species,
            species_names: &SPECIES_NAMES,
            x: &x,
            y: &y,
            vx: &vx,
            vy: &vy,
            radius: &self.radius,
            force,
            bounds: None,
            lattice: Some(&self.lattice),
            accel: Some([&ax, &ay]),
        };
        let r = match &mut self.writer {
            Writer::Xyz(w) => w.write_frame(&f),
            Writer::Dump(w) => w.write_frame(&f),
        };
        if let Err(e) = r {
            self.error = Some(e);
        }
    }
}
