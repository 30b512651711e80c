//! Figures of the extended crystal and the regime map (Fig. 3): force-field colour maps and the map
//! of regimes over the mass and stiffness ratios, through `dem-viz`.
use crate::error::{AppError, AppResult};
use crate::extended::{ExtendedRun, FieldFrame};
use crate::output::OutDir;
use dem_viz::{ParticleField, VizError};
use std::path::PathBuf;

fn viz(e: VizError) -> AppError {
    AppError::Write(e.to_string())
}

/// Panels of force-field snapshots of one run, one shared colour scale.
fn field_panels(
    r: &ExtendedRun,
    frames: &[&FieldFrame],
    stem: &std::path::Path,
    title: &str,
) -> AppResult<Vec<PathBuf>> {
    let x: Vec<f64> = r.positions.iter().map(|p| p.x).collect();
    let y: Vec<f64> = r.positions.iter().map(|p| p.y).collect();
    let fields: Vec<ParticleField> = frames
        .iter()
        .map(|f| ParticleField {
            x: &x,
            y: &y,
            radius: &r.radii,
            value: &f.force,
        })
        .collect();
    let titles: Vec<String> = frames
        .iter()
        .map(|f| format!("{title}, t = {:.0} µs", f.t * 1e6))
        .collect();
    dem_viz::particle_field_panels(stem, &titles, "total compressive force (N)", &fields, None)
        .map_err(viz)
}

/// `figures/force_field` (the chosen snapshots) and `figures/analysis_field` (the snapshot the
/// regime was measured on) of an extended run.
pub fn extended_figures(
    r: &ExtendedRun,
    frames: &[&FieldFrame],
    dir: &OutDir,
) -> AppResult<Vec<PathBuf>> {
    let mut files = field_panels(
        r,
        frames,
        &dir.staged("figures/force_field")?,
        &r.scene.name,
    )?;
    let c = &r.classification;
    let title = format!(
        "{}: {} ({} front)",
        r.scene.name,
        c.regime.name(),
        c.shape.name()
    );
    files.extend(field_panels(
        r,
        &[&r.analysis],
        &dir.staged("figures/analysis_field")?,
        &title,
    )?);
    Ok(files)
}
