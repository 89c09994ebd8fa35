//! The pbrt reader: a located error per kind of mistake (in the file, and in an included
//! file), the tree it makes of each supported directive, and `scenes/pbrt/spheres.pbrt`
//! rendering the same pixels as its TOML twin.

use super::*;
use crate::Scene;
use crate::tree::Value;

/// The error of the pbrt scene `text` (named `t.pbrt`, includes from `dir`).
fn error_in(text: &str, dir: &Path) -> String {
    match Scene::parse(text, "t.pbrt", dir) {
        Ok(_) => panic!("the scene compiled"),
        Err(e) => e.to_string(),
    }
}

fn error(text: &str) -> String {
    error_in(text, Path::new("."))
}

/// The tree of `text`.
fn tree(text: &str) -> Node<'static> {
    match read(text, "t.pbrt", Path::new(".")) {
        Ok((_, root)) => root,
        Err(e) => panic!("{e}"),
    }
}

/// The numbers of an array node.
fn floats(n: &Node<'_>) -> Vec<f64> {
    match &n.value {
        Value::Array(items) => items
            .iter()
            .map(|i| match i.value {
                Value::Float(x) => x,
                Value::Int(k) => k as f64,
                _ => f64::NAN,
            })
            .collect(),
        _ => Vec::new(),
    }
}

fn item<'n>(root: &'n Node<'static>, section: &str, k: usize) -> &'n Node<'static> {
    match &root.get(section).expect("section").value {
        Value::Array(items) => &items[k],
        _ => panic!("{section} is not a list"),
    }
}

fn string<'n>(n: &'n Node<'_>, key: &str) -> &'n str {
    n.get(key).and_then(Node::as_str).unwrap_or("")
}

const HEAD: &str = "LookAt 0 0 5  0 0 0  0 1 0\nCamera \"perspective\"\nWorldBegin\n";

#[test]
fn each_kind_of_mistake_is_located_at_its_directive_or_parameter() {
    let cases = [
        (
            format!("{HEAD}Fooo 1 2\n"),
            "t.pbrt:4:1: unknown directive `Fooo`",
        ),
        (
            format!("{HEAD}Shape \"curve\" \"point3 P\" [0 0 0]\n"),
            "t.pbrt:4:7: shape \"curve\" is unsupported (the supported: sphere, cylinder, disk, trianglemesh, plymesh, bilinearmesh)",
        ),
        (
            format!("{HEAD}Shape \"sphere\"\n  \"string radius\" \"big\"\n"),
            "t.pbrt:5:3: `Shape \"sphere\"`: parameter `radius` is declared `string`, expected `float`",
        ),
        (
            format!("{HEAD}Shape \"sphere\" \"float radius\" [1 2]\n"),
            "t.pbrt:4:31: `Shape \"sphere\"`: parameter `radius` needs 1 values (got 2)",
        ),
        (
            format!("{HEAD}Shape \"sphere\" \"float radius\" 1 \"float bumpiness\" 2\n"),
            "t.pbrt:4:33: `Shape \"sphere\"`: parameter `float bumpiness` is unsupported",
        ),
        (
            "LookAt 0 0 5  0 0 0  0 1 0\nCamera \"perspective\"\n".to_owned(),
            "t.pbrt:3:1: no `WorldBegin`: the file describes no world",
        ),
        (
            "LookAt 0 0 5  0 0 0  0 1 0\nShape \"sphere\"\n".to_owned(),
            "t.pbrt:2:1: `Shape` before `WorldBegin` (it describes the world)",
        ),
        (
            format!("{HEAD}AttributeBegin\nAttributeEnd\nAttributeEnd\n"),
            "t.pbrt:6:1: `AttributeEnd` without a `AttributeBegin` before it",
        ),
        (
            format!("{HEAD}AttributeBegin\nShape \"sphere\"\n"),
            "t.pbrt:4:1: `AttributeBegin` is never closed",
        ),
        (
            format!("{HEAD}Include \"no-such-file.pbrt\"\n"),
            "t.pbrt:4:9: cannot read \"./no-such-file.pbrt\": No such file or directory (os error 2)",
        ),
        (
            format!("{HEAD}Material \"hair\"\n"),
            "t.pbrt:4:10: material \"hair\" is unsupported (the supported: diffuse, coateddiffuse, dielectric, thindielectric, conductor, interface)",
        ),
        (
            format!("{HEAD}LightSource \"goniometric\"\n"),
            "t.pbrt:4:13: light \"goniometric\" is unsupported (the supported: point, spot, distant, infinite)",
        ),
        (
            format!(
                "{HEAD}LightSource \"infinite\" \"rgb L\" [1 1 1] \"string filename\" \"sky.exr\"\n"
            ),
            "t.pbrt:4:24: `LightSource \"infinite\"`: give `L` or `filename`, not both",
        ),
        (
            format!("{HEAD}Shape \"sphere\" \"float radius\" [ 1\n"),
            "t.pbrt:4:31: `Shape \"sphere\"`: parameter `radius`: `[` never closed",
        ),
        (
            format!("{HEAD}Shape \"sphere\" \"float radius\" 1x\n"),
            "t.pbrt:4:31: `Shape \"sphere\"`: parameter `radius`: `1x` is not a number",
        ),
        (
            format!("{HEAD}Translate 1 2\n"),
            "t.pbrt:4:1: `Translate` takes 3 numbers (got 2)",
        ),
        (
            format!("{HEAD}Shape \"sphere\" # unterminated\n\"float radius 1\n"),
            "t.pbrt:5:16: line break inside a string (close it with `\"` first)",
        ),
        (
            format!("{HEAD}Shape \"bilinearmesh\" \"point3 P\" [0 0 0  1 0 0  0 1 0  1 1 1]\n"),
            "t.pbrt:4:1: `Shape \"bilinearmesh\"`: a patch that is not a flat parallelogram is unsupported (only those are quads)",
        ),
        (
            format!("{HEAD}WorldEnd\n"),
            "t.pbrt:4:1: `WorldEnd` is pbrt-v3's (pbrt-v4 files end without it)",
        ),
    ];
    for (text, want) in cases {
        assert_eq!(error(&text), want, "{text}");
    }
}

#[test]
fn the_compiles_errors_point_into_the_pbrt_file() {
    assert_eq!(
        error(&format!("{HEAD}Shape \"sphere\" \"float radius\" -1\n")),
        "t.pbrt:4:31: key `object[0].radius`: must be > 0 (got -1)"
    );
    assert_eq!(
        error(&format!(
            "{HEAD}NamedMaterial \"nowhere\"\nShape \"sphere\"\n"
        )),
        "t.pbrt:4:15: key `object[0].material`: no material named \"nowhere\" (known: none are defined)"
    );
}

/// A folder of its own under the system's temporary folder, for files a test writes.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("raycast-pbrt-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn errors_in_an_included_file_name_that_file_and_its_line() {
    let dir = scratch("include");
    std::fs::write(
        dir.join("inner.pbrt"),
        "# inner\nShape \"sphere\"\n  \"float radius\" -2\n",
    )
    .unwrap();
    std::fs::write(dir.join("bad.pbrt"), "\n\n  Shape \"torus\"\n").unwrap();
    let inner = dir.join("inner.pbrt").display().to_string();
    let bad = dir.join("bad.pbrt").display().to_string();
    let text = format!("{HEAD}Include \"inner.pbrt\"\n");
    assert_eq!(
        error_in(&text, &dir),
        format!("{inner}:3:18: key `object[0].radius`: must be > 0 (got -2)")
    );
    let text = format!("{HEAD}Include \"bad.pbrt\"\nFooo\n");
    assert!(error_in(&text, &dir).starts_with(&format!("{bad}:3:9: shape \"torus\"")));
    // After the include, bytes are the including file's again.
    std::fs::write(dir.join("ok.pbrt"), "Shape \"sphere\"\n").unwrap();
    let text = format!("{HEAD}Import \"ok.pbrt\"\nFooo\n");
    assert_eq!(
        error_in(&text, &dir),
        "t.pbrt:5:1: unknown directive `Fooo`"
    );
    // An import's state stays in it; what it defines is kept.
    std::fs::write(dir.join("defs.pbrt"), "MakeNamedMaterial \"m\" \"string type\" \"diffuse\"\nNamedMaterial \"m\"\nTranslate 5 0 0\n").unwrap();
    let text = format!(
        "{HEAD}Import \"defs.pbrt\"\nShape \"sphere\"\nNamedMaterial \"m\"\nShape \"sphere\"\n"
    );
    let (_, root) = read(&text, "t.pbrt", &dir).unwrap();
    let (a, b) = (item(&root, "object", 0), item(&root, "object", 1));
    assert!(
        a.get("transform").is_none(),
        "the import's `Translate` leaked"
    );
    assert_eq!(
        (string(a, "material"), string(b, "material")),
        ("#default", "m")
    );
    std::fs::write(dir.join("loop.pbrt"), "Include \"loop.pbrt\"\n").unwrap();
    let lp = dir.join("loop.pbrt").display().to_string();
    assert_eq!(
        error_in(&format!("{HEAD}Include \"loop.pbrt\"\n"), &dir),
        format!("{lp}:1:9: \"loop.pbrt\" includes itself")
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_camera_is_pbrts_left_handed_view_and_its_shorter_axis_fov() {
    let root = tree(&format!(
        "Film \"rgb\" \"integer xresolution\" 30 \"integer yresolution\" 60\n{HEAD}"
    ));
    let cam = root.get("camera").unwrap();
    assert_eq!(floats(cam.get("eye").unwrap()), [0.0, 0.0, 5.0]);
    assert!(matches!(
        cam.get("mirror_x").unwrap().value,
        Value::Bool(true)
    ));
    // 90° across the shorter (horizontal) axis of a 1:2 image: tan(fov_y/2) = 2.
    let Value::Float(fov_y) = cam.get("fov_y").unwrap().value else {
        panic!()
    };
    assert!(
        (fov_y - 2.0 * 2f64.atan().to_degrees()).abs() < 1e-9,
        "{fov_y}"
    );
    // `Scale -1 1 1` before `LookAt` unmirrors the image.
    let root = tree(
        "Scale -1 1 1\nLookAt 0 0 5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 30\nWorldBegin\n",
    );
    let cam = root.get("camera").unwrap();
    assert!(cam.get("mirror_x").is_none());
    // The same view as a matrix: the frame read back from it.
    let m = look_at([1.0, 2.0, 3.0, 0.0, 0.5, 0.0, 0.0, 1.0, 0.0]).unwrap();
    let cols = m.to_cols_array().map(|x| x.to_string()).join(" ");
    let root = tree(&format!(
        "Transform [{cols}]\nCamera \"perspective\"\nWorldBegin\n"
    ));
    let cam = root.get("camera").unwrap();
    let eye = floats(cam.get("eye").unwrap());
    let look = floats(cam.get("look_at").unwrap());
    let dir = DVec3::from_slice(&look) - DVec3::from_slice(&eye);
    let want = (DVec3::new(0.0, 0.5, 0.0) - DVec3::new(1.0, 2.0, 3.0)).normalize();
    assert!((DVec3::from_slice(&eye) - DVec3::new(1.0, 2.0, 3.0)).length() < 1e-12);
    assert!((dir - want).length() < 1e-12);
    assert!(matches!(
        cam.get("mirror_x").unwrap().value,
        Value::Bool(true)
    ));
}

#[test]
fn options_map_to_the_renderers_terms() {
    let root = tree(
        "Sampler \"stratified\" \"integer xsamples\" 3 \"integer ysamples\" 5\n\
         Integrator \"path\" \"integer maxdepth\" 3\n\
         Film \"rgb\" \"integer xresolution\" 100 \"integer yresolution\" 50\n\
         LookAt 0 0 5  0 0 0  0 1 0\nCamera \"perspective\"\nWorldBegin\n",
    );
    let film = root.get("film").unwrap();
    assert!(matches!(film.get("spp").unwrap().value, Value::Int(15)));
    assert!(matches!(film.get("width").unwrap().value, Value::Int(100)));
    let render = root.get("render").unwrap();
    // pbrt's maxdepth 3 (bounces) is Mitsuba's and raycast's max_depth 4 (segments).
    assert!(matches!(
        render.get("max_depth").unwrap().value,
        Value::Int(4)
    ));
    assert_eq!(string(render, "filter"), "gaussian");
    // pbrt's defaults, not raycast's: 1280×720, 16 spp, maxdepth 5.
    let root = tree(HEAD);
    let film = root.get("film").unwrap();
    assert!(matches!(film.get("width").unwrap().value, Value::Int(1280)));
    assert!(matches!(film.get("spp").unwrap().value, Value::Int(16)));
    assert!(matches!(
        root.get("render").unwrap().get("max_depth").unwrap().value,
        Value::Int(6)
    ));
}

#[test]
fn materials_become_the_scene_kinds() {
    let root = tree(&format!(
        "{HEAD}Material \"conductor\" \"spectrum eta\" \"metal-Au-eta\" \"spectrum k\" \"metal-Au-k\"\n\
         Material \"conductor\" \"float roughness\" 0.09\n\
         Material \"conductor\" \"rgb eta\" [0.2 0.9 1.1] \"rgb k\" [3 2.5 2] \"float uroughness\" 0.04 \"float vroughness\" 0.16\n\
         Material \"coateddiffuse\" \"rgb reflectance\" [0.1 0.2 0.3] \"float roughness\" 0\n\
         Material \"coateddiffuse\" \"float roughness\" 0.25 \"bool remaproughness\" false \"float eta\" 1.6\n\
         Material \"dielectric\" \"float eta\" 1.33\n\
         Material \"dielectric\" \"float roughness\" 0.01\n\
         Material \"thindielectric\"\n\
         Material \"diffuse\"\n"
    ));
    let m = |k| item(&root, "material", k);
    assert_eq!(
        (string(m(0), "kind"), string(m(0), "metal")),
        ("conductor", "Au")
    );
    assert_eq!(
        (string(m(1), "kind"), string(m(1), "metal")),
        ("rough_conductor", "Cu")
    );
    assert_eq!(
        floats(&Node {
            span: 0..0,
            value: Value::Array(vec![m(1).get("alpha").unwrap().clone()])
        }),
        [0.3]
    );
    assert_eq!(string(m(2), "kind"), "rough_conductor");
    assert_eq!(floats(m(2).get("eta").unwrap()), [0.2, 0.9, 1.1]);
    let alpha = |n: &Node<'_>, k| match n.get(k).map(|v| &v.value) {
        Some(Value::Float(x)) => *x,
        _ => f64::NAN,
    };
    assert!(
        (alpha(m(2), "alpha_u") - 0.2).abs() < 1e-12
            && (alpha(m(2), "alpha_v") - 0.4).abs() < 1e-12
    );
    assert_eq!(string(m(3), "kind"), "plastic");
    assert_eq!(floats(m(3).get("diffuse").unwrap()), [0.1, 0.2, 0.3]);
    assert_eq!(string(m(4), "kind"), "rough_plastic");
    assert_eq!((alpha(m(4), "alpha"), alpha(m(4), "ior")), (0.25, 1.6));
    assert_eq!((string(m(5), "kind"), alpha(m(5), "ior")), ("glass", 1.33));
    assert_eq!(
        (string(m(6), "kind"), alpha(m(6), "alpha")),
        ("rough_glass", 0.1)
    );
    assert_eq!(string(m(7), "kind"), "thin_glass");
    assert_eq!(
        (string(m(8), "kind"), floats(m(8).get("diffuse").unwrap())),
        ("lambert", vec![0.5; 3])
    );
    let e = error(&format!(
        "{HEAD}Material \"conductor\" \"spectrum eta\" \"metal-Au-eta\" \"spectrum k\" \"metal-Ag-k\"\n"
    ));
    assert_eq!(
        e,
        "t.pbrt:4:37: `Material \"conductor\"`: `eta` and `k` name different metals"
    );
    let e = error(&format!(
        "{HEAD}Material \"conductor\" \"spectrum eta\" \"metal-CuZn-eta\" \"spectrum k\" \"metal-CuZn-k\"\n"
    ));
    assert!(
        e.starts_with("t.pbrt:4:37: `Material \"conductor\"`: the spectra \"metal-CuZn-eta\""),
        "{e}"
    );
}

#[test]
fn shapes_and_the_default_material() {
    let root = tree(&format!(
        "{HEAD}Shape \"sphere\" \"float radius\" 2 \"float zmin\" -1 \"float phimax\" 180\n\
         MakeNamedMaterial \"air\" \"string type\" \"interface\"\n\
         AttributeBegin\nNamedMaterial \"air\"\nShape \"sphere\"\nAttributeEnd\n\
         Translate 1 2 3\n\
         Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0 1 1 0] \"integer indices\" [0 1 2 2 1 3] \"point2 uv\" [0 0 1 0 0 1 1 1]\n\
         Shape \"cylinder\" \"float zmax\" 2\n"
    ));
    let o = |k| item(&root, "object", k);
    let Value::Array(objects) = &root.get("object").unwrap().value else {
        panic!()
    };
    // The interface sphere has no surface: left out.
    assert_eq!(objects.len(), 3);
    assert_eq!(string(o(0), "shape"), "sphere");
    assert_eq!(string(o(0), "material"), "#default");
    assert!(o(0).get("z_max").is_none() && o(0).get("z_min").is_some());
    assert_eq!(string(o(1), "shape"), "triangles");
    assert_eq!(floats(item(o(1), "indices", 1)), [2.0, 1.0, 3.0]);
    let xf = o(1).get("transform").unwrap().get("matrix").unwrap();
    assert_eq!(floats(xf)[..4], [1.0, 0.0, 0.0, 1.0]);
    assert_eq!(floats(xf)[4..8], [0.0, 1.0, 0.0, 2.0]);
    assert_eq!(string(o(2), "shape"), "cylinder");
    assert_eq!(
        floats(&Node {
            span: 0..0,
            value: Value::Array(vec![o(2).get("z_min").unwrap().clone()])
        }),
        [-1.0]
    );
    let m = item(&root, "material", 0);
    assert_eq!(
        (string(m, "name"), floats(m.get("diffuse").unwrap())),
        ("#default", vec![0.5; 3])
    );
}

#[test]
fn emitters_face_where_pbrt_says() {
    let area = "AreaLightSource \"diffuse\" \"rgb L\" [2 3 4] \"float scale\" 2\n";
    let root = tree(&format!(
        "{HEAD}AttributeBegin\n{area}ReverseOrientation\n\
         Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0]\n\
         Shape \"bilinearmesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0 1 1 0]\n\
         Shape \"disk\" \"float height\" 0.5\nAttributeEnd\n"
    ));
    let o = |k| item(&root, "object", k);
    let m = item(&root, "material", 0);
    assert_eq!(
        (string(m, "kind"), floats(m.get("radiance").unwrap())),
        ("emissive", vec![4.0, 6.0, 8.0])
    );
    assert_eq!(string(o(0), "material"), string(m, "name"));
    // Reversed: the triangle wound the other way, the quad's edges swapped, the disk
    // mirrored in its plane (z ↦ 1 − z).
    assert_eq!(floats(item(o(0), "indices", 0)), [0.0, 2.0, 1.0]);
    assert_eq!(
        (
            floats(o(1).get("edge_u").unwrap()),
            floats(o(1).get("edge_v").unwrap())
        ),
        (vec![0.0, 1.0, 0.0], vec![1.0, 0.0, 0.0])
    );
    let xf = floats(o(2).get("transform").unwrap().get("matrix").unwrap());
    assert_eq!(xf[8..12], [0.0, 0.0, -1.0, 1.0]);
    let e = error(&format!(
        "{HEAD}AttributeBegin\n{area}Scale 1 1 -1\nShape \"sphere\"\nAttributeEnd\n"
    ));
    assert!(
        e.starts_with("t.pbrt:7:1: `Shape \"sphere\"`: an emitting sphere facing inwards"),
        "{e}"
    );
    // Two-sided: the material says so, and no side needs turning (nor is refused).
    let both = "AreaLightSource \"diffuse\" \"bool twosided\" true\n";
    let root = tree(&format!(
        "{HEAD}AttributeBegin\n{both}ReverseOrientation\n\
         Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0]\nScale 1 1 -1\nShape \"sphere\"\nAttributeEnd\n"
    ));
    let m = item(&root, "material", 0);
    assert!(matches!(
        m.get("two_sided").map(|n| &n.value),
        Some(Value::Bool(true))
    ));
    assert_eq!(
        floats(item(item(&root, "object", 0), "indices", 0)),
        [0.0, 1.0, 2.0]
    );
    assert_eq!(string(item(&root, "object", 1), "shape"), "sphere");
}

#[test]
fn lights_are_placed_by_the_transform() {
    let root = tree(&format!(
        "{HEAD}Translate 0 1 0\n\
         LightSource \"point\" \"rgb I\" [1 2 3] \"point3 from\" [1 0 0]\n\
         LightSource \"spot\" \"point3 from\" [0 0 0] \"point3 to\" [0 -1 0] \"float coneangle\" 20\n\
         Rotate 90 0 1 0\n\
         LightSource \"distant\" \"rgb L\" [2 2 2] \"float scale\" 0.5\n\
         LightSource \"infinite\" \"rgb L\" [0.1 0.2 0.3]\n"
    ));
    let l = |k| item(&root, "light", k);
    assert_eq!(
        (string(l(0), "kind"), floats(l(0).get("position").unwrap())),
        ("point", vec![1.0, 1.0, 0.0])
    );
    assert_eq!(floats(l(0).get("intensity").unwrap()), [1.0, 2.0, 3.0]);
    assert_eq!(floats(l(1).get("direction").unwrap()), [0.0, -1.0, 0.0]);
    assert_eq!(
        floats(&Node {
            span: 0..0,
            value: Value::Array(vec![l(1).get("falloff_deg").unwrap().clone()])
        }),
        [5.0]
    );
    // +z turned 90° about y is +x: the light travels from `from` to `to`.
    let d = floats(l(2).get("direction").unwrap());
    assert!(
        (d[0] - 1.0).abs() < 1e-12 && d[1].abs() < 1e-12 && d[2].abs() < 1e-12,
        "{d:?}"
    );
    assert_eq!(
        (string(l(2), "kind"), floats(l(2).get("intensity").unwrap())),
        ("directional", vec![1.0; 3])
    );
    assert_eq!(
        floats(root.get("environment").unwrap().get("radiance").unwrap()),
        [0.1, 0.2, 0.3]
    );
}

/// The repository's `scenes/pbrt` folder.
fn scenes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/pbrt")
}

#[test]
fn the_pbrt_scene_renders_the_pixels_of_its_toml_twin() {
    let render = |file: &str| {
        let s = Scene::load(&scenes().join(file)).unwrap();
        let settings = raycast_render::RenderSettings {
            width: 32,
            height: 24,
            ..s.render_settings()
        };
        raycast_render::render(&s.world, &settings, &|_, _| {}).unwrap()
    };
    let (toml, pbrt) = (render("spheres.toml"), render("spheres.pbrt"));
    assert!(toml.pixels().iter().any(|p| p.max_element() > 0.1));
    let same = toml
        .pixels()
        .iter()
        .zip(pbrt.pixels())
        .all(|(a, b)| a.to_array().map(f32::to_bits) == b.to_array().map(f32::to_bits));
    assert!(same, "the renders differ");
    let s = Scene::load(&scenes().join("spheres.pbrt")).unwrap();
    assert_eq!(s.objects.len(), 6);
}

#[test]
fn ply_meshes_and_image_textures_keep_their_paths() {
    let root = tree(&format!(
        "{HEAD}Texture \"wood\" \"spectrum\" \"imagemap\" \"string filename\" \"wood.png\"\n\
         Material \"diffuse\" \"texture reflectance\" \"wood\"\n\
         Shape \"plymesh\" \"string filename\" \"meshes/bunny.ply\"\n"
    ));
    let o = item(&root, "object", 0);
    assert_eq!(
        (string(o, "shape"), string(o, "path")),
        ("mesh", "meshes/bunny.ply")
    );
    let m = item(&root, "material", 0);
    assert_eq!(
        (string(m, "kind"), string(m, "texture")),
        ("lambert", "wood.png")
    );
    assert!(m.get("diffuse").is_none());
    let e = error(&format!(
        "{HEAD}Material \"diffuse\" \"texture reflectance\" \"oak\"\n"
    ));
    assert_eq!(
        e,
        "t.pbrt:4:42: `Material \"diffuse\"`: no texture \"oak\" is defined"
    );
    let e = error(&format!(
        "{HEAD}Texture \"c\" \"spectrum\" \"checkerboard\"\n"
    ));
    assert!(
        e.starts_with("t.pbrt:4:24: `Texture \"c\"`: class \"checkerboard\" is unsupported"),
        "{e}"
    );
}

#[test]
fn inline_meshes_compile_their_mistakes_located_and_emitters_face_their_front() {
    let e = error(&format!(
        "{HEAD}Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0]\n  \"integer indices\" [0 1 5]\n"
    ));
    assert_eq!(
        e,
        "t.pbrt:5:21: key `object[0].indices`: index 5 (triangle 0) is out of range: there are 3 positions"
    );
    let e = error(&format!(
        "{HEAD}Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0] \"normal N\" [0 0 1]\n"
    ));
    assert_eq!(
        e,
        "t.pbrt:4:64: key `object[0].normals`: has 1 entries for 3 positions (one per position)"
    );
    // An emitter facing the camera (pbrt's front: a triangle's counter-clockwise side, a
    // patch's ∂p/∂u × ∂p/∂v, a disk's +z) lights the image; reversed, it is dark, unless
    // it is `twosided`.
    let lit_by = |sides: &str, reverse: &str, shape: &str| {
        let text = format!(
            "{HEAD}AttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [1 1 1]{sides}\n{reverse}{shape}\nAttributeEnd\n"
        );
        let s = Scene::parse(&text, "t.pbrt", Path::new(".")).unwrap();
        let settings = raycast_render::RenderSettings {
            width: 8,
            height: 8,
            spp: 1,
            ..s.render_settings()
        };
        let film = raycast_render::render(&s.world, &settings, &|_, _| {}).unwrap();
        film.pixels()[8 * 4 + 4].x
    };
    let lit = |reverse: &str, shape: &str| lit_by("", reverse, shape);
    for shape in [
        "Shape \"trianglemesh\" \"point3 P\" [-1 -1 0 1 -1 0 -1 1 0 1 1 0] \"integer indices\" [0 1 2 2 1 3]",
        "Shape \"bilinearmesh\" \"point3 P\" [-1 -1 0 1 -1 0 -1 1 0 1 1 0]",
        "Shape \"disk\" \"float height\" 0.5",
    ] {
        assert_eq!(
            (lit("", shape), lit("ReverseOrientation\n", shape)),
            (1.0, 0.0),
            "{shape}"
        );
        let both = " \"bool twosided\" true";
        assert_eq!(
            (
                lit_by(both, "", shape),
                lit_by(both, "ReverseOrientation\n", shape)
            ),
            (1.0, 1.0),
            "{shape}, two-sided"
        );
    }
}

#[test]
fn named_coordinate_systems_restore_their_transform() {
    let root = tree(&format!(
        "{HEAD}Translate 1 0 0\nCoordinateSystem \"here\"\nTranslate 0 5 0\nCoordSysTransform \"here\"\n\
         Shape \"sphere\"\nCoordSysTransform \"world\"\nShape \"sphere\"\n"
    ));
    let xf = floats(
        item(&root, "object", 0)
            .get("transform")
            .unwrap()
            .get("matrix")
            .unwrap(),
    );
    assert_eq!((xf[3], xf[7]), (1.0, 0.0));
    assert!(item(&root, "object", 1).get("transform").is_none());
    let e = error(&format!("{HEAD}CoordSysTransform \"there\"\n"));
    assert_eq!(
        e,
        "t.pbrt:4:19: `CoordSysTransform`: no coordinate system \"there\" is defined"
    );
}

/// Writes the `n × n` (or `n × m`) EXR `name` in `dir` whose texel at map coordinates
/// `uv` (its centre) is `colour(uv)`.
#[cfg(feature = "exr")]
fn write_map(
    dir: &Path,
    name: &str,
    (w, h): (u32, u32),
    colour: impl Fn(glam::Vec2) -> glam::Vec3,
) {
    let mut film = raycast_render::Film::new(w, h);
    for j in 0..h {
        for i in 0..w {
            let uv = glam::Vec2::new((i as f32 + 0.5) / w as f32, (j as f32 + 0.5) / h as f32);
            film.set(i, j, colour(uv), raycast_render::AovSample::MISS, 1);
        }
    }
    film.write_exr(&dir.join(name), &[]).unwrap();
}

/// pbrt-v4's image infinite light is the equal-area square map in the light's frame,
/// which the CTM places (`Rotate -90 1 0 0`, the usual preface, turns its `+z` to `+y`),
/// times `scale`: the tree names the map, its layout, scale and transform, and the
/// compiled environment shows the map's upper half (`z > 0` in its frame) overhead. A map
/// that is not square is an error at its file name.
#[cfg(feature = "exr")]
#[test]
fn an_image_infinite_light_is_an_equal_area_map_placed_by_the_ctm() {
    use glam::{Vec3, Vec3A};
    let dir = scratch("infinite");
    let (up, down) = (Vec3::new(1.0, 0.5, 0.25), Vec3::splat(0.1));
    write_map(&dir, "sky.exr", (16, 16), |uv| {
        if raycast_render::equal_area_square_to_sphere(uv).z > 0.0 {
            up
        } else {
            down
        }
    });
    write_map(&dir, "wide.exr", (8, 4), |_| up);
    let text = format!(
        "{HEAD}AttributeBegin\nRotate -90 1 0 0\nLightSource \"infinite\" \"string filename\" \"sky.exr\" \"float scale\" 2\nAttributeEnd\nShape \"sphere\"\n"
    );
    let (_, root) = read(&text, "t.pbrt", &dir).unwrap();
    let env = root.get("environment").unwrap();
    assert_eq!(string(env, "map"), "sky.exr");
    assert_eq!(string(env, "layout"), "equal_area");
    let m = floats(env.get("transform").unwrap().get("matrix").unwrap());
    // Row-major: the light's +z (third column) is the world's +y.
    assert!(
        (m[6] - 1.0).abs() < 1e-12 && m[2].abs() < 1e-12 && m[10].abs() < 1e-12,
        "{m:?}"
    );
    let scene = Scene::parse(&text, "t.pbrt", &dir).unwrap();
    let sky = scene.world.environment.as_ref().unwrap();
    for d in [
        Vec3A::Y,
        Vec3A::new(0.3, 0.9, -0.2).normalize(),
        Vec3A::new(-0.5, 0.2, 0.4).normalize(),
    ] {
        assert_eq!(sky.radiance(d), 2.0 * up, "{d}");
        assert_eq!(sky.radiance(-d), 2.0 * down, "{d}");
    }
    let wide = text.replace("sky.exr", "wide.exr");
    assert_eq!(
        error_in(&wide, &dir),
        "t.pbrt:6:42: key `environment.map`: wide.exr: an equal-area map must be square, not 8×4"
    );
}
