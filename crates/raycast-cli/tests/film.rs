//! `raycast render --stats`, `--time-limit`, `--filter` and `--samples`, the film's bytes
//! and memory, and killed renders, from the outside.

mod common;

use common::{RAYCAST, assert_fails, ok, raycast, temp_dir};
use std::path::{Path, PathBuf};

fn channel(path: &std::path::Path, name: &str) -> Vec<f32> {
    use exr::prelude::{ReadChannels, ReadLayers};
    let img = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .unwrap();
    let list = &img.layer_data.channel_data.list;
    let c = list
        .iter()
        .find(|c| c.name.to_string() == name)
        .unwrap_or_else(|| panic!("no channel {name}"));
    c.sample_data.values_as_f32().collect()
}

/// The count on the `--stats` line that starts with `name`.
fn count(stats: &str, name: &str) -> u64 {
    let line = stats
        .lines()
        .find(|l| l.starts_with(name))
        .unwrap_or_else(|| panic!("no {name} in {stats}"));
    line[name.len()..]
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn stats_count_rays_by_kind() {
    let dir = temp_dir("stats");
    let out = dir.join("s.png");
    let exr = dir.join("s.exr");
    let run_to = |out: &std::path::Path, spp: &str, aovs: &[&str]| {
        let mut args = vec![
            "render",
            "-o",
            out.to_str().unwrap(),
            "--width",
            "40",
            "--height",
            "30",
            "--spp",
            spp,
            "--stats",
            "--quiet",
        ];
        args.extend_from_slice(aovs);
        ok(&raycast(&args))
    };
    let run = |spp: &str| run_to(&out, spp, &[]);
    let one = run("1");
    assert_eq!(count(&one, "camera samples"), 1200);
    assert_eq!(count(&one, "primary rays"), 1200);
    // The default scene has lights: shadow rays, but no bounces under phong.
    assert!(count(&one, "shadow rays") > 0, "{one}");
    assert_eq!(count(&one, "secondary rays"), 0);
    assert!(one.contains("/s"), "{one}");
    let four = run("4");
    assert_eq!(count(&four, "camera samples"), 4800);
    // A PNG has no AOVs: one ray per sample.
    assert_eq!(count(&four, "primary rays"), 4800);
    // With AOVs, one more per pixel: the pixel-centre ray they come from.
    let with_aovs = run_to(&exr, "4", &["--aov", "t,normal"]);
    assert_eq!(count(&with_aovs, "camera samples"), 4800);
    assert_eq!(count(&with_aovs, "primary rays"), 6000);
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_time_limit_writes_the_samples_each_pixel_got() {
    let dir = temp_dir("limit");
    let (limited, plain) = (dir.join("limited.exr"), dir.join("plain.exr"));
    let common = ["--width", "32", "--height", "20", "--spp", "5", "--quiet"];
    let mut a = vec![
        "render",
        "-o",
        limited.to_str().unwrap(),
        "--time-limit",
        "600",
    ];
    a.extend(common);
    ok(&raycast(&a));
    let mut b = vec!["render", "-o", plain.to_str().unwrap(), "--aov", "samples"];
    b.extend(common);
    ok(&raycast(&b));
    // A limit that is not reached changes nothing: the same bytes as without one.
    assert!(std::fs::read(&limited).unwrap() == std::fs::read(&plain).unwrap());
    assert!(channel(&plain, "samples").iter().all(|&n| n == 5.0));
    // A limit that is: a big image, many samples, a millisecond.
    let cut = dir.join("cut.exr");
    let o = raycast(&[
        "render",
        "-o",
        cut.to_str().unwrap(),
        "--width",
        "400",
        "--height",
        "300",
        "--spp",
        "256",
        "--time-limit",
        "0.001",
    ]);
    ok(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("stopped by the time limit"), "{err}");
    let samples = channel(&cut, "samples");
    assert_eq!(samples.len(), 400 * 300);
    assert!(
        samples.iter().all(|&n| (0.0..256.0).contains(&n)),
        "{samples:?}"
    );
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn the_filter_flag_overrides_the_scene_and_unknown_filters_are_refused() {
    let dir = temp_dir("filter");
    let render = |filter: &str| {
        let out = dir.join(format!("{filter}.png"));
        ok(&raycast(&[
            "render",
            "-o",
            out.to_str().unwrap(),
            "--width",
            "24",
            "--height",
            "16",
            "--spp",
            "4",
            "--filter",
            filter,
            "--quiet",
        ]));
        std::fs::read(out).unwrap()
    };
    assert!(render("box") != render("gaussian"));
    let o = raycast(&["render", "--filter", "mitchell", "-o", "x.png"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("mitchell"));
    std::fs::remove_dir_all(dir).ok();
}

/// Renders the default scene at 200×150 (150 scan-line chunks), 4 spp, with AOVs, into
/// `out`, with `extra` arguments.
fn render_150(out: &Path, extra: &[&str]) {
    let mut args = vec![
        "render",
        "-o",
        out.to_str().unwrap(),
        "--quiet",
        "--width",
        "200",
        "--height",
        "150",
        "--spp",
        "4",
        "--filter",
        "gaussian",
        "--aov",
        "t,normal,object_id,albedo,samples",
    ];
    args.extend_from_slice(extra);
    ok(&raycast(&args));
}

fn merge(out: &Path, inputs: &[PathBuf]) -> String {
    let mut args = vec!["merge", "-o", out.to_str().unwrap()];
    args.extend(inputs.iter().map(|p| p.to_str().unwrap()));
    let o = raycast(&args);
    ok(&o);
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn a_render_and_merges_of_its_crops_are_the_same_bytes() {
    let dir = temp_dir("bytes");
    let (a, b) = (dir.join("a.exr"), dir.join("b.exr"));
    render_150(&a, &[]);
    // Two threads finish rows in a different order each run; the chunks go out in line
    // order all the same.
    render_150(&b, &["--threads", "2"]);
    let full = std::fs::read(&a).unwrap();
    assert!(
        full == std::fs::read(&b).unwrap(),
        "two renders differ in their bytes"
    );
    let crops = [
        "0,0,200,41",
        "0,41,77,150",
        "77,41,130,97",
        "130,41,200,150",
        "77,97,130,150",
    ];
    let parts: Vec<PathBuf> = crops
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let p = dir.join(format!("crop{k}.exr"));
            render_150(&p, &["--crop", c]);
            p
        })
        .collect();
    let merged = dir.join("merged.exr");
    merge(&merged, &parts);
    assert!(
        std::fs::read(&merged).unwrap() == full,
        "merged crops differ from the render"
    );
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn sample_splits_merge_into_the_render_within_the_stated_bound() {
    let dir = temp_dir("splits");
    let single = dir.join("single.exr");
    render_150(&single, &[]);
    // Three splits, the middle one as two windows; given out of order.
    let mut parts = Vec::new();
    for (name, samples, crop) in [
        ("c.exr", "3..4", None),
        ("a.exr", "0..1", None),
        ("b-top.exr", "1..3", Some("0,0,200,70")),
        ("b-bottom.exr", "1..3", Some("0,70,200,150")),
    ] {
        let p = dir.join(name);
        let mut extra = vec!["--samples", samples];
        extra.extend(crop.map(|c| ["--crop", c]).into_iter().flatten());
        render_150(&p, &extra);
        parts.push(p);
    }
    let merged = dir.join("merged.exr");
    let said = merge(&merged, &parts);
    assert!(said.contains("3 sample ranges"), "{said}");
    // The first-hit AOVs and the counts are the render's exactly; colour and albedo are
    // within the bound of the merge's docs.
    for name in ["t", "normal.X", "object_id", "samples"] {
        assert!(channel(&merged, name) == channel(&single, name), "{name}");
    }
    let bound = raycast::render::split_bound(4);
    let mut differ = 0;
    for name in ["R", "G", "B", "albedo.R", "albedo.G", "albedo.B"] {
        let (m, s) = (channel(&merged, name), channel(&single, name));
        assert_eq!(m.len(), 200 * 150);
        for (k, (x, y)) in m.iter().zip(&s).enumerate() {
            let scale = f64::from(x.abs().max(y.abs()));
            let d = f64::from((x - y).abs());
            assert!(d <= bound * scale, "{name} pixel {k}: {x} vs {y}");
            differ += usize::from(x != y);
        }
    }
    // The bound is not met by merging nothing: the colour is there.
    assert!(channel(&merged, "R").iter().any(|&v| v > 0.05));
    // The same splits merged whole (the middle one not cropped) are the same file: sample
    // splits and windows of them combine the same way.
    let whole_b = dir.join("b.exr");
    render_150(&whole_b, &["--samples", "1..3"]);
    let again = dir.join("again.exr");
    merge(&again, &[parts[0].clone(), parts[1].clone(), whole_b]);
    assert!(std::fs::read(&again).unwrap() == std::fs::read(&merged).unwrap());
    // One split of every sample is the render itself, bit for bit.
    let all = dir.join("all.exr");
    render_150(&all, &["--samples", "0..4"]);
    assert!(std::fs::read(&all).unwrap() == std::fs::read(&single).unwrap());
    eprintln!("{differ} channel values of the merged splits differ in their last bits");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn sample_ranges_that_do_not_fit_together_are_refused() {
    let dir = temp_dir("bad_splits");
    let part = |name: &str, extra: &[&str]| {
        let p = dir.join(name);
        let mut args = vec![
            "render",
            "-o",
            p.to_str().unwrap(),
            "--quiet",
            "--width",
            "16",
            "--height",
            "8",
            "--spp",
            "4",
        ];
        args.extend_from_slice(extra);
        ok(&raycast(&args));
        p.display().to_string()
    };
    let a = part("a.exr", &["--samples", "0..2"]);
    let b = part("b.exr", &["--samples", "2..4"]);
    let gap = part("gap.exr", &["--samples", "3..4"]);
    let plain = part("plain.exr", &["--aov", "samples"]);
    let half = part("half.exr", &["--samples", "2..4", "--crop", "0,0,16,4"]);
    let out = dir.join("m.exr").display().to_string();
    ok(&raycast(&["merge", &a, &b, "-o", &out, "--quiet"]));
    assert_fails(
        &raycast(&["merge", &a, &gap, "-o", &out]),
        &[
            "gap.exr",
            "samples 3..4 of 4 do not follow on from samples 0..2 of 4",
        ],
    );
    assert_fails(
        &raycast(&["merge", &a, &plain, "-o", &out]),
        &["every sample", "0..2 of 4"],
    );
    assert_fails(
        &raycast(&["merge", &a, &half, "-o", &out]),
        &["64 pixels", "of samples 2..4 of 4", "(0, 4)"],
    );
    assert_fails(
        &raycast(&["render", "-o", &out, "--spp", "4", "--samples", "2..9"]),
        &["--samples 2..9", "4 samples per pixel"],
    );
    assert_fails(
        &raycast(&["render", "-o", "x.png", "--samples", "0..1"]),
        &["x.png", "--samples needs EXR"],
    );
    assert_fails(
        &raycast(&[
            "render",
            "-o",
            &out,
            "--samples",
            "0..1",
            "--time-limit",
            "5",
        ]),
        &["--samples", "--time-limit"],
    );
    assert_fails(
        &raycast(&["render", "-o", &out, "--samples", "3..1"]),
        &["A..B"],
    );
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn memory_is_checked_before_it_is_spent() {
    let dir = temp_dir("memory");
    let out = dir.join("big.exr");
    let o = out.to_str().unwrap();
    let started = std::time::Instant::now();
    // 16384² held whole for a time limit is 17 GB of tile accumulators: refused at once.
    let big = ["render", "-o", o, "--width", "16384", "--height", "16384"];
    let mut args = big.to_vec();
    args.extend([
        "--aov",
        "t,normal,albedo",
        "--time-limit",
        "60",
        "--max-memory",
        "12G",
    ]);
    assert_fails(
        &raycast(&args),
        &[
            "needs about",
            "16384x16384 pixels with t, normal, albedo",
            "12.0 GB is available (--max-memory)",
            "--crop",
            "fewer AOVs",
        ],
    );
    let mut args = big.to_vec();
    args.extend(["--max-memory", "20M"]);
    assert_fails(&raycast(&args), &["20.0 MB is available (--max-memory)"]);
    assert!(
        started.elapsed().as_secs() < 10,
        "the refusals took {:?}",
        started.elapsed()
    );
    assert!(!out.exists());
    assert_fails(
        &raycast(&["render", "--max-memory", "lots"]),
        &["`lots` is not a size"],
    );
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn an_allocation_failure_under_ulimit_ends_in_the_memory_message() {
    let dir = temp_dir("ulimit");
    let out = dir.join("x.exr");
    // 5000² held whole with AOVs is about 1.3 GB of tile accumulators (52 bytes a pixel),
    // more than 800 MB of address space allows.
    let o = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v 800000 && exec {RAYCAST} render -o {} --width 5000 --height 5000 --aov t --time-limit 60 --threads 1 --quiet",
            out.display()
        ))
        .output()
        .unwrap();
    assert_fails(
        &o,
        &[
            "out of memory: cannot allocate",
            "the render needs about 1.",
            "--crop",
        ],
    );
    assert!(!out.exists());
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_render_killed_while_writing_leaves_the_last_image_and_no_input_for_merge() {
    let dir = temp_dir("killed");
    let out = dir.join("frame.exr");
    let args = |w: &str, h: &str| {
        vec![
            "render".to_owned(),
            "-o".to_owned(),
            out.display().to_string(),
            "--quiet".to_owned(),
            "--width".to_owned(),
            w.to_owned(),
            "--height".to_owned(),
            h.to_owned(),
            "--aov".to_owned(),
            "t,normal,albedo".to_owned(),
            "--threads".to_owned(),
            "1".to_owned(),
        ]
    };
    let good = std::process::Command::new(RAYCAST)
        .args(args("40", "30"))
        .output()
        .unwrap();
    ok(&good);
    let before = std::fs::read(&out).unwrap();
    // A render big enough to be killed while its rows are being written.
    let mut child = std::process::Command::new(RAYCAST)
        .args(args("1600", "1200"))
        .spawn()
        .unwrap();
    let temporary = |dir: &Path| {
        std::fs::read_dir(dir)
            .unwrap()
            .flatten()
            .find(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
    };
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    // Kill it once its temporary file holds rows (more than the header and the offset
    // table, 1200 lines × 8 bytes, and the first megabyte of buffered rows).
    loop {
        if let Some(e) = temporary(&dir)
            && e.metadata().is_ok_and(|m| m.len() > 1 << 20)
        {
            break;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the render ended before it was killed"
        );
        assert!(
            std::time::Instant::now() < deadline,
            "no rows written in a minute"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert!(
        std::fs::read(&out).unwrap() == before,
        "the last good image changed"
    );
    // What a merge of `*.exr` would see: the last good image alone (the temporary file
    // is hidden and ends in `.tmp`).
    let exrs: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".exr"))
        .collect();
    assert_eq!(exrs, ["frame.exr"]);
    let left = temporary(&dir).expect("a killed process cannot remove its temporary file");
    assert!(
        left.file_name()
            .to_string_lossy()
            .starts_with(".frame.exr.")
    );
    // The next render of the same image removes it.
    ok(&std::process::Command::new(RAYCAST)
        .args(args("40", "30"))
        .output()
        .unwrap());
    assert!(
        temporary(&dir).is_none(),
        "a dead render's temporary file is still there"
    );
    assert!(std::fs::read(&out).unwrap() == before);
    std::fs::remove_dir_all(dir).ok();
}
