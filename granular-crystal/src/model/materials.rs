//! The materials table (Table I of Leonard et al. 2012) and user-defined materials.
use crate::model::error::{AppError, AppResult};
use dem_core::Material;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A material as written in a scene file: density (kg/m³), Young's modulus (Pa), Poisson's ratio.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Density, kg/m³.
    pub density: f64,
    /// Young's modulus, Pa.
    pub youngs_modulus: f64,
    /// Poisson's ratio, in (−1, 0.5).
    pub poisson_ratio: f64,
}

/// Built-in materials: `(name, density, E, ν)` from Table I of the paper.
pub const BUILTIN: [(&str, f64, f64, f64); 3] = [
    ("steel", 8000.0, 193e9, 0.30),
    ("delrin", 1400.0, 3.1e9, 0.35),
    ("ptfe", 2200.0, 0.5e9, 0.46),
];

/// Other spellings accepted for the built-in names.
fn canonical(name: &str) -> &str {
    match name {
        "steel316" | "steel-316" | "stainless-steel-316" => "steel",
        "teflon" => "ptfe",
        "pom" => "delrin",
        n => n,
    }
}

/// Names of the built-in materials, for messages.
pub fn builtin_names() -> String {
    BUILTIN.map(|m| m.0).join(", ")
}

/// The materials a scene can use: the built-ins plus the user's own (which may not shadow a built-in).
#[derive(Debug, Clone, Default)]
pub struct MaterialTable {
    user: BTreeMap<String, Material>,
}

impl MaterialTable {
    /// The built-ins plus `user` (validated; `field` prefixes messages, e.g. `materials`).
    pub fn new(user: &BTreeMap<String, MaterialSpec>) -> AppResult<Self> {
        let mut out = BTreeMap::new();
        for (name, m) in user {
            let f = |what: &str| format!("materials.{name}.{what}");
            if BUILTIN.iter().any(|b| b.0 == canonical(name)) {
                return Err(AppError::invalid(
                    format!("materials.{name}"),
                    name,
                    format!(
                        "a new name; built-in names cannot be redefined: {}",
                        builtin_names()
                    ),
                ));
            }
            if !(m.density.is_finite() && m.density > 0.0) {
                return Err(AppError::invalid(
                    f("density"),
                    crate::model::error::num(m.density),
                    "a finite number > 0 kg/m^3",
                ));
            }
            if !(m.youngs_modulus.is_finite() && m.youngs_modulus > 0.0) {
                return Err(AppError::invalid(
                    f("youngs_modulus"),
                    crate::model::error::num(m.youngs_modulus),
                    "a finite number > 0 Pa",
                ));
            }
            if !(m.poisson_ratio.is_finite() && m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5) {
                return Err(AppError::invalid(
                    f("poisson_ratio"),
                    m.poisson_ratio,
                    "a number in (-1, 0.5)",
                ));
            }
            let mat = Material::new(m.density, m.youngs_modulus, m.poisson_ratio)
                .map_err(AppError::Model)?;
            out.insert(name.clone(), mat);
        }
        Ok(MaterialTable { user: out })
    }

    /// Looks a material up by name; `field` names the field in the error message.
    pub fn get(&self, field: &str, name: &str) -> AppResult<Material> {
        if let Some(m) = self.user.get(name) {
            return Ok(*m);
        }
        let c = canonical(&name.to_ascii_lowercase()).to_string();
        BUILTIN
            .iter()
            .find(|b| b.0 == c)
            .map(|b| Material::new(b.1, b.2, b.3).expect("built-in materials are valid"))
            .ok_or_else(|| {
                let mut allowed = builtin_names();
                for k in self.user.keys() {
                    allowed.push_str(", ");
                    allowed.push_str(k);
                }
                AppError::invalid(field, name, allowed)
            })
    }

    /// The canonical name of a material (built-in spelling normalised).
    pub fn canonical_name(&self, name: &str) -> String {
        if self.user.contains_key(name) {
            name.to_string()
        } else {
            canonical(&name.to_ascii_lowercase()).to_string()
        }
    }
}

/// Default striker speed for a striker of the given (canonical) material name: the paper's
/// 0.73 m/s for steel and 0.92 m/s for delrin; other materials must give one explicitly.
pub fn default_striker_speed(material: &str) -> Option<f64> {
    match material {
        "steel" => Some(0.73),
        "delrin" => Some(0.92),
        _ => None,
    }
}
