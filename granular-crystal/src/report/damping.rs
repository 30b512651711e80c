//! The damping entries of a run's `summary.json`: written only for a damped run, so that an
//! elastic run's summary stays what it was, byte for byte.
use crate::model::damping::DampingTable;

/// Adds `damping` (the law and its constants, or the per-pair table as run: see
/// [`DampingTable::json`]) and `dissipated_energy_j` to `summary` when some contact was damped.
pub fn annotate(summary: &mut serde_json::Value, damping: &DampingTable, dissipated_j: f64) {
    if let (true, Some(map)) = (damping.is_damped(), summary.as_object_mut()) {
        map.insert("damping".into(), damping.json());
        map.insert("dissipated_energy_j".into(), dissipated_j.into());
        map.insert(
            "energy_error_definition".into(),
            "largest |E - E0| / E0 with E = kinetic + potential + dissipated energy".into(),
        );
    }
}

/// The summary of a binary collision (`granular-crystal collision`).
pub fn collision_summary(r: &crate::run::collision::CollisionRun) -> serde_json::Value {
    let s = &r.spec;
    let mat = |m: &dem_core::Material| serde_json::json!({"density_kg_m3": m.density, "youngs_modulus_pa": m.youngs_modulus, "poisson_ratio": m.poisson_ratio});
    serde_json::json!({
        "scene": "collision",
        "material_a": s.names[0],
        "material_b": s.names[1],
        "materials": {"a": mat(&s.materials[0]), "b": mat(&s.materials[1])},
        "sphere_radius_m": s.radius,
        "speed_m_s": s.speed,
        "damping": s.damping.map_or(serde_json::Value::from("none"), |d| d.json()),
        "restitution": r.restitution,
        "restitution_measured": r.restitution_measured,
        "warnings": r.warnings,
        "contact_time_s": r.contact_time_s,
        "max_overlap_m": r.max_overlap_m,
        "elastic_max_overlap_m": r.elastic.0,
        "elastic_contact_time_s": r.elastic.1,
        "integrator": "verlet",
        "dt_s": r.dt,
        "steps": r.steps,
        "initial_energy_j": r.initial_energy_j,
        "dissipated_energy_j": r.dissipated_energy_j,
        "energy_error": r.energy_error,
        "definitions": {
            "restitution": "relative normal speed after the contact force is off for good, over the approach speed; in [0, 1] (a measured excess over 1 below 1e-6, the integrator's error, reads 1: restitution_measured keeps it); a pass-through or a value outside is an error, not a result",
            "contact_time": "time the contact force was non-zero, to a step (dt = elastic contact time / 2000)",
            "elastic_contact_time": "2.9433 d_max / v, d_max = (5 m* v^2 / (4 k))^(2/5)",
            "energy_error": "|E + D - E0| / E0 at the end, E kinetic + potential, D dissipated (trapezoidal integral of the damping power)",
        },
    })
}
