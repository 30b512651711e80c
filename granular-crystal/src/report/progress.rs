//! Progress bars on standard error (none when it is not a terminal, or with `--quiet`).
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;

/// A bar counting steps.
pub fn progress_bar(quiet: bool, multi: Option<&MultiProgress>) -> Option<ProgressBar> {
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let pb = ProgressBar::with_draw_target(Some(1), ProgressDrawTarget::stderr());
    pb.set_style(
        ProgressStyle::with_template("{prefix:>14} [{bar:30}] {pos}/{len} steps {elapsed} {msg}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    Some(match multi {
        Some(m) => m.add(pb),
        None => pb,
    })
}

/// A bar counting an ensemble's runs.
pub fn members_bar(quiet: bool, multi: Option<&MultiProgress>) -> Option<ProgressBar> {
    let pb = progress_bar(quiet, multi)?;
    pb.set_style(
        ProgressStyle::with_template("{prefix:>14} [{bar:30}] {pos}/{len} runs {elapsed}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    Some(pb)
}
