//! Shared helpers of the root crate's tests: running the `aerolink` binary.

use std::process::{Command, Output};

/// Runs the `aerolink` binary with `args` in the repository root and returns its output.
pub fn aerolink(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aerolink"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run aerolink")
}
