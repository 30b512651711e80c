//! `--scene FILE`, shared by `extended`, `regime`, `regime-map`, `ensemble`, `dissipation` and
//! `paper`: the materials of a crystal's scene file (built-in names or the file's own
//! `[materials]`), so a pair defined once runs everywhere.
use crate::model::error::AppResult;
use crate::model::scene::Scene;
use clap::Args;
use std::path::PathBuf;

/// `--scene FILE`.
#[derive(Debug, Clone, Default, Args)]
pub struct SceneArg {
    /// A crystal's scene file (TOML, as for `run`): its materials (built-in or its own
    /// `[materials]`), sphere radius and damping; a section this subcommand cannot run is refused.
    #[arg(long, value_name = "FILE")]
    pub scene: Option<PathBuf>,
}

impl SceneArg {
    /// The scene, read and parsed (not yet resolved), if `--scene` was given.
    pub fn load(&self) -> AppResult<Option<Scene>> {
        self.scene.as_deref().map(Scene::from_file).transpose()
    }
}
