//! Which pulse of a record is the leading one: a scene's `[pulse]` section and `--lead-pulse`,
//! `--lead-threshold` on the command line. The rules themselves are the library's
//! ([`dem_core::pulse::Leading`]); this module holds the choice and its validation.
//!
//! * `paper` (the default): the paper's rule, unchanged (every published number used it).
//! * `first`: the first distinct pulse reaching `threshold` of the paper's pulse.
//!
//! Under either rule an earlier distinct pulse reaching `threshold` of the taken one is reported
//! beside it (`passed_over` in `summary.json`, a mark in the tables).
use crate::model::error::{AppError, AppResult, num};
pub use dem_core::pulse::{LeadRule, Leading, PASSED_OVER_FRACTION};
use serde::{Deserialize, Serialize};

/// The `[pulse]` section of a scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PulseSpec {
    /// `"paper"` (default) or `"first"`.
    #[serde(default = "paper")]
    pub lead: String,
    /// In (0, 1]; default [`PASSED_OVER_FRACTION`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threshold: Option<f64>,
}

fn paper() -> String {
    "paper".into()
}

/// A validated choice of the leading pulse.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LeadChoice {
    /// The rule.
    pub rule: LeadRule,
    /// The fraction: `first`'s threshold, and the level above which an earlier pulse passed
    /// over is reported.
    pub threshold: f64,
}

impl Default for LeadChoice {
    fn default() -> Self {
        LeadChoice {
            rule: LeadRule::Paper,
            threshold: PASSED_OVER_FRACTION,
        }
    }
}

impl LeadChoice {
    /// Validates a rule name and a threshold; `fields` name them in errors (`pulse.lead`,
    /// `pulse.threshold` or the flags).
    pub fn parse(fields: [&str; 2], rule: &str, threshold: Option<f64>) -> AppResult<LeadChoice> {
        let rule = LeadRule::parse(rule)
            .ok_or_else(|| AppError::invalid(fields[0], rule, "paper, first"))?;
        let threshold = match threshold {
            None => PASSED_OVER_FRACTION,
            Some(f) if f.is_finite() && f > 0.0 && f <= 1.0 => f,
            Some(f) => {
                return Err(AppError::invalid(
                    fields[1],
                    num(f),
                    "a fraction in (0, 1] of the paper's leading pulse",
                ));
            }
        };
        Ok(LeadChoice { rule, threshold })
    }

    /// The library's rule for records with this `floor` (series unit), `boxed` when they may
    /// hold reflections.
    pub fn leading(&self, floor: f64, boxed: bool) -> Leading {
        Leading {
            rule: self.rule,
            fraction: self.threshold,
            floor,
            boxed,
        }
    }

    /// The choice as `summary.json` states it.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "rule": self.rule.name(),
            "threshold": self.threshold,
            "definition": match self.rule {
                LeadRule::Paper => "the paper's rule: first local maximum of |a| reaching 0.5 of the record's largest |a| (in a box: of the largest up to 1.25 t, against a floor)",
                LeadRule::First => "the first distinct pulse reaching `threshold` of the paper's leading pulse (the paper's pulse if none does before it)",
            },
            "distinct_pulse": "a local maximum above the floor from which |a| falls below half of it on both sides before reaching it again",
            "passed_over": "the earliest distinct pulse before the taken one reaching `threshold` of it (null: none)",
        })
    }
}

impl PulseSpec {
    /// The choice this section states.
    pub fn resolve(&self) -> AppResult<LeadChoice> {
        LeadChoice::parse(
            ["pulse.lead", "pulse.threshold"],
            &self.lead,
            self.threshold,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn choices_and_their_errors() {
        let c = LeadChoice::parse(["a", "b"], "first", Some(0.4)).unwrap();
        assert_eq!((c.rule, c.threshold), (LeadRule::First, 0.4));
        assert_eq!(
            LeadChoice::parse(["a", "b"], "paper", None).unwrap(),
            LeadChoice::default()
        );
        let e = LeadChoice::parse(["--lead-pulse", "b"], "last", None).unwrap_err();
        assert!(e.one_line().contains("--lead-pulse"), "{}", e.one_line());
        for bad in [0.0, -0.1, 1.5, f64::NAN] {
            let e = LeadChoice::parse(["a", "--lead-threshold"], "first", Some(bad)).unwrap_err();
            assert!(
                e.one_line().contains("--lead-threshold"),
                "{}",
                e.one_line()
            );
        }
    }
}
