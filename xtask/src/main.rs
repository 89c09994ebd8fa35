//! `cargo xtask`: the project's automation, as named steps.
//!
//! - `ci`: fmt check, clippy with `-D warnings`, the whole test suite, `farm --slurm`,
//!   each library crate built alone without default features, the library tests of the crates that have
//!   default features once more without them, `check-features`, and every example under
//!   `examples/` run (what `.ci/run` runs).
//! - `check-features`: `cargo check` of the facade `raycast` under the feature sets that
//!   mean something on their own: none, each feature alone, the default, and subsets of
//!   `scene` with only some of the object kinds (see [`FEATURE_SETS`]).
//!
//! An example that needs arguments in CI names them on a line of its own in its first 20
//! lines: `// ci-args: shapes` (split on whitespace); without one it runs with none.
//! - `bench [ARGS]`: every criterion bench (`cargo bench --workspace`), extra args passed on.
//! - `gallery`: renders every scene under `scenes/` to `target/gallery/`.
//! - `tradeoff [--quick] [--write] [AREA...]`: the speed-against-accuracy report
//!   (`examples/tradeoff`): every area's methods timed and compared with their reference,
//!   one plot per area, the shipped scenes at each preset. `--write` puts it in
//!   BENCHMARKS.md and `docs/tradeoff/`; `--quick` checks each preset's guarantees only
//!   (CI runs it through the example's `// ci-args: --quick` line).
//! - `extremes [--write]`: the extremes suite with its per-accuracy table (`--write` also
//!   regenerates the table in the `raycast-testkit` crate docs).
//! - `farm --slurm`: a one-node Slurm cluster on localhost renders a frame as the
//!   many-machines docs say and the merged frame is compared bit for bit with a single
//!   render (see `farm.rs`); `ci` runs it after the tests.
//!
//! Programs a step needs from the system come from Debian packages, installed by the step
//! only when missing: GNU parallel (`parallel`, for the many-machines test) before the
//! tests, `slurm-wlm` and `munge` for the farm.

mod farm;

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use std::process::Command;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let root = workspace_root();
    std::env::set_current_dir(&root)?;
    match args.first().map(String::as_str) {
        Some("ci") => ci(),
        Some("check-features") => check_features(),
        Some("bench") => cargo(&[&["bench", "--workspace"][..], &strs(&args[1..])].concat()),
        Some("gallery") => gallery(&root),
        Some("farm") if args.get(1).map(String::as_str) == Some("--slurm") => {
            farm::slurm(&root, &raycast_binary(&["build", "-p", "raycast-cli"])?)
        }
        Some("tradeoff") => cargo(
            &[
                &[
                    "run",
                    "--release",
                    "--quiet",
                    "-p",
                    "raycast",
                    "--example",
                    "tradeoff",
                    "--",
                ][..],
                &strs(&args[1..]),
            ]
            .concat(),
        ),
        Some("extremes") => {
            // `--write` regenerates the table in the testkit's crate docs (the test checks
            // that the docs match the suite otherwise).
            let write = args.get(1).map(String::as_str) == Some("--write");
            let env: &[(&str, &str)] = if write {
                &[("RAYCAST_WRITE_EXTREMES", "1")]
            } else {
                &[]
            };
            cargo_with(
                &[
                    "test",
                    "-p",
                    "raycast",
                    "--test",
                    "extremes",
                    "--",
                    "--nocapture",
                ],
                env,
            )
        }
        _ => {
            eprintln!(
                "usage: cargo xtask <ci | check-features | bench [ARGS] | gallery | tradeoff [--quick] [--write] [AREA...] | extremes [--write] | farm --slurm>"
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

/// The proptest seed CI pins unless `PROPTEST_RNG_SEED` is set: a landing is judged on
/// the same cases every run. It is also the conformance suite's default run seed
/// (`raycast_testkit::DEFAULT_RUN_SEED`, held equal by a testkit test).
const PROPTEST_SEED: &str = "20261218";

/// One named step: a cargo invocation that must succeed.
fn cargo(args: &[&str]) -> Result<()> {
    cargo_with(args, &[])
}

/// `cargo args` with the extra environment variables `env`.
fn cargo_with(args: &[&str], env: &[(&str, &str)]) -> Result<()> {
    eprintln!("==> cargo {}", args.join(" "));
    let start = std::time::Instant::now();
    let seed = std::env::var("PROPTEST_RNG_SEED").unwrap_or_else(|_| PROPTEST_SEED.into());
    let status = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .args(args)
        .env("PROPTEST_RNG_SEED", seed)
        .envs(env.iter().copied())
        .status()
        .with_context(|| format!("running cargo {}", args.join(" ")))?;
    eprintln!("<== {:.1} s", start.elapsed().as_secs_f64());
    if !status.success() {
        bail!("step failed: cargo {}", args.join(" "));
    }
    Ok(())
}

/// The `raycast` executable that `cargo ARGS` builds (or finds fresh), from cargo's JSON
/// messages: the `executable` of the bin target named `raycast` built as a program.
fn raycast_binary(args: &[&str]) -> Result<PathBuf> {
    eprintln!("==> cargo {} (the raycast binary)", args.join(" "));
    let out = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .args(args)
        .args(["--quiet", "--message-format=json"])
        .stderr(std::process::Stdio::inherit())
        .output()
        .with_context(|| format!("running cargo {}", args.join(" ")))?;
    if !out.status.success() {
        bail!("step failed: cargo {}", args.join(" "));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let path = text
        .lines()
        .filter(|l| l.contains(r#""kind":["bin"]"#) && l.contains(r#""name":"raycast""#))
        // Not the harness of the binary's own unit tests, which `cargo test` builds too.
        .filter(|l| l.contains(r#""test":false"#))
        .find_map(|l| {
            let rest = &l[l.find(r#""executable":""#)? + r#""executable":""#.len()..];
            Some(PathBuf::from(&rest[..rest.find('"')?]))
        });
    path.with_context(|| format!("cargo {} built no raycast binary", args.join(" ")))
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
    // The many-machines test runs GNU parallel from the system.
    farm::ensure_packages(&[("parallel", &["parallel"])])?;
    cargo(&["test", "--workspace"])?;
    let farm = std::time::Instant::now();
    // The CLI the test run built (a `cargo build -p raycast-cli` would resolve features for
    // the CLI alone and build its dependency chain a second time).
    let raycast = raycast_binary(&["test", "--workspace", "--no-run"])?;
    farm::slurm(&workspace_root(), &raycast)?;
    eprintln!("<== farm {:.1} s", farm.elapsed().as_secs_f64());
    // Each geometry crate must build alone, without optional features: a user who only
    // wants ray/sphere tests compiles none of the loaders, image writers or threads.
    for krate in [
        "raycast-core",
        "raycast-shapes",
        "raycast-mesh",
        "raycast-csg",
        "raycast-fluid",
        "raycast-render",
        "raycast-scene",
        "raycast",
    ] {
        cargo(&["check", "-p", krate, "--no-default-features"])?;
    }
    // The workspace test run unifies features (the facade turns on `parallel`, the loaders,
    // EXR), so code behind `cfg(not(feature = ...))` is only type-checked there: run the
    // library tests of the crates with default features once without them.
    for krate in ["raycast-mesh", "raycast-render", "raycast-scene"] {
        cargo(&["test", "-p", krate, "--lib", "--no-default-features"])?;
    }
    // The fluid crate's grid builds have serial paths behind `not(parallel)`; its
    // integration tests are the ones that build grids, so they run too.
    cargo(&[
        "test",
        "-p",
        "raycast-fluid",
        "--tests",
        "--no-default-features",
    ])?;
    check_features()?;
    run_examples()
}

/// The facade's feature sets `check-features` builds (`""`: none). Each feature alone on top
/// of none shows that it compiles without the others and pulls in only what it names; the
/// `scene` subsets show that a scene build needs none of the optional object kinds
/// (a scene using one that is off gets a located error, tested in `raycast-scene`).
const FEATURE_SETS: [&str; 17] = [
    "",
    "shapes",
    "mesh",
    "obj",
    "gltf",
    "ply",
    "csg",
    "fluid",
    "render",
    "exr",
    "parallel",
    "scene",
    "scene,obj",
    "scene,ply",
    "scene,gltf,exr",
    "scene,csg,fluid,parallel",
    "default",
];

/// Packages that must stay out of the facade's dependency tree under a feature set: a
/// feature pulls in only what it names.
const MUST_NOT_PULL: [(&str, &[&str]); 4] = [
    ("parallel", &["raycast-render", "rayon"]),
    ("mesh", &["tobj", "gltf", "ply-rs-bw", "rayon"]),
    (
        "scene",
        &[
            "tobj",
            "gltf",
            "ply-rs-bw",
            "raycast-csg",
            "raycast-fluid",
            "exr",
            "rayon",
        ],
    ),
    (
        "scene,obj",
        &["gltf", "ply-rs-bw", "raycast-csg", "raycast-fluid", "exr"],
    ),
];

/// Crates that must use rayon directly when a package is built with its `parallel`
/// feature: `(package, feature set, crates)`.
const PARALLEL_REACHES: [(&str, &str, &[&str]); 2] = [
    (
        "raycast",
        "scene,fluid,parallel",
        &["raycast-mesh", "raycast-render", "raycast-fluid"],
    ),
    (
        "raycast-scene",
        "fluid,parallel",
        &["raycast-mesh", "raycast-render", "raycast-fluid"],
    ),
];

/// The package names in `cargo tree` of `package` under feature set `set` (with
/// `invert`: the packages that depend on that one directly).
fn tree(
    package: &str,
    set: &str,
    invert: Option<&str>,
) -> Result<std::collections::BTreeSet<String>> {
    let mut cmd = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    cmd.args(["tree", "-q", "-p", package, "--no-default-features"])
        .args(["--features", set, "-e", "normal", "--prefix", "none"]);
    if let Some(i) = invert {
        cmd.args(["-i", i, "--depth", "1"]);
    }
    let out = cmd.output().context("running cargo tree")?;
    if !out.status.success() {
        bail!(
            "cargo tree --features {set} failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    Ok(String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().next().map(str::to_owned))
        .collect())
}

/// `cargo check -p raycast` under every set of [`FEATURE_SETS`], in the shared target
/// folder (only the crates whose features change are checked again), after checking the
/// dependency trees of [`MUST_NOT_PULL`] and [`PARALLEL_REACHES`].
fn check_features() -> Result<()> {
    for (set, banned) in MUST_NOT_PULL {
        eprintln!("==> cargo tree -p raycast --features {set}: none of {banned:?}");
        let got = tree("raycast", set, None)?;
        let pulled: Vec<&&str> = banned.iter().filter(|b| got.contains(**b)).collect();
        if !pulled.is_empty() {
            bail!("feature set `{set}` pulls in {pulled:?}");
        }
    }
    for (package, set, crates) in PARALLEL_REACHES {
        eprintln!("==> cargo tree -p {package} --features {set} -i rayon: {crates:?} use it");
        let users = tree(package, set, Some("rayon"))?;
        let missed: Vec<&&str> = crates.iter().filter(|c| !users.contains(**c)).collect();
        if !missed.is_empty() {
            bail!("{package}'s `parallel` does not reach {missed:?} (features `{set}`)");
        }
    }
    for set in FEATURE_SETS {
        let mut args = vec!["check", "--quiet", "-p", "raycast", "--lib"];
        if set != "default" {
            args.push("--no-default-features");
            if !set.is_empty() {
                args.extend(["--features", set]);
            }
        }
        cargo(&args)?;
    }
    Ok(())
}

/// Runs every example: the facade's under `examples/` and each crate's under
/// `crates/NAME/examples/` (`NAME.rs` or `NAME/main.rs`), with the arguments its
/// `// ci-args:` line names.
fn run_examples() -> Result<()> {
    let mut dirs = vec![("raycast".to_owned(), PathBuf::from("examples"))];
    for krate in std::fs::read_dir("crates")? {
        let krate = krate?.path();
        if krate.join("examples").is_dir() {
            let name = krate.file_name().unwrap_or_default().to_string_lossy();
            dirs.push((name.into_owned(), krate.join("examples")));
        }
    }
    dirs.sort();
    let mut count = 0;
    for (package, dir) in dirs {
        for (name, path) in examples_in(&dir)? {
            let source = std::fs::read_to_string(&path)
                .with_context(|| format!("reading {}", path.display()))?;
            let args: Vec<&str> = source
                .lines()
                .take(20)
                .find_map(|l| l.trim().strip_prefix("// ci-args:"))
                .map_or_else(Vec::new, |a| a.split_whitespace().collect());
            cargo(
                &[
                    &["run", "--quiet", "-p", &package, "--example", &name, "--"][..],
                    &args,
                ]
                .concat(),
            )?;
            count += 1;
        }
    }
    if count == 0 {
        bail!("no examples found");
    }
    Ok(())
}

/// The examples in one `examples/` folder, sorted: `(name, main source file)`.
fn examples_in(dir: &Path) -> Result<Vec<(String, PathBuf)>> {
    let mut examples: Vec<(String, PathBuf)> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter_map(|p| {
            if p.extension().is_some_and(|e| e == "rs") {
                Some((p.file_stem()?.to_string_lossy().into_owned(), p))
            } else if p.join("main.rs").is_file() {
                Some((
                    p.file_name()?.to_string_lossy().into_owned(),
                    p.join("main.rs"),
                ))
            } else {
                None
            }
        })
        .collect();
    examples.sort();
    Ok(examples)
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
