//! Running the built `foresight` binary from the CLI's integration tests.

#![allow(dead_code)]

use std::ffi::OsStr;
use std::fmt::Debug;
use std::path::Path;
use std::process::{Command, Output};

/// `foresight args…`, its exit status and output captured.
pub fn run<S: AsRef<OsStr> + Debug>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_foresight"))
        .args(args)
        .output()
        .expect("run foresight")
}

/// The standard output of a run that must succeed (its output shown when it fails).
pub fn ok<S: AsRef<OsStr> + Debug>(args: &[S]) -> String {
    let out = run(args);
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "foresight {args:?} failed:\n{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    text
}

/// The error message of a run that must fail.
pub fn refused<S: AsRef<OsStr> + Debug>(args: &[S]) -> String {
    let out = run(args);
    assert!(!out.status.success(), "foresight {args:?} succeeded");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A temporary path as the `&str` a command line takes.
pub fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 temp path")
}
