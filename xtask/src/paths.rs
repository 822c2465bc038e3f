//! Where the workspace and its build directory are.

use std::path::{Path, PathBuf};

/// The workspace root: the parent of the xtask crate's manifest directory (fixed at compile
/// time, so the binary finds the workspace from any working directory).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives one level below the workspace root")
        .to_path_buf()
}

/// The build directory: `CARGO_TARGET_DIR` when set (a relative value is taken from the
/// current directory, as cargo does), otherwise `<workspace root>/target`.
pub fn target_dir() -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(dir) if !dir.is_empty() => {
            let dir = PathBuf::from(dir);
            if dir.is_absolute() {
                dir
            } else {
                std::env::current_dir()
                    .map(|cwd| cwd.join(&dir))
                    .unwrap_or(dir)
            }
        }
        _ => workspace_root().join("target"),
    }
}

/// `target/paper/`, the output directory of `cargo xtask paper`.
pub fn paper_dir() -> PathBuf {
    target_dir().join("paper")
}

/// Shows a path relative to the workspace root when it lies inside it.
pub fn display(path: &Path) -> String {
    let root = workspace_root();
    path.strip_prefix(&root)
        .unwrap_or(path)
        .display()
        .to_string()
}
