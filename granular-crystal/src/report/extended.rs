//! What an extended run writes: `summary.json` and `force_field.csv` at chosen snapshots.
use crate::run::extended::ExtendedRun;
use crate::run::time_loop::FieldFrame;
use dem_core::Material;
use dem_lattices::CYLINDER;

/// `summary.json` of an extended run.
pub fn extended_summary(r: &ExtendedRun) -> serde_json::Value {
    let s = &r.scene;
    let c = &r.classification;
    let mat = |m: &Material| serde_json::json!({"density_kg_m3": m.density, "youngs_modulus_pa": m.youngs_modulus, "poisson_ratio": m.poisson_ratio});
    let e_final = r.kinetic_energy_j + r.potential_energy_j + r.dissipated_energy_j;
    let mut v = serde_json::json!({
        "scene": s.name,
        "size": s.size,
        "mass_ratio": s.mass_ratio,
        "stiffness_ratio": s.stiffness_ratio,
        "materials": {"sphere": mat(&s.sphere), "sphere_name": s.sphere_name, "cylinder": mat(&s.cylinder)},
        "excitation": {"speed_m_s": s.speed, "direction": s.direction.name(), "spheres": s.excited()},
        "regime": c.regime.name(),
        "front_shape": c.shape.name(),
        "metrics": c.metrics,
        "analysis_time_s": r.analysis.t,
        "particles": r.particles,
        "contacts": r.contacts,
        "steps": r.steps,
        "dt_s": r.dt,
        "t_end_s": r.t_end,
        "stop_reason": r.stop_reason,
        "wall_time_s": r.wall_time_s,
        "kinetic_energy_j": r.kinetic_energy_j,
        "potential_energy_j": r.potential_energy_j,
        "initial_energy_j": r.initial_energy_j,
        "energy_error": if r.initial_energy_j > 0.0 { (e_final - r.initial_energy_j).abs() / r.initial_energy_j } else { 0.0 },
        "snapshot_times_s": r.frames.iter().map(|f| f.t).collect::<Vec<_>>(),
        "active_set": r.active.map(|a| serde_json::json!({
            "particle_steps": a.particle_steps,
            "full_particle_steps": a.full_particle_steps,
            "fraction": a.particle_steps as f64 / a.full_particle_steps.max(1) as f64,
            "growths": a.growths,
            "final_window": a.final_window,
        })),
        "definitions": crate::analysis::regime::DEFINITIONS,
        "warnings": r.warnings,
    });
    crate::report::damping::annotate(&mut v, &s.damping, r.dissipated_energy_j);
    crate::report::provenance::annotate_extended(&mut v, s);
    v
}

/// The one-line answer to "which regime is my pair in": the pair's ratios, the regime, the
/// front, the metrics and the nearest threshold with the factor by which it is cleared or
/// missed (`granular-crystal regime`, `extended`).
pub fn answer_line(r: &ExtendedRun) -> String {
    let s = &r.scene;
    let c = &r.classification;
    let m = &c.metrics;
    use crate::analysis::regime_margin::{nearest_regime, nearest_shape};
    let regime = nearest_regime(c).describe();
    let shape = nearest_shape(c).map_or_else(
        || "none (a directional front is a cross)".to_string(),
        |n| n.describe(),
    );
    format!(
        "{}: mass_ratio {:.4}, stiffness_ratio {:.4} -> regime {}, front {} (axis_share {:.3}, \
         lead_over_trough {:.3}, convexity {:.3}, reach_ratio {:.3}); nearest regime threshold: \
         {regime}; nearest shape threshold: {shape}",
        s.name,
        s.mass_ratio,
        s.stiffness_ratio,
        c.regime.name(),
        c.shape.name(),
        m.axis_share,
        m.lead_over_trough,
        m.convexity,
        m.reach_ratio,
    )
}

/// The snapshots nearest to `times` (each once, in time order); default: the snapshots nearest to
/// 1/4, 1/2, 3/4 and 1 of the analysis time.
pub fn frames_at<'a>(r: &'a ExtendedRun, times: &[f64]) -> Vec<&'a FieldFrame> {
    if r.frames.is_empty() {
        return vec![&r.analysis];
    }
    let defaults: Vec<f64>;
    let times = if times.is_empty() {
        defaults = [0.25, 0.5, 0.75, 1.0]
            .iter()
            .map(|f| f * r.analysis.t)
            .collect();
        &defaults
    } else {
        times
    };
    let mut idx: Vec<usize> = times
        .iter()
        .map(|&t| {
            (0..r.frames.len())
                .min_by(|&a, &b| {
                    (r.frames[a].t - t)
                        .abs()
                        .total_cmp(&(r.frames[b].t - t).abs())
                })
                .expect("frames not empty")
        })
        .collect();
    idx.sort_unstable();
    idx.dedup();
    idx.into_iter().map(|i| &r.frames[i]).collect()
}

/// `force_field.csv`: `t_s,particle,species,x_m,y_m,force_n` at the chosen snapshots (initial
/// positions).
pub fn field_csv(r: &ExtendedRun, frames: &[&FieldFrame]) -> String {
    use std::fmt::Write as _;
    let mut s = String::from("t_s,particle,species,x_m,y_m,force_n\n");
    for f in frames {
        for (i, &v) in f.force.iter().enumerate() {
            let p = r.positions[i];
            let sp = if r.species[i] == CYLINDER {
                "cylinder"
            } else {
                "sphere"
            };
            writeln!(s, "{:e},{i},{sp},{:e},{:e},{:e}", f.t, p.x, p.y, v).expect("string");
        }
    }
    s
}
