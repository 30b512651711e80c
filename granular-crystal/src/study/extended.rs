//! One extended run with its outputs (`granular-crystal extended`).
use crate::model::error::AppResult;
use crate::model::extended::ExtendedScene;
use crate::report::extended::{extended_summary, field_csv, frames_at};
use crate::run::extended::{ExtendedRun, run_extended};

/// What `extended` writes.
#[derive(Debug, Clone, Default)]
pub struct OutputChoice {
    /// Only `summary.json` (the benchmark form).
    pub summary_only: bool,
    /// Figures of the force field.
    pub figures: bool,
    /// Times at which to write the field (default: four snapshots up to the analysis time).
    pub field_times: Vec<f64>,
}

/// Runs an extended scene and writes `summary.json` (and unless `summary_only` the force field CSV
/// and figures) into `out`, atomically.
pub fn run_and_write_extended(
    s: &ExtendedScene,
    out: &std::path::Path,
    choice: &OutputChoice,
) -> AppResult<ExtendedRun> {
    let dir = crate::report::output::OutDir::prepare(out)?;
    let r = run_extended(s, !choice.summary_only)?;
    dir.write(
        "summary.json",
        serde_json::to_string_pretty(&extended_summary(&r))
            .expect("serialisable")
            .as_bytes(),
    )?;
    if !choice.summary_only {
        let frames = frames_at(&r, &choice.field_times);
        dir.write("force_field.csv", field_csv(&r, &frames).as_bytes())?;
        if choice.figures {
            crate::report::regime_figures::extended_figures(&r, &frames, &dir)?;
        }
    }
    dir.commit()?;
    Ok(r)
}
