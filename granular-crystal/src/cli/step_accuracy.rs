//! `--accuracy TOL`, shared by the subcommands that run crystals: the step from the measured
//! error model ([`crate::model::accuracy_rule`]); with `--integrator auto` also the integrator.
use crate::model::accuracy_rule::parse_accuracy;
use crate::model::error::AppResult;
use crate::model::scene::Scene;
use clap::Args;

/// `--accuracy TOL`.
#[derive(Debug, Clone, Default, Args)]
pub struct StepAccuracyArgs {
    /// Relative error allowed on leading-pulse peaks and arrival times, in (0, 0.1]: the step
    /// comes from the integrator's measured error model (docs/accuracy.md, "A step from an
    /// accuracy"); default: the automatic step (3e-4 on the ideal crystals). Where the
    /// integrator can be chosen, `auto` picks the one with the fewest force evaluations.
    #[arg(long, value_name = "TOL", allow_hyphen_values = true)]
    pub accuracy: Option<String>,
}

impl StepAccuracyArgs {
    /// The accuracy asked for, validated with the flag's name.
    pub fn value(&self) -> AppResult<Option<f64>> {
        self.accuracy
            .as_deref()
            .map(|s| parse_accuracy("--accuracy", s))
            .transpose()
    }

    /// Sets the scene's `[run] accuracy` when the flag is given.
    pub fn apply(&self, scene: &mut Scene) -> AppResult<()> {
        if let Some(t) = self.value()? {
            scene.run.accuracy = Some(t);
        }
        Ok(())
    }
}
