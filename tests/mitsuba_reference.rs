//! A Mitsuba 3 XML file read by raycast against Mitsuba's own render of the same file.
//!
//! `benches/mitsuba/xml/direct.xml` (a sphere and a floor with Mitsuba's default BSDF
//! under a small rectangle light and a dim sky, Mitsuba's `direct` integrator, which
//! raycast reads as its path tracer at `max_depth` 2) is rendered by raycast from the XML
//! file and compared with `assets/reference/direct-mitsuba-64x48.exr`, Mitsuba 3.9.1's
//! render of the very same file (`python3 benches/mitsuba/suite.py --reference`): every
//! 16×16 block's mean (and the image's mean) per channel within 2 %, blocks darker than
//! 1 % of the image mean in absolute terms. At the 256 spp rendered here a block holds
//! 65,536 camera samples; over seeds 0 to 3 the worst block lies 0.5–1.2 % from the
//! reference (0.7 % at seed 0, the one rendered), so the test has room for its noise, and a reader that gets the camera's
//! handedness, the default BSDF, `direct`'s depth or the light's one-sidedness wrong
//! misses by far more (BENCHMARKS.md, "Mitsuba 3 XML files read by both").

use raycast::prelude::*;
use std::path::Path;

const W: usize = 64;
const H: usize = 48;
const BLOCK: usize = 16;

/// The reference's pixels, read with the `exr` crate (Mitsuba writes its own block layout).
fn reference() -> Vec<[f32; 3]> {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/reference/direct-mitsuba-64x48.exr");
    let image = exr::prelude::read_first_rgba_layer_from_file(
        &path,
        |res, _| vec![[0.0f32; 3]; res.width() * res.height()],
        |px: &mut Vec<[f32; 3]>, pos, (r, g, b, _a): (f32, f32, f32, f32)| {
            px[pos.y() * W + pos.x()] = [r, g, b];
        },
    )
    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let size = image.layer_data.size;
    assert_eq!((size.width(), size.height()), (W, H));
    image.layer_data.channel_data.pixels
}

/// Mean RGB over each `BLOCK`² block, row-major, then the whole image's mean last.
fn block_means(pixels: &[[f32; 3]]) -> Vec<[f64; 3]> {
    let (nx, ny) = (W / BLOCK, H / BLOCK);
    let mut means = vec![[0.0f64; 3]; nx * ny + 1];
    for (i, p) in pixels.iter().enumerate() {
        let (x, y) = (i % W, i / W);
        for c in 0..3 {
            means[(y / BLOCK) * nx + x / BLOCK][c] += f64::from(p[c]) / (BLOCK * BLOCK) as f64;
            means[nx * ny][c] += f64::from(p[c]) / (W * H) as f64;
        }
    }
    means
}

#[test]
fn an_xml_scene_agrees_with_mitsubas_render_of_the_same_file() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/mitsuba/xml/direct.xml");
    let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((scene.film.width, scene.film.height), (W as u32, H as u32));
    let settings = RenderSettings {
        spp: 256,
        aovs: false,
        ..scene.render_settings()
    };
    let film = render(&scene.world, &settings, &|_, _| {}).unwrap();
    let ours: Vec<[f32; 3]> = film.pixels().iter().map(|p| p.to_array()).collect();
    let (ours, theirs) = (block_means(&ours), block_means(&reference()));
    let mean = theirs[theirs.len() - 1];
    let mut worst = (0.0f64, 0, 0);
    for (b, (o, t)) in ours.iter().zip(&theirs).enumerate() {
        for c in 0..3 {
            let scale = t[c].max(0.01 * mean[c]);
            let rel = (o[c] - t[c]).abs() / scale;
            if rel > worst.0 {
                worst = (rel, b, c);
            }
        }
    }
    assert!(
        worst.0 <= 0.02,
        "block {} channel {} is {:.2} % off Mitsuba's (ours {:?}, theirs {:?})",
        worst.1,
        worst.2,
        100.0 * worst.0,
        ours[worst.1],
        theirs[worst.1]
    );
}
