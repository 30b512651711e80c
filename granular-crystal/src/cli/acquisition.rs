//! `crystal`'s acquisition flags (`--sample-rate`, `--lowpass`, `--order`, `--phase`,
//! `--time-zero`, `--acquire-quantity`): the scene's `[acquisition]` section
//! ([`crate::model::acquisition`]), the same names as `compare`'s chain.
use crate::model::acquisition::AcquisitionSpec;
use crate::model::error::AppResult;
use crate::model::scene::{PAPER_SENSORS, Scene};
use clap::Args;

/// The acquisition chain over the run's own records (any flag turns it on).
#[derive(Debug, Clone, Default, Args)]
pub struct AcquisitionArgs {
    /// Acquire the run's sensor records at this sample rate, Hz (sensors_acquired.csv,
    /// summary.json `acquisition`; docs/experiments.md).
    #[arg(long, value_name = "HZ", allow_hyphen_values = true)]
    pub sample_rate: Option<f64>,
    /// ... behind a Butterworth low-pass at this cut-off, Hz (below Nyquist).
    #[arg(long, value_name = "HZ", allow_hyphen_values = true)]
    pub lowpass: Option<f64>,
    /// The low-pass's order, 1 to 8 (default 4).
    #[arg(long, value_name = "N")]
    pub order: Option<usize>,
    /// causal (default, one pass) or zero (forward-backward; also zero-phase).
    #[arg(long, value_name = "PHASE")]
    pub phase: Option<String>,
    /// t = 0 of the acquired records: a sensor's acquired arrival (Fig. 7: X8Y10) or impact
    /// (default).
    #[arg(long, value_name = "SENSOR")]
    pub time_zero: Option<String>,
    /// The acquired quantity: abs (default), ax, ay or force (with --sensor-force).
    #[arg(long, value_name = "Q")]
    pub acquire_quantity: Option<String>,
}

impl AcquisitionArgs {
    /// Sets the scene's `[acquisition]` when a flag is given, checked with the flags' names.
    pub fn apply(&self, s: &mut Scene) -> AppResult<()> {
        let spec = AcquisitionSpec {
            sample_rate_hz: self.sample_rate,
            lowpass_hz: self.lowpass,
            order: self.order,
            phase: self.phase.clone(),
            time_zero: self.time_zero.clone(),
            quantity: self.acquire_quantity.clone(),
        };
        if spec == AcquisitionSpec::default() {
            return Ok(());
        }
        let mut names: Vec<&str> = Vec::new();
        if s.sensors.paper {
            names.extend(PAPER_SENSORS);
        }
        names.extend(s.sensors.extra.iter().map(String::as_str));
        spec.resolve("--", &names, s.output.sensor_force)?;
        s.acquisition = Some(spec);
        Ok(())
    }
}
