//! Contact damping of a scene: none (the paper's elastic model, the default), Tsuji's dashpot
//! given by a restitution coefficient, or Kuwabara–Kono's viscoelastic Hertz law given by its
//! material damping time (see `dem_contacts::Damped`). `[damping]` in a scene file, or
//! `--damping` with `--restitution` / `--damping-time` on the command line; one law for every
//! contact of the scene (striker, lattice and walls alike).
use crate::model::error::{AppError, AppResult, num};
use dem_contacts::{Damped, KuwabaraKono, PowerLawScaling, Tsuji};
use dem_core::{SystemBuilder, Wall};
use serde::{Deserialize, Serialize};

/// The damping models by name, for messages.
pub const MODELS: &str = "none, tsuji, kuwabara-kono";

/// `[damping]` in a scene file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingSpec {
    /// `"none"`, `"tsuji"` or `"kuwabara-kono"`.
    pub model: String,
    /// Tsuji: the restitution coefficient, in (0, 1].
    pub restitution: Option<f64>,
    /// Kuwabara–Kono: the material damping time `A`, s (≥ 0).
    pub damping_time_s: Option<f64>,
}

/// A resolved damping: the law's dashpot, ready to build contacts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Damping {
    /// Tsuji's dashpot (α solved once, here).
    Tsuji(Tsuji),
    /// Kuwabara–Kono.
    KuwabaraKono(KuwabaraKono),
}

impl Damping {
    /// False for a dashpot that applies no force (Tsuji with `e = 1`, Kuwabara–Kono with
    /// `A = 0`: the elastic law's forces to the bit), which the step rule treats as elastic.
    pub fn dissipates(&self) -> bool {
        match self {
            Damping::Tsuji(t) => t.restitution() < 1.0,
            Damping::KuwabaraKono(k) => k.damping_time() > 0.0,
        }
    }
    /// The restitution coefficient a Tsuji dashpot was made for; `None` for Kuwabara–Kono,
    /// whose restitution depends on the impact speed.
    pub fn restitution(&self) -> Option<f64> {
        match self {
            Damping::Tsuji(t) => Some(t.restitution()),
            Damping::KuwabaraKono(_) => None,
        }
    }
}

impl DampingSpec {
    /// Validates the spec (`prefix` names its fields in messages: `damping.` in a scene file,
    /// `--` on the command line). `None` for model `none`.
    pub fn resolve(&self, flags: bool) -> AppResult<Option<Damping>> {
        let field = |name: &str| {
            if flags {
                format!("--{}", name.replace('_', "-").trim_end_matches("-s"))
            } else {
                format!("damping.{name}")
            }
        };
        let model = if flags {
            "--damping".to_string()
        } else {
            "damping.model".to_string()
        };
        let stray = |name: &str, given: bool, model_name: &str| {
            if given {
                Err(AppError::invalid(
                    field(name),
                    "given",
                    format!("only with the damping model that uses it, not with {model_name}"),
                ))
            } else {
                Ok(())
            }
        };
        match self.model.as_str() {
            "none" => {
                stray("restitution", self.restitution.is_some(), "none")?;
                stray("damping_time_s", self.damping_time_s.is_some(), "none")?;
                Ok(None)
            }
            "tsuji" => {
                stray("damping_time_s", self.damping_time_s.is_some(), "tsuji")?;
                let e = self.restitution.ok_or_else(|| {
                    AppError::invalid(field("restitution"), "(missing)", "a number in (0, 1]")
                })?;
                if !(e > 0.0 && e <= 1.0) {
                    return Err(AppError::invalid(
                        field("restitution"),
                        num(e),
                        "a number in (0, 1]",
                    ));
                }
                let t = Tsuji::from_restitution(e).map_err(AppError::Model)?;
                Ok(Some(Damping::Tsuji(t)))
            }
            "kuwabara-kono" => {
                stray("restitution", self.restitution.is_some(), "kuwabara-kono")?;
                let a = self.damping_time_s.ok_or_else(|| {
                    AppError::invalid(
                        field("damping_time_s"),
                        "(missing)",
                        "a finite number >= 0 s (the material damping time A)",
                    )
                })?;
                if !(a.is_finite() && a >= 0.0) {
                    return Err(AppError::invalid(
                        field("damping_time_s"),
                        num(a),
                        "a finite number >= 0 s (the material damping time A)",
                    ));
                }
                let k = KuwabaraKono::new(a).map_err(AppError::Model)?;
                Ok(Some(Damping::KuwabaraKono(k)))
            }
            other => Err(AppError::invalid(model, other, MODELS)),
        }
    }
}

/// The damping the command-line flags give: `--damping` (default none), `--restitution`,
/// `--damping-time`.
pub fn from_flags(
    model: Option<&str>,
    restitution: Option<f64>,
    damping_time: Option<f64>,
) -> AppResult<Option<Damping>> {
    DampingSpec {
        model: model.unwrap_or("none").to_string(),
        restitution,
        damping_time_s: damping_time,
    }
    .resolve(true)
}

impl Damping {
    /// The model's name.
    pub fn name(&self) -> &'static str {
        match self {
            Damping::Tsuji(_) => "tsuji",
            Damping::KuwabaraKono(_) => "kuwabara-kono",
        }
    }

    /// For `summary.json`.
    pub fn json(&self) -> serde_json::Value {
        match self {
            Damping::Tsuji(t) => serde_json::json!({
                "model": "tsuji",
                "restitution": t.restitution(),
                "alpha": t.alpha(),
                "law": "F = max(0, k d^1.5 + alpha sqrt(m* k) d^0.25 d_dot) in contact",
            }),
            Damping::KuwabaraKono(k) => serde_json::json!({
                "model": "kuwabara-kono",
                "damping_time_s": k.damping_time(),
                "law": "F = max(0, k d^1.5 + 1.5 A k d^0.5 d_dot) in contact",
            }),
        }
    }
}

/// Adds `pairs` under `law`, damped by `damping` if any.
pub fn add_contacts<L>(
    b: &mut SystemBuilder,
    law: L,
    damping: Option<Damping>,
    pairs: &[[usize; 2]],
) -> AppResult<()>
where
    L: PowerLawScaling,
{
    match damping {
        None => b.add_contacts(law, pairs),
        Some(Damping::Tsuji(t)) => b.add_contacts(Damped::new(law, t), pairs),
        Some(Damping::KuwabaraKono(k)) => b.add_contacts(Damped::new(law, k), pairs),
    }
    .map_err(AppError::Model)
}

/// Adds the walls under `law`, damped by `damping` if any.
pub fn add_walls<L>(
    b: &mut SystemBuilder,
    law: L,
    damping: Option<Damping>,
    walls: Vec<Wall>,
    material: dem_core::Material,
    particles: &[usize],
) -> AppResult<()>
where
    L: PowerLawScaling,
{
    match damping {
        None => b.add_walls(law, walls, material, particles),
        Some(Damping::Tsuji(t)) => b.add_walls(Damped::new(law, t), walls, material, particles),
        Some(Damping::KuwabaraKono(k)) => {
            b.add_walls(Damped::new(law, k), walls, material, particles)
        }
    }
    .map_err(AppError::Model)
}

/// Adds a lattice's contacts (the grid when regular) under `law`, damped by `damping` if any.
pub fn add_lattice_contacts<L, T>(
    b: &mut SystemBuilder,
    law: L,
    damping: Option<Damping>,
    lattice: &T,
    offset: usize,
) -> AppResult<()>
where
    L: PowerLawScaling,
    T: dem_core::Lattice + ?Sized,
{
    match damping {
        None => b.add_lattice_contacts(law, lattice, offset),
        Some(Damping::Tsuji(t)) => b.add_lattice_contacts(Damped::new(law, t), lattice, offset),
        Some(Damping::KuwabaraKono(k)) => {
            b.add_lattice_contacts(Damped::new(law, k), lattice, offset)
        }
    }
    .map_err(AppError::Model)
}
