//! Provenance: what a summary says about how its run was made, so that a result file alone
//! tells it: the scene as resolved (materials with their numbers, lattice, boundaries as run,
//! damping, disorder, settling, integrator, precision, the time-step rule) and the pair's place
//! on the regime map (mass and stiffness ratios, the intruder's size; [`crate::model::ratios`]).
//!
//! Summaries call [`annotate_crystal`] / [`annotate_extended`]; the keys they add are new, the
//! old ones stay (`boundaries` is still `"free"` or `"box"`, now true for ensemble members,
//! which are settled and struck in a box although their scene has free edges).
use crate::model::assemble::BoxWalls;
use crate::model::extended::ExtendedScene;
use crate::model::ratios::Ratios;
use crate::model::scene::Resolved;
use crate::model::timestep::{C_OMEGA, N_CONTACT};
use dem_core::Material;
use serde_json::{Value, json};

/// The dt rule, as the summaries state it.
pub const DT_RULE: &str = "dt = min(c_omega / omega_max, t_contact_min / n_contact) over all \
contacts at the striker speed (automatic unless given)";

/// A material's numbers, named.
pub fn material(name: &str, m: &Material) -> Value {
    json!({
        "name": name,
        "density_kg_m3": m.density,
        "youngs_modulus_pa": m.youngs_modulus,
        "poisson_ratio": m.poisson_ratio,
    })
}

/// The ratios' keys: `mass_ratio`, `stiffness_ratio`, `cylinder_radius_m`, `cylinder_height_m`
/// and the formulas.
pub fn ratios(q: &Ratios) -> Value {
    json!({
        "mass_ratio": q.mass_ratio,
        "stiffness_ratio": q.stiffness_ratio,
        "cylinder_radius_m": q.cylinder_radius_m,
        "cylinder_height_m": q.cylinder_height_m,
        "ratio_definitions": "mass_ratio = m_c/m_s = rho_c pi r^2 2R / (rho_s 4/3 pi R^3) = 1.5 (sqrt2-1)^2 rho_c/rho_s with r = (sqrt2-1) R; stiffness_ratio = E_c/E_s",
    })
}

/// The box a run was struck in: walls' material, clearance to the nominal crystal, whether
/// the struck edge has its wall (with the striker's opening).
pub fn boxed(r: &Resolved, w: &BoxWalls) -> Value {
    let name = r
        .material_names
        .wall
        .clone()
        .unwrap_or_else(|| r.material_names.sphere.clone());
    json!({
        "wall_material": material(&name, &w.material),
        "clearance_m": w.gap,
        "struck_edge_wall": w.struck_wall,
    })
}

/// `run` with the step's keys every summary shares: the fixed step (or "automatic"), the
/// accuracy asked for, and the automatic step's rule with its constants.
fn with_step_rule(mut run: Value, dt: Option<f64>, accuracy: Option<f64>) -> Value {
    if let Some(map) = run.as_object_mut() {
        map.insert("dt_s".into(), dt.map_or(json!("automatic"), |d| json!(d)));
        let asked = accuracy.map_or(json!("default (the automatic step)"), |a| json!(a));
        map.insert("accuracy".into(), asked);
        map.insert("dt_rule".into(), json!(DT_RULE));
        map.insert("c_omega".into(), json!(C_OMEGA));
        map.insert("n_contact".into(), json!(N_CONTACT));
    }
    run
}

/// The scene of a crystal run as resolved; `walls`: the box it was struck in, if any.
pub fn crystal_scene(r: &Resolved, walls: Option<&BoxWalls>) -> Value {
    let n = &r.material_names;
    json!({
        "name": r.name,
        "materials": {
            "sphere": material(&n.sphere, &r.sphere),
            "cylinder": material(&n.cylinder, &r.cylinder),
        },
        "lattice": {"kind": "centered-square", "nx": r.nx, "ny": r.ny, "sphere_radius_m": r.radius, "intruders": r.intruders},
        "excitation": match &r.force_history {
            None => json!({"striker_velocity_m_s": r.striker_velocity, "striker": r.striker.json(r.striker_velocity)}),
            Some(_) => json!({"force_history": r.excitation_json()}),
        },
        "sensor_bodies": crate::model::sensor_body::SensorBody::json(r.sensor_body.as_ref(), r.radius),
        "boundaries": match walls {
            None => json!({"kind": "free"}),
            Some(w) => {
                let mut b = boxed(r, w);
                b["kind"] = json!("box");
                if let Some(f) = r.precompression {
                    b["precompression_n"] = json!(f);
                }
                b
            }
        },
        "damping": r.damping.json(),
        "disorder": r.disorder,
        // Settling happens only in an ensemble's box (members and the box ideal); a
        // precompressed crystal is solved to equilibrium instead.
        "settling": if walls.is_some_and(|w| w.struck_wall) && r.precompression.is_none() { serde_json::to_value(&r.settling).expect("serialisable") } else { json!("none") },
        "run": with_step_rule(json!({
            "integrator": r.integrator.name(),
            "precision": r.precision.name(),
            "t_end_s": r.t_end.map_or(json!("automatic"), |t| json!(t)),
            "sensor_interval_steps": r.sensor_interval,
        }), r.dt, r.accuracy),
    })
}

/// Adds to a crystal summary: the ratios, `boundaries` as run (with `box` details when there
/// was one) and `scene_as_run`.
pub fn annotate_crystal(summary: &mut Value, r: &Resolved, walls: Option<&BoxWalls>) {
    let Some(map) = summary.as_object_mut() else {
        return;
    };
    if let Value::Object(q) = ratios(&Ratios::of(&r.sphere, &r.cylinder, r.radius)) {
        map.extend(q);
    }
    map.insert(
        "boundaries".into(),
        json!(if walls.is_some() { "box" } else { "free" }),
    );
    if let Some(w) = walls {
        map.insert("box".into(), boxed(r, w));
    }
    map.insert("scene_as_run".into(), crystal_scene(r, walls));
}

/// Adds to an extended summary: the intruder's size and `scene_as_run` (its ratios are
/// already top-level keys).
pub fn annotate_extended(summary: &mut Value, s: &ExtendedScene) {
    let Some(map) = summary.as_object_mut() else {
        return;
    };
    let q = Ratios::of(&s.sphere, &s.cylinder, s.radius);
    map.insert("cylinder_radius_m".into(), json!(q.cylinder_radius_m));
    map.insert("boundaries".into(), json!("free"));
    map.insert(
        "scene_as_run".into(),
        json!({
            "name": s.name,
            "materials": {
                "sphere": material(&s.sphere_name, &s.sphere),
                "cylinder": material("(from the ratios)", &s.cylinder),
            },
            "lattice": {"kind": "centered-square", "nx": s.size, "ny": s.size, "sphere_radius_m": s.radius, "intruders": true},
            "boundaries": {"kind": "free"},
            "excitation": {"speed_m_s": s.speed, "direction": s.direction.name(), "spheres": "the four around the central cylinder"},
            "damping": s.damping.json(),
            "disorder": "none",
            "settling": "none",
            "run": with_step_rule(json!({
                "integrator": "verlet",
                "precision": "f64",
                "steps": s.steps.map_or(json!("automatic: until the front reaches the boundary region"), |n| json!(n)),
                "active_set": s.active_set,
            }), s.dt, s.accuracy),
        }),
    );
}

/// Adds `scene_as_run` to a chain summary (spheres only: no intruders, no ratios).
pub fn annotate_chain(summary: &mut Value, c: &crate::run::chain::ChainSpec) {
    let Some(map) = summary.as_object_mut() else {
        return;
    };
    map.insert(
        "scene_as_run".into(),
        json!({
            "name": "chain",
            "materials": {"sphere": material(&c.material_name, &c.material)},
            "lattice": {"kind": "chain", "n": c.n, "sphere_radius_m": c.radius},
            "excitation": {"striker_velocity_m_s": c.velocity, "striker": "a sphere identical to the chain's, at one end"},
            "boundaries": {"kind": "free"},
            "damping": c.damping.map_or(json!("none"), |d| d.json()),
            "disorder": "none",
            "settling": "none",
            "run": with_step_rule(json!({
                "integrator": c.integrator.name(),
                "precision": c.precision.name(),
            }), c.dt, c.accuracy),
        }),
    );
}
