//! The outputs of `granular-crystal collision`: `summary.json` (the pair, its damping, the fit
//! if any, one row per speed), `collision.csv` (the same rows) and the figure of `e(v)`.
use crate::model::error::{AppError, AppResult};
use crate::report::output::OutDir;
use crate::run::collision::{CollisionRun, CollisionTable};
use dem_viz::{Axes, Series};
use std::fmt::Write;

/// The columns of `collision.csv`, in order (units in the names).
pub const CSV_HEADER: &str = "speed_m_s,restitution,restitution_measured,restitution_law,\
contact_time_s,elastic_contact_time_s,max_overlap_m,elastic_max_overlap_m,initial_energy_j,\
dissipated_energy_j,energy_error,dt_s,steps";

/// One speed's row.
fn row(r: &CollisionRun) -> serde_json::Value {
    serde_json::json!({
        "speed_m_s": r.spec.speed,
        "restitution": r.restitution,
        "restitution_measured": r.restitution_measured,
        "restitution_law": r.restitution_law,
        "warnings": r.warnings,
        "contact_time_s": r.contact_time_s,
        "max_overlap_m": r.max_overlap_m,
        "elastic_max_overlap_m": r.elastic.0,
        "elastic_contact_time_s": r.elastic.1,
        "dt_s": r.dt,
        "steps": r.steps,
        "initial_energy_j": r.initial_energy_j,
        "dissipated_energy_j": r.dissipated_energy_j,
        "energy_error": r.energy_error,
    })
}

/// `summary.json`: the pair (materials, geometry, radius, damping), the fit if the damping was
/// fitted, and `rows` (one per speed); a single speed's row is also at the top level (the
/// summary of one collision, as before the speed list).
pub fn collision_summary(t: &CollisionTable) -> serde_json::Value {
    let s = &t.runs[0].spec;
    let mat = |m: &dem_core::Material| serde_json::json!({"density_kg_m3": m.density, "youngs_modulus_pa": m.youngs_modulus, "poisson_ratio": m.poisson_ratio});
    let mut out = serde_json::json!({
        "scene": "collision",
        "geometry": s.geometry.name(),
        "material_a": s.names[0],
        "material_b": s.names[1],
        "materials": {"a": mat(&s.materials[0]), "b": mat(&s.materials[1])},
        "sphere_radius_m": s.radius,
        "k_n_per_m1_5": t.runs[0].pair.0,
        "reduced_mass_kg": t.runs[0].pair.1,
        "damping": s.damping.map_or(serde_json::Value::from("none"), |d| d.json()),
        "fit": t.fit.map_or(serde_json::Value::Null, |f| f.json()),
        "integrator": "verlet",
        "rows": t.runs.iter().map(row).collect::<Vec<_>>(),
        "definitions": {
            "geometry": "sphere-sphere: two spheres of sphere_radius_m; sphere-cylinder: a sphere on the crystal's intruder (radius (sqrt 2 - 1) r, height 2r, elliptic Hertz law); sphere-wall: a sphere on a fixed flat wall (k = 4/3 E* sqrt r, wall mass infinite)",
            "restitution": "relative normal speed after the contact force is off for good, over the approach speed; in [0, 1] (a measured excess over 1 below 1e-6, the integrator's error, reads 1: restitution_measured keeps it); a pass-through or a value outside is an error, not a result",
            "restitution_law": "the restitution of the damped law's own scaled collision for this pair and speed (RK4, converged to 1e-12): an independent value for the measured one",
            "contact_time": "time the contact force was non-zero, to a step (dt = elastic contact time / 2000)",
            "elastic_contact_time": "2.9433 d_max / v, d_max = (5 m* v^2 / (4 k))^(2/5)",
            "energy_error": "|E + D - E0| / E0 at the end, E kinetic + potential, D dissipated (trapezoidal integral of the damping power)",
        },
    });
    if let (1, Some(map), serde_json::Value::Object(one)) =
        (t.runs.len(), out.as_object_mut(), row(&t.runs[0]))
    {
        map.extend(one);
    }
    out
}

/// `collision.csv`: [`CSV_HEADER`], then one row per speed.
pub fn collision_csv(t: &CollisionTable) -> String {
    let mut s = format!("{CSV_HEADER}\n");
    for r in &t.runs {
        let _ = writeln!(
            s,
            "{},{},{},{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{}",
            r.spec.speed,
            r.restitution,
            r.restitution_measured,
            r.restitution_law,
            r.contact_time_s,
            r.elastic.1,
            r.max_overlap_m,
            r.elastic.0,
            r.initial_energy_j,
            r.dissipated_energy_j,
            r.energy_error,
            r.dt,
            r.steps
        );
    }
    s
}

/// `figures/restitution.{svg,png}`: the measured `e(v)` (points) beside the law's scaled
/// collision (line), speeds on a log axis when they span a decade or more; the fit's speed
/// marked.
pub fn restitution_figure(t: &CollisionTable, dir: &OutDir) -> AppResult<()> {
    let s = &t.runs[0].spec;
    let v: Vec<f64> = t.runs.iter().map(|r| r.spec.speed).collect();
    let measured: Vec<f64> = t.runs.iter().map(|r| r.restitution).collect();
    let law: Vec<f64> = t.runs.iter().map(|r| r.restitution_law).collect();
    let damping = s
        .damping
        .map_or("elastic".to_string(), |d| d.name().to_string());
    let mut axes = Axes::new(
        format!(
            "{} on {} ({}), {damping}",
            s.names[0],
            s.names[1],
            s.geometry.name()
        ),
        "impact speed (m/s)",
        "restitution coefficient e",
    );
    let (lo, hi) = v
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    if hi >= 10.0 * lo {
        axes = axes.log_x();
    }
    if let Some(f) = t.fit {
        axes = axes.with_x_ref(f.speed, format!("fit: e = {} here", f.restitution));
    }
    let series = [
        Series::new("damped law, scaled collision", v.clone(), law),
        Series::points("simulated collision (dt = t_c/2000)", v, measured),
    ];
    dem_viz::line_plot(&dir.staged("figures/restitution")?, &axes, &series)
        .map_err(|e| AppError::Write(e.to_string()))?;
    Ok(())
}
