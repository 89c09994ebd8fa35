//! The workspace README's testkit snippet is the crate docs' doctest "The README's example"
//! without its hidden lines: the doctest compiles and runs it, this test keeps the two the
//! same.

use std::path::Path;

/// The visible lines of the doctest between the crate docs' markers.
fn doctest() -> String {
    let lib = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs"))
        .expect("the testkit's lib.rs");
    let (a, b) = (
        lib.find("//! <!-- README snippet: begin -->")
            .expect("begin marker"),
        lib.find("//! <!-- README snippet: end -->")
            .expect("end marker"),
    );
    let lines: Vec<&str> = lib[a..b]
        .lines()
        .map(|l| l.strip_prefix("//!").unwrap_or(l))
        .map(|l| l.strip_prefix(' ').unwrap_or(l))
        .collect();
    // Between the opening and closing fences, without rustdoc's hidden (`# `) lines.
    let open = lines
        .iter()
        .position(|l| l.starts_with("```"))
        .expect("a fence");
    lines[open + 1..]
        .iter()
        .take_while(|l| !l.starts_with("```"))
        .filter(|l| !(l.starts_with("# ") || **l == "#"))
        .map(|l| format!("{l}\n"))
        .collect()
}

/// The README's `rust` block under "Property-testing your own shape".
fn readme() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../README.md");
    let text = std::fs::read_to_string(&path).expect("the workspace README");
    let section = &text[text
        .find("## Property-testing your own shape")
        .expect("the README section")..];
    let start = section.find("```rust\n").expect("a rust block") + "```rust\n".len();
    let end = start + section[start..].find("```\n").expect("its end");
    section[start..end].to_string()
}

#[test]
fn the_readme_snippet_is_the_doctest() {
    let (readme, doctest) = (readme(), doctest());
    assert!(readme.contains("fn is_closed") && readme.contains("fn contains"));
    assert_eq!(
        readme, doctest,
        "README.md's testkit snippet differs from the doctest in crates/raycast-testkit/src/lib.rs"
    );
}

#[test]
fn ci_pins_the_conformance_suites_default_seed() {
    // `cargo xtask ci` sets PROPTEST_RNG_SEED to its constant; a plain `cargo test` runs the
    // conformance suite at `DEFAULT_RUN_SEED`: the two must name the same cases.
    let xtask = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../xtask/src/main.rs"),
    )
    .unwrap();
    let line = xtask
        .lines()
        .find(|l| l.starts_with("const PROPTEST_SEED: &str = "))
        .expect("xtask names its proptest seed");
    let pinned: u64 = line.split('"').nth(1).unwrap().parse().unwrap();
    assert_eq!(pinned, raycast_testkit::DEFAULT_RUN_SEED);
}
