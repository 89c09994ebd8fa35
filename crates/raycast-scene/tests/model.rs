//! Model files (glTF, GLB, OBJ) as scenes: the file's camera and `KHR_lights_punctual`
//! lights, the framing camera and light rig of a file without them, and the errors of
//! files that cannot be read. The glTF files are made by `tests/data/make_model.py`.
#![cfg(all(feature = "obj", feature = "gltf"))]

use glam::{Vec3, Vec3A};
use raycast_core::Aabb;
use raycast_render::{Film, Integrator, Light, Projection, RenderSettings, render};
use raycast_scene::{Overrides, Scene, SceneError};
use std::path::{Path, PathBuf};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn model(path: &Path) -> Scene {
    Scene::load_model(path, &Overrides::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn render_at(scene: &Scene, width: u32, height: u32) -> Film {
    let settings = RenderSettings {
        width,
        height,
        ..scene.render_settings()
    };
    render(&scene.world, &settings, &|_, _| {}).unwrap()
}

fn luminance(c: Vec3) -> f32 {
    c.dot(Vec3::new(0.2126, 0.7152, 0.0722))
}

/// How many of `film`'s pixels are brighter than `threshold` (luminance).
fn brighter_than(film: &Film, threshold: f32) -> usize {
    film.pixels()
        .iter()
        .filter(|c| luminance(**c) > threshold)
        .count()
}

/// Where world point `p` lands in a `width × height` image of `scene`'s perspective camera,
/// in `[-1, 1]²` (x right, y up), and whether it is in front of the camera.
fn project(scene: &Scene, p: Vec3A, aspect: f32) -> (f32, f32, bool) {
    let cam = &scene.world.camera;
    let Projection::Perspective { tan_half } = cam.projection() else {
        panic!("not a perspective camera")
    };
    let tan_half = tan_half as f32;
    let [u, v, w] = cam.frame_uvw();
    let d = p - cam.eye();
    let depth = -d.dot(w);
    (
        d.dot(u) / (depth * tan_half * aspect),
        d.dot(v) / (depth * tan_half),
        depth > 0.0,
    )
}

fn corners(b: Aabb) -> impl Iterator<Item = Vec3A> {
    (0..8).map(move |k| {
        Vec3A::new(
            if k & 1 == 0 { b.min.x } else { b.max.x },
            if k & 2 == 0 { b.min.y } else { b.max.y },
            if k & 4 == 0 { b.min.z } else { b.max.z },
        )
    })
}

#[test]
fn gltf_camera_and_punctual_lights_make_the_scene() {
    let scene = model(&data("lit_model.gltf"));
    // The film follows the camera's aspect ratio (1.5) at the documented width.
    assert_eq!((scene.film.width, scene.film.height), (640, 427));
    // Everything is Phong and nothing emits: the same rule as scene files picks `phong`.
    assert_eq!(scene.world.integrator, Integrator::Phong);
    // The file's two lights, not the default rig: candela as radiant intensity.
    match scene.world.lights.as_slice() {
        [
            Light::Spot {
                position,
                direction,
                intensity,
                cos_start,
                cos_total,
                falloff: raycast_render::SpotFalloff::Smoothstep,
            },
            Light::Point {
                position: bulb,
                intensity: bulb_intensity,
            },
        ] => {
            assert!((*position - Vec3A::new(1.2, 3.0, 0.0)).length() < 1e-5);
            assert!((*direction + Vec3A::Y).length() < 1e-5, "{direction}");
            assert_eq!(*intensity, Vec3::splat(30.0));
            assert!((cos_start - 0.15f32.cos()).abs() < 1e-5, "{cos_start}");
            assert!((cos_total - 0.25f32.cos()).abs() < 1e-5, "{cos_total}");
            assert!((*bulb - Vec3A::new(0.0, 2.0, 0.0)).length() < 1e-5);
            assert_eq!(*bulb_intensity, Vec3::splat(2.0));
        }
        other => panic!("lights: {other:?}"),
    }

    // Seen from the file's camera (straight down, image right = +x): the red square at
    // the image centre, the floor lit under the spot at x = 1.2 and much darker at x = -1.2.
    let (w, h) = (48, 32);
    let film = render_at(&scene, w, h);
    for (i, j) in [(23, 15), (24, 16)] {
        let c = film.rgb(i, j);
        assert!(c.x > 3.0 * c.y.max(c.z) && c.x > 0.2, "centre {i},{j}: {c}");
    }
    let pixel = |x: f32| {
        let (px, py, front) = project(&scene, Vec3A::new(x, 0.0, 0.0), w as f32 / h as f32);
        assert!(front);
        let i = ((px + 1.0) * 0.5 * w as f32) as u32;
        let j = ((1.0 - py) * 0.5 * h as f32) as u32;
        film.rgb(i, j)
    };
    let (lit, unlit) = (pixel(1.2), pixel(-1.2));
    // Grey floor: no red bias there.
    assert!((lit.x - lit.y).abs() < 1e-3, "{lit}");
    assert!(
        luminance(lit) > 4.0 * luminance(unlit) && luminance(unlit) > 0.0,
        "lit {lit} vs unlit {unlit}"
    );
}

#[test]
fn a_file_without_camera_or_lights_is_framed_and_lit_by_the_rig() {
    let scene = model(&data("framed.glb"));
    assert_eq!((scene.film.width, scene.film.height), (640, 480));
    let bounds = scene.objects[0].bounds;
    // The squares moved by (10, 3, -4): floor [-2, 2]² at y = 0, red square at y = 0.5.
    let want = Aabb::new(Vec3A::new(8.0, 3.0, -6.0), Vec3A::new(12.0, 3.5, -2.0));
    assert!(
        (bounds.min - want.min).abs().max_element() < 1e-5
            && (bounds.max - want.max).abs().max_element() < 1e-5,
        "{bounds:?}"
    );
    // Every corner of the model's bounds lies inside the image, the centre at its middle,
    // seen from the documented direction.
    let aspect = 640.0 / 480.0;
    for p in corners(bounds) {
        let (x, y, front) = project(&scene, p, aspect);
        assert!(front && x.abs() < 1.0 && y.abs() < 1.0, "{p} at {x}, {y}");
    }
    let centre = (bounds.min + bounds.max) * 0.5;
    let (x, y, _) = project(&scene, centre, aspect);
    assert!(x.abs() < 1e-5 && y.abs() < 1e-5);
    let towards = (scene.world.camera.eye() - centre).normalize();
    let documented = Vec3A::from(raycast_scene::FRAMING_DIRECTION).normalize();
    assert!((towards - documented).length() < 1e-5, "{towards}");
    // The default rig: a key and a fill light, both directional.
    assert_eq!(scene.world.lights.len(), 2);
    assert!(
        (scene.world.lights.iter()).all(|l| matches!(l, Light::Directional { .. })),
        "{:?}",
        scene.world.lights
    );
    // The floor is lit: most of the image's model pixels are brighter than ambient alone
    // (0.1 × 0.8), and the red square shows.
    let film = render_at(&scene, 32, 24);
    let lit = brighter_than(&film, 0.2);
    assert!(lit > 32 * 24 / 10, "only {lit} lit pixels");
    assert!(film.pixels().iter().any(|c| c.x > 3.0 * c.y.max(c.z)));
}

#[test]
fn an_orthographic_gltf_camera_sets_height_and_aspect() {
    // raycast-mesh's quad.glb: an orthographic camera with xmag 4, ymag 3 at (0, 0, 10).
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../raycast-mesh/tests/data/quad.glb");
    let scene = model(&path);
    assert_eq!((scene.film.width, scene.film.height), (640, 480));
    let cam = &scene.world.camera;
    match cam.projection() {
        Projection::Orthographic { half_height } => assert!((half_height - 3.0).abs() < 1e-6),
        other => panic!("{other:?}"),
    }
    assert!((cam.eye() - Vec3A::new(0.0, 0.0, 10.0)).length() < 1e-5);
    assert!(
        (cam.frame_uvw()[2] - Vec3A::Z).length() < 1e-5,
        "looks down −z"
    );
}

#[test]
fn an_obj_model_renders_the_bunny() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/bunny.obj");
    let scene = model(&path);
    assert_eq!(scene.world.lights.len(), 2, "the default rig");
    let film = render_at(&scene, 32, 24);
    // Background is black; the framed bunny covers a good part of the image.
    let covered = brighter_than(&film, 0.05);
    assert!(covered > 32 * 24 / 10 && covered < 32 * 24, "{covered}");
    for p in corners(scene.objects[0].bounds) {
        let (x, y, front) = project(&scene, p, 32.0 / 24.0);
        assert!(front && x.abs() < 1.0 && y.abs() < 1.0, "{p} at {x}, {y}");
    }
}

#[test]
fn emissive_models_need_no_rig_and_use_the_path_tracer() {
    // glowing.gltf holds one emitting square and nothing else.
    let scene = model(&data("glowing.gltf"));
    assert!(scene.world.lights.is_empty());
    assert_eq!(scene.world.area_lights().len(), 1);
    assert_eq!(scene.world.integrator, Integrator::Path);
}

#[test]
fn unreadable_models_are_errors_naming_the_file() {
    let dir = std::env::temp_dir().join(format!("raycast-scene-model-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, bytes: &[u8]| {
        let p = dir.join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    };
    let cases = [
        (dir.join("missing.gltf"), "cannot read"),
        (dir.join("missing.obj"), "cannot read"),
        (write("empty.gltf", b""), ""),
        (write("empty.obj", b""), "no triangle mesh"),
        (write("broken.glb", b"glTF\x02\0\0\0"), "GLB"),
        (write("broken.gltf", b"{\"asset\": {\"version\": "), "glTF"),
    ];
    for (path, needle) in &cases {
        let e = Scene::load_model(path, &Overrides::default()).unwrap_err();
        let text = e.to_string();
        let name = path.file_name().unwrap().to_str().unwrap();
        assert!(matches!(e, SceneError::Model { .. }), "{text}");
        assert!(
            text.starts_with(&path.display().to_string()) && text.contains(name),
            "{text}"
        );
        assert!(text.contains(needle), "{text} lacks {needle}");
        // The loader's error stays reachable as the source.
        assert!(std::error::Error::source(&e).is_some(), "{text}");
    }
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_gltf_mesh_object_imports_every_mesh_under_one_transform() {
    let text = r#"
[camera]
eye = [0.0, 10.0, 20.0]
look_at = [0.0, 0.0, 10.0]

[[object]]
shape = "mesh"
path = "lit_model.gltf"
transform = { translate = [0.0, 0.0, 10.0], scale = [2.0, 2.0, 2.0] }
"#;
    let scene = Scene::parse(text, "s.toml", &data("")).unwrap_or_else(|e| panic!("{e}"));
    // Both meshes (the floor and the red square above it), scaled then moved as one.
    assert_eq!(scene.objects.len(), 1);
    let b = scene.objects[0].bounds;
    let want = Aabb::new(Vec3A::new(-4.0, 0.0, 6.0), Vec3A::new(4.0, 1.0, 14.0));
    assert!(
        (b.min - want.min).abs().max_element() < 1e-5
            && (b.max - want.max).abs().max_element() < 1e-5,
        "{b:?}"
    );
    assert_eq!(scene.mesh_files[0].1, 4, "two squares of two triangles");
    // The TOML scene keeps its own camera and lights: the file's are not imported.
    assert!(scene.world.lights.is_empty());
    assert!((scene.world.camera.eye() - Vec3A::new(0.0, 10.0, 20.0)).length() < 1e-5);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 64, ..Default::default() })]

    /// Byte-corrupted and truncated copies of the model files either load as scenes or
    /// fail with an error naming the copy; none panics.
    #[test]
    fn corrupted_models_never_panic(
        file in 0usize..3,
        edits in proptest::collection::vec((proptest::prelude::any::<usize>(), proptest::prelude::any::<u8>()), 0..8),
        keep in 0.0f64..=1.0,
    ) {
        let (name, ext) = [("lit_model.gltf", "gltf"), ("framed.glb", "glb"), ("glowing.obj", "obj")][file];
        let mut bytes = std::fs::read(data(name)).unwrap();
        for (at, b) in edits {
            let n = bytes.len();
            bytes[at % n] = b;
        }
        bytes.truncate((bytes.len() as f64 * keep).ceil() as usize);
        let dir = std::env::temp_dir().join(format!("raycast-scene-corrupt-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(format!("copy.{ext}"));
        std::fs::write(&path, &bytes).unwrap();
        // The OBJ copy finds its MTL library (or not) beside it; either loads.
        if let Err(e) = Scene::load_model(&path, &Overrides::default()) {
            let text = e.to_string();
            proptest::prop_assert!(text.starts_with(&path.display().to_string()), "{}", text);
            proptest::prop_assert!(!text.contains('\n'), "{}", text);
        }
    }
}
