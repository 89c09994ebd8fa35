//! `shape = "mesh"` with a PLY file, and the `flip_normals` and `face_normals` keys, seen in
//! rendered pixels: one triangle in `z = 0` wound to face `+z`, whose vertex normals lean
//! towards `+x` by `acos 0.8`, under a directional light shining straight down `−z`.
#![cfg(feature = "ply")]

use raycast_render::render;
use raycast_scene::Scene;
use std::path::PathBuf;

const PLY: &str = "ply
format ascii 1.0
element vertex 3
property float x
property float y
property float z
property float nx
property float ny
property float nz
element face 1
property list uchar int vertex_indices
end_header
-4 -4 0 0.6 0 0.8
4 -4 0 0.6 0 0.8
0 4 0 0.6 0 0.8
3 0 1 2
";

/// A tent without normals: two slopes at 45° meeting at a ridge along y at x = 0, z = 1.
const TENT: &str = "ply
format ascii 1.0
element vertex 6
property float x
property float y
property float z
element face 2
property list uchar int vertex_indices
end_header
-1 -4 0
0 -4 1
0 4 1
-1 4 0
1 -4 0
1 4 0
4 0 1 2 3
4 1 4 5 2
";

/// The folder holding `tri.ply` and `tent.ply`, written once for all tests (they run in parallel).
fn folder() -> PathBuf {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("raycast-scene-ply-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("tri.ply"), PLY).unwrap();
        std::fs::write(dir.join("tent.ply"), TENT).unwrap();
        dir
    })
    .clone()
}

/// The scene of every test: an orthographic `width × 3` view down `−z` (`height` world
/// units high) of the mesh file `mesh` made of `material` (`white`, a lambert, or `glow`,
/// an emitter) and carrying `keys`, under a directional light along `−z`, by the path
/// tracer to depth 2.
fn scene(mesh: &str, (width, height): (u32, f32), material: &str, keys: &str) -> Scene {
    let text = format!(
        r#"
[camera]
kind = "orthographic"
eye = [0.0, 0.0, 3.0]
look_at = [0.0, 0.0, 0.0]
height = {height:?}

[film]
width = {width}
height = 3

[render]
integrator = "path"
max_depth = 2

[[light]]
kind = "directional"
direction = [0.0, 0.0, -1.0]
intensity = [1.0, 1.0, 1.0]

[[material]]
name = "white"
kind = "lambert"
diffuse = [1.0, 1.0, 1.0]

[[material]]
name = "glow"
kind = "emissive"
radiance = [2.0, 2.0, 2.0]

[[object]]
shape = "mesh"
path = "{mesh}"
material = "{material}"
{keys}
"#
    );
    Scene::parse(&text, "ply.toml", &folder()).unwrap_or_else(|e| panic!("{e}"))
}

/// The red channel of pixel `k` of `scene`'s render.
fn red(scene: &Scene, k: usize) -> f32 {
    let film = render(&scene.world, &scene.render_settings(), &|_, _| {}).unwrap();
    film.pixels()[k].x
}

/// The centre pixel's red channel of a 3 × 3 view of the triangle, the mesh object made of
/// `material` and carrying `keys`.
fn centre(material: &str, keys: &str) -> f32 {
    let scene = scene("tri.ply", (3, 1.0), material, keys);
    assert!(scene.features.contains("ply"), "{:?}", scene.features);
    assert_eq!(scene.mesh_files[0].1, 1);
    red(&scene, 4)
}

#[test]
fn face_normals_replace_the_files_vertex_normals_in_shading() {
    let smooth = centre("white", "");
    let faces = centre("white", "face_normals = true");
    // Lambert under a light along the geometric normal: cos = 0.8 with the leaning vertex
    // normals, 1 with the triangle's own.
    assert!((smooth / faces - 0.8).abs() < 1e-3, "{smooth} {faces}");
    assert!((faces - 1.0 / std::f32::consts::PI).abs() < 1e-3, "{faces}");
    assert_eq!(centre("white", "face_normals = false"), smooth);
}

#[test]
fn flip_normals_turns_the_triangle_over() {
    // An emitter shines from its front (the winding's side) only: the camera on +z sees
    // the triangle glow, and black once it is turned over.
    assert_eq!(centre("glow", ""), 2.0);
    assert_eq!(centre("glow", "flip_normals = false"), 2.0);
    assert_eq!(centre("glow", "flip_normals = true"), 0.0);
    let text = "[camera]\neye = [0, 0, 3]\nlook_at = [0, 0, 0]\n[[object]]\nshape = \"mesh\"\n\
                path = \"tri.ply\"\nflip_normals = 1\n";
    let e = Scene::parse(text, "bad.toml", &folder())
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("bad.toml:7:16: key `object[0].flip_normals`: invalid type"),
        "{e}"
    );
}

/// The red channel of pixel `(x, 1)` of a 4 × 3 view of the tent, under the light along `−z`.
fn tent(keys: &str, x: usize) -> f32 {
    red(&scene("tent.ply", (4, 1.5), "white", keys), 4 + x)
}

#[test]
fn smooth_normals_bend_the_shading_of_a_mesh_without_normals() {
    // Pixel 1 looks at x = −0.25 on the left slope: its face normal makes cos 45°; the
    // angle-weighted normals, (0, 0, 1) at the ridge and the slope's at its foot, lean it
    // towards the light.
    let (flat, smooth) = (tent("", 1), tent("smooth_normals = true", 1));
    let cos45 = std::f32::consts::FRAC_1_SQRT_2 / std::f32::consts::PI;
    assert!((flat - cos45).abs() < 1e-4, "{flat}");
    assert!(smooth > 1.2 * flat, "{smooth} {flat}");
    // Symmetric about the ridge.
    assert!((tent("smooth_normals = true", 2) - smooth).abs() < 1e-4);
    // A file with normals keeps them.
    assert_eq!(
        centre("white", "smooth_normals = true"),
        centre("white", "")
    );
    let e = Scene::parse(
        "[camera]\neye = [0, 0, 3]\nlook_at = [0, 0, 0]\n[[object]]\nshape = \"mesh\"\n\
         path = \"tent.ply\"\nface_normals = true\nsmooth_normals = true\n",
        "both.toml",
        &folder(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("both.toml:8:18: key `object[0].smooth_normals`: use either"),
        "{e}"
    );
}
