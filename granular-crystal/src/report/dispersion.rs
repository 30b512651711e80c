//! The outputs of `dispersion`: `summary.json` (the record), `bands.csv` (one row per wave
//! vector, one column per band, Hz) and `figures/bands.{svg,png}` (bands along the path, gap
//! edges and the path's corners drawn).
use crate::analysis::dispersion::DispersionRecord;
use crate::model::error::{AppError, AppResult};
use crate::report::output::OutDir;
use dem_viz::{Axes, Series};
use std::fmt::Write;

/// Writes the three outputs into `dir` (staged).
pub fn write_dispersion(r: &DispersionRecord, dir: &OutDir) -> AppResult<()> {
    let text = serde_json::to_string_pretty(r).expect("serialisable");
    dir.write("summary.json", text.as_bytes())?;
    dir.write("bands.csv", bands_csv(r).as_bytes())?;
    bands_figure(r, dir)
}

/// `distance_pi_over_a,qx_pi_over_a,qy_pi_over_a,band_1_hz,…`.
pub fn bands_csv(r: &DispersionRecord) -> String {
    let n = r.frequency_hz.first().map_or(0, Vec::len);
    let mut s = String::from("distance_pi_over_a,qx_pi_over_a,qy_pi_over_a");
    for j in 1..=n {
        let _ = write!(s, ",band_{j}_hz");
    }
    s.push('\n');
    for ((d, q), f) in r.distance.iter().zip(&r.q).zip(&r.frequency_hz) {
        let _ = write!(s, "{d},{},{}", q[0], q[1]);
        for v in f {
            let _ = write!(s, ",{v}");
        }
        s.push('\n');
    }
    s
}

fn viz(e: dem_viz::VizError) -> AppError {
    AppError::Write(e.to_string())
}

/// The bands against the distance along the path (π/a), in kHz, one legend entry each; each
/// gap's two edges and the path's corners as reference lines (the corners named on them), not
/// as data.
pub fn bands_figure(r: &DispersionRecord, dir: &OutDir) -> AppResult<()> {
    let n = r.frequency_hz.first().map_or(0, Vec::len);
    let khz = |v: f64| v / 1e3;
    let series: Vec<Series> = (0..n)
        .map(|j| {
            Series::new(
                format!("band {}", j + 1),
                r.distance.clone(),
                r.frequency_hz.iter().map(|f| khz(f[j])).collect(),
            )
        })
        .collect();
    let mut axes = Axes::new(
        format!(
            "{}: bands at {} N per sphere contact{}",
            r.system,
            r.precompression_n,
            if r.geometric_stiffness {
                ""
            } else {
                " (no geometric stiffness)"
            }
        ),
        format!("distance along {} (π/a)", r.path),
        "frequency (kHz; negative: ω² < 0)",
    );
    for (k, g) in r.gaps.iter().enumerate() {
        let label = format!(
            "gap {}: {:.3}–{:.3} kHz",
            k + 1,
            khz(g.lower_hz),
            khz(g.upper_hz)
        );
        // The label on the lower edge: it is written above its line, inside the gap, where
        // no band runs.
        axes = axes
            .with_y_ref(khz(g.upper_hz), "")
            .with_y_ref(khz(g.lower_hz), label);
    }
    // The inner corners (the path's ends are the axis's).
    for (l, s) in r.ticks.iter().skip(1).take(r.ticks.len().saturating_sub(2)) {
        axes = axes.with_x_ref(*s, l.clone());
    }
    dem_viz::line_plot(&dir.staged("figures/bands")?, &axes, &series).map_err(viz)?;
    Ok(())
}
