//! Helpers shared by the CLI's integration tests (each test file is its own
//! crate and uses what it needs).
#![allow(dead_code)]

use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

/// Runs the `mrlc` binary in `dir` with `args`.
pub fn mrlc(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mrlc"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("the mrlc binary runs")
}

/// The JSON a successful run printed on stdout.
pub fn json(out: &Output) -> Value {
    assert!(
        out.status.success(),
        "mrlc failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}
