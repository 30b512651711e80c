//! Figures of the extended crystal and the regime map (Fig. 3): force-field colour maps and the map
//! of regimes over the mass and stiffness ratios, through `dem-viz`.
use crate::model::error::{AppError, AppResult};
use crate::report::output::OutDir;
use crate::run::extended::ExtendedRun;
use crate::run::time_loop::FieldFrame;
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
    dem_viz::particle_field_panels(
        stem,
        &titles,
        "compressive force on the particle (N)",
        &fields,
        None,
    )
    .map_err(viz)
}

/// `figures/force_field` (the chosen snapshots) and `figures/analysis_field` (the snapshot the
/// regime was measured on) of an extended run.
pub fn extended_figures(
    r: &ExtendedRun,
    frames: &[&FieldFrame],
    dir: &OutDir,
) -> AppResult<Vec<PathBuf>> {
    let name = crate::report::figures::pair_title(&r.scene.name);
    let mut files = field_panels(r, frames, &dir.staged("figures/force_field")?, &name)?;
    let c = &r.classification;
    let title = format!("{}: {} ({} front)", name, c.regime.name(), c.shape.name());
    files.extend(field_panels(
        r,
        &[&r.analysis],
        &dir.staged("figures/analysis_field")?,
        &title,
    )?);
    Ok(files)
}

/// Mass and stiffness ratios of the four experimental systems (physics.md), for the map's markers.
pub fn system_ratios() -> Vec<(String, f64, f64)> {
    crate::model::scene::SYSTEMS
        .iter()
        .map(|s| {
            let e =
                crate::model::extended::ExtendedScene::for_system(s.0, 4).expect("built-in system");
            (s.0.to_string(), e.mass_ratio, e.stiffness_ratio)
        })
        .collect()
}

/// Points shown as insets: for each regime present in the map, the point nearest (in log ratios)
/// to the centroid of that regime's points.
pub fn inset_points(
    points: &[(usize, crate::analysis::regime::PointResult)],
) -> Vec<&crate::analysis::regime::PointResult> {
    use crate::analysis::regime::Regime;
    let mut out = Vec::new();
    for regime in [Regime::Directional, Regime::Transitional, Regime::Pulsed] {
        let of: Vec<&crate::analysis::regime::PointResult> = points
            .iter()
            .map(|p| &p.1)
            .filter(|p| p.regime() == Some(regime))
            .collect();
        if of.is_empty() {
            continue;
        }
        let n = of.len() as f64;
        let cm = of.iter().map(|p| p.mass_ratio.log10()).sum::<f64>() / n;
        let ck = of.iter().map(|p| p.stiffness_ratio.log10()).sum::<f64>() / n;
        let d = |p: &crate::analysis::regime::PointResult| {
            (p.mass_ratio.log10() - cm).powi(2) + (p.stiffness_ratio.log10() - ck).powi(2)
        };
        out.push(
            *of.iter()
                .min_by(|a, b| d(a).total_cmp(&d(b)))
                .expect("not empty"),
        );
    }
    out
}

/// Three significant digits.
fn short(v: f64) -> String {
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$}")
}

/// Panels of several runs' analysis fields, each titled with its regime, front and snapshot
/// time over the pair's ratios (and name, for the four systems) to three digits.
///
/// The map's points (`named == false`) share their spheres, so their forces compare: one
/// colour scale in newtons for all panels. The four systems' spheres differ (delrin's forces
/// are a tenth of steel's), so each of their fields is scaled to its own largest force, and the
/// colour bar says so: their shapes compare, not their magnitudes.
fn inset_panels(
    runs: &[ExtendedRun],
    stem: &std::path::Path,
    named: bool,
) -> AppResult<Vec<PathBuf>> {
    let x: Vec<f64> = runs[0].positions.iter().map(|p| p.x).collect();
    let y: Vec<f64> = runs[0].positions.iter().map(|p| p.y).collect();
    let scaled: Vec<Vec<f64>> = runs
        .iter()
        .map(|r| {
            let m = r.classification.metrics.max_force_n;
            r.analysis
                .force
                .iter()
                .map(|&f| if named && m > 0.0 { f / m } else { f })
                .collect()
        })
        .collect();
    let fields: Vec<ParticleField> = scaled
        .iter()
        .map(|v| ParticleField {
            x: &x,
            y: &y,
            radius: &runs[0].radii,
            value: v,
        })
        .collect();
    let titles: Vec<String> = runs
        .iter()
        .map(|r| {
            let ratios = format!(
                "m_c/m_s = {}, E_c/E_s = {}",
                short(r.scene.mass_ratio),
                short(r.scene.stiffness_ratio)
            );
            let head = if named {
                format!(
                    "{}: {ratios}",
                    crate::report::figures::pair_title(&r.scene.name)
                )
            } else {
                ratios
            };
            format!(
                "{head}\n{}, {} front, t = {:.0} µs",
                r.classification.regime.name(),
                r.classification.shape.name(),
                r.analysis.t * 1e6
            )
        })
        .collect();
    let (label, range) = if named {
        (
            "force / the panel's largest force (each its own scale)",
            Some((0.0, 1.0)),
        )
    } else {
        ("compressive force, one scale for all panels (N)", None)
    };
    dem_viz::particle_field_panels(stem, &titles, label, &fields, range).map_err(viz)
}

/// The map (Fig. 3 centre: regimes over log ratios, the four systems and the user's `marks` as
/// labelled diamonds) and the insets:
/// `figures/regime_map`, `figures/insets_points` (Fig. 3 top), `figures/insets_systems` (bottom).
///
/// `point_runs` are the runs of [`inset_points`]' points, `system_runs` those of the four systems
/// (the study runs them: a report runs nothing).
pub fn map_figures(
    spec: &crate::model::regime_map::MapSpec,
    points: &[(usize, crate::analysis::regime::PointResult)],
    point_runs: &[ExtendedRun],
    system_runs: &[ExtendedRun],
    marks: &[crate::model::regime_map::Mark],
    dir: &std::path::Path,
) -> AppResult<Vec<PathBuf>> {
    let fig = dir.join("figures");
    std::fs::create_dir_all(&fig)
        .map_err(|e| AppError::Write(format!("{}: {e}", fig.display())))?;
    let names: Vec<String> = ["directional", "transitional", "pulsed"]
        .map(String::from)
        .to_vec();
    let cells: Vec<dem_viz::Cell> = points
        .iter()
        .map(|(_, p)| dem_viz::Cell {
            x: p.mass_ratio,
            y: p.stiffness_ratio,
            category: names.iter().position(|n| *n == p.regime).unwrap_or(1),
        })
        .collect();
    let step = |v: &[f64]| -> f64 {
        let l: Vec<f64> = v.iter().map(|x| x.log10()).collect();
        let d = l
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(f64::INFINITY, f64::min);
        if d.is_finite() { 0.5 * d } else { 0.25 }
    };
    let markers: Vec<dem_viz::Marker> = system_ratios()
        .into_iter()
        .map(|(n, m, k)| dem_viz::Marker {
            label: crate::report::figures::pair_title(&n),
            x: m,
            y: k,
        })
        .chain(marks.iter().map(|m| dem_viz::Marker {
            label: m.name.clone(),
            x: m.mass_ratio,
            y: m.stiffness_ratio,
        }))
        .collect();
    let axes = dem_viz::Axes::new(
        format!(
            "Regimes of the extended crystal ({0} × {0} {1} spheres)",
            spec.size, spec.sphere_material
        ),
        "mass ratio m_c/m_s",
        "stiffness ratio E_c/E_s",
    )
    .log_x()
    .log_y();
    let mut files = dem_viz::category_map(
        &fig.join("regime_map"),
        &axes,
        &names,
        &cells,
        (step(&spec.mass_ratios), step(&spec.stiffness_ratios)),
        &markers,
    )
    .map_err(viz)?;
    if !point_runs.is_empty() {
        files.extend(inset_panels(point_runs, &fig.join("insets_points"), false)?);
    }
    files.extend(inset_panels(
        system_runs,
        &fig.join("insets_systems"),
        true,
    )?);
    Ok(files)
}
