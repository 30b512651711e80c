//! Helpers shared by the command-line tests: the built binary, the crate's scene files, JSON.
// Each test crate uses a part of them.
#![allow(dead_code)]
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The built `granular-crystal` binary.
pub const BIN: &str = env!("CARGO_BIN_EXE_granular-crystal");

/// Runs the binary with `args` in `cwd`.
pub fn gc(args: &[&str], cwd: &Path) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("binary runs")
}

/// The crate's scene file `scenes/NAME.toml`.
pub fn scene_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(format!("{name}.toml"))
}

/// A JSON file, parsed (a missing file panics with its name).
pub fn read_json(p: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).unwrap()
}
