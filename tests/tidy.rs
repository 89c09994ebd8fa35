//! Tidy checks over the source tree: every crate root documents what it owns, no test is
//! skipped, and no panic is hidden behind an expected-panic attribute.

use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name();
        if path.is_dir() && name != "target" && !name.to_string_lossy().starts_with('.') {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn every_crate_root_opens_with_a_module_doc() {
    let mut roots = vec![root().join("src/lib.rs"), root().join("xtask/src/main.rs")];
    for entry in std::fs::read_dir(root().join("crates")).unwrap().flatten() {
        for file in ["src/lib.rs", "src/main.rs"] {
            let p = entry.path().join(file);
            if p.exists() {
                roots.push(p);
            }
        }
    }
    assert!(roots.len() >= 10, "found only {} crate roots", roots.len());
    for p in roots {
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(
            text.trim_start().starts_with("//!"),
            "{} does not open with a `//!` paragraph",
            p.display()
        );
    }
}

#[test]
fn no_skipped_or_panic_hiding_tests() {
    let mut files = Vec::new();
    for dir in ["src", "crates", "tests", "benches", "examples", "xtask"] {
        rust_files(&root().join(dir), &mut files);
    }
    assert!(!files.is_empty());
    let skip = concat!("#[", "ignore");
    let hidden_panic = concat!("should", "_panic");
    for p in files {
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(
            !text.contains(skip),
            "{} skips a test with `{skip}`",
            p.display()
        );
        assert!(
            !text.contains(hidden_panic),
            "{} hides a panic with `{hidden_panic}`",
            p.display()
        );
    }
}
