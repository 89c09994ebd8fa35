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

/// The crates whose sources may contain `unsafe` (ARCHITECTURE.md lists what each uses it
/// for): the instruction-set tokens of `raycast-core`, the SIMD kernels, walk stack and
/// node sink of `raycast-mesh`, and the CLI's global allocator.
const UNSAFE_CRATES: &[&str] = &["raycast-core", "raycast-mesh", "raycast-cli"];

/// The raycast crates each crate may depend on, as a library and as a dev-dependency: the
/// dependency direction of ARCHITECTURE.md ("Dependencies point one way, downward"). Core
/// at the bottom; the geometry crates on core only, the renderer on core and the mesh crate
/// (whose `TopLevel` its object list is; their tests may take the testkit and other
/// geometry crates); the scene crate on all of them; the facade on
/// the libraries; the CLI on the facade; xtask on nothing.
const DEPENDENCIES: &[(&str, &[&str], &[&str])] = {
    const CORE: &[&str] = &["raycast-core"];
    const GEOMETRY_TESTS: &[&str] = &[
        "raycast-testkit",
        "raycast-shapes",
        "raycast-mesh",
        "raycast-csg",
        "raycast-fluid",
    ];
    const LIBRARIES: &[&str] = &[
        "raycast-core",
        "raycast-shapes",
        "raycast-mesh",
        "raycast-csg",
        "raycast-fluid",
        "raycast-render",
        "raycast-scene",
    ];
    &[
        ("raycast-core", &[], &[]),
        ("raycast-shapes", CORE, GEOMETRY_TESTS),
        ("raycast-mesh", CORE, GEOMETRY_TESTS),
        ("raycast-csg", CORE, GEOMETRY_TESTS),
        ("raycast-fluid", CORE, GEOMETRY_TESTS),
        (
            "raycast-render",
            &["raycast-core", "raycast-mesh"],
            GEOMETRY_TESTS,
        ),
        ("raycast-testkit", CORE, &[]),
        (
            "raycast-scene",
            &[
                "raycast-core",
                "raycast-shapes",
                "raycast-mesh",
                "raycast-csg",
                "raycast-fluid",
                "raycast-render",
            ],
            &["raycast-testkit"],
        ),
        ("raycast", LIBRARIES, &["raycast-testkit"]),
        ("raycast-cli", &["raycast"], &["raycast-testkit"]),
        ("xtask", &[], &[]),
    ]
};

/// Every package of the workspace: its name and directory.
fn packages() -> Vec<(String, PathBuf)> {
    let mut dirs = vec![root().to_path_buf(), root().join("xtask")];
    for entry in std::fs::read_dir(root().join("crates")).unwrap().flatten() {
        if entry.path().join("Cargo.toml").exists() {
            dirs.push(entry.path());
        }
    }
    dirs.into_iter()
        .map(|dir| {
            let text = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap();
            let name = text
                .lines()
                .skip_while(|l| l.trim() != "[package]")
                .find_map(|l| l.trim().strip_prefix("name = "))
                .unwrap_or_else(|| panic!("{}: no package name", dir.display()))
                .trim_matches('"')
                .to_string();
            (name, dir)
        })
        .collect()
}

/// The raycast crates a manifest names, as `(dev, name)`: `dev` for `[dev-dependencies]`,
/// otherwise a library (or build) dependency, target-specific tables included.
fn raycast_dependencies(manifest: &str) -> Vec<(bool, String)> {
    dependencies(manifest)
        .into_iter()
        .filter(|(_, key)| key == "raycast" || key.starts_with("raycast-"))
        .collect()
}

/// Every dependency a manifest names, as [`raycast_dependencies`] does.
fn dependencies(manifest: &str) -> Vec<(bool, String)> {
    let mut out = Vec::new();
    let mut section = None;
    for line in manifest.lines().map(str::trim) {
        if line.starts_with('[') {
            let header = line.trim_matches(['[', ']']);
            section = if header.starts_with("workspace") {
                None
            } else if header.ends_with("dev-dependencies") {
                Some(true)
            } else if header.ends_with("dependencies") {
                Some(false)
            } else {
                None
            };
            continue;
        }
        let Some(dev) = section else { continue };
        let key: String = line
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '-' || *c == '_')
            .collect();
        if !key.is_empty() && line[key.len()..].trim_start().starts_with(['=', '.']) {
            out.push((dev, key));
        }
    }
    out
}

#[test]
fn dependencies_point_one_way() {
    let packages = packages();
    assert!(
        packages.len() >= 11,
        "found only {} packages",
        packages.len()
    );
    for (name, dir) in &packages {
        let Some((_, lib, dev)) = DEPENDENCIES.iter().find(|(n, ..)| n == name) else {
            panic!(
                "{name} has no entry in tests/tidy.rs's DEPENDENCIES: add it as ARCHITECTURE.md places it"
            );
        };
        let manifest = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap();
        for (is_dev, dep) in raycast_dependencies(&manifest) {
            let allowed = if is_dev { *dev } else { *lib };
            assert!(
                allowed.contains(&dep.as_str()) || (is_dev && lib.contains(&dep.as_str())),
                "{name} depends on {dep}{}, against the one-way direction of ARCHITECTURE.md",
                if is_dev { " (dev)" } else { "" }
            );
        }
    }
}

/// The code of a line, without its `//` comment (a `//` inside a string is rare enough in
/// this workspace's sources to ignore).
fn code_of(line: &str) -> &str {
    line.find("//").map_or(line, |i| &line[..i])
}

/// Whether `code` uses the keyword `kw` (as a whole word).
fn has_word(code: &str, kw: &str) -> bool {
    code.match_indices(kw).any(|(i, _)| {
        let before = code[..i].chars().next_back();
        let after = code[i + kw.len()..].chars().next();
        let word = |c: Option<char>| c.is_some_and(|c| c.is_alphanumeric() || c == '_');
        !word(before) && !word(after)
    })
}

#[test]
fn unsafe_only_where_allowed_and_each_block_says_why() {
    let kw = concat!("un", "safe");
    let mut seen = Vec::new();
    for (name, dir) in packages() {
        let mut files = Vec::new();
        if dir == root() {
            for d in ["src", "tests", "benches", "examples"] {
                rust_files(&dir.join(d), &mut files);
            }
        } else {
            rust_files(&dir, &mut files);
        }
        for p in files {
            let text = std::fs::read_to_string(&p).unwrap();
            let lines: Vec<&str> = text.lines().collect();
            for (i, line) in lines.iter().enumerate() {
                let code = code_of(line);
                if !has_word(code, kw) {
                    continue;
                }
                assert!(
                    UNSAFE_CRATES.contains(&name.as_str()),
                    "{}:{}: `{kw}` in {name}, which ARCHITECTURE.md keeps free of it",
                    p.display(),
                    i + 1
                );
                seen.push(name.clone());
                // A block or an impl states its argument in the comment just above it.
                let block =
                    code.contains(&format!("{kw} {{")) || code.contains(&format!("{kw} impl"));
                if block {
                    let justified = line.contains("SAFETY:")
                        || lines[..i]
                            .iter()
                            .rev()
                            .take_while(|l| {
                                let l = l.trim_start();
                                l.starts_with("//") || l.starts_with("#[")
                            })
                            .any(|l| l.contains("SAFETY:"));
                    assert!(
                        justified,
                        "{}:{}: `{kw}` without a `// SAFETY:` comment just above it",
                        p.display(),
                        i + 1
                    );
                }
            }
        }
    }
    for name in UNSAFE_CRATES {
        assert!(
            seen.iter().any(|s| s == name),
            "{name} no longer uses `{kw}`: take it off UNSAFE_CRATES and ARCHITECTURE.md"
        );
    }
}

/// ARCHITECTURE.md: `raycast-core`'s only dependencies are glam, smallvec and thiserror, and
/// serde and the scene-file formats live in `raycast-scene` (and in the mesh loaders'
/// own dependencies), nowhere else.
#[test]
fn core_stays_small_and_serde_stays_in_the_scene_crate() {
    for (name, dir) in packages() {
        let manifest = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap();
        for (is_dev, dep) in dependencies(&manifest) {
            if is_dev {
                continue;
            }
            if name == "raycast-core" {
                assert!(
                    ["glam", "smallvec", "thiserror"].contains(&dep.as_str()),
                    "raycast-core depends on {dep}: ARCHITECTURE.md allows glam, smallvec and thiserror only"
                );
            }
            if ["serde", "serde_json", "toml"].contains(&dep.as_str()) {
                assert!(
                    name == "raycast-scene",
                    "{name} depends on {dep}: serde and scene formats live in raycast-scene"
                );
            }
        }
    }
}
