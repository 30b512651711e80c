//! `--settling METHOD`: how ensemble members are brought to rest after gravity's ramp.
use crate::model::error::AppResult;
use crate::model::fire::SettlingMethod;
use crate::model::scene::Scene;
use clap::Args;

/// `--settling damped|fire`.
#[derive(Debug, Clone, Default, Args)]
pub struct SettlingArgs {
    /// Relaxation after gravity's ramp: damped (damped dynamics, the default) or fire (FIRE
    /// with an adaptive step; docs/disorder.md, "Settling by FIRE").
    #[arg(long = "settling", value_name = "METHOD")]
    pub method: Option<String>,
}

impl SettlingArgs {
    /// The method asked for, validated with the flag's name.
    pub fn method(&self) -> AppResult<Option<SettlingMethod>> {
        self.method
            .as_deref()
            .map(|m| SettlingMethod::parse("--settling", m))
            .transpose()
    }

    /// Sets the scene's `[settling] method` when the flag is given (validated with its name).
    pub fn apply(&self, scene: &mut Scene) -> AppResult<()> {
        if let Some(m) = &self.method {
            let method = SettlingMethod::parse("--settling", m)?;
            let mut st = scene.settling.clone().unwrap_or_default();
            st.method = method;
            scene.settling = Some(st);
        }
        Ok(())
    }
}
