//! The damping flags shared by `crystal`, `chain`, `ensemble`, `paper` and `collision`.
use crate::model::damping::{Damping, DampingSpec, from_flags};
use crate::model::error::AppResult;
use clap::Args;

/// `--damping`, `--restitution`, `--damping-time`.
#[derive(Debug, Clone, Default, Args)]
pub struct DampingArgs {
    /// Contact damping: none (default: the paper's elastic contacts), tsuji (with
    /// --restitution) or kuwabara-kono (with --damping-time).
    #[arg(long, value_name = "MODEL")]
    pub damping: Option<String>,
    /// Tsuji: the restitution coefficient of a binary collision, in (0, 1].
    #[arg(long, value_name = "E", allow_hyphen_values = true)]
    pub restitution: Option<f64>,
    /// Kuwabara-Kono: the material damping time A, s (restitution falls with impact speed).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub damping_time: Option<f64>,
}

impl DampingArgs {
    /// The damping, validated with the flags' names.
    pub fn resolve(&self) -> AppResult<Option<Damping>> {
        from_flags(self.damping.as_deref(), self.restitution, self.damping_time)
    }

    /// As a scene's `[damping]` (validated first with the flags' names); `None` when no flag
    /// was given, so that the scene stays what it was.
    pub fn spec(&self) -> AppResult<Option<DampingSpec>> {
        self.resolve()?;
        let given =
            self.damping.is_some() || self.restitution.is_some() || self.damping_time.is_some();
        Ok(given.then(|| DampingSpec {
            model: self.damping.clone().unwrap_or_else(|| "none".into()),
            restitution: self.restitution,
            damping_time_s: self.damping_time,
        }))
    }
}
