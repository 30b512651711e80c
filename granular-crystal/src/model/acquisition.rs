//! The scene's `[acquisition]` section (and `crystal`'s `--acq-*` flags): a lab's acquisition
//! chain applied to the run's own sensor records on request (`sensors_acquired.csv`,
//! `summary.json`'s `acquisition`, `figures/acquired_*`; docs/experiments.md).
//!
//! The section is plain numbers here (`model` knows nothing of the analysis); the chain itself
//! is `analysis::signal::Acquisition`, built from [`AcquisitionChoice`] by the report.
use crate::model::error::{AppError, AppResult, num};
use serde::{Deserialize, Serialize};

/// `[acquisition]` as written in a scene.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AcquisitionSpec {
    /// The scope's sample rate, Hz (none: the record's own samples, one per sensor interval).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_rate_hz: Option<f64>,
    /// Butterworth low-pass cut-off, Hz (none: unfiltered).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lowpass_hz: Option<f64>,
    /// The low-pass order, 1 to 8 (default 4).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub order: Option<usize>,
    /// `"causal"` (default; one forward pass) or `"zero"` (forward-backward).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase: Option<String>,
    /// A sensor's name (`t = 0` at its acquired arrival; Fig. 7: `X8Y10`) or `"impact"`
    /// (default: the run's own `t = 0`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_zero: Option<String>,
    /// `"abs"` (default, `|a|`), `"ax"`, `"ay"` or `"force"` (needs `output.sensor_force`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quantity: Option<String>,
}

/// The low-pass as resolved.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LowPassChoice {
    /// Cut-off, Hz.
    pub cutoff_hz: f64,
    /// Order, 1 to 8.
    pub order: usize,
    /// Forward-backward (zero-phase) rather than one causal pass.
    pub zero_phase: bool,
}

/// `[acquisition]` as resolved and checked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AcquisitionChoice {
    /// The sample rate, Hz.
    pub sample_rate_hz: Option<f64>,
    /// The low-pass.
    pub lowpass: Option<LowPassChoice>,
    /// `None`: the run's `t = 0` (the impact); else this sensor's acquired arrival.
    pub time_zero: Option<String>,
    /// `abs`, `ax`, `ay` or `force`.
    pub quantity: String,
    /// How its fields are named in messages (`acquisition.` or `--`).
    pub prefix: String,
}

impl AcquisitionChoice {
    /// The name of one of its fields in messages (`lowpass_hz`: `acquisition.lowpass_hz` or
    /// `--lowpass`).
    pub fn field(&self, name: &str) -> String {
        field(&self.prefix, name)
    }
}

/// The quantities the chain may take.
pub const QUANTITIES: [&str; 4] = ["abs", "ax", "ay", "force"];
/// The orders of the low-pass.
pub const ORDERS: std::ops::RangeInclusive<usize> = 1..=8;

/// A field's name in messages: `acquisition.NAME` in a scene, `crystal`'s flag for `--`.
fn field(prefix: &str, name: &str) -> String {
    if prefix != "--" {
        return format!("{prefix}{name}");
    }
    let flag = match name {
        "sample_rate_hz" => "sample-rate",
        "lowpass_hz" => "lowpass",
        "time_zero" => "time-zero",
        "quantity" => "acquire-quantity",
        other => other,
    };
    format!("--{flag}")
}

impl AcquisitionSpec {
    /// Resolves and checks the section against the run's sensors (`sensors`) and whether it
    /// records the sensor force; `prefix` names the fields (`acquisition.` in a scene, `--acq-`
    /// for flags). A low-pass without a sample rate runs at the record's own rate, so its
    /// Nyquist check waits for the run's step.
    pub fn resolve(
        &self,
        prefix: &str,
        sensors: &[&str],
        sensor_force: bool,
    ) -> AppResult<AcquisitionChoice> {
        let f = |name: &str| field(prefix, name);
        if let Some(r) = self.sample_rate_hz
            && !(r.is_finite() && r > 0.0)
        {
            return Err(AppError::invalid(
                f("sample_rate_hz"),
                num(r),
                "a finite rate > 0 Hz",
            ));
        }
        let order = self.order.unwrap_or(4);
        if !ORDERS.contains(&order) {
            return Err(AppError::invalid(f("order"), order, "an integer 1 to 8"));
        }
        if self.order.is_some() && self.lowpass_hz.is_none() {
            return Err(AppError::invalid(
                f("order"),
                order,
                format!("given with {} (the low-pass's order)", f("lowpass_hz")),
            ));
        }
        let zero_phase = match self.phase.as_deref() {
            None | Some("causal") => false,
            Some("zero" | "zero-phase") => true,
            Some(p) => {
                return Err(AppError::invalid(
                    f("phase"),
                    p,
                    "\"causal\" or \"zero\" (also \"zero-phase\")",
                ));
            }
        };
        let lowpass = match self.lowpass_hz {
            None => None,
            Some(c) => {
                let nyquist = self.sample_rate_hz.map(|r| r / 2.0);
                let ok = c.is_finite() && c > 0.0 && nyquist.is_none_or(|n| c < n);
                if !ok {
                    return Err(AppError::invalid(
                        f("lowpass_hz"),
                        num(c),
                        match nyquist {
                            Some(n) => format!(
                                "a cut-off > 0 and below the Nyquist frequency {} Hz (half the sample rate)",
                                num(n)
                            ),
                            None => "a finite cut-off > 0 Hz".to_string(),
                        },
                    ));
                }
                Some(LowPassChoice {
                    cutoff_hz: c,
                    order,
                    zero_phase,
                })
            }
        };
        let time_zero = match self.time_zero.as_deref() {
            None | Some("impact" | "record") => None,
            Some(s) if sensors.contains(&s) => Some(s.to_string()),
            Some(s) => {
                return Err(AppError::invalid(
                    f("time_zero"),
                    s,
                    format!(
                        "\"impact\" or one of the run's sensors: {}",
                        sensors.join(", ")
                    ),
                ));
            }
        };
        let quantity = self.quantity.clone().unwrap_or_else(|| "abs".into());
        if !QUANTITIES.contains(&quantity.as_str()) {
            return Err(AppError::invalid(
                f("quantity"),
                &quantity,
                "abs, ax, ay, force",
            ));
        }
        if quantity == "force" && !sensor_force {
            return Err(AppError::invalid(
                f("quantity"),
                "force",
                "abs, ax or ay, or force with the sensor force recorded (output.sensor_force = true, --sensor-force)",
            ));
        }
        Ok(AcquisitionChoice {
            sample_rate_hz: self.sample_rate_hz,
            lowpass,
            time_zero,
            quantity,
            prefix: prefix.to_string(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> AcquisitionSpec {
        AcquisitionSpec {
            sample_rate_hz: Some(1e6),
            lowpass_hz: Some(1e5),
            ..Default::default()
        }
    }

    #[test]
    fn defaults_are_causal_order_four_from_the_impact_of_abs() {
        let c = spec().resolve("acquisition.", &["X8Y10"], false).unwrap();
        assert_eq!(
            c.lowpass,
            Some(LowPassChoice {
                cutoff_hz: 1e5,
                order: 4,
                zero_phase: false
            })
        );
        assert_eq!(c.time_zero, None);
        assert_eq!(c.quantity, "abs");
    }

    #[test]
    fn refusals_name_the_field() {
        let err = |s: AcquisitionSpec| {
            s.resolve("acquisition.", &["X8Y10"], false)
                .unwrap_err()
                .to_string()
        };
        let mut s = spec();
        s.sample_rate_hz = Some(0.0);
        assert!(err(s).contains("acquisition.sample_rate_hz"));
        let mut s = spec();
        s.lowpass_hz = Some(5e5);
        assert!(err(s).contains("acquisition.lowpass_hz"), "at Nyquist");
        let mut s = spec();
        s.order = Some(9);
        assert!(err(s).contains("acquisition.order"));
        let mut s = spec();
        s.order = Some(0);
        assert!(err(s).contains("acquisition.order"));
        let mut s = spec();
        s.time_zero = Some("X99Y1".into());
        assert!(err(s).contains("acquisition.time_zero"));
        let mut s = spec();
        s.phase = Some("zero_phase".into());
        assert!(err(s).contains("acquisition.phase"));
        let mut s = spec();
        s.quantity = Some("force".into());
        assert!(err(s).contains("acquisition.quantity"));
    }
}
