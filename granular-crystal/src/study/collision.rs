//! One binary collision with its output (`granular-crystal collision`): `summary.json`.
use crate::model::collision::CollisionSpec;
use crate::model::error::AppResult;
use crate::report::damping::collision_summary;
use crate::report::output::OutDir;
use crate::run::collision::{CollisionRun, run_collision};
use std::path::Path;

/// Runs the collision and, with `out`, writes `summary.json` there (staged, then renamed).
pub fn run_and_write_collision(
    spec: &CollisionSpec,
    out: Option<&Path>,
) -> AppResult<CollisionRun> {
    spec.validate()?;
    let dir = out.map(OutDir::prepare).transpose()?;
    let r = run_collision(spec)?;
    if let Some(dir) = dir {
        let text = serde_json::to_string_pretty(&collision_summary(&r)).expect("serialisable");
        dir.write("summary.json", text.as_bytes())?;
        dir.commit()?;
    }
    Ok(r)
}
