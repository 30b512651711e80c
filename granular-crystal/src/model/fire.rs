//! How the last stage of settling brings a packing to rest: `[settling] method` and the FIRE
//! parameters `[settling.fire]` (the procedure itself is [`crate::run::fire`]).
use crate::model::error::{AppError, AppResult, num};
use serde::{Deserialize, Serialize};

/// The method of the relaxation after gravity's ramp.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SettlingMethod {
    /// Damped dynamics (`−c m v`) until at rest, as during the hold and the ramp.
    #[default]
    Damped,
    /// FIRE (Bitzek et al., PRL 97, 170201, 2006) with an adaptive step.
    Fire,
}

impl SettlingMethod {
    /// The name.
    pub fn name(self) -> &'static str {
        match self {
            SettlingMethod::Damped => "damped",
            SettlingMethod::Fire => "fire",
        }
    }

    /// Parses `damped` or `fire`; `field` names the flag or key in the error.
    pub fn parse(field: &str, s: &str) -> AppResult<SettlingMethod> {
        match s.trim() {
            "damped" => Ok(SettlingMethod::Damped),
            "fire" => Ok(SettlingMethod::Fire),
            other => Err(AppError::invalid(field, other, "\"damped\" or \"fire\"")),
        }
    }
}

/// The FIRE parameters, `[settling.fire]`. Defaults are Bitzek et al.'s, except the largest step,
/// which is tied to the measured stability bound of the packing rather than to an MD step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FireSpec {
    /// Mixing factor after a restart, `α_start` (0.1).
    #[serde(default = "default_alpha")]
    pub alpha_start: f64,
    /// Factor on `α` after each step downhill past `n_min` (0.99).
    #[serde(default = "default_f_alpha")]
    pub f_alpha: f64,
    /// Factor on the step after each step downhill past `n_min` (1.1).
    #[serde(default = "default_f_inc")]
    pub f_inc: f64,
    /// Factor on the step at a restart (uphill power, `F·v < 0`) (0.5).
    #[serde(default = "default_f_dec")]
    pub f_dec: f64,
    /// Steps downhill before the step and the inertia may grow (5).
    #[serde(default = "default_n_min")]
    pub n_min: u32,
    /// Largest step, as a fraction of the Gershgorin bound `2/ω̂` of velocity Verlet's stability
    /// limit at the current state (1: the bound itself, which is never above the true limit).
    #[serde(default = "default_dt_max")]
    pub dt_max: f64,
}

fn default_alpha() -> f64 {
    0.1
}
fn default_f_alpha() -> f64 {
    0.99
}
fn default_f_inc() -> f64 {
    1.1
}
fn default_f_dec() -> f64 {
    0.5
}
fn default_n_min() -> u32 {
    5
}
fn default_dt_max() -> f64 {
    1.0
}

impl Default for FireSpec {
    fn default() -> Self {
        FireSpec {
            alpha_start: default_alpha(),
            f_alpha: default_f_alpha(),
            f_inc: default_f_inc(),
            f_dec: default_f_dec(),
            n_min: default_n_min(),
            dt_max: default_dt_max(),
        }
    }
}

fn open_unit(field: &str, v: f64, allowed: &str) -> AppResult<()> {
    if v.is_finite() && v > 0.0 && v < 1.0 {
        Ok(())
    } else {
        Err(AppError::invalid(field, num(v), allowed))
    }
}

impl FireSpec {
    /// Validates every parameter (field names as in a scene: `settling.fire.*`).
    pub fn resolve(self) -> AppResult<FireSpec> {
        open_unit(
            "settling.fire.alpha_start",
            self.alpha_start,
            "a number in (0, 1)",
        )?;
        open_unit("settling.fire.f_alpha", self.f_alpha, "a number in (0, 1)")?;
        open_unit("settling.fire.f_dec", self.f_dec, "a number in (0, 1)")?;
        if !(self.f_inc.is_finite() && self.f_inc > 1.0 && self.f_inc <= 2.0) {
            return Err(AppError::invalid(
                "settling.fire.f_inc",
                num(self.f_inc),
                "a number in (1, 2]",
            ));
        }
        if self.n_min > 1000 {
            return Err(AppError::invalid(
                "settling.fire.n_min",
                self.n_min,
                "an integer in 0..=1000",
            ));
        }
        if !(self.dt_max.is_finite() && self.dt_max > 0.0 && self.dt_max <= 1.0) {
            return Err(AppError::invalid(
                "settling.fire.dt_max",
                num(self.dt_max),
                "a number in (0, 1] (fraction of the stability bound 2/omega)",
            ));
        }
        Ok(self)
    }
}
