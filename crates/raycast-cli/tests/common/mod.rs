//! What the CLI's test files share: running the binary, temporary folders, and the checks
//! on its exit status and messages. (Each test file compiles this module and uses part of
//! it.)
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

/// The `raycast` binary under test.
pub const RAYCAST: &str = env!("CARGO_BIN_EXE_raycast");

/// Runs `raycast` with `args`.
pub fn raycast(args: &[&str]) -> Output {
    Command::new(RAYCAST)
        .args(args)
        .output()
        .expect("run raycast")
}

/// A fresh temporary folder for one test, named after the test file and `name`.
pub fn temp_dir(name: &str) -> PathBuf {
    let crate_name = env!("CARGO_CRATE_NAME");
    let d = std::env::temp_dir().join(format!(
        "raycast-{crate_name}-{name}-{}",
        std::process::id()
    ));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Success (else both streams are shown); standard output as text.
pub fn ok(o: &Output) -> String {
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success(), "{out}{}", stderr(o));
    out
}

/// Exit code 2 and exactly one line on standard error, containing every piece of `want`.
pub fn assert_fails(o: &Output, want: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "not one line: {err:?}");
    for w in want {
        assert!(err.contains(w), "{err:?} lacks {w:?}");
    }
}
