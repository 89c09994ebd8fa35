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
