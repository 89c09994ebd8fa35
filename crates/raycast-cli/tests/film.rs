//! `raycast render --stats`, `--time-limit` and `--filter` from the outside.

mod common;

use common::{ok, raycast, temp_dir};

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
