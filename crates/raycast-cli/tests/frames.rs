//! Frame sequences: `raycast render --frames A..B -o out/frame_{:04}.png` over a scene whose
//! fluid reads `particles = "frames/fluid_{:04}.bgeo"` renders one image per frame, skips
//! frames already written unless `--force`, and stops at a missing or malformed frame with
//! one located line, the frames before it written.

mod common;

use common::{assert_fails, ok, raycast, stderr, temp_dir};
use std::path::{Path, PathBuf};

const DAM_BREAK: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../assets/fluid/dam_break_frame_23_24389_particles.bgeo"
);

/// A scene in `dir` whose fluid (object 1) reads `particles`, relative to the scene.
fn scene(dir: &Path, particles: &str) -> PathBuf {
    let text = format!(
        "[camera]\neye = [3.6, 3.4, 6.4]\nlook_at = [0.0, 0.7, 0.0]\n\n\
         [[light]]\nkind = \"directional\"\ndirection = [0.3, -1.0, -0.5]\nintensity = [1.0, 1.0, 1.0]\n\n\
         [[object]]\nshape = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]\n\n\
         [[object]]\nshape = \"fluid\"\nparticles = \"{particles}\"\nradius = 0.025\ncell_size = 1.5\n"
    );
    let p = dir.join("seq.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// A folder with the dam-break frame copied as `frames/fluid_0000.bgeo` for each frame of
/// `frames`, and the scene reading them.
fn sequence(name: &str, frames: &[u64]) -> (PathBuf, PathBuf) {
    let dir = temp_dir(name);
    std::fs::create_dir_all(dir.join("frames")).unwrap();
    for f in frames {
        std::fs::copy(DAM_BREAK, dir.join(format!("frames/fluid_{f:04}.bgeo"))).unwrap();
    }
    let s = scene(&dir, "frames/fluid_{:04}.bgeo");
    (dir, s)
}

fn render(scene: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--width",
        "32",
        "--height",
        "24",
        "--spp",
        "1",
    ];
    args.extend(extra);
    raycast(&args)
}

/// The PNG's size, or `None` when the file is not a PNG.
fn png_size(path: &Path) -> Option<(u32, u32)> {
    let file = std::fs::File::open(path).ok()?;
    let info = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .ok()?;
    Some((info.info().width, info.info().height))
}

#[test]
fn three_frames_render_then_skip_then_force() {
    let (dir, s) = sequence("three", &[0, 1, 2]);
    let out = dir.join("out/frame_{:04}.png");
    let frame = |f: u64| dir.join(format!("out/frame_{f:04}.png"));
    let o = render(&s, &out, &["--frames", "0..3"]);
    ok(&o);
    for f in 0..3 {
        assert_eq!(png_size(&frame(f)), Some((32, 24)), "frame {f}");
    }
    assert!(!frame(3).exists());
    assert!(
        stderr(&o).contains("frames 0..3: 3 rendered, 0 skipped"),
        "{}",
        stderr(&o)
    );
    let same: Vec<Vec<u8>> = (0..3).map(|f| std::fs::read(frame(f)).unwrap()).collect();
    assert!(same[0] == same[1] && same[1] == same[2]);

    // A second run writes nothing: a planted non-PNG in place of frame 1 stays.
    std::fs::write(frame(1), b"not a png").unwrap();
    let o = render(&s, &out, &["--frames", "0..3"]);
    let err = ok(&o) + &stderr(&o);
    assert!(err.contains("0 rendered, 3 skipped"), "{err}");
    assert!(err.contains("skipped frame 1: "), "{err}");
    assert_eq!(std::fs::read(frame(1)).unwrap(), b"not a png");

    // --force renders every frame again.
    let o = render(&s, &out, &["--frames", "0..3", "--force"]);
    ok(&o);
    assert!(
        stderr(&o).contains("3 rendered, 0 skipped"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read(frame(1)).unwrap(), same[1]);

    // One frame: `--frames N`, and a plain output name is fine for it.
    let one = dir.join("one.png");
    ok(&render(&s, &one, &["--frames", "2", "--quiet"]));
    assert_eq!(std::fs::read(&one).unwrap(), same[2]);
    // Without --frames the pattern reads frame 0.
    let zero = dir.join("zero.png");
    ok(&render(&s, &zero, &["--quiet"]));
    assert_eq!(std::fs::read(&zero).unwrap(), same[0]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_missing_or_malformed_frame_stops_the_run_after_the_frames_before_it() {
    let (dir, s) = sequence("broken", &[0, 1, 3]);
    let out = dir.join("out/frame_{:04}.png");
    let frame = |f: u64| dir.join(format!("out/frame_{f:04}.png"));
    let scene_name = s.display().to_string();
    // One located line naming the scene, the key, the frame and its file.
    let fails_at_frame_2 = || {
        let o = render(&s, &out, &["--frames", "0..4", "--quiet"]);
        assert_fails(
            &o,
            &[
                &format!("{scene_name}:"),
                "key `object[1].particles`: frame 2: ",
                "fluid_0002.bgeo",
            ],
        );
    };
    fails_at_frame_2();
    assert!(frame(0).exists() && frame(1).exists());
    assert!(!frame(2).exists() && !frame(3).exists());

    // Garbage in place of frame 2: the particle reader's own error, located the same way.
    std::fs::write(
        dir.join("frames/fluid_0002.bgeo"),
        b"\x00\x01garbage bytes\xff",
    )
    .unwrap();
    fails_at_frame_2();
    assert!(!frame(2).exists() && !frame(3).exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_frame_arguments_and_patterns_are_one_line_errors() {
    let (dir, s) = sequence("args", &[0, 1]);
    let plain = dir.join("plain.png");
    assert_fails(
        &render(&s, &plain, &["--frames", "0..2"]),
        &[
            "plain.png",
            "--frames 0..2 renders 2 images",
            "no frame placeholder",
        ],
    );
    assert!(!plain.exists());
    for bad in ["3..3", "4..2", "x", "1..", "1.5"] {
        assert_fails(
            &render(&s, &plain, &["--frames", bad]),
            &[&format!("frames `{bad}` is not A..B")],
        );
    }
    assert_fails(
        &render(&s, &dir.join("f_{:x}.png"), &["--frames", "0..2"]),
        &["f_{:x}.png", "`{:x}` at byte", "not a frame placeholder"],
    );
    let bad = scene(&dir, "frames/fluid_{:4}.bgeo");
    assert_fails(
        &render(&bad, &dir.join("f_{}.png"), &["--frames", "0..2"]),
        &[
            "seq.toml:",
            "key `object[1].particles`",
            "`{:4}` at byte 13",
        ],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `raycast info` of a sequence reads frame 0, or the first of `--frames`.
#[test]
fn info_reports_frame_zero_or_the_first_frame_given() {
    let dir = temp_dir("info");
    let fluid = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/fluid");
    std::fs::copy(fluid.join("cube_2366_particles.vtk"), dir.join("p_0.vtk")).unwrap();
    std::fs::copy(
        fluid.join("bunny_frame_14_7705_particles.vtk"),
        dir.join("p_1.vtk"),
    )
    .unwrap();
    let s = scene(&dir, "p_{}.vtk");
    let bounds = |out: &str| {
        out.lines()
            .find(|l| l.trim_start().starts_with("1: fluid"))
            .unwrap_or_else(|| panic!("{out}"))
            .to_owned()
    };
    let zero = ok(&raycast(&["info", s.to_str().unwrap()]));
    assert!(zero.contains("frame: 0 (of a sequence)"), "{zero}");
    let one = ok(&raycast(&["info", s.to_str().unwrap(), "--frames", "1..5"]));
    assert!(one.contains("frame: 1 (of a sequence)"), "{one}");
    assert_ne!(bounds(&zero), bounds(&one));
    assert_fails(
        &raycast(&["info", s.to_str().unwrap(), "--frames", "2"]),
        &["key `object[1].particles`: frame 2: ", "p_2.vtk"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
