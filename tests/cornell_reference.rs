//! `scenes/cornell.toml` against Mitsuba 3's render of the same box, radiometrically.
//!
//! The reference, `assets/reference/cornell-mitsuba-64.exr`, is Mitsuba 3.9.1's `path`
//! integrator (`scalar_rgb`, 16,384 spp, box filter) on `mi.cornell_box()` with its light
//! made non-reflecting, which is the scene the TOML file describes; the script that renders
//! it is `benches/mitsuba/cornell_reference.py`. Two unbiased estimators of the same
//! integral agree up to their noise, so every 16×16 block's mean radiance (and the image's
//! mean per channel) must agree within 2 %.
//!
//! Power: measured over six seeds at 512 spp, a block mean's relative standard deviation
//! is 0.1–0.4 % per channel, and 0.4–1.1 % in the two top corners (the ceiling, lit only
//! by light that has bounced); the image mean's is under 0.1 %. This test renders 1,024
//! spp (each block 262,144 camera samples), so the noisiest block sits at 0.8 %: a correct
//! estimator passes (seed 0 is fixed, so the outcome is the same on every run), and a 5 %
//! energy error lies more than 10 standard deviations beyond the 2 % band in every block
//! but those two, and 3.7 beyond it there. Planted bugs it catches: emission
//! scaled by 0.95 (4.7 % off), roulette survivors not reweighted (5.3 %), the MIS weight
//! dropped from emission hit by BSDF sampling (106 %).

use raycast::prelude::*;
use std::path::Path;

const SIZE: usize = 64;
const BLOCK: usize = 16;

/// The reference's pixels, read with the `exr` crate itself: the renderer's `Film::read_exr`
/// reads only raycast's own layout (one-line scan-line blocks in line order), and Mitsuba
/// writes blocks of its own.
fn reference() -> Vec<[f32; 3]> {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/reference/cornell-mitsuba-64.exr");
    let image = exr::prelude::read_first_rgba_layer_from_file(
        &path,
        |res, _| vec![[0.0f32; 3]; res.width() * res.height()],
        |px: &mut Vec<[f32; 3]>, pos, (r, g, b, _a): (f32, f32, f32, f32)| {
            px[pos.y() * SIZE + pos.x()] = [r, g, b];
        },
    )
    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let size = image.layer_data.size;
    assert_eq!((size.width(), size.height()), (SIZE, SIZE));
    image.layer_data.channel_data.pixels
}

/// Mean RGB over each `BLOCK`² block, row-major, then the whole image's mean last.
fn block_means(pixels: &[[f32; 3]]) -> Vec<[f64; 3]> {
    let n = SIZE / BLOCK;
    let mut means = vec![[0.0f64; 3]; n * n + 1];
    for (i, p) in pixels.iter().enumerate() {
        let (x, y) = (i % SIZE, i / SIZE);
        for c in 0..3 {
            means[(y / BLOCK) * n + x / BLOCK][c] += f64::from(p[c]) / (BLOCK * BLOCK) as f64;
            means[n * n][c] += f64::from(p[c]) / (SIZE * SIZE) as f64;
        }
    }
    means
}

#[test]
fn cornell_box_agrees_with_mitsuba_block_by_block() {
    let scene = Scene::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    let settings = RenderSettings {
        width: SIZE as u32,
        height: SIZE as u32,
        spp: 1024,
        aovs: false,
        ..scene.render_settings()
    };
    let film = render(&scene.world, &settings, &|_, _| {}).unwrap();
    let ours: Vec<[f32; 3]> = film.pixels().iter().map(|p| p.to_array()).collect();
    let (ours, theirs) = (block_means(&ours), block_means(&reference()));
    let mut worst = (0.0f64, 0, 0);
    for (b, (o, t)) in ours.iter().zip(&theirs).enumerate() {
        for c in 0..3 {
            // Blocks darker than 1 % of the image mean are compared in absolute terms.
            let scale = t[c].max(0.01 * theirs[theirs.len() - 1][c]);
            let rel = (o[c] - t[c]).abs() / scale;
            if rel > worst.0 {
                worst = (rel, b, c);
            }
        }
    }
    let (rel, b, c) = worst;
    let what = if b + 1 == ours.len() {
        "the image mean".to_string()
    } else {
        format!("block {b}")
    };
    assert!(
        rel < 0.02,
        "{what}, channel {c}: raycast {:.5} against Mitsuba {:.5} ({:.2} % apart)",
        ours[b][c],
        theirs[b][c],
        100.0 * rel
    );
}
