//! Every scene under `scenes/` (the gallery) loads through the facade and renders a small
//! image that shows something: geometry is hit and the picture is not uniform.

use raycast::prelude::*;
use std::path::Path;

#[test]
fn every_gallery_scene_loads_and_renders() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut names = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap().flatten() {
        let path = entry.path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            !scene.objects.is_empty(),
            "{} has no objects",
            path.display()
        );
        let settings = RenderSettings {
            width: 24,
            height: 16,
            spp: 1,
            ..scene.render_settings()
        };
        let film = render(&scene.world, &settings, &|_, _| {}).unwrap();
        let hits = film
            .aov_samples()
            .iter()
            .filter(|a| a.t.is_finite())
            .count();
        assert!(hits > 0, "{}: no primary ray hits anything", path.display());
        let first = film.pixels()[0];
        assert!(
            film.pixels()
                .iter()
                .any(|p| (*p - first).abs().max_element() > 1e-3),
            "{}: the image is uniform",
            path.display()
        );
        names.push(path.file_stem().unwrap().to_string_lossy().into_owned());
    }
    names.sort();
    for expected in ["default", "quadrics", "bunny"] {
        assert!(
            names.iter().any(|n| n == expected),
            "scenes/{expected}.toml is missing: {names:?}"
        );
    }
}

/// A point light inside a closed mesh lights none of its outside: every shadow ray from
/// the outer surface to the light crosses the surface once more, so it must be occluded
/// (the watertight triangle test of Woop et al. 2013 leaves no crack between triangles
/// sharing an edge). Held at the bunny's size and a thousand times it, and the same scene
/// with the light outside the mesh shows that the picture can be lit (BENCHMARKS.md,
/// "Triangle test: leaks through closed meshes", has Mitsuba 3 on the same scene).
#[test]
fn a_light_inside_a_closed_mesh_leaves_its_outside_dark() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    for scale in [1.0_f32, 1000.0] {
        for (inside, light) in [(true, [0.0, 0.0, 0.0]), (false, [0.6, 0.8, 1.0])] {
            let text = format!(
                "[camera]\neye = [0.0, 0.0, {eye}]\nlook_at = [0.0, 0.0, 0.0]\nfov_y = 40.0\n\
                 [film]\nwidth = 32\nheight = 24\nspp = 4\n\
                 [render]\nintegrator = \"path\"\nmax_depth = 4\n\
                 [[light]]\nkind = \"point\"\nposition = [{x}, {y}, {z}]\n\
                 intensity = [{i}, {i}, {i}]\n\
                 [[material]]\nname = \"matte\"\nkind = \"lambert\"\n\
                 diffuse = [0.7, 0.7, 0.7]\n\
                 [[object]]\nshape = \"mesh\"\npath = \"bunny75k.obj\"\nmaterial = \"matte\"\n\
                 transform = {{ scale = [{scale}, {scale}, {scale}] }}\n",
                eye = 2.5 * scale,
                x = light[0] * scale,
                y = light[1] * scale,
                z = light[2] * scale,
                i = 4.0 * scale * scale,
            );
            let scene = Scene::parse(&text, "leak.toml", &dir).unwrap_or_else(|e| panic!("{e}"));
            let film = render(&scene.world, &scene.render_settings(), &|_, _| {}).unwrap();
            let lit = film
                .pixels()
                .iter()
                .filter(|p| p.max_element() > 0.0)
                .count();
            if inside {
                assert_eq!(lit, 0, "scale {scale}: {lit} pixels lit through the mesh");
            } else {
                assert!(
                    lit > 100,
                    "scale {scale}: only {lit} pixels lit from outside"
                );
            }
        }
    }
}
