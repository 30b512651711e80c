//! One error type for the tool. Bad input (exit code 2) is kept apart from failures during a run
//! (exit code 1), and every message fits on one line: `error: <field>: <what> (allowed: …)`.
use std::fmt;

/// Everything that can go wrong in `granular-crystal`.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// A value given by the user (command line or scene file) is not allowed.
    #[error("{field}: {value} is invalid (allowed: {allowed})")]
    Invalid {
        /// The field, as the user wrote it (`--dt`, `lattice.nx`, `sensors.extra`, …).
        field: String,
        /// The offending value, as text.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// A scene file cannot be read.
    #[error("scene: cannot read '{path}': {reason} (allowed: a readable TOML scene file)")]
    SceneRead {
        /// Path given.
        path: String,
        /// Why.
        reason: String,
    },
    /// A scene file is not valid TOML or does not match the scene model.
    #[error("scene: '{path}' line {line}: {message}")]
    SceneParse {
        /// Path given.
        path: String,
        /// 1-based line of the problem (0 when unknown).
        line: usize,
        /// The parser's message, on one line.
        message: String,
    },
    /// The output folder cannot be created or written.
    #[error("--out: cannot write to '{path}': {reason} (allowed: a writable folder)")]
    OutputDir {
        /// The folder.
        path: String,
        /// Why.
        reason: String,
    },
    /// A framework error raised while assembling the system (bad material, radius …): bad input.
    #[error("{0}")]
    Model(dem_core::DemError),
    /// The simulation failed while running (non-finite state, energy blow-up).
    #[error("simulation failed: {0}")]
    Run(dem_core::DemError),
    /// Writing results failed after a run.
    #[error("output: {0}")]
    Write(String),
    /// A realization did not come to rest within the settling time: a failure during a run.
    #[error("settling failed: {0}")]
    NotSettled(String),
    /// A crystal run ended on its time cap because sensors the stopping rule watches never saw a
    /// pulse: a failure during a run (nothing of it is written).
    #[error("no pulse: {0}")]
    NoPulse(String),
    /// The run was stopped by a signal (SIGINT, SIGTERM); `kept` says what stays and how to
    /// resume.
    #[error("interrupted by {}{}{kept}", signal_name(*signal), if kept.is_empty() { "" } else { "; " })]
    Interrupted {
        /// The signal's number.
        signal: i32,
        /// What was kept and how to resume (empty until a study fills it in).
        kept: String,
    },
}

impl AppError {
    /// Shorthand for [`AppError::Invalid`].
    pub fn invalid(
        field: impl Into<String>,
        value: impl fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        AppError::Invalid {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    /// The process exit code: 2 for bad input, 1 for failures during or after a run, 128 + the
    /// signal for an interrupted run (130 SIGINT, 143 SIGTERM).
    pub fn exit_code(&self) -> i32 {
        match self {
            AppError::Run(_)
            | AppError::Write(_)
            | AppError::NotSettled(_)
            | AppError::NoPulse(_) => 1,
            AppError::Interrupted { signal, .. } => 128 + signal,
            _ => 2,
        }
    }

    /// The message on a single line (newlines from foreign errors folded into spaces).
    pub fn one_line(&self) -> String {
        let s = self.to_string();
        s.split_whitespace().collect::<Vec<_>>().join(" ")
    }
}

/// `SIGINT`, `SIGTERM` or `signal N`.
pub fn signal_name(signal: i32) -> String {
    match signal {
        2 => "SIGINT".into(),
        15 => "SIGTERM".into(),
        s => format!("signal {s}"),
    }
}

/// Fills in what an interrupted run kept (`kept` is only called for [`AppError::Interrupted`]
/// without a message yet); other errors pass through.
pub fn with_kept(e: AppError, kept: impl FnOnce() -> String) -> AppError {
    match e {
        AppError::Interrupted { signal, kept: k } if k.is_empty() => AppError::Interrupted {
            signal,
            kept: kept(),
        },
        e => e,
    }
}

/// Shorthand for results carrying an [`AppError`].
pub type AppResult<T> = Result<T, AppError>;

/// A number as a user would write it: plain for ordinary magnitudes, exponent form otherwise.
pub fn num(v: f64) -> String {
    let a = v.abs();
    if v.is_finite() && a != 0.0 && !(1e-3..1e6).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Checks that `value` is finite and > 0.
pub fn positive(field: &str, value: f64, unit: &str) -> AppResult<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(AppError::invalid(
            field,
            num(value),
            format!("a finite number > 0 {unit}").trim_end(),
        ))
    }
}
