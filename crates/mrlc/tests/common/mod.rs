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

/// Runs the `mrlc` binary with `args` in a fresh temporary folder.
pub fn mrlc_tmp(args: &[&str]) -> Output {
    let dir = tempfile::tempdir().expect("a temporary folder");
    mrlc(dir.path(), args)
}

/// The JSON of a successful run of `args` in a fresh temporary folder.
pub fn json_tmp(args: &[&str]) -> Value {
    let out = mrlc_tmp(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

/// The error message of a run of `args` (in a fresh temporary folder) that
/// must fail.
pub fn refused_tmp(args: &[&str]) -> String {
    let out = mrlc_tmp(args);
    assert!(!out.status.success(), "{args:?} should fail");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A JSON number.
pub fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}
