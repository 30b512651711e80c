//! The scene section `[settling]`: how a realization is settled in its box before an impact (the
//! procedure itself is [`crate::run::settle`]).
use crate::model::error::{AppError, AppResult, num, positive};
use crate::model::fire::{FireSpec, SettlingMethod};
use dem_core::Vec2;
use serde::{Deserialize, Serialize};

/// Where gravity points during settling.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GravityDirection {
    /// Towards the side wall at `Y = 1` (`−y`): a crystal standing on its side, as in the
    /// experiment's upright box.
    Side,
    /// Towards the far wall (`+x`, along the impact): packs the wave's path.
    Far,
    /// Towards the far corner at `Y = 1` (`(+x, −y)/√2`): packs rows and columns at once.
    #[default]
    Corner,
}

impl GravityDirection {
    /// Unit vector.
    pub fn unit(self) -> Vec2 {
        match self {
            GravityDirection::Side => Vec2::new(0.0, -1.0),
            GravityDirection::Far => Vec2::new(1.0, 0.0),
            GravityDirection::Corner => Vec2::new(1.0, -1.0) / 2f64.sqrt(),
        }
    }
    /// The name.
    pub fn name(self) -> &'static str {
        match self {
            GravityDirection::Side => "side",
            GravityDirection::Far => "far",
            GravityDirection::Corner => "corner",
        }
    }
}

/// The scene section `[settling]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SettlingSpec {
    /// `"corner"` (default), `"far"` or `"side"`.
    #[serde(default)]
    pub gravity_direction: GravityDirection,
    /// Gravity, m/s².
    #[serde(default = "default_gravity")]
    pub gravity: f64,
    /// Clearance between each wall of the box and the nominal crystal, m (default 0: the box fits
    /// the nominal crystal; with 0.025 mm the packed ideal crystal opens gaps, see the README).
    #[serde(default = "default_clearance")]
    pub clearance: f64,
    /// Viscous damping rate `c`, 1/s.
    #[serde(default = "default_damping")]
    pub damping: f64,
    /// Time at full gravity, s.
    #[serde(default = "default_hold")]
    pub hold: f64,
    /// Duration of gravity's linear ramp down to zero, s.
    #[serde(default = "default_ramp")]
    pub ramp: f64,
    /// At rest: kinetic energy below this fraction of the striker's.
    #[serde(default = "default_ke_tol")]
    pub kinetic_tolerance: f64,
    /// At rest: largest net force below this fraction of the striker's force scale.
    #[serde(default = "default_force_tol")]
    pub force_tolerance: f64,
    /// Give up when not at rest after this long, s.
    #[serde(default = "default_max_time")]
    pub max_time: f64,
    /// Safety factor of the adaptive step (fraction of the stability limit).
    #[serde(default = "default_safety")]
    pub dt_safety: f64,
    /// How the packing is brought to rest after gravity's ramp: `"damped"` (default) or `"fire"`.
    #[serde(default)]
    pub method: SettlingMethod,
    /// FIRE's parameters (`[settling.fire]`; used with `method = "fire"`).
    #[serde(default)]
    pub fire: FireSpec,
}

fn default_clearance() -> f64 {
    0.0
}
fn default_gravity() -> f64 {
    9.81
}
fn default_damping() -> f64 {
    500.0
}
fn default_hold() -> f64 {
    2e-3
}
fn default_ramp() -> f64 {
    4e-3
}
/// 1e-8: at 1e-6 the crystal is still creeping back from gravity's compression when the check
/// passes (delrin–steel's ideal crystal: gaps to 0.24 µm, displacements to 0.54 µm, its X8Y10
/// peak 1.15 % low); 1e-8 cuts the velocities 10×, the gaps to 0.11 µm (X8Y10 0.37 % low).
/// Tighter is not safe: a few disordered members keep creeping at a kinetic energy of a few
/// 1e-9 (light cylinders under residual forces ~1e-8 of the striker's, `v = F/(c m)`), and
/// 1e-9 left delrin–steel's realization 6 unsettled at 0.5 s.
fn default_ke_tol() -> f64 {
    1e-8
}
fn default_force_tol() -> f64 {
    1e-4
}
/// Generous: most realizations are at rest after 0.04-0.08 s, but some creep for longer (a
/// delrin-steel realization needed 0.112 s at damping 500/s); the cap only guards against a
/// settling that never ends, and costs nothing to the members that settle earlier.
fn default_max_time() -> f64 {
    0.5
}
fn default_safety() -> f64 {
    0.8
}

impl Default for SettlingSpec {
    fn default() -> Self {
        SettlingSpec {
            gravity_direction: GravityDirection::default(),
            gravity: default_gravity(),
            clearance: default_clearance(),
            damping: default_damping(),
            hold: default_hold(),
            ramp: default_ramp(),
            kinetic_tolerance: default_ke_tol(),
            force_tolerance: default_force_tol(),
            max_time: default_max_time(),
            dt_safety: default_safety(),
            method: SettlingMethod::default(),
            fire: FireSpec::default(),
        }
    }
}

/// Validated settling parameters (same fields as [`SettlingSpec`]).
pub type Settling = SettlingSpec;

fn non_negative(field: &str, v: f64, unit: &str) -> AppResult<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(AppError::invalid(
            field,
            num(v),
            format!("a finite number >= 0 {unit}"),
        ))
    }
}

impl SettlingSpec {
    /// Validates every number.
    pub fn resolve(self) -> AppResult<Settling> {
        non_negative("settling.gravity", self.gravity, "m/s^2")?;
        non_negative("settling.clearance", self.clearance, "m")?;
        positive("settling.damping", self.damping, "1/s")?;
        non_negative("settling.hold", self.hold, "s")?;
        positive("settling.ramp", self.ramp, "s")?;
        positive("settling.kinetic_tolerance", self.kinetic_tolerance, "")?;
        positive("settling.force_tolerance", self.force_tolerance, "")?;
        positive("settling.max_time", self.max_time, "s")?;
        if !(self.dt_safety > 0.0 && self.dt_safety <= 1.0) {
            return Err(AppError::invalid(
                "settling.dt_safety",
                num(self.dt_safety),
                "a number in (0, 1]",
            ));
        }
        if self.max_time <= self.hold + self.ramp {
            return Err(AppError::invalid(
                "settling.max_time",
                num(self.max_time),
                format!("more than hold + ramp = {} s", num(self.hold + self.ramp)),
            ));
        }
        self.fire.resolve()?;
        Ok(self)
    }
}
