//! One frame over many machines: windows rendered with `--crop` (here by GNU parallel from
//! the system, Debian's `parallel` package, as any job scheduler would) and assembled by
//! `raycast merge` equal the single-machine render bit for bit; bad sets of windows fail
//! with one line. `cargo xtask farm --slurm` does the same through a Slurm job array.

mod common;

use common::{RAYCAST, assert_fails, ok, raycast, temp_dir};
use std::path::Path;
use std::process::{Command, Output};

/// The common render arguments: the default scene, 48×32, 4 spp, Gaussian filter, AOVs.
const ARGS: [&str; 10] = [
    "--width",
    "48",
    "--height",
    "32",
    "--spp",
    "4",
    "--filter",
    "gaussian",
    "--aov",
    "t,normal,object_id,albedo,samples",
];

fn render(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["render", "-o", out.to_str().unwrap(), "--quiet"];
    args.extend(ARGS);
    args.extend(extra);
    raycast(&args)
}

#[test]
fn four_crops_through_gnu_parallel_merge_into_the_full_render() {
    let dir = temp_dir("parallel");
    let full = dir.join("full.exr");
    ok(&render(&full, &[]));

    // GNU parallel runs one `raycast render --crop` per window, two at a time; `{#}` is the
    // job number. HOME points into the test folder: parallel keeps its state in ~/.parallel.
    let template = format!(
        "{RAYCAST} render -o {}/part-{{#}}.exr --quiet {} --crop {{}}",
        dir.display(),
        ARGS.join(" ")
    );
    let o = Command::new("parallel")
        .args([
            "--will-cite",
            "--halt",
            "now,fail=1",
            "-j",
            "2",
            &template,
            ":::",
        ])
        .args(["0,0,20,12", "20,0,48,12", "0,12,33,32", "33,12,48,32"])
        .env("HOME", &dir)
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run GNU parallel ({e}): install it (Debian: `apt-get install parallel`; `cargo xtask ci` does)")
        });
    ok(&o);
    let parts: Vec<String> = (1..=4)
        .map(|k| dir.join(format!("part-{k}.exr")).display().to_string())
        .collect();
    let merged = dir.join("merged.exr");
    let mut args = vec!["merge", "-o", merged.to_str().unwrap(), "--quiet"];
    args.extend(parts.iter().rev().map(String::as_str));
    ok(&raycast(&args));
    let (a, b) = (
        std::fs::read(&full).unwrap(),
        std::fs::read(&merged).unwrap(),
    );
    assert!(a == b, "merged image differs from the full render");
    // The parts really are windows, not four copies of the whole image.
    let part = std::fs::read(&parts[0]).unwrap();
    assert!(part.len() < a.len() / 2, "{} vs {}", part.len(), a.len());
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn overlapping_missing_and_mismatched_windows_are_refused() {
    let dir = temp_dir("bad");
    let part = |name: &str, crop: &str, aov: &str| {
        let p = dir.join(name);
        let o = raycast(&[
            "render",
            "-o",
            p.to_str().unwrap(),
            "--quiet",
            "--width",
            "16",
            "--height",
            "8",
            "--crop",
            crop,
            "--aov",
            aov,
        ]);
        ok(&o);
        p.display().to_string()
    };
    let left = part("left.exr", "0,0,8,8", "t");
    let right = part("right.exr", "8,0,16,8", "t");
    let wide = part("wide.exr", "6,0,16,8", "t");
    let narrow = part("narrow.exr", "10,0,16,8", "t");
    let other = part("other.exr", "8,0,16,8", "t,normal");
    let out = dir.join("m.exr").display().to_string();
    ok(&raycast(&["merge", &left, &right, "-o", &out, "--quiet"]));
    assert_fails(
        &raycast(&["merge", &left, &wide, "-o", &out]),
        &["left.exr", "wide.exr", "both hold pixel (6, 0)"],
    );
    assert_fails(
        &raycast(&["merge", &left, &narrow, "-o", &out]),
        &["16 pixels", "in no input", "(8, 0)"],
    );
    assert_fails(
        &raycast(&["merge", &left, &other, "-o", &out]),
        &["other.exr", "normal.X", "channels"],
    );
    assert_fails(
        &raycast(&["merge", &left, "/no/such.exr", "-o", &out]),
        &["/no/such.exr"],
    );
    assert_fails(&raycast(&["merge", &left, &right, "-o", "m.png"]), &["EXR"]);
    assert_fails(
        &raycast(&[
            "render", "-o", &out, "--width", "16", "--height", "8", "--crop", "0,0,17,8",
        ]),
        &["--crop", "outside the 16x8 image"],
    );
    assert_fails(
        &raycast(&["render", "-o", &out, "--crop", "4,4,4,9"]),
        &["--crop", "empty"],
    );
    std::fs::remove_dir_all(dir).ok();
}
