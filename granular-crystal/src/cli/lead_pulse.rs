//! `--lead-pulse RULE` and `--lead-threshold F`, shared by every subcommand that reports
//! pulses: which pulse of a record is the leading one ([`crate::model::lead`]).
use crate::model::error::AppResult;
use crate::model::lead::{LeadChoice, PulseSpec};
use crate::model::scene::Scene;
use clap::Args;

/// `--lead-pulse`, `--lead-threshold`.
#[derive(Debug, Clone, Default, Args)]
pub struct LeadPulseArgs {
    /// Which pulse of a record is the leading one: `paper` (the paper's rule, the default) or
    /// `first` (the first distinct pulse reaching --lead-threshold of the paper's pulse). Either
    /// way an earlier distinct pulse reaching the threshold of the taken one is reported
    /// (summary.json `pulse.passed_over`, a mark in the tables). Overrides a scene's `[pulse]`.
    #[arg(long, value_name = "RULE")]
    pub lead_pulse: Option<String>,
    /// The threshold of --lead-pulse, a fraction in (0, 1] (default 0.25).
    #[arg(long, value_name = "F", allow_hyphen_values = true)]
    pub lead_threshold: Option<f64>,
}

impl LeadPulseArgs {
    /// The choice the flags state (`None`: neither flag given).
    pub fn choice(&self) -> AppResult<Option<LeadChoice>> {
        if self.lead_pulse.is_none() && self.lead_threshold.is_none() {
            return Ok(None);
        }
        let rule = self.lead_pulse.as_deref().unwrap_or("paper");
        LeadChoice::parse(
            ["--lead-pulse", "--lead-threshold"],
            rule,
            self.lead_threshold,
        )
        .map(Some)
    }

    /// The `[pulse]` section the flags state (`None`: neither flag given), validated with the
    /// flags' names; for studies that build their scenes themselves.
    pub fn spec(&self) -> AppResult<Option<PulseSpec>> {
        Ok(self.choice()?.map(|_| PulseSpec {
            lead: self.lead_pulse.clone().unwrap_or_else(|| "paper".into()),
            threshold: self.lead_threshold,
        }))
    }

    /// Sets the scene's `[pulse]` section when a flag is given (a threshold alone keeps the
    /// scene's rule).
    pub fn apply(&self, scene: &mut Scene) -> AppResult<()> {
        if self.choice()?.is_none() {
            return Ok(());
        }
        let lead = match (&self.lead_pulse, &scene.pulse) {
            (Some(r), _) => r.clone(),
            (None, Some(p)) => p.lead.clone(),
            (None, None) => "paper".into(),
        };
        let spec = PulseSpec {
            lead,
            threshold: self
                .lead_threshold
                .or(scene.pulse.as_ref().and_then(|p| p.threshold)),
        };
        // Validated with the flags' names.
        LeadChoice::parse(
            ["--lead-pulse", "--lead-threshold"],
            &spec.lead,
            spec.threshold,
        )?;
        scene.pulse = Some(spec);
        Ok(())
    }
}
