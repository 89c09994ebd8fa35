//! `cargo xtask`: the project's automation, as named steps.
//!
//! - `ci`: fmt check, clippy with `-D warnings`, the whole test suite, and each library crate
//!   built alone without default features (what `.ci/run` runs).
//! - `bench [ARGS]`: every criterion bench (`cargo bench --workspace`), extra args passed on.
//! - `gallery`: renders every scene under `scenes/` to `target/gallery/`.
//! - `tradeoff [AREA]`: speed-against-accuracy tables (`shapes`, `bvolume`; all by default).
//! - `extremes`: the extremes suite with its per-accuracy table.

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use std::process::Command;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let root = workspace_root();
    std::env::set_current_dir(&root)?;
    match args.first().map(String::as_str) {
        Some("ci") => ci(),
        Some("bench") => cargo(&[&["bench", "--workspace"][..], &strs(&args[1..])].concat()),
        Some("gallery") => gallery(&root),
        Some("tradeoff") => {
            let area = args.get(1).map_or("all", String::as_str);
            cargo(&[
                "run",
                "--release",
                "--quiet",
                "-p",
                "raycast",
                "--example",
                "tradeoff",
                "--",
                area,
            ])
        }
        Some("extremes") => cargo(&[
            "test",
            "-p",
            "raycast",
            "--test",
            "extremes",
            "--",
            "--nocapture",
        ]),
        _ => {
            eprintln!(
                "usage: cargo xtask <ci | bench [ARGS] | gallery | tradeoff [shapes|bvolume] | extremes>"
            );
            std::process::exit(2);
        }
    }
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace root")
        .to_path_buf()
}

/// One named step: a cargo invocation that must succeed.
fn cargo(args: &[&str]) -> Result<()> {
    eprintln!("==> cargo {}", args.join(" "));
    let status = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .args(args)
        .status()
        .with_context(|| format!("running cargo {}", args.join(" ")))?;
    if !status.success() {
        bail!("step failed: cargo {}", args.join(" "));
    }
    Ok(())
}

fn ci() -> Result<()> {
    cargo(&["fmt", "--all", "--", "--check"])?;
    cargo(&[
        "clippy",
        "--workspace",
        "--all-targets",
        "--",
        "-D",
        "warnings",
    ])?;
    cargo(&["test", "--workspace"])?;
    // Each geometry crate must build alone, without optional features: a user who only
    // wants ray/sphere tests compiles none of the loaders, image writers or threads.
    for krate in [
        "raycast-core",
        "raycast-shapes",
        "raycast-mesh",
        "raycast-csg",
        "raycast-fluid",
        "raycast-render",
        "raycast",
    ] {
        cargo(&["check", "-p", krate, "--no-default-features"])?;
    }
    Ok(())
}

fn gallery(root: &Path) -> Result<()> {
    let out = root.join("target/gallery");
    std::fs::create_dir_all(&out)?;
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(root.join("scenes"))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    scenes.sort();
    for scene in scenes {
        let png = out
            .join(scene.file_stem().expect("a scene file has a name"))
            .with_extension("png");
        let (scene, png) = (
            scene.to_string_lossy().into_owned(),
            png.to_string_lossy().into_owned(),
        );
        cargo(&[
            "run",
            "--release",
            "--quiet",
            "-p",
            "raycast-cli",
            "--",
            "render",
            &scene,
            "-o",
            &png,
            "--quiet",
        ])?;
        eprintln!("    {png}");
    }
    Ok(())
}
