//! Runs the `raycast` binary on good and bad input and checks exit codes, messages and images.

mod common;

use common::{assert_fails, ok, raycast, stderr, temp_dir};
use std::path::{Path, PathBuf};

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// The frame of the PNG at `path` and its pixel bytes.
fn read_png(path: &Path) -> (png::OutputInfo, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info, buf)
}

const CAMERA: &str = "[camera]\neye = [0, 1, 5]\nlook_at = [0, 0, 0]\n";

#[test]
fn default_scene_renders_a_non_uniform_png() {
    let dir = temp_dir("default");
    let out = dir.join("d.png");
    let o = raycast(&[
        "render",
        "-o",
        out.to_str().unwrap(),
        "--width",
        "48",
        "--height",
        "30",
        "--spp",
        "2",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stderr.is_empty(), "--quiet printed {:?}", stderr(&o));
    let (info, bytes) = read_png(&out);
    assert_eq!(
        (info.width, info.height, info.color_type),
        (48, 30, png::ColorType::Rgb)
    );
    let px: Vec<[u8; 3]> = bytes.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
    let distinct: std::collections::HashSet<[u8; 3]> = px.iter().copied().collect();
    assert!(
        distinct.len() > 50,
        "only {} distinct colours",
        distinct.len()
    );
    // Something reddish (the red sphere), something dark (shadow) and the bright sky.
    assert!(
        px.iter()
            .any(|p| u16::from(p[0]) > 2 * u16::from(p[1].max(p[2])) && p[0] > 100)
    );
    assert!(px.iter().any(|p| p.iter().all(|&c| c < 90)));
    assert!(px.iter().any(|p| p.iter().all(|&c| c > 150)));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn progress_and_summary_go_to_stderr_unless_quiet() {
    let dir = temp_dir("progress");
    let out = dir.join("p.png");
    let o = raycast(&[
        "render",
        "-o",
        out.to_str().unwrap(),
        "--width",
        "8",
        "--height",
        "8",
        "--threads",
        "1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.is_empty());
    assert!(
        stderr(&o).contains("wrote") && stderr(&o).contains("8x8"),
        "{}",
        stderr(&o)
    );
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn bad_scenes_fail_with_a_located_message() {
    let dir = temp_dir("bad");
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "unknown.toml",
            "[[object]]\nshape = \"sphere\"\nradius = 1\nradiuss = 2\n",
            &[":7:1: key `object[0].radiuss`", "unknown field"],
        ),
        (
            "missing.toml",
            "[[object]]\nshape = \"sphere\"\n",
            &[":4:1: key `object[0].radius`", "missing"],
        ),
        (
            "type.toml",
            "[[object]]\nshape = \"sphere\"\nradius = \"one\"\n",
            &[":6:10: key `object[0].radius`", "invalid type"],
        ),
        (
            "radius.toml",
            "[[object]]\nshape = \"sphere\"\nradius = -2\n",
            &[":6:10: key `object[0].radius`", "> 0"],
        ),
        (
            "nan.toml",
            "[[object]]\nshape = \"sphere\"\nradius = nan\n",
            &[":6:10: key `object[0].radius`", "finite"],
        ),
        (
            "normal.toml",
            "[[object]]\nshape = \"plane\"\npoint = [0, 0, 0]\nnormal = [0, 0, 0]\n",
            &[":7:10: key `object[0].normal`", "zero"],
        ),
        (
            "dangling.toml",
            "[[object]]\nshape = \"sphere\"\nradius = 1\nmaterial = \"gold\"\n",
            &[":7:12: key `object[0].material`", "\"gold\""],
        ),
        (
            "singular.toml",
            "[[object]]\nshape = \"sphere\"\nradius = 1\ntransform = { scale = [0, 1, 1] }\n",
            &[":7:23: key `object[0].transform.scale`", "singular"],
        ),
        ("syntax.toml", "[[object]\n", &[":4:10:"]),
        (
            "open_operand.toml",
            "[[object]]\ncsg = \"difference\"\nleft = { shape = \"sphere\", radius = 1 }\nright = { shape = \"disk\", radius = 1 }\n",
            &[
                ":7:9: key `object[0].right`",
                "`disk` is not a closed solid",
            ],
        ),
    ];
    for (name, body, want) in cases {
        let scene = write(&dir, name, &format!("{CAMERA}{body}"));
        let file = scene.display().to_string();
        let o = raycast(&[
            "render",
            &file,
            "-o",
            dir.join("x.png").to_str().unwrap(),
            "--quiet",
        ]);
        let mut want = want.to_vec();
        want.push(&file);
        assert_fails(&o, &want);
        assert!(!dir.join("x.png").exists(), "{name}: wrote an image");
        // `info` reads scenes the same way.
        assert_fails(&raycast(&["info", &file]), &want);
    }
    std::fs::remove_dir_all(dir).ok();
}

/// A CSG tree whose crossing list along the camera's axis cannot be completed (an inner
/// union of 520 balls in a row: 1040 crossings, past `MAX_CROSSINGS`): the render stops
/// with a located error and writes no image, rather than an image with holes.
#[test]
fn an_unanswerable_csg_query_is_an_error_not_a_hole() {
    let dir = temp_dir("csg_too_many");
    let balls: Vec<String> = (0..520)
        .map(|k| {
            format!(
                "{{ shape = \"sphere\", center = [0.0, 0.0, {}], radius = 0.2 }}",
                -0.5 * k as f32
            )
        })
        .collect();
    let text = format!(
        "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\n\n[film]\nwidth = 3\nheight = 3\n\n\
         [[object]]\ncsg = \"union\"\nchildren = [ {{ csg = \"union\", children = [ {} ] }}, \
         {{ shape = \"sphere\", center = [3.0, 0.0, 0.0], radius = 0.5 }} ]\n",
        balls.join(", ")
    );
    let scene = write(&dir, "row.toml", &text);
    let out = dir.join("row.png");
    let o = raycast(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let err = stderr(&o);
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("key `object[0]`") && err.contains("more than 1024 times"),
        "{err}"
    );
    assert!(!out.exists(), "wrote an image with holes");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn bad_usage_fails_with_one_line() {
    let dir = temp_dir("usage");
    let png = dir.join("o.png").display().to_string();
    assert_fails(&raycast(&["render", "--bogus"]), &["--bogus"]);
    assert_fails(
        &raycast(&["render", "--width", "0", "-o", &png]),
        &["--width"],
    );
    assert_fails(
        &raycast(&["render", "--spp", "many", "-o", &png]),
        &["--spp"],
    );
    assert_fails(
        &raycast(&["render", "--aov", "t,depth", "-o", &png]),
        &["depth"],
    );
    assert_fails(&raycast(&["render", "--aov", "t", "-o", &png]), &["EXR"]);
    assert_fails(
        &raycast(&["render", "-o", dir.join("o.jpg").to_str().unwrap()]),
        &["o.jpg", "unsupported"],
    );
    assert_fails(
        &raycast(&["render", "/no/such/scene.toml", "-o", &png]),
        &["/no/such/scene.toml"],
    );
    assert_fails(&raycast(&["frobnicate"]), &["frobnicate"]);
    assert_fails(&raycast(&[]), &[]);
    let help = raycast(&["--help"]);
    assert!(help.status.success() && String::from_utf8_lossy(&help.stdout).contains("render"));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn info_lists_objects_lights_and_bounds() {
    let dir = temp_dir("info");
    let scene = write(
        &dir,
        "s.toml",
        &format!(
            "{CAMERA}[[light]]\nkind = \"point\"\nposition = [0, 5, 0]\nintensity = [1, 1, 1]\n\
             [[object]]\nshape = \"sphere\"\ncenter = [1, 0, 0]\nradius = 0.5\n\
             [[object]]\nshape = \"sphere\"\ncenter = [-1, 0, 0]\nradius = 0.5\n\
             [[object]]\nshape = \"plane\"\npoint = [0, -1, 0]\nnormal = [0, 1, 0]\n"
        ),
    );
    let out = ok(&raycast(&["info", scene.to_str().unwrap()]));
    assert!(out.contains("objects: 3 (plane 1, sphere 2)"), "{out}");
    assert!(out.contains("lights: 1 (point 1)"), "{out}");
    assert!(out.contains("area lights: 0"), "{out}");
    assert!(out.contains("(1 unbounded)"), "{out}");
    // The Cornell box is lit by its ceiling quad alone.
    let cornell = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/cornell.toml");
    let box_info = ok(&raycast(&["info", cornell]));
    assert!(
        box_info.lines().any(|l| l.starts_with("lights: 0")),
        "{box_info}"
    );
    assert!(
        box_info.lines().any(|l| l == "area lights: 1"),
        "{box_info}"
    );
    assert!(
        box_info
            .lines()
            .any(|l| l == "environment: none (background [0, 0, 0])"),
        "{box_info}"
    );
    // The environment, constant or a map, with the map's size and layout.
    let sky = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../benches/mitsuba/suite/spheres.toml"
    );
    let sky_info = ok(&raycast(&["info", sky]));
    assert!(
        sky_info
            .lines()
            .any(|l| l == "environment: constant [0.4, 0.45, 0.5]"),
        "{sky_info}"
    );
    let map = write(
        &dir,
        "map.toml",
        &format!(
            "{CAMERA}[environment]\nmap = \"{}\"\nscale = 2\n\
             [[object]]\nshape = \"sphere\"\nradius = 0.5\n",
            concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../assets/reference/cornell-mitsuba-64.exr"
            )
        ),
    );
    let map_info = ok(&raycast(&["info", map.to_str().unwrap()]));
    let env = map_info
        .lines()
        .find(|l| l.starts_with("environment: map "))
        .unwrap_or("");
    assert_eq!(
        env, "environment: map 64×64 lat_long, scale 2, importance-sampled",
        "{map_info}"
    );
    let bounds = out.lines().find(|l| l.starts_with("bounds:")).unwrap();
    assert!(
        bounds.contains("[-1.5") && bounds.contains("[1.5"),
        "{bounds}"
    );
    std::fs::remove_dir_all(dir).ok();
}

/// Every pixel's `t` AOV matches the analytic distance to the sphere.
#[test]
fn exr_aovs_match_the_analytic_sphere() {
    let dir = temp_dir("exr");
    let (w, h) = (64u32, 48u32);
    let (centre, radius) = ([0.2f64, -0.1, 0.3], 1.1f64);
    let scene = write(
        &dir,
        "one.toml",
        "[camera]\neye = [0.3, 0.8, 4.0]\nlook_at = [0.1, 0.0, 0.0]\nfov_y = 45.0\n\
         [[light]]\nkind = \"point\"\nposition = [3, 4, 5]\nintensity = [30, 30, 30]\n\
         [[object]]\nshape = \"sphere\"\ncenter = [0.2, -0.1, 0.3]\nradius = 1.1\n",
    );
    let out = dir.join("out.exr");
    ok(&raycast(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--aov",
        "t,normal,object_id",
        "--width",
        &w.to_string(),
        "--height",
        &h.to_string(),
        "--spp",
        "3",
        "--quiet",
    ]));

    use exr::prelude::{ReadChannels, ReadLayers};
    let img = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(&out)
        .unwrap();
    let list = &img.layer_data.channel_data.list;
    let mut names: Vec<String> = list.iter().map(|c| c.name.to_string()).collect();
    names.sort();
    assert_eq!(
        names,
        [
            "B",
            "G",
            "R",
            "normal.X",
            "normal.Y",
            "normal.Z",
            "object_id",
            "t"
        ]
    );
    let chan = |n: &str| -> Vec<f32> {
        let c = list.iter().find(|c| c.name.to_string() == n).unwrap();
        assert!(
            matches!(c.sample_data, exr::prelude::FlatSamples::F32(_)),
            "{n} is not 32-bit float"
        );
        c.sample_data.values_as_f32().collect()
    };
    let (t, nx, ny, nz, id) = (
        chan("t"),
        chan("normal.X"),
        chan("normal.Y"),
        chan("normal.Z"),
        chan("object_id"),
    );

    // The camera convention of the `raycast-render` crate docs ("Camera convention"),
    // evaluated in f64.
    let eye = [0.3f64, 0.8, 4.0];
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let norm = |a: [f64; 3]| {
        let l = dot(a, a).sqrt();
        [a[0] / l, a[1] / l, a[2] / l]
    };
    let wv = norm(sub(eye, [0.1, 0.0, 0.0]));
    let uv = norm(cross([0.0, 1.0, 0.0], wv));
    let vv = cross(wv, uv);
    let tan = (22.5f64).to_radians().tan();
    let (mut hits, mut misses, mut grazing) = (0, 0, 0);
    for j in 0..h {
        for i in 0..w {
            let k = (j * w + i) as usize;
            let sx = 2.0 * (f64::from(i) + 0.5) / f64::from(w) - 1.0;
            let sy = 1.0 - 2.0 * (f64::from(j) + 0.5) / f64::from(h);
            let a = sx * f64::from(w) / f64::from(h) * tan;
            let d = norm([
                a * uv[0] + sy * tan * vv[0] - wv[0],
                a * uv[1] + sy * tan * vv[1] - wv[1],
                a * uv[2] + sy * tan * vv[2] - wv[2],
            ]);
            // |o + t d − c|² = r² with |d| = 1: t = b − √(b² − |f|² + r²), b = −f·d.
            let f = sub(eye, centre);
            let b = -dot(f, d);
            let disc = b * b - (dot(f, f) - radius * radius);
            if disc.abs() < 1e-5 * radius * radius {
                // Within a hair of the silhouette the f32 ray may fall either side.
                grazing += 1;
                continue;
            }
            if disc < 0.0 {
                misses += 1;
                assert_eq!(t[k], f32::INFINITY, "pixel ({i}, {j}) should miss");
                assert_eq!(
                    (nx[k], ny[k], nz[k], id[k]),
                    (0.0, 0.0, 0.0, -1.0),
                    "pixel ({i}, {j})"
                );
                continue;
            }
            hits += 1;
            let exact = b - disc.sqrt();
            let rel = (f64::from(t[k]) - exact).abs() / exact;
            assert!(
                rel <= 1e-5,
                "pixel ({i}, {j}): t = {} but the exact distance is {exact} (rel {rel:e})",
                t[k]
            );
            assert_eq!(id[k], 0.0);
            let n = [f64::from(nx[k]), f64::from(ny[k]), f64::from(nz[k])];
            assert!(
                (dot(n, n).sqrt() - 1.0).abs() < 1e-5,
                "pixel ({i}, {j}): normal not unit"
            );
            let p = [
                eye[0] + exact * d[0],
                eye[1] + exact * d[1],
                eye[2] + exact * d[2],
            ];
            let n_exact = norm(sub(p, centre));
            assert!(dot(n, n_exact) > 1.0 - 1e-6, "pixel ({i}, {j}): normal off");
        }
    }
    assert!(
        hits > 500 && misses > 500 && grazing <= 4,
        "hits {hits} misses {misses} grazing {grazing}"
    );
    std::fs::remove_dir_all(dir).ok();
}

/// `--seed`: the same seed renders the same bytes on any thread count, another seed an
/// independent image of the same scene (the Cornell box, path traced, so every pixel's
/// value is a Monte Carlo estimate).
#[test]
fn the_seed_flag_picks_the_random_streams() {
    let dir = temp_dir("seed");
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/cornell.toml");
    let render = |seed: &str, threads: &str| {
        let out = dir.join(format!("s{seed}_{threads}.exr"));
        ok(&raycast(&[
            "render",
            scene,
            "-o",
            out.to_str().unwrap(),
            "--width",
            "16",
            "--height",
            "16",
            "--spp",
            "2",
            "--threads",
            threads,
            "--seed",
            seed,
            "--quiet",
        ]));
        std::fs::read(out).unwrap()
    };
    let a = render("7", "1");
    assert!(
        a == render("7", "2"),
        "seed 7 differs between thread counts"
    );
    assert!(a != render("8", "1"), "seeds 7 and 8 give the same image");
    let bad = raycast(&["render", scene, "--seed", "-1", "--quiet"]);
    assert_eq!(bad.status.code(), Some(2));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn images_do_not_depend_on_the_thread_count() {
    let dir = temp_dir("threads");
    let render = |threads: &str| {
        let out = dir.join(format!("t{threads}.png"));
        ok(&raycast(&[
            "render",
            "-o",
            out.to_str().unwrap(),
            "--width",
            "24",
            "--height",
            "16",
            "--spp",
            "3",
            "--threads",
            threads,
            "--quiet",
        ]));
        std::fs::read(out).unwrap()
    };
    assert!(render("1") == render("2"));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn variables_come_from_the_file_and_the_command_line() {
    let dir = temp_dir("vars");
    let scene = write(
        &dir,
        "s.toml",
        "[vars]\nr = 1.0\n\n[camera]\neye = [0.0, 0.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\n\
         [film]\nwidth = 16\nheight = 16\nspp = 1\n\
         [[object]]\nshape = \"sphere\"\nradius = \"$r\"\n",
    );
    let s = scene.to_str().unwrap();
    assert!(ok(&raycast(&["info", s])).contains("0: sphere [-1.0000, -1.0000, -1.0000]"));
    assert!(
        ok(&raycast(&["info", s, "-D", "r=0.5"])).contains("0: sphere [-0.5000, -0.5000, -0.5000]")
    );
    // A render with a variable overridden on the command line: the smaller sphere.
    let out = dir.join("out.exr");
    ok(&raycast(&[
        "render",
        s,
        "-D",
        "r=0.5",
        "-o",
        out.to_str().unwrap(),
        "--quiet",
    ]));
    assert!(out.exists());
    assert_fails(
        &raycast(&[
            "render",
            s,
            "-D",
            "r=wide",
            "-o",
            out.to_str().unwrap(),
            "--quiet",
        ]),
        &[
            "s.toml:13:10: key `object[0].radius`",
            "(from the variable \"$r\")",
        ],
    );
    let unset = write(
        &dir,
        "u.toml",
        "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\n[[object]]\nshape = \"sphere\"\nradius = \"$q\"\n",
    );
    assert_fails(
        &raycast(&["info", unset.to_str().unwrap()]),
        &["u.toml:6:10: key `$q`: undefined variable"],
    );
}

/// A `.json` scene is the JSON form of the format: it renders, takes `-D` variables, and
/// its mistakes are located in the JSON file.
#[test]
fn json_scenes_render_and_their_mistakes_are_located() {
    let dir = temp_dir("json");
    let scene = write(
        &dir,
        "s.json",
        "{\n  \"vars\": {\"r\": 1.0},\n  \"camera\": {\"eye\": [0, 0, 5], \"look_at\": [0, 0, 0]},\n  \
         \"film\": {\"width\": 16, \"height\": 16},\n  \
         \"object\": [{\"shape\": \"sphere\", \"radius\": \"$r\"}]\n}\n",
    );
    let s = scene.to_str().unwrap();
    let out = dir.join("out.png");
    ok(&raycast(&[
        "render",
        s,
        "-o",
        out.to_str().unwrap(),
        "--quiet",
    ]));
    assert!(out.exists());
    assert!(
        ok(&raycast(&["info", s, "-D", "r=0.5"])).contains("0: sphere [-0.5000, -0.5000, -0.5000]")
    );
    assert_fails(
        &raycast(&["info", s, "-D", "r=wide"]),
        &[
            &format!("{s}:5:44: key `object[0].radius`"),
            "(from the variable \"$r\")",
        ],
    );
    let bad = write(
        &dir,
        "bad.json",
        "{\"camera\": {\"eye\": [0, 0, 5], \"look_at\": [0, 0, 0]},\n \"object\": [{\"shape\": \"sphere\", \"radius\": -1}]}\n",
    );
    let b = bad.to_str().unwrap();
    let bad_out = dir.join("bad.png");
    assert_fails(
        &raycast(&["render", b, "-o", bad_out.to_str().unwrap(), "--quiet"]),
        &[&format!(
            "{b}:2:43: key `object[0].radius`: must be > 0 (got -1)"
        )],
    );
    assert!(!bad_out.exists());
    let syntax = write(&dir, "syntax.json", "{\"camera\": {\"eye\": [0, 0, 5],}}\n");
    assert_fails(
        &raycast(&["info", syntax.to_str().unwrap()]),
        &[":1:29: trailing commas are not allowed"],
    );
    std::fs::remove_dir_all(dir).ok();
}

/// `--accuracy` reaches the scene: on a sphere 10⁶ sizes away `fast` (the textbook f32
/// quadratic) loses the hits `robust` finds, so the images differ, while the scene's own
/// `[render] accuracy = "fast"` gives the `fast` image and the flag overrides it. A bad name
/// is a usage error.
#[test]
fn the_accuracy_flag_overrides_the_scene_preset() {
    let dir = temp_dir("accuracy");
    let scene = |global: &str| {
        format!(
            "[camera]\neye = [0, 0, 0]\nlook_at = [6e5, -4.8e5, 6.4e5]\nfov_y = 0.0002\n[render]\nintegrator = \"normals\"\n{global}\n[[object]]\nshape = \"sphere\"\ncenter = [6e5, -4.8e5, 6.4e5]\nradius = 1\n"
        )
    };
    let plain = write(&dir, "plain.toml", &scene(""));
    let fast = write(&dir, "fast.toml", &scene("accuracy = \"fast\""));
    let render = |scene: &Path, flag: Option<&str>| {
        let out = dir.join("o.png");
        let mut args = vec![
            "render",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--width",
            "24",
            "--height",
            "24",
            "--quiet",
        ];
        if let Some(a) = flag {
            args.extend(["--accuracy", a]);
        }
        ok(&raycast(&args));
        std::fs::read(out).unwrap()
    };
    let robust = render(&plain, None);
    assert_ne!(
        robust,
        render(&plain, Some("fast")),
        "--accuracy fast changes nothing"
    );
    assert_eq!(render(&fast, None), render(&plain, Some("fast")));
    assert_eq!(render(&fast, Some("robust")), robust);
    assert_fails(
        &raycast(&["render", plain.to_str().unwrap(), "--accuracy", "best"]),
        &["best"],
    );
    std::fs::remove_dir_all(dir).ok();
}

/// A scene error keeps the mesh error that caused it as its `source()` and quotes it too:
/// the message names the problem once, not once per link of the chain.
#[test]
fn a_missing_mesh_file_is_reported_once() {
    let dir = temp_dir("missing-mesh");
    let scene = write(
        &dir,
        "m.toml",
        &format!("{CAMERA}[[object]]\nshape = \"mesh\"\npath = \"nowhere.obj\"\n"),
    );
    let out = dir.join("m.png");
    let o = raycast(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_fails(&o, &["m.toml:6:8: key `object[0].path`", "nowhere.obj"]);
    let message = stderr(&o);
    assert_eq!(message.matches("nowhere.obj").count(), 1, "{message}");
    assert_eq!(message.matches("os error 2").count(), 1, "{message}");
    std::fs::remove_dir_all(dir).ok();
}

/// Mangled scenes never crash the CLI: every one of these byte-level mutations of shipped
/// scenes (a byte deleted, doubled or replaced by TOML punctuation, at spread positions)
/// either loads (exit 0) or is refused with one located line (exit 2), never a panic.
#[test]
fn mangled_scenes_exit_with_0_or_2() {
    let dir = temp_dir("mangled");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let punctuation = b"\"[]={},.-0e\n#$";
    let mut refused = 0;
    for (s, name) in ["csg.toml", "quadrics.toml", "quadrics.json"]
        .iter()
        .enumerate()
    {
        let text = std::fs::read(root.join(name)).unwrap();
        for k in 0..24usize {
            let at = (k * 7919 + s * 104_729) % text.len();
            let mut bytes = text.clone();
            match k % 3 {
                0 => {
                    bytes.remove(at);
                }
                1 => bytes.insert(at, bytes[at]),
                _ => bytes[at] = punctuation[k % punctuation.len()],
            }
            let file = write(&dir, name, "");
            std::fs::write(&file, &bytes).unwrap();
            let o = raycast(&["info", file.to_str().unwrap()]);
            let e = stderr(&o);
            match o.status.code() {
                Some(0) => {}
                Some(2) => {
                    refused += 1;
                    assert!(
                        e.starts_with("error: ") && e.trim_end().lines().count() == 1,
                        "{e}"
                    );
                }
                code => panic!("{name} mutated at byte {at}: exit {code:?}: {e}"),
            }
        }
    }
    // The mutations reach the checks (most of them break the file).
    assert!(refused >= 24, "only {refused} of 72 refused");
    std::fs::remove_dir_all(dir).ok();
}

/// The scene crate's model fixtures (`make_model.py` there).
fn model_fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../raycast-scene/tests/data")
        .join(name)
}

#[test]
fn model_files_render_and_describe_as_scenes() {
    let dir = temp_dir("model");
    for (model, size) in [
        (model_fixture("framed.glb"), ("32", "24")),
        (model_fixture("lit_model.gltf"), ("30", "20")),
        (
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/bunny.obj"),
            ("32", "24"),
        ),
    ] {
        let out = dir.join("out.png");
        std::fs::remove_file(&out).ok();
        let o = raycast(&[
            "render",
            model.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--width",
            size.0,
            "--height",
            size.1,
            "--quiet",
        ]);
        assert!(o.status.success(), "{}: {}", model.display(), stderr(&o));
        assert!(o.stderr.is_empty(), "--quiet printed {:?}", stderr(&o));
        let (info, bytes) = read_png(&out);
        assert_eq!(
            (info.width.to_string(), info.height.to_string()),
            (size.0.to_owned(), size.1.to_owned())
        );
        // Not an empty frame: the model is in view and lit.
        assert!(
            bytes.iter().filter(|&&c| c > 60).count() > 30,
            "{}: nearly black",
            model.display()
        );
    }
    // `--integrator` works as for scene files.
    ok(&raycast(&[
        "render",
        model_fixture("framed.glb").to_str().unwrap(),
        "-o",
        dir.join("n.png").to_str().unwrap(),
        "--width",
        "8",
        "--height",
        "6",
        "--integrator",
        "normals",
        "--quiet",
    ]));

    let out = ok(&raycast(&[
        "info",
        model_fixture("lit_model.gltf").to_str().unwrap(),
    ]));
    for want in [
        "camera: perspective, eye [0.0000, 5.0000, 0.0000]",
        "film: 640x427",
        "integrator: phong",
        "lights: 2 (point 1, spot 1)",
        "objects: 1 (mesh 1)",
    ] {
        assert!(out.contains(want), "{want:?} not in {out}");
    }
    let out = ok(&raycast(&[
        "info",
        model_fixture("framed.glb").to_str().unwrap(),
    ]));
    assert!(
        out.contains("film: 640x480") && out.contains("lights: 2 (directional 2)"),
        "{out}"
    );
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn missing_and_malformed_models_fail_naming_the_file() {
    let dir = temp_dir("bad-model");
    let missing = dir.join("missing.glb");
    let empty = write(&dir, "empty.obj", "");
    let broken = write(&dir, "broken.gltf", "{\"asset\": {\"version\": ");
    for (path, what) in [
        (&missing, "cannot read"),
        (&empty, "no triangle mesh"),
        (&broken, "invalid glTF"),
    ] {
        let p = path.to_str().unwrap();
        let out = dir.join("out.png");
        assert_fails(
            &raycast(&["render", p, "-o", out.to_str().unwrap(), "--quiet"]),
            &[p, what],
        );
        assert!(!out.exists(), "an image was written for {p}");
        assert_fails(&raycast(&["info", p]), &[p, what]);
    }
    std::fs::remove_dir_all(dir).ok();
}

/// `raycast info … | head -1`: the reader closes the pipe after its first line, and the
/// process ends without a panic message (SIGPIPE ends it, as it does other Unix tools).
#[cfg(unix)]
#[test]
fn info_into_a_closed_pipe_ends_without_a_panic() {
    use std::io::Read;
    use std::process::{Command, Stdio};
    // 4,000 objects: `info` lists each, far more than a pipe holds, so its writes meet the
    // closed pipe.
    let mut text = String::from("[camera]\neye = [0.0, 0.0, 30.0]\nlook_at = [0.0, 0.0, 0.0]\n");
    for i in 0..4000 {
        let (x, y) = (f64::from(i % 64) - 32.0, f64::from(i / 64) - 32.0);
        text +=
            &format!("[[object]]\nshape = \"sphere\"\ncenter = [{x}, {y}, 0.0]\nradius = 0.2\n");
    }
    let scene = write(&common::temp_dir("closed_pipe"), "many.toml", &text);
    let mut child = Command::new(env!("CARGO_BIN_EXE_raycast"))
        .arg("info")
        .arg(&scene)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Read one byte, then close the pipe before the rest is written.
    let mut first = [0u8; 1];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    child.wait().unwrap();
    assert!(!err.contains("panicked"), "{err}");
}
