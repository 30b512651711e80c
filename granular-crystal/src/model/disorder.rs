//! Weak disorder (Leonard et al. 2012, section II.B.2): every particle's diameter drawn about its
//! nominal value from the manufacturer's tolerance.
//!
//! * **Tolerances** are on the *diameter*, as the paper gives them: steel spheres ±0.0127 mm,
//!   delrin spheres ±0.0254 mm, cylinders ±0.0127 mm ([`paper_sphere_tolerance`],
//!   [`PAPER_CYLINDER_TOLERANCE`]). Both can be overridden (`sphere_tolerance`,
//!   `cylinder_tolerance`, m) and all are multiplied by `tolerance_scale`.
//! * **Distribution**: `normal` with `σ_d = tol/3` (the ±tol band spans 6σ; on the radius
//!   `σ_R = tol/6`), not truncated; or `uniform` over `±tol`.
//! * **Masses follow the radii** through the bodies: a sphere's mass `∝ R³`, a cylinder's
//!   `∝ r² h` with the nominal height `h = 2R`. Every contact's Hertz constant, and for
//!   sphere–cylinder contacts the contact ellipse's eccentricity, are then computed per pair from
//!   that pair's own radii when the contact list is built (`dem_contacts::Hertz::pair_params`).
//! * **Random numbers**: ChaCha8 seeded with `seed`, stream `k` for realization `k`
//!   (`ChaCha8Rng::seed_from_u64(seed)` then `set_stream(k)`), so that realization `k` is rebuilt
//!   alone and identically whatever the thread count or order. Within a stream the draws are in
//!   particle order: the spheres column by column (as [`crate::model::assemble`] numbers them), then the
//!   cylinders. The striker keeps its nominal radius: it is one and the same sphere in every
//!   realization.
use crate::model::error::{AppError, AppResult, num};
use serde::{Deserialize, Serialize};

/// Diameter tolerance of the paper's cylinders, m (7.8908 ± 0.0127 mm).
pub const PAPER_CYLINDER_TOLERANCE: f64 = 0.0127e-3;

/// The paper's diameter tolerance for spheres of a built-in material, m: steel ±0.0127 mm,
/// delrin ±0.0254 mm; `None` for other materials (a scene must then give `sphere_tolerance`).
pub fn paper_sphere_tolerance(material: &str) -> Option<f64> {
    match material {
        "steel" => Some(0.0127e-3),
        "delrin" => Some(0.0254e-3),
        _ => None,
    }
}

/// How diameters scatter about their nominal value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Distribution {
    /// Normal, `σ_d = tol/3` (the paper's reading of a mechanical tolerance).
    #[default]
    Normal,
    /// Uniform over `±tol` (the paper's comparison case).
    Uniform,
}

impl Distribution {
    /// Parses `normal` or `uniform`; `field` names the field in the error.
    pub fn parse(field: &str, s: &str) -> AppResult<Self> {
        match s {
            "normal" => Ok(Distribution::Normal),
            "uniform" => Ok(Distribution::Uniform),
            _ => Err(AppError::invalid(field, s, "normal, uniform")),
        }
    }
    /// The name.
    pub fn name(self) -> &'static str {
        match self {
            Distribution::Normal => "normal",
            Distribution::Uniform => "uniform",
        }
    }
}

/// Which ensemble: many realizations struck once, or one realization struck many times.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum EnsembleMode {
    /// Multiple realizations, single impacts.
    #[default]
    #[serde(rename = "mr-si")]
    MrSi,
    /// Single realization, multiple impacts.
    #[serde(rename = "sr-mi")]
    SrMi,
}

impl EnsembleMode {
    /// Parses `mr-si` or `sr-mi`; `field` names the field in the error.
    pub fn parse(field: &str, s: &str) -> AppResult<Self> {
        match s {
            "mr-si" => Ok(EnsembleMode::MrSi),
            "sr-mi" => Ok(EnsembleMode::SrMi),
            _ => Err(AppError::invalid(field, s, "mr-si, sr-mi")),
        }
    }
    /// The name.
    pub fn name(self) -> &'static str {
        match self {
            EnsembleMode::MrSi => "mr-si",
            EnsembleMode::SrMi => "sr-mi",
        }
    }
}

/// The scene section `[disorder]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisorderSpec {
    /// `"normal"` (default) or `"uniform"`.
    #[serde(default)]
    pub distribution: Distribution,
    /// Seed of the realizations' random streams.
    #[serde(default)]
    pub seed: u64,
    /// Multiplies every tolerance (0: the ideal crystal).
    #[serde(default = "one")]
    pub tolerance_scale: f64,
    /// Sphere diameter tolerance, m (default: the paper's, by sphere material).
    pub sphere_tolerance: Option<f64>,
    /// Cylinder diameter tolerance, m (default: the paper's ±0.0127 mm).
    pub cylinder_tolerance: Option<f64>,
    /// Ensemble mode (used by [`crate::model::scene`]'s ensemble runs).
    #[serde(default)]
    pub mode: EnsembleMode,
    /// Members of the ensemble: realizations (MR-SI) or impacts (SR-MI).
    #[serde(default = "fifteen")]
    pub count: usize,
    /// The realization struck in SR-MI (an index of the MR-SI set).
    #[serde(default)]
    pub realization: usize,
}

fn one() -> f64 {
    1.0
}
fn fifteen() -> usize {
    15
}

impl Default for DisorderSpec {
    fn default() -> Self {
        DisorderSpec {
            distribution: Distribution::Normal,
            seed: 0,
            tolerance_scale: 1.0,
            sphere_tolerance: None,
            cylinder_tolerance: None,
            mode: EnsembleMode::MrSi,
            count: 15,
            realization: 0,
        }
    }
}

/// Validated disorder: every tolerance known.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Disorder {
    /// Distribution.
    pub distribution: Distribution,
    /// Seed.
    pub seed: u64,
    /// Scale applied to both tolerances below.
    pub tolerance_scale: f64,
    /// Sphere diameter tolerance before scaling, m.
    pub sphere_tolerance: f64,
    /// Cylinder diameter tolerance before scaling, m.
    pub cylinder_tolerance: f64,
    /// Ensemble mode.
    pub mode: EnsembleMode,
    /// Ensemble size.
    pub count: usize,
    /// SR-MI's realization.
    pub realization: usize,
}

fn tolerance(field: &str, v: f64) -> AppResult<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(AppError::invalid(
            field,
            num(v),
            "a finite number >= 0 (m, on the diameter)",
        ))
    }
}

impl DisorderSpec {
    /// Validates; `sphere_material` is the canonical name of the spheres' material.
    pub fn resolve(&self, sphere_material: &str) -> AppResult<Disorder> {
        let tolerance_scale = tolerance("disorder.tolerance_scale", self.tolerance_scale)?;
        let sphere_tolerance = match self.sphere_tolerance {
            Some(v) => tolerance("disorder.sphere_tolerance", v)?,
            None => paper_sphere_tolerance(sphere_material).ok_or_else(|| {
                AppError::invalid(
                    "disorder.sphere_tolerance",
                    "(missing)",
                    format!(
                        "a finite number >= 0 m; required for sphere material '{sphere_material}' \
                         (the paper gives tolerances for steel and delrin spheres only)"
                    ),
                )
            })?,
        };
        let cylinder_tolerance = match self.cylinder_tolerance {
            Some(v) => tolerance("disorder.cylinder_tolerance", v)?,
            None => PAPER_CYLINDER_TOLERANCE,
        };
        if self.count == 0 {
            return Err(AppError::invalid("disorder.count", 0, "an integer >= 1"));
        }
        Ok(Disorder {
            distribution: self.distribution,
            seed: self.seed,
            tolerance_scale,
            sphere_tolerance,
            cylinder_tolerance,
            mode: self.mode,
            count: self.count,
            realization: self.realization,
        })
    }
}
