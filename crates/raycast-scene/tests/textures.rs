//! Base-colour textures from every source (the scene's `texture` key, MTL `map_Kd`, glTF
//! `baseColorTexture` as a file, a GLB buffer view and a data URI), probed in rendered
//! pixels; mesh files' emission; and the errors of missing or undecodable images.
//!
//! The assets are made by `tests/data/make_textured.py`: an 8 × 8 checker of four
//! distinct quadrants on the square [-1, 1]² in z = 0, seen from +z by an orthographic
//! camera that frames it exactly, so pixel (1, 1) of an 8 × 8 image looks at the middle
//! of the top-left quadrant, where bilinear filtering blends texels of one colour only.
#![cfg(all(feature = "obj", feature = "gltf"))]

use glam::Vec3;
use raycast_render::{Film, Material, render};
use raycast_scene::Scene;
use std::path::{Path, PathBuf};

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

/// sRGB 8-bit → linear (IEC 61966-2-1), for the expected values.
fn linear(c: u8) -> f32 {
    let c = f32::from(c) / 255.0;
    if c <= 0.040_45 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A scene of one object (`object` keys) and `extra` tables, looking at the square from +z.
fn scene_text(object: &str, extra: &str) -> String {
    format!(
        r#"
[camera]
kind = "orthographic"
eye = [0.0, 0.0, 3.0]
look_at = [0.0, 0.0, 0.0]
height = 2.0

[film]
width = 8
height = 8

[render]
integrator = "cast"

{extra}

[[object]]
{object}
"#
    )
}

fn render_scene(text: &str, dir: &Path) -> Film {
    let scene = Scene::parse(text, "t.toml", dir).unwrap_or_else(|e| panic!("{e}"));
    render(&scene.world, &scene.render_settings(), &|_, _| {}).unwrap()
}

fn close(got: Vec3, want: Vec3, what: &str) {
    assert!(
        (got - want).abs().max_element() < 1e-5,
        "{what}: {got} vs {want}"
    );
}

/// The four quadrants' centres show their colours, each times `factor`, in the colour
/// (the `cast` view of a surface facing the camera is its base colour) and the albedo AOV.
fn probe(film: &Film, factor: Vec3, what: &str) {
    let quadrants = [
        ((1, 1), [255, 0, 0], "top left"),
        ((6, 1), [0, 255, 0], "top right"),
        ((1, 6), [0, 0, 255], "bottom left"),
        ((6, 6), [255, 255, 128], "bottom right"),
    ];
    for ((i, j), srgb, corner) in quadrants {
        let want = Vec3::from_array(srgb.map(linear)) * factor;
        close(film.rgb(i, j), want, &format!("{what}, {corner}"));
        close(
            film.aov(i, j).albedo,
            want,
            &format!("{what}, {corner} albedo"),
        );
    }
}

#[test]
fn mtl_and_gltf_base_colour_textures_render_upright() {
    let dir = data();
    // Kd and baseColorFactor are (1, 1, 0.5): they multiply the image.
    let factor = Vec3::new(1.0, 1.0, 0.5);
    for file in [
        "checker_quad.obj",
        "checker_quad.gltf",
        "checker_quad.glb",
        "checker_datauri.gltf",
    ] {
        let film = render_scene(
            &scene_text(&format!("shape = \"mesh\"\npath = \"{file}\""), ""),
            &dir,
        );
        probe(&film, factor, file);
    }
}

#[test]
fn the_scene_texture_key_loads_png_and_jpeg() {
    let dir = data();
    let lambert = |texture: &str| {
        format!("[[material]]\nname = \"t\"\nkind = \"lambert\"\ntexture = \"{texture}\"\n")
    };
    let object = "shape = \"mesh\"\npath = \"checker_quad.obj\"\nmaterial = \"t\"";
    let film = render_scene(&scene_text(object, &lambert("checker.png")), &dir);
    probe(&film, Vec3::ONE, "texture key, PNG");

    // JPEG, written here by the `image` crate's encoder: lossy, so only near the colours.
    let tmp = std::env::temp_dir().join(format!("raycast-tex-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let img = image::open(dir.join("checker.png")).unwrap();
    img.save(tmp.join("checker.jpg")).unwrap();
    std::fs::copy(dir.join("checker_quad.obj"), tmp.join("checker_quad.obj")).unwrap();
    let film = render_scene(&scene_text(object, &lambert("checker.jpg")), &tmp);
    let (tl, br) = (film.rgb(1, 1), film.rgb(6, 6));
    assert!(tl.x > 0.8 && tl.y < 0.1 && tl.z < 0.1, "{tl}");
    assert!(
        br.x > 0.8 && br.y > 0.8 && (br.z - linear(128)).abs() < 0.1,
        "{br}"
    );
    std::fs::remove_dir_all(&tmp).ok();
}

#[test]
fn one_image_named_twice_is_loaded_once() {
    let text = scene_text(
        "shape = \"mesh\"\npath = \"checker_quad.obj\"\nmaterial = \"b\"",
        "[[material]]\nname = \"a\"\nkind = \"lambert\"\ntexture = \"checker.png\"\n\
         [[material]]\nname = \"b\"\nkind = \"lambert\"\ntexture = \"./checker.png\"\n\
         [[object]]\nshape = \"mesh\"\npath = \"checker_quad.obj\"\n\
         transform = { translate = [0, 0, -5] }\n",
    );
    let s = Scene::parse(&text, "t.toml", &data()).unwrap();
    // The key's image and the MTL's map_Kd are one file.
    assert_eq!(s.world.textures().len(), 1);
}

#[test]
fn missing_and_undecodable_images_name_the_files() {
    let dir = data();
    let d = dir.display().to_string();
    let err = |object: &str, extra: &str| {
        Scene::parse(&scene_text(object, extra), "t.toml", &dir)
            .err()
            .unwrap_or_else(|| panic!("{object} loads"))
            .to_string()
            .replace(&d, "DIR")
    };
    let mesh = |f: &str| format!("shape = \"mesh\"\npath = \"{f}\"");
    // The object table starts on line 17, its `path` on line 19 (`path = ` is 7 columns).
    let at = "t.toml:19:8: key `object[0].path`:";
    let missing = "cannot read: No such file or directory (os error 2)";
    assert_eq!(
        err(&mesh("missing_map.obj"), ""),
        format!(
            "{at} DIR/missing_map.mtl: material \"missing_map\": base-colour texture \
             DIR/no_such.png: {missing}"
        )
    );
    assert_eq!(
        err(&mesh("missing_image.gltf"), ""),
        format!(
            "{at} DIR/missing_image.gltf: material \"checker\": base-colour texture \
             DIR/no_such.png: {missing}"
        )
    );
    let bad = err(&mesh("bad_map.obj"), "");
    assert!(
        bad.starts_with(&format!(
            "{at} DIR/bad_map.mtl: material \"bad_map\": base-colour texture \
             DIR/not_an_image.png: cannot decode the image: "
        )),
        "{bad}"
    );
    let key = err(
        "shape = \"sphere\"\nradius = 1.0\nmaterial = \"t\"",
        "[[material]]\nname = \"t\"\nkind = \"lambert\"\ntexture = \"not_an_image.png\"\n",
    );
    assert!(
        key.starts_with(
            "t.toml:18:11: key `material[0].texture`: DIR/not_an_image.png: cannot decode the image: "
        ),
        "{key}"
    );
}

/// MTL `Ke` and glTF `emissiveFactor` make the part an emitter (and an area light).
#[test]
fn mesh_file_emission_becomes_emitters() {
    for (file, radiance) in [
        ("glowing.obj", Vec3::new(4.0, 2.0, 1.0)),
        ("glowing.gltf", Vec3::new(1.0, 0.5, 0.25)),
    ] {
        let text = scene_text(&format!("shape = \"mesh\"\npath = \"{file}\""), "");
        let s = Scene::parse(&text, "t.toml", &data()).unwrap_or_else(|e| panic!("{e}"));
        let w = &s.world;
        let emitters: Vec<&Material> = w
            .materials()
            .iter()
            .filter(|m| m.emission() != Vec3::ZERO)
            .collect();
        assert_eq!(emitters.len(), 1, "{file}");
        assert_eq!(emitters[0].emission(), radiance, "{file}");
        assert_eq!(w.area_lights().len(), 1, "{file}");
        // The square's area, 4.
        assert!(
            (w.area_lights()[0].shape.area() - 4.0).abs() < 1e-5,
            "{file}"
        );
        // Seen from the front it glows with its radiance (the `cast` view shows emitters
        // by their base colour, radiance scaled into [0, 1]).
        let film = render(w, &s.render_settings(), &|_, _| {}).unwrap();
        close(
            film.rgb(4, 4),
            radiance / radiance.max_element().max(1.0),
            file,
        );
    }
}
