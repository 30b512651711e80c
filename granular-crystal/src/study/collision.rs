//! Binary collisions with their output (`granular-crystal collision`): one pair at a list of
//! speeds, optionally with its damping fitted to "restitution `e` at speed `v`"; `summary.json`,
//! `collision.csv` and, for two speeds or more, the figure of `e(v)`.
use crate::model::collision::{CollisionSpec, RestitutionFit, fit_restitution};
use crate::model::error::{AppError, AppResult, num};
use crate::report::collision::{collision_csv, collision_summary, restitution_figure};
use crate::report::output::OutDir;
use crate::run::collision::{CollisionTable, run_collision};
use std::path::Path;

/// The speeds, validated (`field` names them in errors): at least one, each finite and > 0.
pub fn check_speeds(field: &str, speeds: &[f64]) -> AppResult<()> {
    if speeds.is_empty() {
        return Err(AppError::invalid(
            field,
            "(empty)",
            "one speed or more, m/s",
        ));
    }
    for &v in speeds {
        if !(v.is_finite() && v > 0.0) {
            return Err(AppError::invalid(
                field,
                num(v),
                "finite speeds > 0 m/s, comma-separated",
            ));
        }
    }
    Ok(())
}

/// The physical sense of `spec`'s pair at every speed ([`CollisionSpec::review`]): each
/// distinct warning once, or the refusal of a speed the contact law cannot model (`field`
/// names the speeds: `--speed`, `--speeds`).
pub fn review_collisions(
    spec: &CollisionSpec,
    speeds: &[f64],
    field: &str,
) -> AppResult<Vec<String>> {
    let mut warnings = Vec::new();
    for &speed in speeds {
        let at = CollisionSpec {
            speed,
            ..spec.clone()
        };
        for w in at.review_as(field)? {
            if !warnings.contains(&w) {
                warnings.push(w);
            }
        }
    }
    Ok(warnings)
}

/// The fit of `spec`'s pair to restitution `e` at speed `v` (flags `--fit-restitution`,
/// `--at-speed`), and the spec with its damping set to the fitted Kuwabara–Kono law.
pub fn fitted(spec: &CollisionSpec, e: f64, v: f64) -> AppResult<(CollisionSpec, RestitutionFit)> {
    let [a, b] = spec.bodies()?;
    let fit = fit_restitution(&a, &b, e, v, ["--fit-restitution", "--at-speed"])?;
    let mut spec = spec.clone();
    spec.damping = Some(fit.kuwabara_kono()?);
    Ok((spec, fit))
}

/// Runs `spec`'s pair at every speed of `speeds` (its own `speed` is ignored) with its damping,
/// or with the damping fitted to `fit = (e, v)`; with `out`, writes `summary.json`,
/// `collision.csv` and (two speeds or more) `figures/restitution.{svg,png}` there, staged, then
/// renamed. Every input is checked before anything runs or is written.
pub fn run_and_write_collisions(
    spec: &CollisionSpec,
    speeds: &[f64],
    fit: Option<(f64, f64)>,
    out: Option<&Path>,
) -> AppResult<CollisionTable> {
    check_speeds("--speeds", speeds)?;
    spec.validate()?;
    let (spec, fit) = match fit {
        Some((e, v)) => {
            let (s, f) = fitted(spec, e, v)?;
            (s, Some(f))
        }
        None => (spec.clone(), None),
    };
    let at = |v: f64| CollisionSpec {
        speed: v,
        ..spec.clone()
    };
    review_collisions(&spec, speeds, "--speeds")?;
    let dir = out.map(OutDir::prepare).transpose()?;
    let runs = speeds
        .iter()
        .map(|&v| run_collision(&at(v)))
        .collect::<AppResult<Vec<_>>>()?;
    let table = CollisionTable { runs, fit };
    if let Some(dir) = dir {
        let text = serde_json::to_string_pretty(&collision_summary(&table)).expect("serialisable");
        dir.write("summary.json", text.as_bytes())?;
        dir.write("collision.csv", collision_csv(&table).as_bytes())?;
        if table.runs.len() > 1 {
            restitution_figure(&table, &dir)?;
        }
        dir.commit()?;
    }
    Ok(table)
}
